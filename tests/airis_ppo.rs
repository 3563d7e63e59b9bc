//! The shipped airis variant (`configs/airis_ppo.toml`) learns at a small budget:
//! warm-started by its causal teacher (40 demonstrated episodes of 100 slots) and then
//! trained by PPO for 30 episodes, its policy flies the held-out episodes far better
//! than the same learner trained without the teacher, and reaches at least a quarter
//! of the causal planner's return on the same episodes. On this machine: 2.54 against
//! 0.09 without the teacher and 6.06 for the planner (0.42 of it).
//! `results/diag_issue28` holds its 3000-episode runs (`teacher_vel_s*`).

use airis::env::uav_irs::planner::{Foresight, Planner, SearchConfig};
use airis::env::{UavIrsConfig, UavIrsEnv};
use airis::rl::NoCallback;
use airis::study::eval::{evaluate_policy, held_out_seed};
use airis::study::{RunSpec, teacher};

const HORIZON: usize = 100;
const EPISODES: usize = 30;
const HELD_OUT: usize = 5;

/// The mean held-out return of the variant after `EPISODES` PPO episodes, warm-started
/// by its teacher (with `demos` demonstrated episodes) or not.
fn trained_return(spec: &RunSpec, demos: Option<usize>) -> f64 {
    let env_cfg = spec.env_config();
    let algo = spec.learner_config().unwrap();
    let envs = (0..algo.n_envs()).map(|_| UavIrsEnv::new(env_cfg.clone()).unwrap()).collect();
    let mut learner = algo.build(envs).unwrap();
    if let Some(episodes) = demos {
        let t = teacher::TeacherConfig { episodes, ..spec.variant.teacher.clone().unwrap() };
        teacher::warm_start(learner.as_mut(), &env_cfg, &t, spec.seed).unwrap();
    }
    airis::rl::learner::run(learner.as_mut(), &mut NoCallback).unwrap();
    let rows = evaluate_policy(learner.policy().unwrap().as_mut(), &env_cfg, HELD_OUT, EPISODES).unwrap();
    rows.iter().map(|r| r.m.ret).sum::<f64>() / HELD_OUT as f64
}

#[test]
fn airis_ppo_with_its_teacher_beats_ppo_alone_and_reaches_a_quarter_of_the_causal_planner() {
    let variant = airis::variants::get("airis_ppo").unwrap();
    let scenario = UavIrsConfig { horizon: HORIZON, ..UavIrsConfig::single_user() };
    let spec = RunSpec {
        variant,
        scenario_name: "single_user".into(),
        scenario,
        seed: 1,
        episodes: EPISODES,
        eval: Default::default(),
    };
    let taught = trained_return(&spec, Some(40));
    let alone = trained_return(&spec, None);
    let planner = Planner::new(Foresight::Causal, SearchConfig::default()).unwrap();
    let mut env = UavIrsEnv::new(spec.env_config()).unwrap();
    let causal = (0..HELD_OUT).map(|k| planner.fly(&mut env, held_out_seed(k), |_, _| {}).unwrap().ret).sum::<f64>()
        / HELD_OUT as f64;
    println!("held-out return: taught {taught:.2}, alone {alone:.2}, causal planner {causal:.2}");
    assert!(taught >= 0.25 * causal, "taught {taught:.2} vs causal planner {causal:.2}");
    assert!(taught >= alone + 1.0, "taught {taught:.2} vs alone {alone:.2}");
}
