use crate::env::{Env, Step};
use crate::error::EnvError;
use crate::space::BoxSpace;
use serde::{Deserialize, Serialize};

/// Running mean and variance (Chan et al.'s parallel update, as Gymnasium's
/// `RunningMeanStd`), saveable with serde.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunningMeanStd {
    /// Per-dimension mean.
    pub mean: Vec<f64>,
    /// Per-dimension (population) variance.
    pub var: Vec<f64>,
    /// Number of samples seen (starts at 1e-4, as Gymnasium).
    pub count: f64,
}

impl RunningMeanStd {
    /// Mean 0, variance 1, count 1e-4.
    pub fn new(dim: usize) -> Self {
        Self { mean: vec![0.0; dim], var: vec![1.0; dim], count: 1e-4 }
    }

    /// Checks statistics read from a file for `dim` dimensions: `dim` means and
    /// variances, all finite, variances non-negative, and a finite positive count.
    /// A negative variance would turn into NaN actions later; a short vector would
    /// panic at the first normalisation.
    ///
    /// ```
    /// use airis_env::wrappers::RunningMeanStd;
    /// assert!(RunningMeanStd::new(3).check(3).is_ok());
    /// let empty = RunningMeanStd { var: vec![], ..RunningMeanStd::new(3) };
    /// assert!(empty.check(3).unwrap_err().contains("var"));
    /// let negative = RunningMeanStd { var: vec![1.0, -1.0, 1.0], ..RunningMeanStd::new(3) };
    /// assert!(negative.check(3).unwrap_err().contains("var[1]"));
    /// ```
    pub fn check(&self, dim: usize) -> Result<(), String> {
        for (name, v) in [("mean", &self.mean), ("var", &self.var)] {
            if v.len() != dim {
                return Err(format!("`{name}` has {} entries, need {dim}", v.len()));
            }
        }
        if let Some(i) = self.mean.iter().position(|m| !m.is_finite()) {
            return Err(format!("`mean[{i}]` = {} is not finite", self.mean[i]));
        }
        if let Some(i) = self.var.iter().position(|v| !(v.is_finite() && *v >= 0.0)) {
            return Err(format!("`var[{i}]` = {} must be finite and >= 0", self.var[i]));
        }
        if !(self.count.is_finite() && self.count > 0.0) {
            return Err(format!("`count` = {} must be finite and > 0", self.count));
        }
        Ok(())
    }

    /// Adds one sample.
    pub fn update(&mut self, x: &[f64]) {
        self.update_batch(x);
    }

    /// Adds a batch of `n = x.len() / dim` samples laid out back to back (for
    /// `n = 1` this is exactly [`RunningMeanStd::update`]).
    pub fn update_batch(&mut self, x: &[f64]) {
        let dim = self.mean.len();
        if dim == 0 || x.len() < dim {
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

    /// Writes `clip((x - mean) / sqrt(var + eps), -clip, clip)` into `out`.
    pub fn normalize(&self, x: &[f64], eps: f64, clip: f64, out: &mut [f64]) {
        for (o, ((xi, m), v)) in out.iter_mut().zip(x.iter().zip(&self.mean).zip(&self.var)) {
            *o = ((xi - m) / (v + eps).sqrt()).clamp(-clip, clip);
        }
    }
}

/// Normalises observations by a running mean and variance (Gymnasium's
/// `NormalizeObservation`, with clipping to `[-clip, clip]`). Updating can be
/// frozen for evaluation; the statistics can be saved and restored.
#[derive(Debug, Clone)]
pub struct NormalizeObservation<E> {
    env: E,
    stats: RunningMeanStd,
    /// Whether to update the statistics on each observation.
    pub training: bool,
    /// Added to the variance (default 1e-8).
    pub epsilon: f64,
    /// Clip bound of normalised values (default 10).
    pub clip: f64,
    buf: Vec<f64>,
    space: BoxSpace,
}

impl<E: Env> NormalizeObservation<E> {
    /// Wraps `env` with fresh statistics.
    pub fn new(env: E) -> Self {
        let dim = env.observation_space().dim();
        let clip = 10.0;
        Self {
            env,
            stats: RunningMeanStd::new(dim),
            training: true,
            epsilon: 1e-8,
            clip,
            buf: vec![0.0; dim],
            space: BoxSpace::uniform(dim, -clip, clip),
        }
    }

    /// The statistics, to save.
    pub fn stats(&self) -> &RunningMeanStd {
        &self.stats
    }

    /// Restores saved statistics (of the observation's dimension, finite, with
    /// non-negative variances: [`RunningMeanStd::check`]).
    pub fn set_stats(&mut self, stats: RunningMeanStd) -> Result<(), EnvError> {
        stats.check(self.buf.len()).map_err(|reason| EnvError::Config { field: "stats".into(), reason })?;
        self.stats = stats;
        Ok(())
    }

    fn process(stats: &mut RunningMeanStd, training: bool, eps: f64, clip: f64, obs: &[f64], buf: &mut [f64]) {
        if training {
            stats.update(obs);
        }
        stats.normalize(obs, eps, clip, buf);
    }
}

impl<E: Env> Env for NormalizeObservation<E> {
    type Info = E::Info;

    fn observation_space(&self) -> &BoxSpace {
        &self.space
    }

    fn action_space(&self) -> &BoxSpace {
        self.env.action_space()
    }

    fn reset(&mut self, seed: Option<u64>) -> (&[f64], &E::Info) {
        let (obs, info) = self.env.reset(seed);
        Self::process(&mut self.stats, self.training, self.epsilon, self.clip, obs, &mut self.buf);
        (&self.buf, info)
    }

    fn step(&mut self, action: &[f64]) -> Result<Step<'_, E::Info>, EnvError> {
        let s = self.env.step(action)?;
        Self::process(&mut self.stats, self.training, self.epsilon, self.clip, s.obs, &mut self.buf);
        Ok(Step { obs: &self.buf, reward: s.reward, terminated: s.terminated, truncated: s.truncated, info: s.info })
    }
}
