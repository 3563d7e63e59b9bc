//! The shipped airis variants learn at a small budget (episodes of 100 slots, 30 PPO
//! episodes after the teacher, 5 held-out episodes):
//! - AIRIS-PPO (`configs/airis_ppo.toml`), warm-started by its causal teacher (40
//!   demonstrated episodes), flies the held-out episodes far better than the same
//!   learner trained without the teacher, and reaches at least a quarter of the causal
//!   planner's return. On this machine: 2.54 against 0.09 without the teacher and 6.06
//!   for the planner (0.42 of it). `results/diag_issue28` holds its 3000-episode runs
//!   (`teacher_vel_s*`).
//! - AIRIS-DAgger (`configs/airis_dagger.toml`, issue 39), its categorical policy
//!   cloned from 20 demonstrated episodes and refined by 3 DAgger rounds of 10, beats
//!   AIRIS-PPO's Gaussian clone of the same 20 demonstrations trained alike, and
//!   reaches two fifths of the planner's return. On this machine: 2.68 against 0.95
//!   for the Gaussian clone and 6.06 for the planner (0.44 of it).
//!   `results/single_user` holds its
//!   3000-episode runs (`airis_dagger__single_user__s*`).

use airis::env::uav_irs::planner::{Foresight, Planner, SearchConfig};
use airis::env::{UavIrsConfig, UavIrsEnv};
use airis::rl::NoCallback;
use airis::study::eval::{evaluate_policy, held_out_seed};
use airis::study::{RunSpec, teacher};

const HORIZON: usize = 100;
const EPISODES: usize = 30;
const HELD_OUT: usize = 5;

/// The run spec of the shipped variant `stem` at the test's budget.
fn spec(stem: &str) -> RunSpec {
    let variant = airis::variants::get(stem).unwrap();
    let scenario = UavIrsConfig { horizon: HORIZON, ..UavIrsConfig::single_user() };
    RunSpec {
        variant,
        scenario_name: "single_user".into(),
        scenario,
        seed: 1,
        episodes: EPISODES,
        eval: Default::default(),
    }
}

/// The causal beam planner's mean held-out return on `spec`'s env.
fn planner_return(spec: &RunSpec) -> f64 {
    let planner = Planner::new(Foresight::Causal, SearchConfig::default()).unwrap();
    let mut env = UavIrsEnv::new(spec.env_config()).unwrap();
    (0..HELD_OUT).map(|k| planner.fly(&mut env, held_out_seed(k), |_, _| {}).unwrap().ret).sum::<f64>()
        / HELD_OUT as f64
}

/// The mean held-out return of the variant after `EPISODES` PPO episodes, warm-started
/// by its teacher (with `demos` demonstrated episodes and `rounds` DAgger rounds of 10
/// episodes) or not.
fn trained_return(spec: &RunSpec, demos: Option<usize>, rounds: usize) -> f64 {
    let env_cfg = spec.env_config();
    let algo = spec.learner_config().unwrap();
    let envs = (0..algo.n_envs()).map(|_| UavIrsEnv::new(env_cfg.clone()).unwrap()).collect();
    let mut learner = algo.build(envs).unwrap();
    if let Some(episodes) = demos {
        let t = teacher::TeacherConfig {
            episodes,
            dagger_rounds: rounds,
            dagger_episodes: 10,
            ..spec.variant.teacher.clone().unwrap()
        };
        teacher::warm_start(learner.as_mut(), &env_cfg, &t, spec.seed).unwrap();
    }
    airis::rl::learner::run(learner.as_mut(), &mut NoCallback).unwrap();
    let rows = evaluate_policy(learner.policy().unwrap().as_mut(), &env_cfg, HELD_OUT, EPISODES).unwrap();
    rows.iter().map(|r| r.m.ret).sum::<f64>() / HELD_OUT as f64
}

#[test]
fn airis_ppo_with_its_teacher_beats_ppo_alone_and_reaches_a_quarter_of_the_causal_planner() {
    let spec = spec("airis_ppo");
    let taught = trained_return(&spec, Some(40), 0);
    let alone = trained_return(&spec, None, 0);
    let causal = planner_return(&spec);
    println!("held-out return: taught {taught:.2}, alone {alone:.2}, causal planner {causal:.2}");
    assert!(taught >= 0.25 * causal, "taught {taught:.2} vs causal planner {causal:.2}");
    assert!(taught >= alone + 1.0, "taught {taught:.2} vs alone {alone:.2}");
}

#[test]
fn airis_dagger_beats_the_gaussian_clone_and_reaches_two_fifths_of_the_planner() {
    let dagger = trained_return(&spec("airis_dagger"), Some(20), 3);
    let gaussian = trained_return(&spec("airis_ppo"), Some(20), 0);
    let causal = planner_return(&spec("airis_dagger"));
    println!("held-out return: AIRIS-DAgger {dagger:.2}, AIRIS-PPO {gaussian:.2}, causal beam planner {causal:.2}");
    assert!(dagger >= 0.4 * causal, "AIRIS-DAgger {dagger:.2} vs causal planner {causal:.2}");
    assert!(dagger >= gaussian + 1.0, "AIRIS-DAgger {dagger:.2} vs AIRIS-PPO {gaussian:.2}");
}
