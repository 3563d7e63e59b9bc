//! PPO's hyperparameters and their checks. Defaults follow CleanRL's
//! `ppo_continuous_action`; each field's docs state its default.

use crate::device::BackendKind;
use crate::error::{RlError, cfg_err};
use crate::memory::Estimate;
use crate::nn::limits::{MAX_WIDTH, check_hidden};
use crate::ppo::necsa::NecsaConfig;
use crate::ppo::policy::{ActorKind, PolicySpec, Squash};
use airis_validate::{at_least_one, finite, non_negative, positive, unit_interval};
use serde::{Deserialize, Serialize};

/// The config values that can make a PPO loss or action non-finite (named in
/// [`RlError::NonFinite`]).
pub const PPO_CAUSES: &str = "`learning_rate` too large, `max_grad_norm`, `adam_eps` too small, `log_std_init`, \
    `vf_coef`/`ent_coef`, `norm_reward` off with a large reward, or the env's reward scale \
    (`reward` and `energy` sections of the scenario)";

/// The most bins per action entry of a categorical head.
pub const MAX_BINS: usize = 255;

/// The most env copies.
pub const MAX_ENVS: usize = 4096;
/// The most samples in one rollout (`n_envs x n_steps`).
pub const MAX_ROLLOUT: usize = 100_000_000;

/// PPO hyperparameters. Defaults follow CleanRL's `ppo_continuous_action`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PpoConfig {
    /// burn's backend for the conversions to burn modules (default flex; see
    /// [`crate::device`]): the learner trains on the native engine whatever it says.
    pub backend: BackendKind,
    /// Seed of everything: network init, sampling, env resets (default 1).
    pub seed: u64,
    /// Total env steps (default 1e6).
    pub total_steps: usize,
    /// Parallel envs (default 1).
    pub n_envs: usize,
    /// Steps per env per rollout (default 2048).
    pub n_steps: usize,
    /// Discount (default 0.99).
    pub gamma: f64,
    /// GAE lambda (default 0.95).
    pub gae_lambda: f64,
    /// Adam learning rate (default 3e-4).
    pub learning_rate: f64,
    /// Anneal the learning rate linearly to 0 (default true).
    pub anneal_lr: bool,
    /// Adam epsilon (default 1e-8, PyTorch's; burn's own default is 1e-5).
    pub adam_eps: f64,
    /// Epochs per rollout (default 10).
    pub epochs: usize,
    /// Minibatch size in samples (default 64).
    pub minibatch_size: usize,
    /// Surrogate clip epsilon (default 0.2; the paper's table lists 0.02, see docs/model.md).
    pub clip_coef: f64,
    /// Clip the value loss around the old values (default false).
    pub clip_vloss: bool,
    /// Entropy coefficient (default 0).
    pub ent_coef: f64,
    /// Value-loss coefficient (default 0.5).
    pub vf_coef: f64,
    /// Global gradient-norm clip (default 0.5).
    pub max_grad_norm: f64,
    /// Normalise advantages per minibatch (default true).
    pub norm_adv: bool,
    /// Normalise observations by running statistics (default false).
    pub norm_obs: bool,
    /// Scale rewards by the running std of the discounted return (default false).
    pub norm_reward: bool,
    /// Hidden widths of actor and critic (default [64, 64]).
    pub hidden: Vec<usize>,
    /// Actor body (default MLP).
    pub actor: ActorKind,
    /// Recurrent hidden size (default 64).
    pub rnn_hidden: usize,
    /// Training chunk length for recurrent actors (default 16).
    pub seq_len: usize,
    /// Mogrifier rounds (default 5).
    pub mogrifier_rounds: usize,
    /// Mogrifier rank (default none: full rank).
    pub mogrifier_rank: Option<usize>,
    /// Initial log-std (default 0).
    pub log_std_init: f64,
    /// How a Gaussian sample becomes an env action (default clip).
    pub squash: Squash,
    /// State-dependent log-std head (default false).
    pub state_dependent_std: bool,
    /// Bins per action entry of a categorical head instead of the Gaussian one
    /// (default 0: the Gaussian; otherwise 2 to 255, [`crate::nn::categorical`]).
    pub action_bins: usize,
    /// NECSA episodic reward revision (default off).
    pub necsa: Option<NecsaConfig>,
}

