//! A learner's config as one tagged enum (`algo = "ppo"`, `"ddpg"`, `"td3"`, `"sac"`),
//! with one build and one resume function for every algorithm.
//!
//! Every algorithm's config implements [`LearnerConfig`] (name, validate, budget,
//! build, resume), so each arm of [`AlgoConfig`] and of the `dispatch!` table below is
//! the same one-liner. Adding an off-policy algorithm: write its module (its settings
//! implementing [`crate::offpolicy::OffPolicyParams`], its networks
//! [`crate::offpolicy::OffPolicyAlgorithm`]); `OffPolicyConfig<ItsSettings>` is then a
//! `LearnerConfig`; add one arm to [`AlgoConfig`] and one to `dispatch!`. An algorithm
//! with its own loop implements [`crate::Learner`] and [`LearnerConfig`] for its
//! config, and gets the same two arms. Nothing outside airis-rl changes.

use crate::error::RlError;
use crate::learner::Learner;
use crate::offpolicy::{
    DdpgConfig, LoopConfig, OffPolicy, OffPolicyConfig, OffPolicyParams, SacConfig, Td3Config, TqcConfig,
};
use crate::ppo::PpoConfig;
use crate::ppo::trainer::Trainer;
use airis_env::Snapshot;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// A learner's caller data, saved with its checkpoint.
pub type UserData = serde_json::Value;

/// What every algorithm's config answers: its name, its checks, its budget, and how
/// to build and resume its learner. Each [`AlgoConfig`] arm holds one.
pub trait LearnerConfig: Clone + std::fmt::Debug + PartialEq + Serialize + DeserializeOwned {
    /// The `algo` tag.
    const NAME: &'static str;

    /// Checks every field.
    fn validate(&self) -> Result<(), RlError>;

    /// Env copies the learner trains on.
    fn n_envs(&self) -> usize;

    /// The seed.
    fn seed(&self) -> u64;

    /// This config with `seed` and a budget of at least `env_steps` env steps.
    fn for_run(&self, seed: u64, env_steps: usize) -> Self;

    /// A fresh learner on `envs` ([`LearnerConfig::n_envs`] copies).
    fn build<E: Snapshot + 'static>(&self, envs: Vec<E>) -> Result<Box<dyn Learner>, RlError>;

    /// A learner on `envs` restored from the checkpoint in `dir`, with the caller
    /// data saved with it.
    fn resume<E: Snapshot + 'static>(&self, envs: Vec<E>, dir: &Path) -> Result<(Box<dyn Learner>, UserData), RlError>;

    /// The off-policy loop's knobs, for an off-policy algorithm.
    fn loop_mut(&mut self) -> Option<&mut LoopConfig> {
        None
    }
}

impl LearnerConfig for PpoConfig {
    const NAME: &'static str = "ppo";

    fn validate(&self) -> Result<(), RlError> {
        PpoConfig::validate(self)
    }

    fn n_envs(&self) -> usize {
        self.n_envs
    }

    fn seed(&self) -> u64 {
        self.seed
    }

    /// Rounds the budget up to whole rollouts.
    fn for_run(&self, seed: u64, env_steps: usize) -> Self {
        let per_rollout = self.n_envs.saturating_mul(self.n_steps).max(1);
        Self { seed, total_steps: env_steps.div_ceil(per_rollout).saturating_mul(per_rollout), ..self.clone() }
    }

    fn build<E: Snapshot + 'static>(&self, envs: Vec<E>) -> Result<Box<dyn Learner>, RlError> {
        Ok(Box::new(Trainer::new(envs, self.clone())?))
    }

    fn resume<E: Snapshot + 'static>(&self, envs: Vec<E>, dir: &Path) -> Result<(Box<dyn Learner>, UserData), RlError> {
        let (t, user) = Trainer::resume(envs, self.clone(), dir)?;
        Ok((Box::new(t), user))
    }
}

impl<P: OffPolicyParams> LearnerConfig for OffPolicyConfig<P> {
    const NAME: &'static str = <P::Algo as crate::offpolicy::OffPolicyAlgorithm>::NAME;

    fn validate(&self) -> Result<(), RlError> {
        OffPolicyConfig::validate(self)
    }

    /// One: an off-policy learner trains on one env.
    fn n_envs(&self) -> usize {
        1
    }

    fn seed(&self) -> u64 {
        self.run.seed
    }

    fn for_run(&self, seed: u64, env_steps: usize) -> Self {
        let mut c = self.clone();
        (c.run.seed, c.run.total_steps) = (seed, env_steps);
        c
    }

