//! Wrappers: time limit, observation normalisation, action rescale and clip, and
//! episode statistics. Each is an [`crate::Env`] around an inner env.

mod normalize;
mod rescale;
mod stats;
mod time_limit;

pub use normalize::{NormalizeObservation, RunningMeanStd};
pub use rescale::RescaleAction;
pub use stats::EpisodeStatistics;
pub use time_limit::TimeLimit;
