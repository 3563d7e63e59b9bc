//! The actor-critic's shape and its action mapping: MLP or recurrent Gaussian actor,
//! MLP critic. The network itself is [`crate::ppo::kernels::DenseActorCritic`] (and,
//! with the `burn` feature, the burn module `crate::ppo::module::ActorCritic` of the
//! same parameters).
//!
//! Implementation details:
//! 1. Actor: `obs -> tanh MLP -> [recurrent cell] -> Linear -> mean`. Log-std is a
//!    state-independent parameter (CleanRL, SB3) or, when `state_dependent_std`,
//!    a second head output clamped to `[-20, 2]`.
//! 2. Critic: `obs -> tanh MLP -> Linear -> V`, always feed-forward.
//! 3. Action squashing ([`Squash`]): the Gaussian sample `u` is unbounded; the env
//!    gets `clip(u)` (CleanRL, SB3's default) or `tanh(u)` rescaled to the box. The
//!    tanh density is `N(u) / prod (1 - tanh^2 u)`; its log-Jacobian depends only on
//!    the stored sample `u`, so it cancels in PPO's ratio and the log-probabilities
//!    are kept for `u`. The entropy bonus uses the Gaussian's entropy.
//! 4. Gaussian log-probability and entropy: [`crate::nn::gaussian`].
//! 5. With `action_bins > 0` the head is a factorised categorical instead
//!    ([`crate::nn::categorical`]): `A * bins` logits, no log-std, each action entry
//!    one of `bins` evenly spaced values across its bounds. It keeps several modes
//!    per entry (issue 39), which a Gaussian averages.

use serde::{Deserialize, Serialize};

/// The clamp of a state-dependent log-std head's output, `[LOG_STD_MIN, LOG_STD_MAX]`.
pub const LOG_STD_MIN: f32 = -20.0;
/// See [`LOG_STD_MIN`].
pub const LOG_STD_MAX: f32 = 2.0;

/// The actor's body.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ActorKind {
    /// Feed-forward.
    #[default]
    Mlp,
    /// MLP, then an LSTM cell.
    Lstm,
    /// MLP, then a GRU cell.
    Gru,
    /// MLP, then a Mogrifier LSTM cell.
    Mogrifier,
}

/// How an unbounded Gaussian sample becomes an action inside the Box space.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Squash {
    /// Clip each entry to `[low, high]` (CleanRL, SB3).
    #[default]
    Clip,
    /// `low + (tanh(u) + 1) / 2 (high - low)`: a tanh-squashed Gaussian.
    Tanh,
}

impl Squash {
    /// Maps the samples `u` (a whole number of actions of `space`) into `space`, in place.
    ///
    /// ```
    /// use airis_env::BoxSpace;
    /// use airis_rl::ppo::policy::Squash;
    /// let s = BoxSpace::uniform(2, -1.0, 1.0);
    /// let mut u = [3.0, 0.0];
    /// Squash::Clip.apply(&mut u, &s);
    /// assert_eq!(u, [1.0, 0.0]);
    /// let mut u = [3.0, 0.0];
    /// Squash::Tanh.apply(&mut u, &s);
    /// assert!((u[0] - 3f64.tanh()).abs() < 1e-12 && u[1] == 0.0);
    /// ```
    pub fn apply(self, u: &mut [f64], space: &airis_env::BoxSpace) {
        match self {
            Self::Clip => {
                for a in u.chunks_mut(space.dim().max(1)) {
                    space.clip(a);
                }
            }
            Self::Tanh => {
                let d = space.dim().max(1);
                for (i, v) in u.iter_mut().enumerate() {
                    let (lo, hi) = (space.low[i % d], space.high[i % d]);
                    *v = lo + 0.5 * (v.tanh() + 1.0) * (hi - lo);
                }
            }
        }
    }
}

/// Sizes of the actor-critic.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PolicySpec {
    /// Observation width.
    pub obs_dim: usize,
    /// Action width.
    pub act_dim: usize,
    /// Hidden widths of the MLP bodies (actor and critic).
    pub hidden: Vec<usize>,
    /// Actor body.
    pub actor: ActorKind,
    /// Recurrent hidden size.
    pub rnn_hidden: usize,
    /// Mogrifier rounds.
    pub mogrifier_rounds: usize,
    /// Mogrifier rank (None = full).
    pub mogrifier_rank: Option<usize>,
    /// Initial log-std.
    pub log_std_init: f64,
    /// State-dependent log-std head.
    pub state_dependent_std: bool,
    /// Bins per action entry of a categorical head ([`crate::nn::categorical`]); 0
    /// for the Gaussian head.
    #[serde(default)]
    pub action_bins: usize,
}