impl Default for PpoConfig {
    fn default() -> Self {
        Self {
            backend: BackendKind::Flex,
            seed: 1,
            total_steps: 1_000_000,
            n_envs: 1,
            n_steps: 2048,
            gamma: 0.99,
            gae_lambda: 0.95,
            learning_rate: 3e-4,
            anneal_lr: true,
            adam_eps: 1e-8,
            epochs: 10,
            minibatch_size: 64,
            clip_coef: 0.2,
            clip_vloss: false,
            ent_coef: 0.0,
            vf_coef: 0.5,
            max_grad_norm: 0.5,
            norm_adv: true,
            norm_obs: false,
            norm_reward: false,
            hidden: vec![64, 64],
            actor: ActorKind::Mlp,
            rnn_hidden: 64,
            seq_len: 16,
            mogrifier_rounds: 5,
            mogrifier_rank: None,
            log_std_init: 0.0,
            squash: Squash::Clip,
            state_dependent_std: false,
            action_bins: 0,
            necsa: None,
        }
    }
}

impl PpoConfig {
    /// The estimate for PPO on an env of `obs_dim` observations and `act_dim` actions, or
    /// an error naming the fields when it passes [`crate::memory::MAX_MEMORY_BYTES`].
    ///
    /// ```
    /// use airis_rl::PpoConfig;
    /// assert!(PpoConfig::default().memory_estimate(5, 3).is_ok());
    /// let wide = PpoConfig { hidden: vec![65536, 65536], ..PpoConfig::default() };
    /// assert!(wide.memory_estimate(5, 3).unwrap_err().to_string().contains("hidden"));
    /// ```
    pub fn memory_estimate(&self, obs_dim: usize, act_dim: usize) -> Result<Estimate, RlError> {
        let cfg = self;
        let (od, ad, h) = (obs_dim as u64, act_dim as u64, cfg.rnn_hidden as u64);
        let recurrent = cfg.actor != ActorKind::Mlp;
        // The MLP body, then (recurrent) a cell over its last width and a head.
        let outs = act_dim.saturating_mul(cfg.action_bins.max(2));
        let body = crate::memory::widths(obs_dim, &cfg.hidden, outs);
        let actor = if recurrent {
            let x = cfg.hidden.last().copied().unwrap_or(obs_dim) as u64;
            let gates = 4 * h * (x + h + 1);
            let mogrifier = cfg.mogrifier_rounds as u64 * 2 * x.max(h) * h;
            let head = crate::memory::mlp_params(&[cfg.rnn_hidden, outs]);
            crate::memory::mlp_params(&body).saturating_add(gates).saturating_add(mogrifier).saturating_add(head)
        } else {
            crate::memory::mlp_params(&body)
        };
        let critic = crate::memory::mlp_params(&crate::memory::widths(obs_dim, &cfg.hidden, 1));
        let networks = actor.saturating_add(critic).saturating_mul(6 * 4);
        let samples = (cfg.n_envs as u64).saturating_mul(cfg.n_steps as u64);
        let per_sample = od + ad + 6 + if recurrent { 2 * h } else { 0 };
        let data = samples.saturating_mul(per_sample).saturating_mul(4);
        let width: u64 =
            cfg.hidden.iter().map(|w| *w as u64).sum::<u64>() + od + 2 * ad + if recurrent { 8 * h } else { 0 };
        let activations = (cfg.minibatch_size as u64).saturating_mul(width).saturating_mul(2 * 3 * 4);
        Estimate { networks, data, activations }.check("hidden, rnn_hidden, n_envs, n_steps, minibatch_size")
    }

    /// rl-zoo's Pendulum-v1 settings (without gSDE): 4 envs, 1024 steps, gamma 0.9,
    /// lr 1e-3, 10 epochs, minibatch 64, 64x64, 100k steps.
    pub fn pendulum() -> Self {
        Self { total_steps: 100_000, n_envs: 4, n_steps: 1024, gamma: 0.9, learning_rate: 1e-3, ..Self::default() }
    }

