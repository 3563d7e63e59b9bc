//! The actor-critic: MLP or recurrent Gaussian actor, MLP critic.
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

use crate::nn::{GruCell, LstmCell, Mlp, MogrifierLstm, Rnn, RnnState};
use burn::module::{Module, Param};
use burn::nn::Linear;
use burn::tensor::{Device, Tensor};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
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
}

/// The actor-critic module.
#[derive(Module, Debug)]
pub struct ActorCritic {
    /// Actor MLP body.
    pub pre: Mlp,
    /// Optional recurrent cell.
    pub rnn: Option<Rnn>,
    /// Mean head (and log-std head when state-dependent: `2 A` outputs).
    pub head: Linear,
    /// State-independent log-std, `[A]`.
    pub log_std: Param<Tensor<1>>,
    /// Critic MLP body.
    pub critic: Mlp,
    /// Critic output.
    pub value_head: Linear,
}

impl ActorCritic {
    /// Builds the module on `device`, with every weight drawn from `seed`.
    pub fn new(spec: &PolicySpec, seed: u64, device: &Device) -> Self {
        let rng = &mut ChaCha8Rng::seed_from_u64(seed);
        let pre_hidden: Vec<usize> = match spec.actor {
            ActorKind::Mlp => spec.hidden.clone(),
            _ => spec.hidden.iter().take(1).copied().collect(),
        };
        let pre = Mlp::new(spec.obs_dim, &pre_hidden, rng, device);
        let d = pre.output_dim(spec.obs_dim);
        let rnn = match spec.actor {
            ActorKind::Mlp => None,
            ActorKind::Lstm => Some(Rnn::Lstm(LstmCell::new(d, spec.rnn_hidden, rng, device))),
            ActorKind::Gru => Some(Rnn::Gru(GruCell::new(d, spec.rnn_hidden, rng, device))),
            ActorKind::Mogrifier => Some(Rnn::Mogrifier(MogrifierLstm::new(
                d,
                spec.rnn_hidden,
                spec.mogrifier_rounds,
                spec.mogrifier_rank,
                rng,
                device,
            ))),
        };
        let head_in = if rnn.is_some() { spec.rnn_hidden } else { d };
        let outs = if spec.state_dependent_std { 2 * spec.act_dim } else { spec.act_dim };
        // The mean head is scaled down (CleanRL's 0.01 gain): near-zero initial means.
        let head = crate::nn::init::linear(rng, head_in, outs, true, 0.01, device);
        let log_std = Param::from_tensor(Tensor::<1>::full([spec.act_dim], spec.log_std_init, device));
        let critic = Mlp::new(spec.obs_dim, &spec.hidden, rng, device);
        let value_head = crate::nn::init::linear(rng, critic.output_dim(spec.obs_dim), 1, true, 1.0, device);
        Self { pre, rnn, head, log_std, critic, value_head }
    }

    /// Whether the actor is recurrent.
    pub fn is_recurrent(&self) -> bool {
        self.rnn.is_some()
    }

    /// Recurrent hidden size (0 for an MLP actor).
    pub fn rnn_hidden(&self) -> usize {
        self.rnn.as_ref().map(|r| r.hidden_size()).unwrap_or(0)
    }

    /// Splits head output into `(mean, log_std)`, both `[B, A]`.
    fn split_head(&self, out: Tensor<2>, act_dim: usize) -> (Tensor<2>, Tensor<2>) {
        let [b, w] = out.dims();
        if w == 2 * act_dim {
            let mean = out.clone().narrow(1, 0, act_dim);
            let ls = out.narrow(1, act_dim, act_dim).clamp(LOG_STD_MIN, LOG_STD_MAX);
            (mean, ls)
        } else {
            let ls = self.log_std.val().unsqueeze::<2>().expand([b, act_dim]);
            (out, ls)
        }
    }

    /// Action width.
    pub fn act_dim(&self) -> usize {
        self.log_std.dims()[0]
    }

    /// Feed-forward actor: `obs [B, O] -> (mean, log_std) [B, A]`.
    pub fn actor(&self, obs: Tensor<2>) -> (Tensor<2>, Tensor<2>) {
        let z = self.pre.forward(obs);
        self.split_head(self.head.forward(z), self.act_dim())
    }

    /// One recurrent actor step (an MLP actor ignores the state and returns it).
    pub fn actor_step(&self, obs: Tensor<2>, state: RnnState) -> (Tensor<2>, Tensor<2>, RnnState) {
        let z = self.pre.forward(obs);
        match &self.rnn {
            Some(rnn) => {
                let s = rnn.step(z, state);
                let (m, ls) = self.split_head(self.head.forward(s.h.clone()), self.act_dim());
                (m, ls, s)
            }
            None => {
                let (m, ls) = self.split_head(self.head.forward(z), self.act_dim());
                (m, ls, state)
            }
        }
    }

    /// Recurrent actor over sequences: `obs` is `[L * B, O]` time-major (row
    /// `t * B + b`), `keep` is `[L * B, 1]` with 0 where a new episode starts at that
    /// step (the state is zeroed before it). Returns `(mean, log_std)`, `[L * B, A]`.
    pub fn actor_seq(
        &self,
        obs: Tensor<2>,
        keep: Tensor<2>,
        state0: RnnState,
        seq_len: usize,
    ) -> (Tensor<2>, Tensor<2>) {
        let Some(rnn) = &self.rnn else {
            return self.actor(obs);
        };
        let [lb, _] = obs.dims();
        let b = lb / seq_len;
        let z = self.pre.forward(obs);
        let mut s = state0;
        let mut hs = Vec::with_capacity(seq_len);
        for t in 0..seq_len {
            let k = keep.clone().narrow(0, t * b, b);
            s = RnnState { h: s.h * k.clone(), c: s.c * k };
            s = rnn.step(z.clone().narrow(0, t * b, b), s);
            hs.push(s.h.clone());
        }
        let h = Tensor::cat(hs, 0);
        self.split_head(self.head.forward(h), self.act_dim())
    }

    /// Critic: `obs [B, O] -> V [B, 1]`.
    pub fn value(&self, obs: Tensor<2>) -> Tensor<2> {
        self.value_head.forward(self.critic.forward(obs))
    }
}
