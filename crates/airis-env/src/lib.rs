#![doc = include_str!("../README.md")]
#![cfg_attr(docsrs, feature(doc_cfg))]
//!
//! ## Example
//! ```
//! use airis_env::{Env, UavIrsConfig, UavIrsEnv, check_env};
//! let mut env = UavIrsEnv::new(UavIrsConfig::multi_user(3)?)?;
//! check_env(&mut env, 0, 400).unwrap();
//! let (obs, _) = env.reset(Some(42));
//! assert_eq!(obs.len(), 3 + 2 * 3);
//! let s = env.step(&[1.0, 0.0, 0.0])?;
//! assert_eq!(s.info.rates_mbps.len(), 3);
//! assert!(s.reward.is_finite());
//! # Ok::<(), airis_env::EnvError>(())
//! ```
//!
//! ## Modules
//! - [`env`](mod@env) — the trait, [`Step`] and [`StepInfo`].
//! - [`space`] — [`BoxSpace`].
//! - `strategies` (feature `proptest`) — proptest strategies for valid scenarios.
//! - [`vector`] — [`VecEnv`].
//! - [`check`] — [`check_env`].
//! - [`episode`] — [`run_episode`], the one episode loop of every evaluation.
//! - [`wrappers`] — time limit, normalisation, action rescale, episode statistics.
//! - [`pendulum`] — Pendulum-v1.
//! - [`seeding`] — child seeds from a run seed (no colliding `seed + i` streams).
//! - [`snapshot`] — exact save and restore of an env's state, for resumable runs.
//! - [`uav_irs`] — the paper's MDP, its config, Jain fairness, the evaluation metrics
//!   of an episode ([`uav_irs::metrics`]) and the reference planners ([`uav_irs::planner`]).

pub mod baseline;
pub mod check;
pub mod env;
pub mod episode;
pub mod error;
pub mod pendulum;
pub mod seeding;
pub mod snapshot;
pub mod space;
#[cfg(feature = "proptest")]
pub mod strategies;
pub mod uav_irs;
pub mod vector;
pub mod wrappers;

pub use baseline::random_policy_return;
pub use check::{CheckError, CheckReport, check_env};
pub use env::{Env, NoInfo, Step, StepInfo};
pub use episode::{EpisodeOutcome, run_episode};
pub use error::EnvError;
pub use pendulum::{Pendulum, PendulumState};
pub use seeding::{SeedPurpose, child_seed};
pub use snapshot::Snapshot;
pub use space::BoxSpace;
pub use uav_irs::config::{
    ActionMode, DEFAULT_USER_STARTS_M, FadingStream, MAX_SPEED_M_S, MAX_USERS, PhaseMode, UavIrsConfig,
};
pub use uav_irs::env::{UavIrsEnv, UavIrsInfo, UavIrsState};
pub use uav_irs::fairness::jain_index;
pub use vector::{EpisodeAccumulator, EpisodeRecord, VecEnv, VecEnvState};
