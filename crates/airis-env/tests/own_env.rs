//! The recipe's own env (examples/own_env.rs) passes check_env, its bad config is an
//! `EnvError::Custom`, and a normalised stack fails with the hint until frozen.

#[path = "../examples/own_env.rs"]
mod own_env;

#[test]
fn the_recipes_own_env_and_its_wrapper_stacks_behave_as_documented() {
    own_env::main().unwrap();
}
