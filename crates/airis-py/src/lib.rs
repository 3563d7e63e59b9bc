#![doc = include_str!("../README.md")]
//!
//! Implementation details:
//! 1. [`env::EnvCore`]: one env (the UAV-IRS MDP of `airis-env` or its Pendulum-v1),
//!    reset and stepped from Python; observations come back as new `float64` arrays,
//!    infos as dicts (rates in Mbit/s, energy in J, positions in m).
//! 2. [`vector::VectorCore`]: N copies stepped in one call with the GIL released,
//!    written into caller-owned numpy arrays, with Gymnasium's two autoreset modes
//!    (next-step, the default of Gymnasium 1.x, and same-step with the final
//!    observation kept).
//! 3. [`physics`]: the channel and energy models on numpy arrays (steering vectors,
//!    LoS links, phase control, the cascaded gain of paper Eq. (3) and the rate of
//!    Eq. (4) with the corrections of `docs/model.md`, the propulsion power of Eq. (9)).
//! 4. [`config`]: scenario configs from TOML or JSON files, JSON text (what the
//!    Python side makes of a dict) and JSON overrides, merged key by key.
//! 5. Nothing panics across the boundary: every input is checked by the Rust
//!    validators (`EnvError`, `ChannelError`, `EnergyError`), whose messages name the
//!    field and what is allowed.

use pyo3::prelude::*;

pub mod config;
pub mod env;
pub mod error;
pub mod physics;
pub mod vector;

/// The extension module `airis._airis`.
#[pymodule]
fn _airis(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<env::EnvCore>()?;
    m.add_class::<vector::VectorCore>()?;
    m.add_function(wrap_pyfunction!(config::default_config_json, m)?)?;
    m.add_function(wrap_pyfunction!(env::env_core_from_state, m)?)?;
    physics::register(m)?;
    Ok(())
}
