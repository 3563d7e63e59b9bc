//! The interface every learning algorithm implements, and the deterministic policy
//! it hands out.
//!
//! - [`Learner`]: training step by step ([`Learner::iterate`]), the log, the current
//!   [`Policy`], and exact checkpoints. PPO ([`crate::Trainer`]) and the off-policy
//!   learners ([`crate::offpolicy::OffPolicy`]) implement it; [`crate::AlgoConfig`]
//!   builds and resumes any of them from a config.
//! - [`Policy`]: observation and recurrent state in, action out.
//! - [`evaluate`]: deterministic episodes of a policy through
//!   [`airis_env::run_episode`], the one episode loop of the workspace.

use crate::demo::{Demonstrations, WarmStartConfig, WarmStartStats};
use crate::error::RlError;
use crate::log::{Callback, Control, TrainLog};
use airis_env::{Env, EnvError, SeedPurpose, child_seed, run_episode};
use std::path::Path;

/// A policy's recurrent state between two steps: the hidden state `h` and the cell
/// state `c` (the GRU carries `c` unchanged), `[hidden]` each; both empty for a
/// feed-forward policy.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PolicyState {
    /// Hidden state.
    pub h: Vec<f32>,
    /// Cell state.
    pub c: Vec<f32>,
}

impl PolicyState {
    /// The zero state of a `hidden`-wide cell (empty for 0).
    ///
    /// ```
    /// let s = airis_rl::PolicyState::zeros(3);
    /// assert_eq!((s.h, s.c), (vec![0.0; 3], vec![0.0; 3]));
    /// ```
    pub fn zeros(hidden: usize) -> Self {
        Self { h: vec![0.0; hidden], c: vec![0.0; hidden] }
    }
}

/// A deterministic policy: observation and recurrent state in, action out.
pub trait Policy {
    /// The recurrent state at an episode's start (empty for feed-forward policies).
    fn initial_state(&self) -> PolicyState;

    /// The action for `obs` (in the env's action space) and the next state.
    fn act(&mut self, obs: &[f64], state: PolicyState) -> (Vec<f64>, PolicyState);
}

/// Runs one episode of `policy` on `env` reset with `seed`, carrying its recurrent
/// state; `observe` sees the reset (`None`) and each step's reward and info.
pub fn policy_episode<E, P, X>(
    policy: &mut P,
    env: &mut E,
    seed: Option<u64>,
    observe: impl FnMut(Option<f64>, &E::Info) -> Result<(), X>,
) -> Result<airis_env::EpisodeOutcome, X>
where
    E: Env,
    P: Policy + ?Sized,
    X: From<EnvError>,
{
    let mut state = Some(policy.initial_state());
    let act = |obs: &[f64], a: &mut [f64]| {
        let s0 = state.take().unwrap_or_else(|| policy.initial_state());
        let (action, s) = policy.act(obs, s0);
        state = Some(s);
        a.copy_from_slice(&action);
    };
    run_episode(env, seed, act, observe)
}

/// The returns of `episodes` deterministic episodes, episode `k` reset with
/// `child_seed(seed, Evaluation, k)`.
pub fn evaluate<E: Env, P: Policy + ?Sized>(
    policy: &mut P,
    env: &mut E,
    episodes: usize,
    seed: u64,
) -> Result<Vec<f64>, EnvError> {
    (0..episodes)
        .map(|k| {
            let reset = child_seed(seed, SeedPurpose::Evaluation, k as u64);
            policy_episode(policy, env, Some(reset), |_, _| Ok::<(), EnvError>(())).map(|o| o.ret)
        })
        .collect()
}

/// A learning algorithm in training.
pub trait Learner {
    /// The algorithm's config tag, e.g. `ppo` or `sac`.
    fn algo(&self) -> &'static str;

    /// One training iteration: a PPO rollout and update, or `steps_per_iteration`
    /// off-policy env steps, each followed by a gradient step. `cb` sees every
    /// finished episode; a checkpoint may be saved between iterations.
    fn iterate(&mut self, cb: &mut dyn Callback) -> Result<Control, RlError>;

    /// Iterations done.
    fn iterations(&self) -> usize;

    /// Iterations in the step budget.
    fn total_iterations(&self) -> usize;

    /// Env steps done.
    fn steps(&self) -> usize;

    /// The log so far.
    fn log(&self) -> &TrainLog;

    /// The current deterministic policy, detached from training, or an error if the
    /// learner's networks cannot be read back (never a default in their place).
    fn policy(&self) -> Result<Box<dyn Policy>, RlError>;

    /// Trains the fresh learner on a teacher's `demos` before its first iteration
    /// (behaviour cloning, [`crate::demo`]); returns the fits' final errors. A
    /// learner without a warm start says so with a config error.
    fn warm_start(&mut self, demos: &Demonstrations, cfg: &WarmStartConfig) -> Result<WarmStartStats, RlError> {
        let _ = (demos, cfg);
        Err(crate::error::cfg_err("teacher", self.algo(), "a learner with a warm start (ppo with an mlp actor)"))
    }

    /// Saves everything needed to continue exactly (networks, optimisers, buffers,
    /// RNGs, env snapshots, the log and the caller's `user` data) to the checkpoint
    /// directory `dir`, atomically.
    fn save_checkpoint(&self, dir: &Path, user: serde_json::Value) -> Result<(), RlError>;
}

/// Iterates `learner` until its budget is spent or `cb` stops it; returns whether
/// the budget was reached.
pub fn run(learner: &mut dyn Learner, cb: &mut dyn Callback) -> Result<bool, RlError> {
    while learner.iterations() < learner.total_iterations() {
        if learner.iterate(cb)? == Control::Stop {
            return Ok(false);
        }
    }
    Ok(true)
}
