//! The uniform-random policy as a baseline: "does training beat random?"

use crate::env::Env;
use crate::error::EnvError;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// The mean undiscounted return of `episodes` episodes of uniform-random actions
/// (from `ChaCha8Rng::seed_from_u64(seed)`), resetting episode `k` with
/// [`child_seed`](crate::child_seed)`(seed, Baseline, k)`.
///
/// ```
/// use airis_env::{Pendulum, random_policy_return};
/// let r = random_policy_return(&mut Pendulum::new(), 5, 0).unwrap();
/// assert!(r < -500.0); // random play never balances the pendulum
/// ```
pub fn random_policy_return<E: Env>(env: &mut E, episodes: usize, seed: u64) -> Result<f64, EnvError> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let space = env.action_space().clone();
    let mut total = 0.0;
    for k in 0..episodes {
        let reset = crate::seeding::child_seed(seed, crate::seeding::SeedPurpose::Baseline, k as u64);
        let out =
            crate::run_episode(env, Some(reset), |_, a| space.sample_into(&mut rng, a), |_, _| Ok::<(), EnvError>(()))?;
        total += out.ret;
    }
    Ok(total / episodes.max(1) as f64)
}
