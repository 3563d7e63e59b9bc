//! airis-rl's tests on the native engine (one test binary): checkpoints and their
//! compatibility, PPO's learning, determinism and exact resume, the off-policy
//! learners, the unit formulas, and the warm start.

#![allow(clippy::needless_range_loop)] // index loops read like the formulas here

mod compat;
mod defaults;
mod learning;
mod offpolicy;
mod unit;
mod warm_start;
