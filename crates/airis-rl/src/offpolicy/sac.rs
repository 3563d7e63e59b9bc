//! SAC (Haarnoja et al. 2018), as CleanRL's `sac_continuous_action`.
//!
//! Implementation details:
//! 1. A tanh-squashed Gaussian actor: outputs `(mean, log_std)`, log-std clamped to
//!    `[-5, 2]`; `a = tanh(u)`, `u ~ N(mean, exp(log_std))`.
//! 2. Log-probability with the stable tanh correction
//!    `log pi(a) = log N(u) - sum 2 (ln 2 - u - softplus(-2 u))`
//!    ([`super::tanh_gaussian_log_prob`]).
//! 3. Twin critics with targets (no actor target): next actions from the current actor,
//!    `y = r + gamma (1 - term) (min(Q1', Q2')(s', a') - alpha log pi(a'|s'))`.
//! 4. Every step: the critics towards `y`; the actor by
//!    `mean(alpha log pi(a|s) - min(Q1, Q2)(s, a))` through frozen critics; the
//!    critic targets by Polyak averaging.
//! 5. Automatic entropy tuning (`autotune`): `alpha = exp(log_alpha)`, `log_alpha`
//!    stepped by a scalar Adam at the critic learning rate on
//!    `-mean(log_alpha (log pi + A x target_entropy_per_dim))`.

use super::{AlgoState, Devices, OffPolicyAlgorithm, OffPolicyConfig, actor_output, critic_step, td_targets};
use crate::error::RlError;
use crate::nn::activation::tanh;
use crate::nn::{Critics, ReluMlp, params};
use crate::optim::{FusedAdam, ScalarAdam, polyak};
use crate::replay::Batch;
use crate::tensor::{tensor2, to_vec};
use burn::module::Module;
use burn::optim::GradientsParams;
use burn::tensor::{Device, Tensor};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

/// SAC's networks, optimisers and temperature.
#[derive(Debug)]
pub struct Sac {
    actor: ReluMlp,
    critics: Critics,
    critics_target: Critics,
    actor_opt: FusedAdam,
    critic_opt: FusedAdam,
    log_alpha: f64,
    alpha_opt: ScalarAdam,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
struct SacState {
    actor_opt: FusedAdam,
    critic_opt: FusedAdam,
    log_alpha: f64,
    alpha_opt: ScalarAdam,
}

/// `(mean, log_std)` of the actor output, log-std clamped to `[-5, 2]`.
fn head(out: Tensor<2>, ad: usize) -> (Tensor<2>, Tensor<2>) {
    (out.clone().narrow(1, 0, ad), out.narrow(1, ad, ad).clamp(-5.0, 2.0))
}

/// `n` standard normal draws.
fn normal(n: usize, rng: &mut ChaCha8Rng) -> Vec<f32> {
    (0..n).map(|_| <StandardNormal as Distribution<f64>>::sample(&StandardNormal, rng) as f32).collect()
}

/// A reparameterised sample `a = tanh(mean + std eps)` and its log-probability `[B, 1]`.
fn sample(out: Tensor<2>, b: usize, ad: usize, rng: &mut ChaCha8Rng, dev: &Device) -> (Tensor<2>, Tensor<2>) {
    let (m, ls) = head(out, ad);
    let eps = tensor2(normal(b * ad, rng), b, ad, dev);
    let u = m.clone() + ls.clone().exp() * eps;
    let logp = super::tanh_gaussian_log_prob(u.clone(), m, ls);
    (tanh(u), logp)
}

impl Sac {
    /// The temperature `alpha = exp(log_alpha)`.
    pub fn alpha(&self) -> f64 {
        self.log_alpha.exp()
    }

    fn actor_step(&mut self, cfg: &OffPolicyConfig, batch: &Batch, rng: &mut ChaCha8Rng, dev: &Device) {
        let b = batch.rew.len();
        let (od, ad) = (batch.obs.len() / b.max(1), batch.act.len() / b.max(1));
        let o = tensor2(batch.obs.clone(), b, od, dev);
        let (act, logp) = sample(self.actor.forward(o.clone()), b, ad, rng, dev);
        // Frozen critics: the actor loss needs no critic weight gradients.
        let q = self.critics.clone().no_grad().min(o, act);
        let lp = to_vec(logp.clone().detach());
        let loss = (logp.mul_scalar(self.alpha()) - q).mean();
        let grads = GradientsParams::from_grads(loss.backward(), &self.actor);
        self.actor = self.actor_opt.step(cfg.actor_lr, self.actor.take(), grads);
        if cfg.autotune {
            // d/d log_alpha of -(log_alpha (log pi + target_entropy)).mean()
            let target = cfg.target_entropy_per_dim * ad as f64;
            let g = -lp.iter().map(|l| *l as f64 + target).sum::<f64>() / lp.len() as f64;
            self.alpha_opt.step(&mut self.log_alpha, g, cfg.critic_lr);
        }
    }
}

impl OffPolicyAlgorithm for Sac {
    const NAME: &'static str = "sac";

