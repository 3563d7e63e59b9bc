//! The tanh-squashed Gaussian actor head that SAC and TQC share: a reparameterised
//! sample of a batch, its log-probability and the gradient of
//! `mean(alpha log pi - Q)` with respect to the actor's outputs.
//!
//! Implementation details:
//! 1. The actor outputs `(mean, log_std)`, log-std clamped to `[-5, 2]` (CleanRL);
//!    `a = tanh(u)`, `u = mean + exp(log_std) eps`, `eps ~ N(0, 1)`.
//! 2. Log-probability with the stable tanh correction
//!    `log pi(a) = log N(u) - sum 2 (ln 2 - u - softplus(-2 u))`
//!    ([`super::tanh_gaussian_log_prob_scalar`] is its scalar reference); `tanh(u)` and
//!    `softplus(-2u)` share one exponential `e = exp(-2|u|)`.
//! 3. The gradient by hand (reparameterised): with `z = (u - mean) / std`,
//!    `d log pi / du = -z / std + 2 tanh(u)`, `d log pi / d mean = z / std`,
//!    `d log pi / d log_std = z^2 - 1`, `du/d mean = 1`, `du/d log_std = std eps`;
//!    `dL/da` comes from the critics, times `1 - a^2`; no gradient where the log-std
//!    is clamped.
//! 4. The buffers are kept between calls: a step allocates nothing once warm.

use super::SacConfig;
use super::nets::Net;
use crate::nn::LN_2PI;
use crate::optim::{ScalarAdam, SliceAdam};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

/// The largest magnitude of a restored `log_alpha`: the entropy temperature of SAC
/// and TQC stays within e^-50 to e^50 in any run (a forged -700 would silence the
/// entropy term for good).
pub const MAX_LOG_ALPHA: f64 = 50.0;

/// A reparameterised tanh-Gaussian sample of a batch and what its gradient needs.
#[derive(Debug, Clone, Default)]
pub struct SquashedGaussian {
    /// The standard normal draws `eps`, `[B, A]`.
    pub eps: Vec<f32>,
    /// The actions `a = tanh(u)`, `[B, A]`.
    pub a: Vec<f32>,
    /// The standard deviations `exp(log_std)`, `[B, A]`.
    pub std: Vec<f32>,
    /// `z = (u - mean) / std`, `[B, A]`.
    pub z: Vec<f32>,
    /// Whether the raw log-std was inside its clamp, `[B, A]`.
    pub free: Vec<bool>,
    /// `log pi(a)`, nats, `[B]`.
    pub logp: Vec<f32>,
    /// The gradient with respect to the actor output `[B, 2A]`.
    pub dout: Vec<f32>,
    /// `dL/da`, `[B, A]` (the critics' part, written by the caller).
    pub da: Vec<f32>,
    /// Per row, the critic that is the minimum (a buffer for the caller).
    pub pick: Vec<usize>,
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

impl SquashedGaussian {
    /// Samples from the actor output `out` (`[B, 2A]`), drawing `eps` from `rng`.
    pub fn sample(&mut self, out: &[f32], ad: usize, rng: &mut ChaCha8Rng) {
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
    pub fn backward(&mut self, alpha: f32, ad: usize) {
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

/// The squashed-Gaussian actor of SAC and TQC: the network, its Adam, the
/// temperature `alpha = exp(log_alpha)` with its Adam, and the head's buffers.
#[derive(Debug)]
pub struct SquashedActor {
    /// The network `obs -> (mean, log_std)`.
    pub net: Net,
    /// The network's Adam.
    pub opt: SliceAdam,
    /// `ln alpha`.
    pub log_alpha: f64,
    /// `log_alpha`'s Adam.
    pub alpha_opt: ScalarAdam,
    /// The last sample and its gradient buffers.
    pub head: SquashedGaussian,
    one: Vec<f32>,
}

impl SquashedActor {
    /// `obs_dim -> hidden -> 2 act_dim`, drawn from `init`, with `alpha = alpha_init`.
    pub fn new(cfg: &SacConfig, obs_dim: usize, act_dim: usize, init: &mut ChaCha8Rng) -> Self {
        let mut sizes = vec![obs_dim];
        sizes.extend(&cfg.hidden);
        sizes.push(2 * act_dim);
        Self {
            net: Net::new(&sizes, init),
            opt: SliceAdam::new(1e-8),
            log_alpha: cfg.alpha_init.ln(),
            alpha_opt: ScalarAdam::default(),
            head: SquashedGaussian::default(),
            one: Vec::new(),
        }
    }

    /// The temperature `alpha = exp(log_alpha)`.
    pub fn alpha(&self) -> f64 {
        self.log_alpha.exp()
    }

    /// A stochastic action `tanh(mean + std eps)` for one observation, one normal
    /// draw per entry.
    pub fn explore(&mut self, obs: &[f64], rng: &mut ChaCha8Rng, out: &mut [f64]) {
        let ad = out.len();
        let o = self.net.forward_one(obs, &mut self.one);
        for (i, a) in out.iter_mut().enumerate() {
            let ls = (o[ad + i] as f64).clamp(-5.0, 2.0);
            let eps: f64 = StandardNormal.sample(rng);
            *a = (o[i] as f64 + ls.exp() * eps).tanh();
        }
    }

    /// Samples actions for the rows of `obs` into [`SquashedActor::head`].
    pub fn sample(&mut self, obs: &[f32], ad: usize, rng: &mut ChaCha8Rng) {
        self.net.forward(obs);
        self.head.sample(self.net.cache.output(), ad, rng);
    }

    /// One Adam step of the actor on `mean(alpha log pi - Q)` of the last
    /// [`SquashedActor::sample`], its `dL/da` already in `head.da`; then, when
    /// `autotune`, one step of `log_alpha` on `-mean(log_alpha (log pi + target))`
    /// at the critic learning rate.
    pub fn step(&mut self, cfg: &SacConfig, ad: usize) {
        let b = self.head.logp.len();
        self.head.backward(self.alpha() as f32, ad);
        self.net.backward(&self.head.dout, true, false);
        self.opt.step(cfg.actor_lr, self.net.mlp.params_mut(), &self.net.grads);
        if cfg.autotune {
            let target = cfg.target_entropy_per_dim * ad as f64;
            let g = -self.head.logp.iter().map(|l| *l as f64 + target).sum::<f64>() / b.max(1) as f64;
            self.alpha_opt.step(&mut self.log_alpha, g, cfg.critic_lr);
        }
    }

    /// Checks and installs a checkpoint's network, Adam moments and temperature.
    pub fn restore(
        &mut self,
        net: Vec<Vec<f32>>,
        opt: SliceAdam,
        log_alpha: f64,
        alpha_opt: ScalarAdam,
    ) -> Result<(), String> {
        self.net.load(net)?;
        opt.check("actor optimiser", &self.net.param_lens(), &self.opt, crate::optim::MAX_OPTIMISER_STEPS)?;
        alpha_opt.check("alpha optimiser", crate::optim::MAX_OPTIMISER_STEPS)?;
        if !(log_alpha.is_finite() && log_alpha.abs() <= MAX_LOG_ALPHA) {
            return Err(format!(
                "log_alpha = {} must be finite and within [-{MAX_LOG_ALPHA}, {MAX_LOG_ALPHA}] (a temperature from e^-{MAX_LOG_ALPHA} to e^{MAX_LOG_ALPHA})",
                airis_validate::show(log_alpha)
            ));
        }
        (self.opt, self.log_alpha, self.alpha_opt) = (opt, log_alpha, alpha_opt);
        Ok(())
    }
}
