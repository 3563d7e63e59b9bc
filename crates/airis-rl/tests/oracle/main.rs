//! The native engine against burn (the `burn` feature; one test binary): every
//! native network draws the numbers of its burn module, and computes the same
//! outputs and gradients (weights, biases, inputs, initial states) as burn's
//! autodiff, to 1e-5; the one Adam follows burn's.
//!
//! `cargo test -p airis-rl --features burn --test oracle`

#![cfg(feature = "burn")]
#![allow(clippy::needless_range_loop)] // index loops read like the formulas here

mod common;
mod kernels;
mod modules;
mod offpolicy;