    fn new(cfg: &OffPolicyConfig, obs_dim: usize, act_dim: usize, init: &mut ChaCha8Rng, dev: &Devices) -> Self {
        let mut sizes = vec![obs_dim];
        sizes.extend(&cfg.hidden);
        sizes.push(2 * act_dim);
        let actor = ReluMlp::new(&sizes, 1.0, init, &dev.train);
        let critics = Critics::new(2, obs_dim, act_dim, &cfg.hidden, init, &dev.train);
        Self {
            critics_target: critics.valid(),
            actor,
            critics,
            actor_opt: FusedAdam::new(1e-8),
            critic_opt: FusedAdam::new(1e-8),
            log_alpha: cfg.alpha_init.ln(),
            alpha_opt: ScalarAdam::default(),
        }
    }

    fn explore(&mut self, _cfg: &OffPolicyConfig, obs: &[f64], rng: &mut ChaCha8Rng, dev: &Devices, out: &mut [f64]) {
        let ad = out.len();
        let o = actor_output(&self.actor, obs, &dev.inner);
        for (i, a) in out.iter_mut().enumerate() {
            let ls = (o[ad + i] as f64).clamp(-5.0, 2.0);
            let eps: f64 = StandardNormal.sample(rng);
            *a = (o[i] as f64 + ls.exp() * eps).tanh();
        }
    }

    fn update(
        &mut self,
        cfg: &OffPolicyConfig,
        batch: &Batch,
        rng: &mut ChaCha8Rng,
        dev: &Devices,
        update: usize,
    ) -> Result<(), RlError> {
        let b = batch.rew.len();
        let (od, ad) = (batch.obs.len() / b.max(1), batch.act.len() / b.max(1));
        let o2 = tensor2(batch.next_obs.clone(), b, od, &dev.inner);
        let (a2, logp) = sample(self.actor.valid().forward(o2.clone()), b, ad, rng, &dev.inner);
        let q_next = to_vec(self.critics_target.min(o2, a2) - logp.mul_scalar(self.alpha()));
        let y = td_targets(batch, cfg.gamma, &q_next, update)?;
        critic_step(&mut self.critics, &mut self.critic_opt, cfg.critic_lr, batch, y, &dev.train);
        self.actor_step(cfg, batch, rng, &dev.train);
        self.critics_target =
            polyak(std::mem::replace(&mut self.critics_target, self.critics.valid()), &self.critics, cfg.tau);
        Ok(())
    }

    fn actor(&self) -> &ReluMlp {
        &self.actor
    }

    fn save(&self) -> AlgoState {
        let state = SacState {
            actor_opt: self.actor_opt.clone(),
            critic_opt: self.critic_opt.clone(),
            log_alpha: self.log_alpha,
            alpha_opt: self.alpha_opt,
        };
        let mut tensors = params::flatten(&self.actor);
        tensors.extend(params::flatten(&self.critics));
        tensors.extend(params::flatten(&self.critics_target));
        AlgoState { tensors, state: serde_json::to_value(state).unwrap_or_default() }
    }

    fn load(&mut self, st: AlgoState) -> Result<(), String> {
        let s: SacState = serde_json::from_value(st.state).map_err(|e| e.to_string())?;
        let (na, nc) = (params::flatten(&self.actor).len(), params::flatten(&self.critics).len());
        let mut g = params::split(st.tensors, &[na, nc, nc])?.into_iter();
        let mut next = || g.next().unwrap_or_default();
        self.actor = params::load(self.actor.take(), next())?;
        self.critics = params::load(self.critics.take(), next())?;
        self.critics_target = params::load(self.critics_target.take(), next())?;
        (self.actor_opt, self.critic_opt, self.log_alpha, self.alpha_opt) =
            (s.actor_opt, s.critic_opt, s.log_alpha, s.alpha_opt);
        Ok(())
    }
}