    fn build<E: Snapshot + 'static>(&self, envs: Vec<E>) -> Result<Box<dyn Learner>, RlError> {
        let env = crate::offpolicy::single(envs)?;
        Ok(Box::new(OffPolicy::<E, P::Algo>::new(env, self.clone())?))
    }

    fn resume<E: Snapshot + 'static>(&self, envs: Vec<E>, dir: &Path) -> Result<(Box<dyn Learner>, UserData), RlError> {
        let env = crate::offpolicy::single(envs)?;
        let (t, user) = OffPolicy::<E, P::Algo>::resume(env, self.clone(), dir)?;
        Ok((Box::new(t), user))
    }

    fn loop_mut(&mut self) -> Option<&mut LoopConfig> {
        Some(&mut self.run)
    }
}

/// A learner's config, tagged by `algo`.
///
/// ```
/// let c: airis_rl::AlgoConfig = toml::from_str("algo = \"sac\"\nbatch_size = 64").unwrap();
/// assert_eq!(c.name(), "sac");
/// assert_eq!(c.n_envs(), 1);
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "algo", rename_all = "snake_case")]
pub enum AlgoConfig {
    /// PPO and its family: recurrent actors, NECSA, EPPO.
    Ppo(PpoConfig),
    /// DDPG.
    Ddpg(OffPolicyConfig<DdpgConfig>),
    /// TD3.
    Td3(OffPolicyConfig<Td3Config>),
    /// SAC.
    Sac(OffPolicyConfig<SacConfig>),
    /// TQC.
    Tqc(OffPolicyConfig<TqcConfig>),
}

/// Applies `$body` to the inner config `$c` (a [`LearnerConfig`]) of every arm.
macro_rules! dispatch {
    ($self:expr, $c:ident => $body:expr) => {
        match $self {
            AlgoConfig::Ppo($c) => $body,
            AlgoConfig::Ddpg($c) => $body,
            AlgoConfig::Td3($c) => $body,
            AlgoConfig::Sac($c) => $body,
            AlgoConfig::Tqc($c) => $body,
        }
    };
}

/// The `algo` tag of a config's type.
fn name_of<C: LearnerConfig>(_: &C) -> &'static str {
    C::NAME
}

impl AlgoConfig {
    /// The `algo` tag.
    pub fn name(&self) -> &'static str {
        dispatch!(self, c => name_of(c))
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<(), RlError> {
        dispatch!(self, c => LearnerConfig::validate(c))
    }

    /// Env copies the learner trains on.
    pub fn n_envs(&self) -> usize {
        dispatch!(self, c => c.n_envs())
    }

    /// The seed.
    pub fn seed(&self) -> u64 {
        dispatch!(self, c => LearnerConfig::seed(c))
    }

    /// This config with `seed` and a budget of at least `env_steps` env steps.
    /// PPO rounds the budget up to whole rollouts.
    pub fn for_run(&self, seed: u64, env_steps: usize) -> Self {
        let mut out = self.clone();
        dispatch!(&mut out, c => *c = c.for_run(seed, env_steps));
        out
    }

    /// A fresh learner on `envs` ([`AlgoConfig::n_envs`] copies).
    pub fn build<E: Snapshot + 'static>(&self, envs: Vec<E>) -> Result<Box<dyn Learner>, RlError> {
        dispatch!(self, c => c.build(envs))
    }

    /// A learner on `envs` restored from the checkpoint in `dir`, with the caller
    /// data saved with it; it continues exactly as the saved run would have.
    pub fn resume<E: Snapshot + 'static>(
        &self,
        envs: Vec<E>,
        dir: &Path,
    ) -> Result<(Box<dyn Learner>, UserData), RlError> {
        dispatch!(self, c => c.resume(envs, dir))
    }

    /// The PPO config, if this is PPO.
    pub fn ppo(&self) -> Option<&PpoConfig> {
        match self {
            Self::Ppo(c) => Some(c),
            _ => None,
        }
    }

    /// The PPO config, mutably, if this is PPO.
    pub fn ppo_mut(&mut self) -> Option<&mut PpoConfig> {
        match self {
            Self::Ppo(c) => Some(c),
            _ => None,
        }
    }

    /// The off-policy loop's knobs, mutably, for an off-policy algorithm.
    pub fn loop_mut(&mut self) -> Option<&mut LoopConfig> {
        dispatch!(self, c => c.loop_mut())
    }
}
