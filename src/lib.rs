//! # airis: a UAV-carried IRS for urban mmWave, simulated and learned
//!
//! This facade re-exports the workspace's crates, so that one dependency brings
//! the whole stack. Each crate is also usable on its own:
//!
//! - [`geom`] (airis-geom): the city, exact line-of-sight blockage, user mobility.
//! - [`channel`] (airis-channel): mmWave links, IRS steering, phase control, rate.
//! - [`energy`] (airis-energy): rotary-wing propulsion power and energy.
//! - [`env`](mod@env) (airis-env): the Gymnasium-shaped env trait, the UAV-IRS MDP, Pendulum-v1.
//!
//! ```
//! use airis::geom::{City, CityConfig};
//! let city = City::generate(&CityConfig::default()).unwrap();
//! assert_eq!(city.buildings().len(), 72);
//! ```

pub use airis_channel as channel;
pub use airis_energy as energy;
pub use airis_env as env;
pub use airis_geom as geom;
