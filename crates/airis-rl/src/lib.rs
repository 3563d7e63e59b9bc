#![doc = include_str!("../README.md")]
#![cfg_attr(docsrs, feature(doc_cfg))]
//!
//! Every network is a native object on hand-written kernels ([`nn::dense`],
//! [`ppo::kernels`]); burn is the optional oracle and interop (the `burn` feature,
//! [`device`]).
//!
//! ```no_run
//! use airis_env::Pendulum;
//! use airis_rl::{PpoConfig, train, NoCallback};
//! let cfg = PpoConfig::pendulum();
//! let envs = (0..cfg.n_envs).map(|_| Pendulum::new()).collect();
//! let (mut agent, log) = train(envs, cfg, &mut NoCallback).unwrap();
//! let returns = agent.evaluate(&mut Pendulum::new(), 10, 1000).unwrap();
//! println!("{} episodes, eval mean {}", log.episodes.len(), returns.iter().sum::<f64>() / 10.0);
//! ```

pub mod algo;
pub mod buffer;
pub mod checkpoint;
pub mod demo;
pub mod device;
pub mod error;
pub mod learner;
pub mod log;
pub mod memory;
pub mod nn;
pub mod offpolicy;
pub mod optim;
pub mod ppo;
#[cfg(feature = "burn")]
pub mod tensor;

pub use algo::{AlgoConfig, LearnerConfig};
pub use demo::{Demonstrations, WarmStartConfig, WarmStartStats};
pub use device::BackendKind;
pub use error::RlError;
pub use learner::{Learner, Policy, PolicyState, evaluate};
pub use log::{Callback, Control, EpisodeLog, NoCallback, TrainLog};
pub use offpolicy::{
    Ddpg, DdpgConfig, LoopConfig, NoiseKind, OffPolicy, OffPolicyAgent, OffPolicyAlgorithm, OffPolicyConfig, Sac,
    SacConfig, Td3, Td3Config, Tqc, TqcConfig,
};
#[cfg(feature = "burn")]
pub use ppo::ActorCritic;
pub use ppo::{ActorKind, Agent, Necsa, NecsaConfig, PpoConfig, PpoLearner, Squash, Trainer, UpdateStats, train};
