//! The UAV-IRS environment of the EPPO paper: config, MDP and fairness.

pub mod config;
pub mod env;
pub mod fairness;
