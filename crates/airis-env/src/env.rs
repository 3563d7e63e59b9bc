//! The Gymnasium-shaped environment trait.
//!
//! Implementation details:
//! 1. `reset(seed)` returns the first observation and info; `Some(seed)` reseeds the
//!    env's own RNG (`ChaCha8Rng::seed_from_u64`), `None` continues its stream.
//! 2. `step(action)` returns a [`Step`] that borrows the env's buffers: stepping
//!    allocates nothing. Truncation (a time limit) is kept apart from termination,
//!    because value targets bootstrap on truncation and not on termination.
//! 3. Bad actions (wrong length, NaN, infinite) are errors, never silent NaN.
//! 4. Infos are typed per env; [`StepInfo`] exposes their scalar metrics by name so
//!    that generic code (logging, the trainer) can aggregate them.

use crate::error::EnvError;
use crate::space::BoxSpace;

/// The scalar metrics of a step's info, for generic aggregation.
pub trait StepInfo {
    /// Names of the scalars, in the order [`StepInfo::scalars`] writes them.
    fn scalar_names(&self) -> Vec<String>;
    /// Writes the scalars into `out` (length `scalar_names().len()`).
    fn scalars(&self, out: &mut [f64]);
}

/// An info with no metrics.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct NoInfo;

impl StepInfo for NoInfo {
    fn scalar_names(&self) -> Vec<String> {
        Vec::new()
    }
    fn scalars(&self, _out: &mut [f64]) {}
}

/// One transition, borrowing the env's buffers.
#[derive(Debug)]
pub struct Step<'a, I> {
    /// The next observation.
    pub obs: &'a [f64],
    /// The reward of this transition.
    pub reward: f64,
    /// Whether a terminal state was reached (no bootstrap).
    pub terminated: bool,
    /// Whether the episode was cut by a time limit (bootstrap from `obs`).
    pub truncated: bool,
    /// The typed info.
    pub info: &'a I,
}

impl<I> Step<'_, I> {
    /// `terminated || truncated`.
    pub fn done(&self) -> bool {
        self.terminated || self.truncated
    }
}

/// A Gymnasium-shaped environment with Box spaces and `f64` vectors.
pub trait Env {
    /// The typed per-step info.
    type Info: StepInfo;

    /// The observation space.
    fn observation_space(&self) -> &BoxSpace;

    /// The action space.
    fn action_space(&self) -> &BoxSpace;

    /// Starts an episode; `Some(seed)` reseeds the env's RNG.
    fn reset(&mut self, seed: Option<u64>) -> (&[f64], &Self::Info);

    /// Applies `action` (length `action_space().dim()`, finite).
    fn step(&mut self, action: &[f64]) -> Result<Step<'_, Self::Info>, EnvError>;
}
