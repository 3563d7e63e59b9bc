//! PPO's update (CleanRL's details 4 to 10): `epochs` passes over the rollout in
//! shuffled minibatches, each one gradient step on the clipped surrogate, the value
//! loss and the entropy bonus, with a global gradient-norm clip and Adam.

use crate::error::RlError;
use crate::log::Metrics;
use crate::nn::{RnnState, gaussian_entropy, gaussian_log_prob};
use crate::optim::clip_global_grad_norm;
use crate::ppo::config::{PPO_CAUSES, PpoConfig};
use crate::ppo::kernels::engine::RecurrentEngine;
use crate::ppo::loss::{clipped_surrogate, value_loss};
use crate::ppo::minibatch::Minibatch;
use crate::ppo::policy::ActorCritic;
use crate::ppo::rollout::Rollout;
use crate::tensor::{tensor2, to_vec};
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::tensor::Device;
use serde::{Deserialize, Serialize};

/// Per-update training statistics (CleanRL's names).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct UpdateStats {
    /// Update index.
    pub update: usize,
    /// Env steps so far.
    pub steps: usize,
    /// Learning rate used.
    pub learning_rate: f64,
    /// Policy-gradient loss (last epoch mean).
    pub pg_loss: f64,
    /// Value loss.
    pub v_loss: f64,
    /// Entropy.
    pub entropy: f64,
    /// Approximate KL (`mean((r - 1) - ln r)`).
    pub approx_kl: f64,
    /// Fraction of clipped ratios.
    pub clip_frac: f64,
    /// The rollout's explained variance of the returns by the values it was
    /// collected with, `1 - var(R - V) / var(R)` (CleanRL's `explained_variance`).
    #[serde(default)]
    pub explained_variance: f64,
    /// The policy's mean standard deviation over the last epoch's minibatches (in
    /// the Gaussian's pre-squash units).
    #[serde(default)]
    pub std: f64,
    /// Wall time of the rollout, in seconds.
    pub rollout_s: f64,
    /// Wall time of the update, in seconds.
    pub update_s: f64,
}

impl Metrics for UpdateStats {
    const NAMES: &'static [&'static str] = &[
        "learning_rate",
        "policy_loss",
        "value_loss",
        "entropy",
        "approx_kl",
        "clip_frac",
        "explained_variance",
        "std",
        "rollout_s",
        "update_s",
    ];

    fn at(&self) -> (usize, usize) {
        (self.update, self.steps)
    }

    fn values(&self) -> Vec<f64> {
        vec![
            self.learning_rate,
            self.pg_loss,
            self.v_loss,
            self.entropy,
            self.approx_kl,
            self.clip_frac,
            self.explained_variance,
            self.std,
            self.rollout_s,
            self.update_s,
        ]
    }
}

/// `1 - var(y - x) / var(y)` (0 when `y` has no variance), in f64.
fn explained_variance(y: &[f32], x: &[f32]) -> f64 {
    let n = y.len().max(1) as f64;
    let var = |v: &mut dyn Iterator<Item = f64>| {
        let xs: Vec<f64> = v.collect();
        let m = xs.iter().sum::<f64>() / n;
        xs.iter().map(|a| (a - m) * (a - m)).sum::<f64>() / n
    };
    let vy = var(&mut y.iter().map(|v| *v as f64));
    if vy <= 0.0 {
        return 0.0;
    }
    1.0 - var(&mut y.iter().zip(x).map(|(a, b)| (*a - *b) as f64)) / vy
}

/// The learner: model, optimiser and hyperparameters.
pub struct PpoLearner {
    /// Hyperparameters.
    pub cfg: PpoConfig,
    /// The model, on the training (autodiff) device.
    pub model: ActorCritic,
    /// Adam state.
    pub optim: ModuleOptimizer,
    /// Training device.
    pub device: Device,
    /// The recurrent actor-critic on the kernels, which trains and rolls out a
    /// recurrent actor ([`crate::ppo::kernels`]; `None` for an MLP actor).
    pub engine: Option<RecurrentEngine>,
}

impl std::fmt::Debug for PpoLearner {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PpoLearner").field("cfg", &self.cfg).finish_non_exhaustive()
    }
}

impl PpoLearner {
    /// A fresh learner for the given env dimensions, initialised from `cfg.seed`.
    pub fn new(cfg: PpoConfig, obs_dim: usize, act_dim: usize) -> Result<Self, RlError> {
        cfg.validate()?;
        let device = cfg.backend.train_device()?;
        let model = ActorCritic::new(&cfg.policy_spec(obs_dim, act_dim), cfg.seed, &device);
        let optim = Self::make_optim(&cfg);
        let engine = match model.is_recurrent() {
            true => Some(RecurrentEngine::new(&model, cfg.adam_eps as f32)?),
            false => None,
        };
        Ok(Self { cfg, model, optim, device, engine })
    }

    pub(crate) fn make_optim(cfg: &PpoConfig) -> ModuleOptimizer {
        AdamConfig::new().with_epsilon(cfg.adam_eps as f32).init()
    }

