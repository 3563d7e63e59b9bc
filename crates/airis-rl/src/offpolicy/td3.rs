//! TD3 (Fujimoto et al. 2018).
//!
//! Implementation details:
//! 1. A deterministic tanh actor `mu` and twin critics `Q1, Q2`, each with a target
//!    ([`DeterministicActorCritic`]).
//! 2. Exploration as DDPG: `clip(tanh(mu(s)) + noise, -1, 1)`.
//! 3. Target-policy smoothing:
//!    `a' = clip(tanh(mu'(s')) + clip(N(0, target_noise), -noise_clip, noise_clip), -1, 1)`.
//! 4. Clipped double-Q target: `y = r + gamma (1 - term) min(Q1', Q2')(s', a')`.
//! 5. Both critics step every update; the actor (by `-mean Q1(s, tanh(mu(s)))`) and
//!    all targets every `policy_delay` updates.

use super::deterministic::DeterministicActorCritic;
use super::{AlgoState, Devices, OffPolicyAlgorithm, OffPolicyConfig, td_targets};
use crate::buffer::replay::Batch;
use crate::error::RlError;
use crate::nn::ReluMlp;
use crate::offpolicy::StepLosses;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

/// TD3's smoothed target actions: `clip(mu + clip(N(0, sigma), -c, c), -1, 1)`.
pub fn td3_target_actions<R: rand::Rng + ?Sized>(mu: &[f32], sigma: f64, clip: f64, rng: &mut R) -> Vec<f32> {
    mu.iter()
        .map(|m| {
            let eps: f64 = StandardNormal.sample(rng);
            (*m as f64 + (eps * sigma).clamp(-clip, clip)).clamp(-1.0, 1.0) as f32
        })
        .collect()
}

/// TD3's networks and optimisers.
#[derive(Debug)]
pub struct Td3(DeterministicActorCritic);

impl OffPolicyAlgorithm for Td3 {
    const NAME: &'static str = "td3";

    fn new(cfg: &OffPolicyConfig, obs_dim: usize, act_dim: usize, init: &mut ChaCha8Rng, dev: &Devices) -> Self {
        Self(DeterministicActorCritic::new(cfg, obs_dim, act_dim, 2, init, dev))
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
        rng: &mut ChaCha8Rng,
        _dev: &Devices,
        update: usize,
    ) -> Result<StepLosses, RlError> {
        let n = &mut self.0;
        let b = batch.rew.len();
        let (od, ad) = (batch.obs.len() / b.max(1), batch.act.len() / b.max(1));
        let mu = n.target_actions(batch);
        let a2 = td3_target_actions(mu, cfg.target_noise, cfg.noise_clip, rng);
        let q_next = n.target_q(batch, &a2, od, ad);
        let y = td_targets(batch, cfg.gamma, q_next, update)?;
        let (critic_loss, q_mean) = n.critic_step(batch, &y, cfg.critic_lr, od, ad);
        let mut actor_loss = None;
        if (update + 1).is_multiple_of(cfg.policy_delay) {
            actor_loss = Some(n.actor_step(batch, cfg.actor_lr, od, ad));
            n.update_actor_target(cfg.tau);
            n.update_critics_target(cfg.tau);
        }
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
