#![doc = include_str!("../README.md")]
#![cfg_attr(docsrs, feature(doc_cfg))]
//!
//! ## Conventions
//! (`docs/conventions.md` in the repository has them all.)
//! - Frame: metres, z up; the IRS lies in the y-z plane at the UAV's position.
//! - Angles in radians; phases wrapped to `[-pi, pi)`.
//! - Element `i = m_r M_c + m_c`, 0-based, rows along z, columns along y.
//! - `[a(u)]_i = exp(j 2 pi l/lambda (m_c u_y + m_r u_z))`, with `u` the unit vector
//!   from the IRS to the other node (`sin(phi) cos(psi) = u_y`, `sin(psi) = u_z`).
//! - Powers in watts inside, dB/dBm only in config fields named `_db`/`_dbm_hz`.
//!   Rates in bit/s.
//!
//! ## Example: the paper's geometry
//! ```
//! use airis_channel::{ChannelConfig, ChannelModel, Fading, PhaseControl};
//! use airis_geom::Point3;
//! use rand::SeedableRng;
//! let model = ChannelModel::new(ChannelConfig { fading: Fading::LosOnly, ..Default::default() })?;
//! let su = Point3::new(-200.0, 0.0, 25.0);
//! let irs = Point3::new(305.0, 205.0, 100.0);
//! let user = Point3::new(305.0, 205.0, 0.0);
//! let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
//! let (mut g, mut h) = (model.link(), model.link());
//! model.update_link(&mut g, &irs, &su, true, &mut rng);
//! model.update_link(&mut h, &irs, &user, true, &mut rng);
//! let mut theta = model.phases();
//! theta.apply(PhaseControl::Geometric, &g, &h, model.upa().cols, &mut rng);
//! let rate_mbps = model.rate_bps(&g, &theta, &h) / 1e6;
//! assert!((rate_mbps - 18.9).abs() < 0.3);
//! # Ok::<(), airis_channel::ChannelError>(())
//! ```

pub mod array;
pub mod config;
pub mod error;
pub mod fading;
pub mod hardware;
pub mod irs;
pub mod link;
pub mod pathloss;
pub mod rate;
#[cfg(feature = "proptest")]
pub mod strategies;
pub mod units;

pub use array::{PhaseSlope, Upa};
pub use config::{ChannelConfig, PAPER_CARRIER_HZ, TR38901_CARRIER_HZ};
pub use error::ChannelError;
pub use fading::Fading;
pub use hardware::{IrsHardware, Reflection, csi_coherence, csi_power_factor, quantisation_power_factor};
pub use irs::{PhaseControl, PhaseShifts, wrap_phase};
pub use link::Link;
/// The complex numbers of every channel coefficient (`num_complex`, re-exported so that
/// code using this crate's types needs no second dependency).
pub use num_complex::{self, Complex64};
pub use pathloss::{Hop, PathLoss, free_space_db};
pub use rate::{ChannelModel, cascaded_gain};
