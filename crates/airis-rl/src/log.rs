//! Training callbacks and the per-episode log shared by every learner.

use crate::ppo::UpdateStats;
use serde::{Deserialize, Serialize};

/// Whether training goes on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Control {
    /// Keep training.
    Continue,
    /// Stop after this call (early stopping).
    Stop,
}

/// Hooks for progress and early stopping. Every method has a default.
pub trait Callback {
    /// After each finished episode.
    fn on_episode(&mut self, _episode: &EpisodeLog, _metric_names: &[String]) -> Control {
        Control::Continue
    }
    /// After each update.
    fn on_update(&mut self, _stats: &UpdateStats) -> Control {
        Control::Continue
    }
}

/// No callbacks.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoCallback;
impl Callback for NoCallback {}

/// One finished training episode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpisodeLog {
    /// Episode number (0-based, in finishing order).
    pub episode: usize,
    /// Env steps done when it finished.
    pub steps: usize,
    /// Which env copy ran it.
    pub env_index: usize,
    /// Undiscounted env return (before any scaling or NECSA revision).
    pub ret: f64,
    /// Length in steps.
    pub length: usize,
    /// Per-step means of the env's info scalars (see [`TrainLog::metric_names`]).
    pub metrics: Vec<f64>,
    /// Fraction of the episode's steps whose sampled action had an entry outside
    /// the action space, clipped before the env saw it (0 under tanh squashing).
    #[serde(default)]
    pub clipped_frac: f64,
}

/// Everything a training run logged.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TrainLog {
    /// Names of [`EpisodeLog::metrics`].
    pub metric_names: Vec<String>,
    /// Episodes in finishing order.
    pub episodes: Vec<EpisodeLog>,
    /// Update statistics.
    pub updates: Vec<UpdateStats>,
}
