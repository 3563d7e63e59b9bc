//! SAC (Haarnoja et al. 2018), as CleanRL's `sac_continuous_action`.
//!
//! Implementation details:
//! 1. A tanh-squashed Gaussian actor: outputs `(mean, log_std)`, log-std clamped to
//!    `[-5, 2]`; `a = tanh(u)`, `u = mean + exp(log_std) eps`, `eps ~ N(0, 1)`.
//! 2. Log-probability with the stable tanh correction
//!    `log pi(a) = log N(u) - sum 2 (ln 2 - u - softplus(-2 u))`
//!    ([`super::tanh_gaussian_log_prob`] is its tensor form); `tanh(u)` and
//!    `softplus(-2u)` share one exponential `e = exp(-2|u|)`.
//! 3. Twin critics with targets (no actor target): next actions from the current actor,
//!    `y = r + gamma (1 - term) (min(Q1', Q2')(s', a') - alpha log pi(a'|s'))`.
//! 4. Every step: the critics towards `y`; the actor by
//!    `mean(alpha log pi(a|s) - min(Q1, Q2)(s, a))` through frozen critics; the
//!    critic targets by Polyak averaging.
//! 5. The actor's gradient by hand (reparameterised): with `z = (u - mean) / std`,
//!    `d log pi / du = -z / std + 2 tanh(u)`, `d log pi / d mean = z / std`,
//!    `d log pi / d log_std = z^2 - 1`, `du/d mean = 1`, `du/d log_std = std eps`;
//!    `d min Q / da` flows to the critic that is the minimum of each row, times
//!    `1 - a^2`; no gradient where the log-std is clamped.
//! 6. Automatic entropy tuning (`autotune`): `alpha = exp(log_alpha)`, `log_alpha`
//!    stepped by a scalar Adam at the critic learning rate on
//!    `-mean(log_alpha (log pi + A x target_entropy_per_dim))`.
//! 7. Randomness: the target's `eps` (`B x A` normal draws, row-major), then the
//!    actor step's, from the learner's stream; exploration draws one per entry.

use super::nets::{DenseCritics, Net};
use super::{AlgoState, Devices, OffPolicyAlgorithm, OffPolicyConfig, td_targets};
use crate::buffer::replay::Batch;
use crate::error::RlError;
use crate::nn::LN_2PI;
use crate::nn::ReluMlp;
use crate::offpolicy::StepLosses;
use crate::optim::{ScalarAdam, SliceAdam};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

/// SAC's networks, optimisers and temperature.
#[derive(Debug)]
pub struct Sac {
    actor: Net,
    critics: DenseCritics,
    critics_target: DenseCritics,
    actor_opt: SliceAdam,
    log_alpha: f64,
    alpha_opt: ScalarAdam,
    head: Head,
    rows: Vec<f32>,
    one: Vec<f32>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
struct SacState {
    actor_opt: SliceAdam,
    critic_opt: SliceAdam,
    log_alpha: f64,
    alpha_opt: ScalarAdam,
}

/// A reparameterised tanh-Gaussian sample of a batch and what its gradient needs.
#[derive(Debug, Clone, Default)]
struct Head {
    /// `eps`, `a = tanh(u)`, `std`, `z` and whether the log-std was inside its
    /// clamp, `[B, A]`; `log pi(a)`, `[B]`.
    eps: Vec<f32>,
    a: Vec<f32>,
    std: Vec<f32>,
    z: Vec<f32>,
    free: Vec<bool>,
    logp: Vec<f32>,
    /// The gradient with respect to the actor output `[B, 2A]`.
    dout: Vec<f32>,
    /// `dL/da`, `[B, A]`.
    da: Vec<f32>,
    pick: Vec<usize>,
}

/// `(tanh(u), softplus(-2u))` from one exponential: with `e = exp(-2|u|)`,
/// `tanh(u) = sign(u) (1 - e) / (1 + e)` and `softplus(-2u) = max(-2u, 0) + ln(1 + e)`
/// (glibc's `log1pf` took a quarter of a SAC step; `e` lies in `(0, 1]`, where
/// `ln(1 + e)` is accurate to the f32 rounding of its sum).
fn tanh_softplus(u: f32) -> (f32, f32) {
    let e = (-2.0 * u.abs()).exp();
    let t = (1.0 - e) / (1.0 + e);
    (if u < 0.0 { -t } else { t }, (-2.0 * u).max(0.0) + (1.0 + e).ln())
}

impl Head {
    /// Samples from the actor output `out` (`[B, 2A]`), drawing `eps` from `rng`.
    fn sample(&mut self, out: &[f32], ad: usize, rng: &mut ChaCha8Rng) {
        let b = out.len() / (2 * ad);
        self.eps.clear();
        self.eps
            .extend((0..b * ad).map(|_| <StandardNormal as Distribution<f64>>::sample(&StandardNormal, rng) as f32));
        for v in [&mut self.a, &mut self.std, &mut self.z] {
            v.resize(b * ad, 0.0);
        }
        self.free.resize(b * ad, false);
        self.logp.resize(b, 0.0);
        let c = 0.5 * LN_2PI as f32;
        let ln2 = std::f32::consts::LN_2;
        for i in 0..b {
            let row = &out[i * 2 * ad..(i + 1) * 2 * ad];
            let mut lp = 0.0f32;
            for j in 0..ad {
                let k = i * ad + j;
                let (m, raw) = (row[j], row[ad + j]);
                let ls = raw.clamp(-5.0, 2.0);
                self.free[k] = (-5.0..=2.0).contains(&raw);
                let std = ls.exp();
                let u = m + std * self.eps[k];
                let z = (u - m) / std;
                let (a, sp) = tanh_softplus(u);
                lp += -0.5 * z * z - ls - c - 2.0 * (ln2 - u - sp);
                (self.a[k], self.std[k], self.z[k]) = (a, std, z);
            }
            self.logp[i] = lp;
        }
    }

