//! The estimated memory of a learner, bounded before anything is allocated.
//!
//! A config whose every field is inside its own limit can still ask for more memory
//! than a machine has (`hidden = [65536, 65536]`, `rnn_hidden = 65536`, a large SAC
//! batch and width, `n_envs = 4096` with a long `n_steps`): the process would then
//! abort in the allocator, with nothing said. The estimate, in bytes (`f32` = 4), adds:
//! 1. every network's parameters times the copies training keeps: weights, gradients
//!    and Adam's two moments, and for PPO the inference copy an evaluation holds
//!    with its buffers (x6 for PPO; x4 for the off-policy networks, whose target
//!    copies count as networks);
//! 2. the rollout (PPO: observations, actions and six scalars per sample, and the
//!    recurrent states) or the replay buffer (off-policy);
//! 3. one minibatch's activations through every layer, forward and backward.
//!
//! Each algorithm writes its own estimate (`PpoConfig::memory_estimate`,
//! `OffPolicyConfig::memory_estimate`) from the helpers here.
//!
//! It is an upper estimate of what training holds at once, not a measurement; a
//! learner whose estimate passes [`MAX_MEMORY_BYTES`] is a config error that names
//! the fields it comes from.

use crate::error::{RlError, cfg_err};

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
pub fn widths(first: usize, hidden: &[usize], last: usize) -> Vec<usize> {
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
    pub fn check(self, fields: &str) -> Result<Self, RlError> {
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
