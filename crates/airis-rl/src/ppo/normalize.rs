//! Observation and reward normalisation (as Gymnasium's `NormalizeObservation` and
//! `NormalizeReward`, used by CleanRL and SB3's `VecNormalize`).

use serde::{Deserialize, Serialize};

/// Running mean and variance over vectors (Chan et al.'s parallel update): the env
/// crate's [`airis_env::wrappers::RunningMeanStd`], shared so both sides normalise
/// alike.
pub type RunningStats = airis_env::wrappers::RunningMeanStd;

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
        (r * self.factor()).clamp(-10.0, 10.0)
    }

    /// The factor the last [`RewardScaler::scale`] multiplied by, `1 / sqrt(var(G) +
    /// 1e-8)` (1 when disabled); a reward revision is scaled by it too.
    pub fn factor(&self) -> f64 {
        if self.enabled { 1.0 / (self.stats.var[0] + 1e-8).sqrt() } else { 1.0 }
    }
}