    /// The gradient of `mean(alpha log pi - min Q)` with respect to the actor output,
    /// given `da` (the `- min Q / B` part's gradient with respect to `a`).
    fn backward(&mut self, alpha: f32, ad: usize) {
        let b = self.logp.len();
        let w = alpha / b as f32;
        self.dout.resize(b * 2 * ad, 0.0);
        for i in 0..b {
            for j in 0..ad {
                let k = i * ad + j;
                let (a, std, z) = (self.a[k], self.std[k], self.z[k]);
                let du = w * (-z / std + 2.0 * a) + self.da[k] * (1.0 - a * a);
                self.dout[i * 2 * ad + j] = du + w * z / std;
                self.dout[i * 2 * ad + ad + j] =
                    if self.free[k] { du * std * self.eps[k] + w * (z * z - 1.0) } else { 0.0 };
            }
        }
    }
}

impl Sac {
    /// The temperature `alpha = exp(log_alpha)`.
    pub fn alpha(&self) -> f64 {
        self.log_alpha.exp()
    }

    /// One actor step (and alpha's, when tuned); returns the actor loss
    /// `mean(alpha log pi - min_k Q_k)` before the step.
    fn actor_step(&mut self, cfg: &OffPolicyConfig, batch: &Batch, rng: &mut ChaCha8Rng, od: usize, ad: usize) -> f64 {
        let b = batch.rew.len();
        self.actor.forward(&batch.obs);
        self.head.sample(self.actor.cache.output(), ad, rng);
        // Frozen critics: the actor loss needs only their input gradients.
        self.critics.set_input(&batch.obs, &self.head.a, od, ad);
        self.critics.forward();
        let (q1, q2) = (self.critics.q[0].cache.output(), self.critics.q[1].cache.output());
        let alpha = self.alpha();
        let loss = q1
            .iter()
            .zip(q2)
            .zip(&self.head.logp)
            .map(|((a, b), lp)| alpha * *lp as f64 - a.min(*b) as f64)
            .sum::<f64>()
            / b.max(1) as f64;
        self.head.pick.clear();
        self.head.pick.extend(q1.iter().zip(q2).map(|(a, b)| usize::from(b < a)));
        self.head.da.resize(b * ad, 0.0);
        self.critics.action_grad(-1.0 / b as f32, &self.head.pick, od, ad, &mut self.head.da);
        self.head.backward(alpha as f32, ad);
        self.actor.backward(&self.head.dout, true, false);
        self.actor_opt.step(cfg.actor_lr, self.actor.mlp.params_mut(), &self.actor.grads);
        if cfg.autotune {
            // d/d log_alpha of -(log_alpha (log pi + target_entropy)).mean()
            let target = cfg.target_entropy_per_dim * ad as f64;
            let g = -self.head.logp.iter().map(|l| *l as f64 + target).sum::<f64>() / b as f64;
            self.alpha_opt.step(&mut self.log_alpha, g, cfg.critic_lr);
        }
        loss
    }
}

impl OffPolicyAlgorithm for Sac {
    const NAME: &'static str = "sac";

