//! A variant's teacher: a reference planner whose flights warm-start the learner
//! (behaviour cloning, [`airis_rl::demo`]), an airis extension beyond the paper.
//!
//! Implementation details:
//! 1. The teacher flies `episodes` episodes of the run's own scenario, episode `k`
//!    reset with `child_seed(seed, Demonstration, k)`: a stream of its own, disjoint
//!    from the training episodes and the held-out evaluation episodes.
//! 2. Its flights are replayed (the user paths are exogenous, so a replay meets the
//!    same users) to record the observation before each action, the action and the
//!    reward: the learner sees exactly what it would have seen flying them.
//! 3. The planner needs `phase_mode = "control"` and displacement actions.
//! 4. Demonstrations cost env episodes that the training budget does not count:
//!    `teacher.json` in the run folder says how many, and the return they reached.

use crate::error::StudyError;
use airis_env::uav_irs::planner::{Foresight, Planner, SearchConfig};
use airis_env::{Env, SeedPurpose, UavIrsConfig, UavIrsEnv, child_seed};
use airis_rl::{Demonstrations, WarmStartConfig, WarmStartStats};
use serde::{Deserialize, Serialize};

/// The teacher of a variant (`[teacher]` in its TOML).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TeacherConfig {
    /// What the planner knows of the users (default `causal`: only what the learner
    /// sees).
    pub foresight: Foresight,
    /// Episodes it demonstrates (default 100).
    pub episodes: usize,
    /// Its search effort (default beam 8, 8 headings, horizon 5: 98.9% of the
    /// default planners' return at a fifth of their cost, docs/reproduction.md).
    pub search: SearchConfig,
    /// How the learner trains on the demonstrations.
    pub warm_start: WarmStartConfig,
}

impl Default for TeacherConfig {
    fn default() -> Self {
        Self {
            foresight: Foresight::Causal,
            episodes: 100,
            search: SearchConfig { beam: 8, headings: 8, horizon: 5, ..SearchConfig::default() },
            warm_start: WarmStartConfig::default(),
        }
    }
}

impl TeacherConfig {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), StudyError> {
        if self.episodes == 0 || self.episodes > 100_000 {
            return Err(crate::error::invalid("teacher.episodes", self.episodes, "1 to 100000"));
        }
        Planner::new(self.foresight, self.search)?;
        self.warm_start.validate()?;
        Ok(())
    }
}

/// What a run's teacher did (its `teacher.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TeacherReport {
    /// The teacher's config.
    pub teacher: TeacherConfig,
    /// Demonstrated env steps.
    pub steps: usize,
    /// The teacher's mean return over its episodes.
    pub mean_return: f64,
    /// The warm start's final fits.
    pub fit: WarmStartStats,
    /// Seconds the planner flew and the learner fitted.
    pub wall_s: f64,
}

/// The teacher's demonstrations on `scenario` for a run of seed `seed`, and their
/// mean return.
pub fn demonstrations(
    scenario: &UavIrsConfig,
    teacher: &TeacherConfig,
    seed: u64,
) -> Result<(Demonstrations, f64), StudyError> {
    let planner = Planner::new(teacher.foresight, teacher.search)?;
    let mut env = UavIrsEnv::new(scenario.clone())?;
    let (od, ad) = (env.observation_space().dim(), env.action_space().dim());
    let mut demos = Demonstrations::new(od, ad);
    let mut total = 0.0;
    for k in 0..teacher.episodes {
        let reset = child_seed(seed, SeedPurpose::Demonstration, k as u64);
        let flown = planner.fly(&mut env, reset, |_, _| {})?;
        total += flown.ret;
        let mut obs = env.reset(Some(reset)).0.to_vec();
        for a in &flown.actions {
            let s = env.step(a)?;
            demos.push(&obs, a, s.reward);
            obs.clear();
            obs.extend_from_slice(s.obs);
        }
        demos.end_episode();
    }
    Ok((demos, total / teacher.episodes as f64))
}
