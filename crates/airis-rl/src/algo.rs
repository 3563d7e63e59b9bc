//! A learner's config as one tagged enum (`algo = "ppo"`, `"ddpg"`, `"td3"`, `"sac"`),
//! with one build and one resume function for every algorithm.
//!
//! Adding an off-policy algorithm: write its module (a type implementing
//! [`crate::offpolicy::OffPolicyAlgorithm`]), then add one arm to [`AlgoConfig`], one
//! to the `dispatch!` table below and one to the or-pattern of
//! [`AlgoConfig::for_run`]. An algorithm with its own loop implements
//! [`crate::Learner`] and gets its own arm in `dispatch!`. Nothing outside airis-rl
//! changes.

use crate::error::RlError;
use crate::learner::Learner;
use crate::offpolicy::{Ddpg, OffPolicy, OffPolicyAlgorithm, OffPolicyConfig, Sac, Td3};
use crate::ppo::PpoConfig;
use crate::ppo::trainer::Trainer;
use airis_env::Snapshot;
use serde::{Deserialize, Serialize};
use std::path::Path;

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
    Ddpg(OffPolicyConfig),
    /// TD3.
    Td3(OffPolicyConfig),
    /// SAC.
    Sac(OffPolicyConfig),
}

fn ppo_for_run(c: &PpoConfig, seed: u64, env_steps: usize) -> PpoConfig {
    let per_rollout = c.n_envs.saturating_mul(c.n_steps).max(1);
    PpoConfig { seed, total_steps: env_steps.div_ceil(per_rollout).saturating_mul(per_rollout), ..c.clone() }
}

fn ppo_build<E: Snapshot + 'static>(c: &PpoConfig, envs: Vec<E>) -> Result<Box<dyn Learner>, RlError> {
    Ok(Box::new(Trainer::new(envs, c.clone())?))
}

fn ppo_resume<E: Snapshot + 'static>(
    c: &PpoConfig,
    envs: Vec<E>,
    dir: &Path,
) -> Result<(Box<dyn Learner>, serde_json::Value), RlError> {
    let (t, user) = Trainer::resume(envs, c.clone(), dir)?;
    Ok((Box::new(t), user))
}

/// The off-policy algorithm `A` on the shared config.
struct OffPolicyOf<'a, A>(&'a OffPolicyConfig, std::marker::PhantomData<A>);

impl<A: OffPolicyAlgorithm + 'static> OffPolicyOf<'_, A> {
    fn build<E: Snapshot + 'static>(&self, envs: Vec<E>) -> Result<Box<dyn Learner>, RlError> {
        let env = crate::offpolicy::single(envs)?;
        Ok(Box::new(OffPolicy::<E, A>::new(env, self.0.clone())?))
    }
    fn resume<E: Snapshot + 'static>(
        &self,
        envs: Vec<E>,
        dir: &Path,
    ) -> Result<(Box<dyn Learner>, serde_json::Value), RlError> {
        let env = crate::offpolicy::single(envs)?;
        let (t, user) = OffPolicy::<E, A>::resume(env, self.0.clone(), dir)?;
        Ok((Box::new(t), user))
    }
}

fn offpolicy_for_run(c: &OffPolicyConfig, seed: u64, env_steps: usize) -> OffPolicyConfig {
    OffPolicyConfig { seed, total_steps: env_steps, ..c.clone() }
}

/// Applies `$body` to the inner config `$c` of every arm; `$a` is the off-policy
/// algorithm type of the arm (PPO's arm takes `$ppo`).
macro_rules! dispatch {
    ($self:expr, $c:ident => $ppo:expr, $a:ident => $off:expr) => {
        match $self {
            AlgoConfig::Ppo($c) => $ppo,
            AlgoConfig::Ddpg($c) => {
                type $a = Ddpg;
                $off
            }
            AlgoConfig::Td3($c) => {
                type $a = Td3;
                $off
            }
            AlgoConfig::Sac($c) => {
                type $a = Sac;
                $off
            }
        }
    };
}

impl AlgoConfig {
    /// The `algo` tag.
    pub fn name(&self) -> &'static str {
        dispatch!(self, _c => "ppo", A => <A as OffPolicyAlgorithm>::NAME)
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<(), RlError> {
        dispatch!(self, c => c.validate(), _A => c.validate())
    }

    /// Env copies the learner trains on.
    pub fn n_envs(&self) -> usize {
        dispatch!(self, c => c.n_envs, _A => { let _ = c; 1 })
    }

    /// The seed.
    pub fn seed(&self) -> u64 {
        dispatch!(self, c => c.seed, _A => c.seed)
    }

    /// This config with `seed` and a budget of at least `env_steps` env steps.
    /// PPO rounds the budget up to whole rollouts.
    pub fn for_run(&self, seed: u64, env_steps: usize) -> Self {
        let mut out = self.clone();
        match &mut out {
            Self::Ppo(c) => *c = ppo_for_run(c, seed, env_steps),
            Self::Ddpg(c) | Self::Td3(c) | Self::Sac(c) => *c = offpolicy_for_run(c, seed, env_steps),
        }
        out
    }

    /// A fresh learner on `envs` ([`AlgoConfig::n_envs`] copies).
    pub fn build<E: Snapshot + 'static>(&self, envs: Vec<E>) -> Result<Box<dyn Learner>, RlError> {
        dispatch!(self, c => ppo_build(c, envs), A => OffPolicyOf::<A>(c, Default::default()).build(envs))
    }

    /// A learner on `envs` restored from the checkpoint in `dir`, with the caller
    /// data saved with it; it continues exactly as the saved run would have.
    pub fn resume<E: Snapshot + 'static>(
        &self,
        envs: Vec<E>,
        dir: &Path,
    ) -> Result<(Box<dyn Learner>, serde_json::Value), RlError> {
        dispatch!(self, c => ppo_resume(c, envs, dir), A => OffPolicyOf::<A>(c, Default::default()).resume(envs, dir))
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

    /// The off-policy config, mutably, if this is DDPG, TD3 or SAC.
    pub fn offpolicy_mut(&mut self) -> Option<&mut OffPolicyConfig> {
        match self {
            Self::Ppo(_) => None,
            Self::Ddpg(c) | Self::Td3(c) | Self::Sac(c) => Some(c),
        }
    }
}
