//! The actor-critic as a burn module (the `burn` feature): the gradient oracle of the
//! native network's tests, and the way to carry a network trained here onto burn
//! (wider networks, accelerator backends). It holds the parameters of
//! [`crate::ppo::kernels::DenseActorCritic`], in the same order, drawn from the same
//! seed; [`ActorCritic::from_native`] and
//! [`crate::ppo::kernels::DenseActorCritic::from_module`] convert both ways.

use crate::nn::{GruCell, LstmCell, Mlp, MogrifierLstm, Rnn, RnnState};
use crate::ppo::policy::{ActorKind, LOG_STD_MAX, LOG_STD_MIN, PolicySpec};
use burn::module::{Module, Param};
use burn::nn::Linear;
use burn::tensor::{Device, Tensor};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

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

    /// The module of `spec` on `device` holding the parameters of the native `net`
    /// (of the same spec), or why they do not fit (a categorical head, issue 39, is
    /// native only: never written twice).
    pub fn from_native(
        net: &crate::ppo::kernels::DenseActorCritic,
        spec: &PolicySpec,
        device: &Device,
    ) -> Result<Self, String> {
        if net.bins() > 0 || spec.action_bins > 0 {
            return Err("a categorical head has no burn module (the Gaussian head only)".into());
        }
        crate::nn::params::load(Self::new(spec, 0, device), net.params())
    }
}
