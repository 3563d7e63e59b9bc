//! Observation and reward normalisation (as Gymnasium's `NormalizeObservation` and
//! `NormalizeReward`, used by CleanRL and SB3's `VecNormalize`).

use serde::{Deserialize, Serialize};

/// Running mean and variance over vectors (parallel update of Chan et al.).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunningStats {
    /// Per-dimension mean.
    pub mean: Vec<f64>,
    /// Per-dimension variance.
    pub var: Vec<f64>,
    /// Samples seen (starts at 1e-4).
    pub count: f64,
}

impl RunningStats {
    /// Mean 0, variance 1.
    pub fn new(dim: usize) -> Self {
        Self { mean: vec![0.0; dim], var: vec![1.0; dim], count: 1e-4 }
    }

    /// Adds a batch of `n = x.len() / dim` samples.
    pub fn update_batch(&mut self, x: &[f64]) {
        let dim = self.mean.len();
        if dim == 0 || x.is_empty() {
            return;
        }
        let n = (x.len() / dim) as f64;
        for d in 0..dim {
            let (mut s, mut s2) = (0.0, 0.0);
            for row in x.chunks_exact(dim) {
                s += row[d];
            }
            let bm = s / n;
            for row in x.chunks_exact(dim) {
                s2 += (row[d] - bm).powi(2);
            }
            let bv = s2 / n;
            let delta = bm - self.mean[d];
            let tot = self.count + n;
            self.mean[d] += delta * n / tot;
            let m2 = self.var[d] * self.count + bv * n + delta * delta * self.count * n / tot;
            self.var[d] = m2 / tot;
        }
        self.count += n;
    }
}

/// Optional observation normaliser: `clip((x - mean) / sqrt(var + 1e-8), -10, 10)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ObsNormalizer {
    /// Whether it is on; when off it copies.
    pub enabled: bool,
    /// The statistics.
    pub stats: RunningStats,
}

impl ObsNormalizer {
    /// A normaliser for `dim` dimensions.
    pub fn new(dim: usize, enabled: bool) -> Self {
        Self { enabled, stats: RunningStats::new(dim) }
    }

    /// Optionally updates on the batch `x`, then writes the normalised batch to `out` as f32.
    pub fn apply(&mut self, x: &[f64], update: bool, out: &mut [f32]) {
        if !self.enabled {
            for (o, v) in out.iter_mut().zip(x) {
                *o = *v as f32;
            }
            return;
        }
        if update {
            self.stats.update_batch(x);
        }
        let dim = self.stats.mean.len();
        for (i, (o, v)) in out.iter_mut().zip(x).enumerate() {
            let d = i % dim;
            *o = ((v - self.stats.mean[d]) / (self.stats.var[d] + 1e-8).sqrt()).clamp(-10.0, 10.0) as f32;
        }
    }
}

/// Optional reward scaling by the running std of the discounted return (Gymnasium's
/// `NormalizeReward`): `r / sqrt(var(G) + 1e-8)`, clipped to `[-10, 10]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RewardScaler {
    /// Whether it is on; when off rewards pass through.
    pub enabled: bool,
    /// Discount of the running return.
    pub gamma: f64,
    /// Per-env running discounted return.
    pub ret: Vec<f64>,
    /// Statistics of the running return.
    pub stats: RunningStats,
}

impl RewardScaler {
    /// A scaler for `n_envs` envs.
    pub fn new(n_envs: usize, gamma: f64, enabled: bool) -> Self {
        Self { enabled, gamma, ret: vec![0.0; n_envs], stats: RunningStats::new(1) }
    }

    /// Scales env `e`'s reward, updating the statistics; `done` resets its return.
    pub fn scale(&mut self, e: usize, r: f64, done: bool) -> f64 {
        if !self.enabled {
            return r;
        }
        self.ret[e] = self.ret[e] * self.gamma + r;
        self.stats.update_batch(&[self.ret[e]]);
        if done {
            self.ret[e] = 0.0;
        }
        (r / (self.stats.var[0] + 1e-8).sqrt()).clamp(-10.0, 10.0)
    }
}
