//! Training callbacks and the per-episode log shared by every learner.

use serde::{Deserialize, Serialize};

/// Whether training goes on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Control {
    /// Keep training.
    Continue,
    /// Stop after this call (early stopping).
    Stop,
}

/// Hooks for progress and early stopping. Every method has a default.
pub trait Callback {
    /// After each finished episode.
    fn on_episode(&mut self, _episode: &EpisodeLog, _metric_names: &[String]) -> Control {
        Control::Continue
    }
    /// After each update (a PPO update, or an off-policy iteration's gradient
    /// steps): its metrics row and the names of its values.
    fn on_update(&mut self, _row: &UpdateRow, _names: &[&'static str]) -> Control {
        Control::Continue
    }
}

/// No callbacks.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoCallback;
impl Callback for NoCallback {}

/// One finished training episode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpisodeLog {
    /// Episode number (0-based, in finishing order).
    pub episode: usize,
    /// Env steps done when it finished.
    pub steps: usize,
    /// Which env copy ran it.
    pub env_index: usize,
    /// Undiscounted env return (before any scaling or NECSA revision).
    pub ret: f64,
    /// Length in steps.
    pub length: usize,
    /// Per-step means of the env's info scalars (see [`TrainLog::metric_names`]).
    pub metrics: Vec<f64>,
    /// Fraction of the episode's steps whose sampled action had an entry outside
    /// the action space, clipped before the env saw it (0 under tanh squashing).
    #[serde(default)]
    pub clipped_frac: f64,
}

/// Everything a training run logged.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TrainLog {
    /// Names of [`EpisodeLog::metrics`].
    pub metric_names: Vec<String>,
    /// Episodes in finishing order.
    pub episodes: Vec<EpisodeLog>,
    /// The names of each [`UpdateRow`]'s values (the algorithm's [`Metrics::NAMES`]).
    #[serde(default)]
    pub update_names: Vec<String>,
    /// One row of metrics per update.
    pub updates: Vec<UpdateRow>,
}

impl TrainLog {
    /// The values of the update metric `name` over the updates, or `None` when the
    /// algorithm does not log it.
    ///
    /// ```
    /// let mut log = airis_rl::TrainLog { update_names: vec!["loss".into()], ..Default::default() };
    /// log.updates.push(airis_rl::log::UpdateRow { update: 0, steps: 10, values: vec![0.5] });
    /// assert_eq!(log.column("loss"), Some(vec![0.5]));
    /// assert_eq!(log.column("alpha"), None);
    /// ```
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let i = self.update_names.iter().position(|n| n == name)?;
        Some(self.updates.iter().map(|u| u.values.get(i).copied().unwrap_or(f64::NAN)).collect())
    }
}

/// One update's metrics as a row: an algorithm's typed record ([`Metrics`]) made
/// into values in the order of its names.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct UpdateRow {
    /// Update index (PPO update, or off-policy iteration).
    pub update: usize,
    /// Env steps so far.
    pub steps: usize,
    /// The values, in the order of [`TrainLog::update_names`]; NaN where the
    /// algorithm has no value (stored as JSON `null`).
    #[serde(with = "nan_as_null")]
    pub values: Vec<f64>,
}

/// `f64`s with NaN as JSON `null` (JSON has no NaN).
mod nan_as_null {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(v: &[f64], s: S) -> Result<S::Ok, S::Error> {
        let o: Vec<Option<f64>> = v.iter().map(|x| x.is_finite().then_some(*x)).collect();
        o.serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
        Ok(Vec::<Option<f64>>::deserialize(d)?.into_iter().map(|x| x.unwrap_or(f64::NAN)).collect())
    }
}

/// An algorithm's typed per-update metrics record, the quantities CleanRL logs for
/// it, with one name per value.
pub trait Metrics {
    /// The names of the values, in order (the columns of `updates.csv`).
    const NAMES: &'static [&'static str];

    /// The update index and env steps.
    fn at(&self) -> (usize, usize);

    /// The values, in the order of [`Metrics::NAMES`].
    fn values(&self) -> Vec<f64>;

    /// The record as a row.
    fn row(&self) -> UpdateRow {
        let (update, steps) = self.at();
        UpdateRow { update, steps, values: self.values() }
    }
}
