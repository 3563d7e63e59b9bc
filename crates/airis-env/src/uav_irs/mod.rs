//! The UAV-IRS environment of the EPPO paper: config, MDP, fairness, the evaluation
//! metrics of an episode, and the reference planners.

pub mod config;
pub mod env;
pub mod fairness;
pub mod metrics;
pub mod planner;