    /// One PPO update over `ro` (advantages and returns filled); `order` is the
    /// shuffled sample (or chunk) order per epoch, drawn by the caller. The
    /// statistics are the means over the last epoch's minibatches.
    pub fn update(
        &mut self,
        ro: &Rollout,
        lr: f64,
        orders: &[Vec<usize>],
        update: usize,
    ) -> Result<UpdateStats, RlError> {
        let seq = if ro.hidden > 0 { self.cfg.seq_len } else { 1 };
        let per_mb = (self.cfg.minibatch_size / seq).max(1);
        let mut sums = [0.0f64; 6];
        let mut count = 0.0;
        if let Some(e) = &mut self.engine {
            e.sync_from(&self.model)?;
        }
        for (epoch, order) in orders.iter().enumerate() {
            for mb in order.chunks(per_mb) {
                let batch = Minibatch::gather(ro, mb, seq, self.cfg.norm_adv);
                let last_epoch = epoch + 1 == orders.len();
                let st = match &mut self.engine {
                    Some(e) => e.step(&batch, lr, &self.cfg, last_epoch, update)?,
                    None => self.step(&batch, lr, last_epoch, update)?,
                };
                if let Some(st) = st {
                    sums.iter_mut().zip(st).for_each(|(s, v)| *s += v);
                    count += 1.0;
                }
            }
        }
        if let Some(e) = &self.engine {
            self.model = e.write_to(self.model.clone())?;
        }
        let mut stats = UpdateStats { update, learning_rate: lr, ..Default::default() };
        stats.explained_variance = explained_variance(&ro.returns, &ro.values);
        if count > 0.0 {
            let [pg, v, ent, kl, cf, sd] = sums.map(|x| x / count);
            (stats.pg_loss, stats.v_loss, stats.entropy, stats.approx_kl, stats.clip_frac) = (pg, v, ent, kl, cf);
            stats.std = sd;
        }
        Ok(stats)
    }

    /// One gradient step on a minibatch: the clipped surrogate, the (optionally
    /// clipped) value loss and the entropy bonus, a global gradient-norm clip, Adam.
    /// With `stats`, returns `[pg_loss, v_loss, entropy, approx_kl, clip_frac, std]`.
    fn step(&mut self, b: &Minibatch, lr: f64, stats: bool, update: usize) -> Result<Option<[f64; 6]>, RlError> {
        let cfg = &self.cfg;
        let d = &self.device;
        let (rows, od, ad) = (b.rows, b.obs_dim, b.act_dim);
        let obs_t = tensor2(b.obs.clone(), rows, od, d);
        let (mean, log_std) = match &b.state {
            Some((h0, c0, hd)) => {
                let chunks = h0.len() / hd;
                let state = RnnState { h: tensor2(h0.clone(), chunks, *hd, d), c: tensor2(c0.clone(), chunks, *hd, d) };
                self.model.actor_seq(obs_t.clone(), tensor2(b.keep.clone(), rows, 1, d), state, rows / chunks)
            }
            None => self.model.actor(obs_t.clone()),
        };
        let new_logp = gaussian_log_prob(tensor2(b.act.clone(), rows, ad, d), mean, log_std.clone());
        let log_ratio = new_logp - tensor2(b.logp.clone(), rows, 1, d);
        let pg_loss = clipped_surrogate(log_ratio.clone().exp(), tensor2(b.adv.clone(), rows, 1, d), cfg.clip_coef);
        let v = self.model.value(obs_t);
        let (ret_t, old_v) = (tensor2(b.ret.clone(), rows, 1, d), tensor2(b.val.clone(), rows, 1, d));
        let v_loss = value_loss(v, ret_t, old_v, cfg.clip_vloss.then_some(cfg.clip_coef));
        let std_t = stats.then(|| log_std.clone().detach().exp().mean());
        let entropy = gaussian_entropy(log_std).mean();
        let loss = pg_loss.clone() - entropy.clone().mul_scalar(cfg.ent_coef) + v_loss.clone().mul_scalar(cfg.vf_coef);
        let mut grads = GradientsParams::from_grads(loss.backward(), &self.model);
        clip_global_grad_norm(&self.model, &mut grads, cfg.max_grad_norm);
        // Module clones share their tensors (reference-counted handles).
        self.model = self.optim.step(lr, self.model.clone(), grads);
        if !stats {
            return Ok(None);
        }
        let lr_v: Vec<f32> = to_vec(log_ratio.detach());
        let (pg, vl, en): (f32, f32, f32) = (pg_loss.into_scalar(), v_loss.into_scalar(), entropy.into_scalar());
        if !(pg.is_finite() && vl.is_finite()) {
            return Err(RlError::NonFinite { what: "loss", update, causes: PPO_CAUSES });
        }
        let n = lr_v.len() as f64;
        let kl = lr_v.iter().map(|l| ((*l as f64).exp() - 1.0) - *l as f64).sum::<f64>() / n;
        let cf = lr_v.iter().filter(|l| ((**l as f64).exp() - 1.0).abs() > cfg.clip_coef).count() as f64 / n;
        let sd: f32 = std_t.map_or(0.0, |t| t.into_scalar());
        Ok(Some([pg as f64, vl as f64, en as f64, kl, cf, sd as f64]))
    }
}
