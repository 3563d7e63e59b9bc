//! Experience storage: the off-policy learners' replay buffer.

pub mod replay;

pub use replay::{Batch, ReplayBuffer};
