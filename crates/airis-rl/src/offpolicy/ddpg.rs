//! DDPG (Lillicrap et al. 2016).
//!
//! Implementation details:
//! 1. A deterministic tanh actor `mu` and one critic `Q`, each with a target copy
//!    ([`DeterministicActorCritic`]).
//! 2. Exploration: `clip(tanh(mu(s)) + noise, -1, 1)`, the noise Gaussian
//!    `N(0, exploration_noise)` or Ornstein-Uhlenbeck ([`super::ExplorationNoise`]).
//! 3. Target: `y = r + gamma (1 - term) Q'(s', tanh(mu'(s')))`.
//! 4. Every step: the critic towards `y`, the actor by `-mean Q(s, tanh(mu(s)))`,
//!    then both targets by Polyak averaging.

use super::config::{OffPolicyParams, check_actor_critic};
use super::deterministic::DeterministicActorCritic;
use super::{AlgoState, NoiseKind, OffPolicyAlgorithm, OffPolicyConfig, td_targets};
use crate::buffer::replay::Batch;
use crate::error::RlError;
use crate::offpolicy::StepLosses;
use airis_validate::non_negative;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// DDPG's own settings (TD3 extends them, [`super::Td3Config`]); the defaults are
/// rl-zoo's Pendulum-v1 settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct DdpgConfig {
    /// Actor learning rate (default 1e-3).
    pub actor_lr: f64,
    /// Critic learning rate (default 1e-3).
    pub critic_lr: f64,
    /// Hidden widths of actor and critics (default [400, 300]).
    pub hidden: Vec<usize>,
    /// Exploration noise std in `[-1, 1]` action units (default 0.1).
    pub exploration_noise: f64,
    /// Exploration noise process (default Gaussian).
    pub noise: NoiseKind,
}

impl Default for DdpgConfig {
    fn default() -> Self {
        Self {
            actor_lr: 1e-3,
            critic_lr: 1e-3,
            hidden: vec![400, 300],
            exploration_noise: 0.1,
            noise: NoiseKind::Gaussian,
        }
    }
}

impl DdpgConfig {
    /// Checks every field.
    pub fn check(&self) -> Result<(), RlError> {
        check_actor_critic(self.actor_lr, self.critic_lr, &self.hidden)?;
        non_negative("exploration_noise", self.exploration_noise)?;
        Ok(())
    }
}

impl OffPolicyParams for DdpgConfig {
    type Algo = Ddpg;
    fn validate(&self) -> Result<(), RlError> {
        self.check()
    }

    fn hidden(&self) -> &[usize] {
        &self.hidden
    }

    fn actor_outputs(&self, act_dim: usize) -> usize {
        act_dim
    }

    fn critics(&self) -> (usize, usize) {
        (1, 1)
    }
}

/// DDPG's networks and optimisers.
#[derive(Debug)]
pub struct Ddpg(DeterministicActorCritic);

impl OffPolicyAlgorithm for Ddpg {
    type Params = DdpgConfig;
    const NAME: &'static str = "ddpg";

    fn new(cfg: &OffPolicyConfig<DdpgConfig>, obs_dim: usize, act_dim: usize, init: &mut ChaCha8Rng) -> Self {
        Self(DeterministicActorCritic::new(&cfg.algo.hidden, obs_dim, act_dim, 1, init))
    }

    fn explore(&mut self, cfg: &OffPolicyConfig<DdpgConfig>, obs: &[f64], rng: &mut ChaCha8Rng, out: &mut [f64]) {
        self.0.explore(&cfg.algo, obs, rng, out);
    }

    fn update(
        &mut self,
        cfg: &OffPolicyConfig<DdpgConfig>,
        batch: &Batch,
        _rng: &mut ChaCha8Rng,
        update: usize,
    ) -> Result<StepLosses, RlError> {
        let n = &mut self.0;
        let b = batch.rew.len();
        let (od, ad) = (batch.obs.len() / b.max(1), batch.act.len() / b.max(1));
        n.target_actions(batch);
        let q_next = n.target_q_unsmoothed(batch, od, ad);
        let y = td_targets(batch, cfg.run.gamma, q_next, update)?;
        let (critic_loss, q_mean) = n.critic_step(batch, &y, cfg.algo.critic_lr, od, ad);
        let actor_loss = Some(n.actor_step(batch, cfg.algo.actor_lr, od, ad));
        n.update_actor_target(cfg.run.tau);
        n.update_critics_target(cfg.run.tau);
        Ok(StepLosses { critic_loss, q_mean, actor_loss, alpha: None })
    }

    forward_to_deterministic!();
}
