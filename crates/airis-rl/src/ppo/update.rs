//! PPO's update (CleanRL's details 4 to 10): `epochs` passes over the rollout in
//! shuffled minibatches, each one gradient step on the clipped surrogate, the value
//! loss and the entropy bonus, with a global gradient-norm clip and Adam.

use crate::error::RlError;
use crate::log::Metrics;
use crate::ppo::config::PpoConfig;
use crate::ppo::kernels::PpoEngine;
use crate::ppo::minibatch::Minibatch;
use crate::ppo::rollout::Rollout;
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

/// The learner: the actor-critic on the kernels (the model of record), its Adam and
/// the hyperparameters.
pub struct PpoLearner {
    /// Hyperparameters.
    pub cfg: PpoConfig,
    /// The network, its Adam and its loss buffers ([`crate::ppo::kernels`]).
    pub(crate) engine: PpoEngine,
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
        let engine = PpoEngine::new(&cfg.policy_spec(obs_dim, act_dim), cfg.seed, cfg.adam_eps as f32);
        Ok(Self { cfg, engine })
    }

    /// The actor-critic (the model of record).
    pub fn net(&self) -> &crate::ppo::kernels::DenseActorCritic {
        &self.engine.net
    }

    /// Its Adam.
    pub fn adam(&self) -> &crate::optim::SliceAdam {
        &self.engine.adam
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
        for (epoch, order) in orders.iter().enumerate() {
            for mb in order.chunks(per_mb) {
                let batch = Minibatch::gather(ro, mb, seq, self.cfg.norm_adv);
                let last_epoch = epoch + 1 == orders.len();
                if let Some(st) = self.engine.step(&batch, lr, &self.cfg, last_epoch, update)? {
                    sums.iter_mut().zip(st).for_each(|(s, v)| *s += v);
                    count += 1.0;
                }
            }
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
}