    fn new(cfg: &OffPolicyConfig, obs_dim: usize, act_dim: usize, init: &mut ChaCha8Rng, dev: &Devices) -> Self {
        let mut sizes = vec![obs_dim];
        sizes.extend(&cfg.hidden);
        sizes.push(2 * act_dim);
        let actor = Net::new(&sizes, init, &dev.inner);
        let critics = DenseCritics::new(2, obs_dim, act_dim, &cfg.hidden, init, &dev.inner);
        Self {
            critics_target: critics.clone(),
            actor,
            critics,
            actor_opt: SliceAdam::new(1e-8),
            log_alpha: cfg.alpha_init.ln(),
            alpha_opt: ScalarAdam::default(),
            head: Head::default(),
            rows: Vec::new(),
            one: Vec::new(),
        }
    }

    fn explore(&mut self, _cfg: &OffPolicyConfig, obs: &[f64], rng: &mut ChaCha8Rng, _dev: &Devices, out: &mut [f64]) {
        let ad = out.len();
        let o = self.actor.forward_one(obs, &mut self.one);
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
        _dev: &Devices,
        update: usize,
    ) -> Result<StepLosses, RlError> {
        let b = batch.rew.len();
        let (od, ad) = (batch.obs.len() / b.max(1), batch.act.len() / b.max(1));
        // Target: next actions from the current actor.
        self.actor.forward(&batch.next_obs);
        self.head.sample(self.actor.cache.output(), ad, rng);
        self.critics_target.set_input(&batch.next_obs, &self.head.a, od, ad);
        self.critics_target.forward();
        self.critics_target.min_into(&mut self.rows);
        let alpha = self.alpha() as f32;
        self.rows.iter_mut().zip(&self.head.logp).for_each(|(q, lp)| *q -= alpha * lp);
        let y = td_targets(batch, cfg.gamma, &self.rows, update)?;
        self.critics.set_input(&batch.obs, &batch.act, od, ad);
        let (critic_loss, q_mean) = self.critics.step(&y, cfg.critic_lr);
        let actor_loss = self.actor_step(cfg, batch, rng, od, ad);
        self.critics_target.polyak_from(&self.critics, cfg.tau);
        Ok(StepLosses { critic_loss, q_mean, actor_loss: Some(actor_loss), alpha: Some(self.alpha()) })
    }

    fn actor(&self) -> Result<ReluMlp, RlError> {
        self.actor.to_burn()
    }

    fn save(&self) -> Result<AlgoState, RlError> {
        let state = SacState {
            actor_opt: self.actor_opt.clone(),
            critic_opt: self.critics.adam.clone(),
            log_alpha: self.log_alpha,
            alpha_opt: self.alpha_opt,
        };
        let mut tensors = self.actor.flatten();
        tensors.extend(self.critics.flatten());
        tensors.extend(self.critics_target.flatten());
        let state = serde_json::to_value(state).map_err(|e| RlError::State(format!("optimiser state: {e}")))?;
        Ok(AlgoState { tensors, state })
    }

    fn load(&mut self, st: AlgoState) -> Result<(), String> {
        let s: SacState = serde_json::from_value(st.state).map_err(|e| e.to_string())?;
        let (na, nc) = (self.actor.tensors(), self.critics.tensors());
        let mut g = crate::nn::params::split(st.tensors, &[na, nc, nc])?.into_iter();
        let mut next = || g.next().unwrap_or_default();
        self.actor.load(next())?;
        self.critics.load(next())?;
        self.critics_target.load(next())?;
        s.actor_opt.check("actor optimiser", &self.actor.param_lens())?;
        s.critic_opt.check("critic optimiser", &self.critics.param_lens())?;
        s.alpha_opt.check("alpha optimiser")?;
        if !s.log_alpha.is_finite() {
            return Err(format!("log_alpha = {} is not finite", s.log_alpha));
        }
        (self.actor_opt, self.critics.adam, self.log_alpha, self.alpha_opt) =
            (s.actor_opt, s.critic_opt, s.log_alpha, s.alpha_opt);
        Ok(())
    }
}
