//! Conformance of every shipped variant (`configs/*.toml`, embedded as
//! `airis::variants::FILES`) through the one `Learner` interface:
//! - built, iterated, saved, dropped and resumed, it ends with the same log and the
//!   same final policy as an uninterrupted run of the same seed;
//! - every action it sends the env lies in the env's action space and is finite.

use airis::env::{BoxSpace, Env, EnvError, Snapshot, Step, UavIrsConfig, UavIrsEnv};
use airis::rl::{Learner, NoCallback};
use airis::study::RunSpec;
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

/// The env, counting the actions outside its action space (or non-finite).
struct Checked {
    env: UavIrsEnv,
    bad: Arc<AtomicUsize>,
}

impl Env for Checked {
    type Info = <UavIrsEnv as Env>::Info;
    fn observation_space(&self) -> &BoxSpace {
        self.env.observation_space()
    }
    fn action_space(&self) -> &BoxSpace {
        self.env.action_space()
    }
    fn reset(&mut self, seed: Option<u64>) -> (&[f64], &Self::Info) {
        self.env.reset(seed)
    }
    fn step(&mut self, action: &[f64]) -> Result<Step<'_, Self::Info>, EnvError> {
        let s = self.env.action_space();
        let inside = action.iter().enumerate().all(|(i, a)| a.is_finite() && *a >= s.low[i] && *a <= s.high[i]);
        if !inside {
            self.bad.fetch_add(1, Ordering::Relaxed);
        }
        self.env.step(action)
    }
}

impl Snapshot for Checked {
    type State = <UavIrsEnv as Snapshot>::State;
    fn snapshot(&self) -> Self::State {
        self.env.snapshot()
    }
    fn restore(&mut self, state: &Self::State) -> Result<(), EnvError> {
        self.env.restore(state)
    }
}

/// Deterministic actions of `learner`'s policy on the first observations of a fixed
/// episode.
fn probe(learner: &dyn Learner, cfg: &UavIrsConfig) -> Vec<Vec<f64>> {
    let mut env = UavIrsEnv::new(cfg.clone()).unwrap();
    let mut policy = learner.policy().unwrap();
    let mut state = policy.initial_state();
    let mut obs = env.reset(Some(11)).0.to_vec();
    (0..5)
        .map(|_| {
            let (a, next) = policy.act(&obs, state.clone());
            state = next;
            obs = env.step(&a).unwrap().obs.to_vec();
            a
        })
        .collect()
}

#[test]
fn every_shipped_variant_resumes_exactly_and_acts_inside_its_action_space() {
    let scenario = UavIrsConfig { horizon: 30, ..UavIrsConfig::single_user() };
    for (stem, _) in airis::variants::FILES {
        let variant = airis::variants::get(stem).unwrap();
        let spec = RunSpec {
            variant,
            scenario_name: "conformance".into(),
            scenario: scenario.clone(),
            seed: 5,
            episodes: 1,
            eval: Default::default(),
        };
        let env_cfg = spec.env_config();
        // Three iterations: PPO's rollouts, or the off-policy warm-up and learning.
        let mut algo = spec.learner_config().unwrap();
        let per_iteration = algo.ppo().map(|c| c.n_envs * c.n_steps).unwrap_or(0);
        let steps = if per_iteration > 0 { 3 * per_iteration } else { 1500 };
        algo = algo.for_run(5, steps);
        if let Some(c) = algo.loop_mut() {
            c.steps_per_iteration = 500;
        }
        let bad = Arc::new(AtomicUsize::new(0));
        let envs = || {
            (0..algo.n_envs())
                .map(|_| Checked { env: UavIrsEnv::new(env_cfg.clone()).unwrap(), bad: bad.clone() })
                .collect::<Vec<_>>()
        };
        let mut whole = algo.build(envs()).unwrap();
        airis::rl::learner::run(whole.as_mut(), &mut NoCallback).unwrap();
        assert_eq!(whole.iterations(), 3, "{stem}");

        let dir = std::env::temp_dir().join(format!("airis-conformance-{stem}-{}", std::process::id()));
        let mut first = algo.build(envs()).unwrap();
        first.iterate(&mut NoCallback).unwrap();
        first.save_checkpoint(&dir, serde_json::json!({"stem": stem})).unwrap();
        drop(first);
        let (mut resumed, user) = algo.resume(envs(), &dir).unwrap();
        assert_eq!(user["stem"], *stem);
        airis::rl::learner::run(resumed.as_mut(), &mut NoCallback).unwrap();
        std::fs::remove_dir_all(&dir).ok();

        assert!(!whole.log().episodes.is_empty(), "{stem}: no episode finished");
        assert_eq!(whole.log().episodes, resumed.log().episodes, "{stem}: the resumed run's episodes differ");
        assert_eq!(whole.steps(), resumed.steps(), "{stem}");
        assert_eq!(probe(whole.as_ref(), &env_cfg), probe(resumed.as_ref(), &env_cfg), "{stem}: final policies differ");
        assert_eq!(bad.load(Ordering::Relaxed), 0, "{stem}: actions outside the action space");
    }
}
