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

use super::config::OffPolicyParams;
use super::deterministic::DeterministicActorCritic;
use super::{AlgoState, DdpgConfig, OffPolicyAlgorithm, OffPolicyConfig, td_targets};
use crate::buffer::replay::Batch;
use crate::error::RlError;
use crate::offpolicy::StepLosses;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

/// TD3's own settings: DDPG's and the delay and target smoothing; the defaults are
/// rl-zoo's Pendulum-v1 settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Td3Config {
    /// The actor, critics and exploration, as DDPG's (written flat in the table).
    #[serde(flatten)]
    pub ddpg: DdpgConfig,
    /// Critic updates per actor and target update (default 2).
    pub policy_delay: usize,
    /// Target smoothing std, in `[-1, 1]` action units (default 0.2).
    pub target_noise: f64,
    /// Target smoothing clip, in `[-1, 1]` action units (default 0.5).
    pub noise_clip: f64,
}

impl Default for Td3Config {
    fn default() -> Self {
        Self { ddpg: DdpgConfig::default(), policy_delay: 2, target_noise: 0.2, noise_clip: 0.5 }
    }
}

impl OffPolicyParams for Td3Config {
    type Algo = Td3;
    fn validate(&self) -> Result<(), RlError> {
        self.ddpg.check()?;
        airis_validate::at_least_one("policy_delay", self.policy_delay)?;
        if self.policy_delay > 1_000_000 {
            return Err(crate::error::cfg_err("policy_delay", self.policy_delay, "at most 1000000"));
        }
        airis_validate::non_negative("target_noise", self.target_noise)?;
        airis_validate::non_negative("noise_clip", self.noise_clip)?;
        Ok(())
    }

    fn hidden(&self) -> &[usize] {
        &self.ddpg.hidden
    }

    fn actor_outputs(&self, act_dim: usize) -> usize {
        act_dim
    }

    fn critics(&self) -> (usize, usize) {
        (2, 1)
    }
}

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
    type Params = Td3Config;
    const NAME: &'static str = "td3";

    fn new(cfg: &OffPolicyConfig<Td3Config>, obs_dim: usize, act_dim: usize, init: &mut ChaCha8Rng) -> Self {
        Self(DeterministicActorCritic::new(&cfg.algo.ddpg.hidden, obs_dim, act_dim, 2, init))
    }

    fn explore(&mut self, cfg: &OffPolicyConfig<Td3Config>, obs: &[f64], rng: &mut ChaCha8Rng, out: &mut [f64]) {
        self.0.explore(&cfg.algo.ddpg, obs, rng, out);
    }

    fn update(
        &mut self,
        cfg: &OffPolicyConfig<Td3Config>,
        batch: &Batch,
        rng: &mut ChaCha8Rng,
        update: usize,
    ) -> Result<StepLosses, RlError> {
        let n = &mut self.0;
        let b = batch.rew.len();
        let (od, ad) = (batch.obs.len() / b.max(1), batch.act.len() / b.max(1));
        let mu = n.target_actions(batch);
        let (a, r) = (&cfg.algo, &cfg.run);
        let a2 = td3_target_actions(mu, a.target_noise, a.noise_clip, rng);
        let q_next = n.target_q(batch, &a2, od, ad);
        let y = td_targets(batch, r.gamma, q_next, update)?;
        let (critic_loss, q_mean) = n.critic_step(batch, &y, a.ddpg.critic_lr, od, ad);
        let mut actor_loss = None;
        if (update + 1).is_multiple_of(a.policy_delay) {
            actor_loss = Some(n.actor_step(batch, a.ddpg.actor_lr, od, ad));
            n.update_actor_target(r.tau);
            n.update_critics_target(r.tau);
        }
        Ok(StepLosses { critic_loss, q_mean, actor_loss, alpha: None })
    }

    forward_to_deterministic!();
}
