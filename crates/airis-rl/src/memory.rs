//! The estimated memory of a learner, bounded before anything is allocated.
//!
//! A config whose every field is inside its own limit can still ask for more memory
//! than a machine has (`hidden = [65536, 65536]`, `rnn_hidden = 65536`, a large SAC
//! batch and width, `n_envs = 4096` with a long `n_steps`): the process would then
//! abort in the allocator, with nothing said. The estimate, in bytes (`f32` = 4), adds:
//! 1. every network's parameters times the copies training keeps: weights, gradients
//!    and Adam's two moments, and for PPO burn's autodiff graph (x6 for PPO; x4 for
//!    the off-policy networks, whose target copies count as networks);
//! 2. the rollout (PPO: observations, actions and six scalars per sample, and the
//!    recurrent states) or the replay buffer (off-policy);
//! 3. one minibatch's activations through every layer, forward and backward.
//!
//! It is an upper estimate of what training holds at once, not a measurement; a
//! learner whose estimate passes [`MAX_MEMORY_BYTES`] is a config error that names
//! the fields it comes from.

use crate::error::{RlError, cfg_err};
use crate::offpolicy::OffPolicyConfig;
use crate::policy::ActorKind;
use crate::ppo::PpoConfig;

/// The most memory a learner's estimate may reach, in bytes (16 GiB).
pub const MAX_MEMORY_BYTES: u64 = 16 << 30;

/// Parameters of a dense MLP of widths `sizes` (input first): `sum (in + 1) out`.
///
/// ```
/// assert_eq!(airis_rl::memory::mlp_params(&[3, 64, 64, 1]), 4 * 64 + 65 * 64 + 65);
/// ```
pub fn mlp_params(sizes: &[usize]) -> u64 {
    sizes.windows(2).map(|w| (w[0] as u64 + 1).saturating_mul(w[1] as u64)).fold(0, u64::saturating_add)
}

/// `[first] + hidden + [last]`.
fn widths(first: usize, hidden: &[usize], last: usize) -> Vec<usize> {
    std::iter::once(first).chain(hidden.iter().copied()).chain(std::iter::once(last)).collect()
}

/// The estimate's parts, in bytes: networks with their optimiser, rollout or buffer,
/// and one minibatch's activations.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Estimate {
    /// Networks, gradients, optimiser moments (and autodiff copies), in bytes.
    pub networks: u64,
    /// The rollout (PPO) or the replay buffer (off-policy), in bytes.
    pub data: u64,
    /// One minibatch's activations and their gradients, in bytes.
    pub activations: u64,
}

impl Estimate {
    /// The total, in bytes.
    pub fn total(&self) -> u64 {
        self.networks.saturating_add(self.data).saturating_add(self.activations)
    }

    /// An error naming `fields` when the total passes [`MAX_MEMORY_BYTES`].
    fn check(self, fields: &str) -> Result<Self, RlError> {
        if self.total() <= MAX_MEMORY_BYTES {
            return Ok(self);
        }
        let gib = |b: u64| b as f64 / (1u64 << 30) as f64;
        Err(cfg_err(
            fields,
            format!(
                "an estimated {:.1} GiB (networks and optimiser {:.1}, rollout or buffer {:.1}, activations {:.1})",
                gib(self.total()),
                gib(self.networks),
                gib(self.data),
                gib(self.activations)
            ),
            format!("together at most {} GiB of estimated memory (airis_rl::memory)", MAX_MEMORY_BYTES >> 30),
        ))
    }
}

/// The estimate for PPO on an env of `obs_dim` observations and `act_dim` actions, or
/// an error naming the fields when it passes [`MAX_MEMORY_BYTES`].
///
/// ```
/// use airis_rl::{PpoConfig, memory};
/// assert!(memory::ppo(&PpoConfig::default(), 5, 3).is_ok());
/// let wide = PpoConfig { hidden: vec![65536, 65536], ..PpoConfig::default() };
/// assert!(memory::ppo(&wide, 5, 3).unwrap_err().to_string().contains("hidden"));
/// ```
pub fn ppo(cfg: &PpoConfig, obs_dim: usize, act_dim: usize) -> Result<Estimate, RlError> {
    let (od, ad, h) = (obs_dim as u64, act_dim as u64, cfg.rnn_hidden as u64);
    let recurrent = cfg.actor != ActorKind::Mlp;
    // The MLP body, then (recurrent) a cell over its last width and a head.
    let body = widths(obs_dim, &cfg.hidden, 2 * act_dim);
    let actor = if recurrent {
        let x = cfg.hidden.last().copied().unwrap_or(obs_dim) as u64;
        let gates = 4 * h * (x + h + 1);
        let mogrifier = cfg.mogrifier_rounds as u64 * 2 * x.max(h) * h;
        let head = mlp_params(&[cfg.rnn_hidden, 2 * act_dim]);
        mlp_params(&body).saturating_add(gates).saturating_add(mogrifier).saturating_add(head)
    } else {
        mlp_params(&body)
    };
    let critic = mlp_params(&widths(obs_dim, &cfg.hidden, 1));
    let networks = actor.saturating_add(critic).saturating_mul(6 * 4);
    let samples = (cfg.n_envs as u64).saturating_mul(cfg.n_steps as u64);
    let per_sample = od + ad + 6 + if recurrent { 2 * h } else { 0 };
    let data = samples.saturating_mul(per_sample).saturating_mul(4);
    let width: u64 =
        cfg.hidden.iter().map(|w| *w as u64).sum::<u64>() + od + 2 * ad + if recurrent { 8 * h } else { 0 };
    let activations = (cfg.minibatch_size as u64).saturating_mul(width).saturating_mul(2 * 3 * 4);
    Estimate { networks, data, activations }.check("hidden, rnn_hidden, n_envs, n_steps, minibatch_size")
}

/// The estimate for an off-policy learner (SAC, TD3, DDPG: an actor, two critics and
/// their targets) on an env of `obs_dim` observations and `act_dim` actions, or an
/// error naming the fields when it passes [`MAX_MEMORY_BYTES`].
///
/// ```
/// use airis_rl::{OffPolicyConfig, memory};
/// assert!(memory::offpolicy(&OffPolicyConfig::pendulum(), 3, 1).is_ok());
/// let big = OffPolicyConfig { hidden: vec![16384, 16384], batch_size: 100_000, ..OffPolicyConfig::pendulum() };
/// assert!(memory::offpolicy(&big, 108, 103).unwrap_err().to_string().contains("batch_size"));
/// ```
pub fn offpolicy(cfg: &OffPolicyConfig, obs_dim: usize, act_dim: usize) -> Result<Estimate, RlError> {
    let (od, ad) = (obs_dim as u64, act_dim as u64);
    let actor = mlp_params(&widths(obs_dim, &cfg.hidden, 2 * act_dim));
    let critic = mlp_params(&widths(obs_dim + act_dim, &cfg.hidden, 1));
    let networks = actor.saturating_mul(2).saturating_add(critic.saturating_mul(4)).saturating_mul(4 * 4);
    let cap = cfg.buffer_size.min(cfg.total_steps.max(1)) as u64;
    let data = cap.saturating_mul(2 * od + ad + 2).saturating_mul(4);
    let width: u64 = cfg.hidden.iter().map(|w| *w as u64).sum::<u64>() + od + 2 * ad;
    let activations = (cfg.batch_size as u64).saturating_mul(width).saturating_mul(6 * 2 * 4);
    Estimate { networks, data, activations }.check("hidden, batch_size, buffer_size")
}
