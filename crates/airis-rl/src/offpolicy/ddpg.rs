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

use super::deterministic::DeterministicActorCritic;
use super::{AlgoState, Devices, OffPolicyAlgorithm, OffPolicyConfig, td_targets};
use crate::buffer::replay::Batch;
use crate::error::RlError;
use crate::nn::ReluMlp;
use crate::offpolicy::StepLosses;
use rand_chacha::ChaCha8Rng;

/// DDPG's networks and optimisers.
#[derive(Debug)]
pub struct Ddpg(DeterministicActorCritic);

impl OffPolicyAlgorithm for Ddpg {
    const NAME: &'static str = "ddpg";

    fn new(cfg: &OffPolicyConfig, obs_dim: usize, act_dim: usize, init: &mut ChaCha8Rng, dev: &Devices) -> Self {
        Self(DeterministicActorCritic::new(cfg, obs_dim, act_dim, 1, init, dev))
    }

    fn explore(&mut self, cfg: &OffPolicyConfig, obs: &[f64], rng: &mut ChaCha8Rng, _dev: &Devices, out: &mut [f64]) {
        self.0.explore(cfg, obs, rng, out);
    }

    fn episode_start(&mut self) {
        self.0.noise.reset();
    }

    fn update(
        &mut self,
        cfg: &OffPolicyConfig,
        batch: &Batch,
        _rng: &mut ChaCha8Rng,
        _dev: &Devices,
        update: usize,
    ) -> Result<StepLosses, RlError> {
        let n = &mut self.0;
        let b = batch.rew.len();
        let (od, ad) = (batch.obs.len() / b.max(1), batch.act.len() / b.max(1));
        n.target_actions(batch);
        let q_next = n.target_q_unsmoothed(batch, od, ad);
        let y = td_targets(batch, cfg.gamma, q_next, update)?;
        let (critic_loss, q_mean) = n.critic_step(batch, &y, cfg.critic_lr, od, ad);
        let actor_loss = Some(n.actor_step(batch, cfg.actor_lr, od, ad));
        n.update_actor_target(cfg.tau);
        n.update_critics_target(cfg.tau);
        Ok(StepLosses { critic_loss, q_mean, actor_loss, alpha: None })
    }

    fn actor(&self) -> Result<ReluMlp, RlError> {
        self.0.actor.to_burn()
    }

    fn save(&self) -> Result<AlgoState, RlError> {
        self.0.save()
    }

    fn load(&mut self, state: AlgoState) -> Result<(), String> {
        self.0.load(state)
    }
}
