#![doc = include_str!("../README.md")]
//!
//! ```
//! use airis_energy::{PropulsionConfig, PropulsionModel};
//! let uav = PropulsionModel::new(PropulsionConfig::default())?;
//! let hover = uav.hover_power_w();
//! let cruise = uav.power_w(10.0, 0.0)?;
//! assert!(cruise < hover); // forward flight is cheaper than hover
//! # Ok::<(), airis_energy::EnergyError>(())
//! ```

pub mod error;
pub mod rotary_wing;

pub use error::EnergyError;
pub use rotary_wing::{PropulsionConfig, PropulsionModel, SEARCH_MAX_SPEED_M_S};