    /// Checks every field; returns the first problem.
    pub fn validate(&self) -> Result<(), RlError> {
        for (f, v) in [
            ("total_steps", self.total_steps),
            ("n_envs", self.n_envs),
            ("n_steps", self.n_steps),
            ("epochs", self.epochs),
            ("minibatch_size", self.minibatch_size),
            ("rnn_hidden", self.rnn_hidden),
        ] {
            at_least_one(f, v)?;
        }
        self.backend.check()?;
        unit_interval("gamma", self.gamma)?;
        unit_interval("gae_lambda", self.gae_lambda)?;
        for (f, v) in [
            ("learning_rate", self.learning_rate),
            ("adam_eps", self.adam_eps),
            ("clip_coef", self.clip_coef),
            ("max_grad_norm", self.max_grad_norm),
        ] {
            positive(f, v)?;
        }
        non_negative("ent_coef", self.ent_coef)?;
        non_negative("vf_coef", self.vf_coef)?;
        finite("log_std_init", self.log_std_init)?;
        check_hidden(&self.hidden)?;
        self.validate_sizes()?;
        if self.action_bins == 1 || self.action_bins > MAX_BINS {
            return Err(cfg_err("action_bins", self.action_bins, format!("0 (a Gaussian head) or 2 to {MAX_BINS}")));
        }
        if self.action_bins > 0 && (self.state_dependent_std || self.squash != Squash::Clip || self.necsa.is_some()) {
            return Err(cfg_err(
                "action_bins",
                self.action_bins,
                "0 with `state_dependent_std`, `squash = \"tanh\"` or `necsa` (a categorical head has no log-std, \
                 its values lie in the box, and NECSA abstracts continuous actions)",
            ));
        }
        if self.mogrifier_rank == Some(0) {
            return Err(cfg_err("mogrifier_rank", 0, "at least 1, or absent for full rank"));
        }
        if let Some(n) = &self.necsa {
            n.validate()?;
        }
        Ok(())
    }

    /// The size limits: each count's maximum, the rollout's size, the minibatch
    /// within the rollout, and a recurrent actor's sequence length.
    fn validate_sizes(&self) -> Result<(), RlError> {
        for (f, v, max) in [
            ("n_envs", self.n_envs, MAX_ENVS),
            ("n_steps", self.n_steps, MAX_ROLLOUT),
            ("epochs", self.epochs, 10_000),
            ("rnn_hidden", self.rnn_hidden, MAX_WIDTH),
            ("mogrifier_rounds", self.mogrifier_rounds, 64),
        ] {
            if v > max {
                return Err(cfg_err(f, v, format!("at most {max}")));
            }
        }
        if self.n_envs.checked_mul(self.n_steps).is_none_or(|b| b > MAX_ROLLOUT) {
            return Err(cfg_err(
                "n_steps",
                self.n_steps,
                format!("with n_envs, a rollout of at most {MAX_ROLLOUT} samples"),
            ));
        }
        let batch = self.n_envs * self.n_steps;
        if self.minibatch_size > batch {
            return Err(cfg_err(
                "minibatch_size",
                self.minibatch_size,
                format!("at most the rollout size n_envs * n_steps = {batch}"),
            ));
        }
        if self.actor != ActorKind::Mlp {
            if self.seq_len == 0 || !self.n_steps.is_multiple_of(self.seq_len) {
                return Err(cfg_err("seq_len", self.seq_len, format!("a divisor of n_steps = {}", self.n_steps)));
            }
            if self.minibatch_size < self.seq_len {
                return Err(cfg_err(
                    "minibatch_size",
                    self.minibatch_size,
                    format!("at least seq_len = {} for a recurrent actor", self.seq_len),
                ));
            }
        }
        Ok(())
    }

    /// The network sizes for an env of these dimensions.
    pub fn policy_spec(&self, obs_dim: usize, act_dim: usize) -> PolicySpec {
        PolicySpec {
            obs_dim,
            act_dim,
            hidden: self.hidden.clone(),
            actor: self.actor,
            rnn_hidden: self.rnn_hidden,
            mogrifier_rounds: self.mogrifier_rounds,
            mogrifier_rank: self.mogrifier_rank,
            log_std_init: self.log_std_init,
            state_dependent_std: self.state_dependent_std,
            action_bins: self.action_bins,
        }
    }
}
