//! Demonstrations: what a teacher (a planner, a human, another policy) did, episode
//! by episode, for a learner's warm start ([`crate::Learner::warm_start`]).
//!
//! The learner knows the teacher only through these arrays: the env's observations
//! before each action, the actions in the env's action space, and the rewards the
//! env paid for them.

use crate::error::{RlError, cfg_err};
use serde::{Deserialize, Serialize};

/// A teacher's episodes, flattened: step `t` has `obs[t * obs_dim..]`,
/// `actions[t * act_dim..]` and `rewards[t]`; `episode_ends` lists each episode's
/// end (one past its last step), increasing, the last equal to the step count.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Demonstrations {
    /// Observation width.
    pub obs_dim: usize,
    /// Action width.
    pub act_dim: usize,
    /// Observations, `[steps x obs_dim]`.
    pub obs: Vec<f64>,
    /// Actions in the env's action space, `[steps x act_dim]`.
    pub actions: Vec<f64>,
    /// Rewards, one per step.
    pub rewards: Vec<f64>,
    /// One past each episode's last step.
    pub episode_ends: Vec<usize>,
}

impl Demonstrations {
    /// Empty demonstrations for an env of these widths.
    pub fn new(obs_dim: usize, act_dim: usize) -> Self {
        Self { obs_dim, act_dim, ..Self::default() }
    }

    /// Appends one step.
    pub fn push(&mut self, obs: &[f64], action: &[f64], reward: f64) {
        self.obs.extend_from_slice(obs);
        self.actions.extend_from_slice(action);
        self.rewards.push(reward);
    }

    /// Ends the running episode (a no-op when it has no step).
    pub fn end_episode(&mut self) {
        if self.episode_ends.last().copied().unwrap_or(0) < self.len() {
            self.episode_ends.push(self.len());
        }
    }

    /// Steps held.
    pub fn len(&self) -> usize {
        self.rewards.len()
    }

    /// Whether there is no step.
    pub fn is_empty(&self) -> bool {
        self.rewards.is_empty()
    }

    /// Checks the shapes against a learner's widths, that every value is finite and
    /// that the episodes cover the steps.
    ///
    /// ```
    /// let mut d = airis_rl::Demonstrations::new(2, 1);
    /// d.push(&[0.0, 1.0], &[0.5], 1.0);
    /// d.end_episode();
    /// assert!(d.check(2, 1).is_ok());
    /// assert!(d.check(3, 1).unwrap_err().to_string().contains("obs_dim"));
    /// ```
    pub fn check(&self, obs_dim: usize, act_dim: usize) -> Result<(), RlError> {
        let n = self.len();
        let bad = |field: &str, value: String, allowed: &str| Err(cfg_err(field, value, allowed));
        if (self.obs_dim, self.act_dim) != (obs_dim, act_dim) {
            let widths = format!("{}/{}", self.obs_dim, self.act_dim);
            return bad("demonstrations.obs_dim/act_dim", widths, &format!("the learner's {obs_dim}/{act_dim}"));
        }
        if n == 0 || self.obs.len() != n * obs_dim || self.actions.len() != n * act_dim {
            let shapes = format!("{} steps, {} obs and {} action values", n, self.obs.len(), self.actions.len());
            return bad("demonstrations", shapes, "at least one step, with obs_dim and act_dim values per step");
        }
        let finite = |xs: &[f64]| xs.iter().all(|x| x.is_finite());
        if !(finite(&self.obs) && finite(&self.actions) && finite(&self.rewards)) {
            return bad("demonstrations", "a non-finite value".into(), "finite observations, actions and rewards");
        }
        let ordered = self.episode_ends.windows(2).all(|w| w[0] < w[1]);
        if !ordered || self.episode_ends.first() == Some(&0) || self.episode_ends.last() != Some(&n) {
            return bad(
                "demonstrations.episode_ends",
                format!("{:?}", self.episode_ends),
                "increasing, ending at the step count",
            );
        }
        Ok(())
    }
}

/// How a learner's warm start trains on demonstrations (behaviour cloning).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WarmStartConfig {
    /// Passes over the demonstrations (default 30).
    pub epochs: usize,
    /// Steps per gradient step (default 256).
    pub minibatch_size: usize,
    /// Adam's learning rate (default 1e-3).
    pub learning_rate: f64,
    /// Whether the critic is fitted too, to the demonstrations' discounted returns
    /// (default true), so that the first advantages are not a random critic's.
    pub value: bool,
}

impl Default for WarmStartConfig {
    fn default() -> Self {
        Self { epochs: 30, minibatch_size: 256, learning_rate: 1e-3, value: true }
    }
}

impl WarmStartConfig {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), RlError> {
        let limit = |field: &str, v: usize, max: usize| -> Result<(), RlError> {
            if v == 0 || v > max {
                return Err(cfg_err(field, v.to_string(), format!("1 to {max}")));
            }
            Ok(())
        };
        limit("warm_start.epochs", self.epochs, 10_000)?;
        limit("warm_start.minibatch_size", self.minibatch_size, 1 << 20)?;
        airis_validate::positive("warm_start.learning_rate", self.learning_rate)?;
        if self.learning_rate > 1.0 {
            return Err(cfg_err("warm_start.learning_rate", airis_validate::show(self.learning_rate), "in (0, 1]"));
        }
        Ok(())
    }
}

/// What a warm start ended at.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WarmStartStats {
    /// Demonstration steps trained on.
    pub steps: usize,
    /// The actor's mean squared error to the demonstrated actions (pre-squash
    /// space), over the last epoch.
    pub actor_mse: f64,
    /// The critic's mean squared error to the (scaled) discounted returns over the
    /// last epoch; 0 when the critic is not fitted.
    pub value_mse: f64,
    /// A categorical head's cross-entropy to the demonstrated actions' nearest bins,
    /// nats per action entry, over the last epoch (0 for a Gaussian head; under a
    /// categorical one `actor_mse` is that of each entry's most probable bin against
    /// the demonstrated action's nearest bin).
    #[serde(default)]
    pub actor_nll: f64,
}
