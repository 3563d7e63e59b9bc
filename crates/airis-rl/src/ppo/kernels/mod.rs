//! PPO's actor-critic on hand-written kernels: forward and backward (truncated BPTT
//! over `seq_len`) of the LSTM, GRU and Mogrifier LSTM cells, the tanh bodies, the
//! heads and PPO's loss, on plain `f32` slices and gemm. A feed-forward actor is the
//! same network without a cell.
//!
//! burn's fixed cost per op (a few microseconds) dominates a recurrent step at the
//! paper's widths (64): the Mogrifier's five gating rounds alone are about 20 ops a
//! step, each step of a 20-step chunk is recorded on the autodiff tape, and the
//! rollout steps the cell one env step at a time. These kernels do the same
//! arithmetic with one gemm call per matrix product and fused elementwise loops.
//!
//! Implementation details:
//! 1. The network is drawn from the seed in the order of the burn module
//!    `crate::ppo::ActorCritic` (the same numbers, in its visiting order) and is
//!    the model of record; with the `burn` feature a test checks that the init
//!    equals the module's and that the gradients equal burn's autodiff to 1e-5
//!    (weights, biases, inputs, initial states) on the paper's shapes.
//! 2. Sequences are time-major, `[len * batch, width]` (row `t * batch + b`), as
//!    `crate::ppo::ActorCritic::actor_seq`; `keep[t * batch + b] = 0` zeroes the
//!    state before step `t` where an episode starts.
//! 3. Each cell keeps a tape of every step's values, sized once and reused: the
//!    kernels allocate nothing once warm (gemm itself takes and frees a small
//!    packing buffer per product; `tests/kernels_no_alloc.rs` checks both).
//! 4. The loss gradient (`loss`) is PPO's (CleanRL's details 6 to 8) written out:
//!    `d pg / d log pi = -A r / N` where the unclipped term is the larger (burn's
//!    `max_pair` sends ties to it) or the ratio lies inside the clip range, else 0;
//!    `d log pi / d mu = z / sigma`, `d log pi / d log sigma = z^2 - 1`.
//! 5. `sigmoid(x) = 1 / (1 + exp(-x))` and `tanh` in the exp form of
//!    `crate::nn::activation`, inputs clamped to `[-15, 15]`.

pub(crate) mod actor_critic;
pub(crate) mod engine;
pub(crate) mod gru;
pub(crate) mod loss;
pub(crate) mod lstm;
pub(crate) mod mogrifier;

pub use actor_critic::DenseActorCritic;
pub use engine::PpoEngine;
pub use gru::DenseGru;
pub use lstm::DenseLstm;
pub use mogrifier::DenseMogrifier;

use crate::nn::dense::Activation;
use crate::nn::init::uniform;
use crate::ppo::ActorKind;
use rand_chacha::ChaCha8Rng;

/// `1 / (1 + exp(-x))`, `x` clamped to `[-15, 15]`.
#[inline]
pub(crate) fn sigmoid(x: f32) -> f32 {
    1.0 / (1.0 + (-x.clamp(-15.0, 15.0)).exp())
}

/// `tanh` in the form of `crate::nn::activation::tanh`.
#[inline]
pub(crate) fn tanh(x: f32) -> f32 {
    Activation::Tanh.apply(x)
}

/// Adds `bias` to every row of `y`.
pub(crate) fn add_bias(y: &mut [f32], bias: &[f32]) {
    for row in y.chunks_exact_mut(bias.len()) {
        row.iter_mut().zip(bias).for_each(|(v, b)| *v += b);
    }
}

/// `out = sum over rows of d` (`d` of width `w`).
pub(crate) fn col_sums(d: &[f32], w: usize, out: &mut [f32]) {
    out.fill(0.0);
    for row in d.chunks_exact(w) {
        out.iter_mut().zip(row).for_each(|(o, v)| *o += v);
    }
}

/// `dst[b] = src[b] * keep[b]` per row of width `w`.
pub(crate) fn mask_rows(dst: &mut [f32], src: &[f32], keep: &[f32], w: usize) {
    for ((d, s), k) in dst.chunks_exact_mut(w).zip(src.chunks_exact(w)).zip(keep) {
        d.iter_mut().zip(s).for_each(|(d, s)| *d = s * k);
    }
}

/// The state entering step `s` before its mask: `init` at `s = 0`, else step
/// `s - 1`'s rows (`n` values a step) of the sequence `seq`.
pub(crate) fn prev_state<'a>(s: usize, n: usize, init: &'a [f32], seq: &'a [f32]) -> &'a [f32] {
    if s == 0 { init } else { &seq[(s - 1) * n..s * n] }
}

/// `dh *= keep`, `dc *= keep` per row of width `w`: the gradients of the states
/// before the episode-start mask.
pub(crate) fn mask_in_place(dh: &mut [f32], dc: &mut [f32], keep: &[f32], w: usize) {
    for ((h, c), k) in dh.chunks_exact_mut(w).zip(dc.chunks_exact_mut(w)).zip(keep) {
        h.iter_mut().for_each(|v| *v *= k);
        c.iter_mut().for_each(|v| *v *= k);
    }
}

/// What a cell's backward reads and writes.
pub(crate) struct BackIo<'a> {
    /// `dL/dh_t` from outside the recurrence (the head), `[len * batch, hidden]`.
    pub(crate) dhs: &'a [f32],
    /// The cell's parameter gradients, shaped as its parameters (overwritten).
    pub(crate) grads: &'a mut [Vec<f32>],
    /// The input gradient, `[len * batch, input]` (overwritten).
    pub(crate) dx: &'a mut [f32],
    /// The initial states' gradients, `[batch, hidden]` each (overwritten).
    pub(crate) dh: &'a mut [f32],
    pub(crate) dc: &'a mut [f32],
    /// The episode-start mask of the forward.
    pub(crate) keep: &'a [f32],
}

/// Any of the recurrent cells on slices.
#[derive(Debug, Clone)]
pub enum DenseCell {
    /// LSTM.
    Lstm(DenseLstm),
    /// GRU.
    Gru(DenseGru),
    /// Mogrifier LSTM.
    Mogrifier(DenseMogrifier),
}

impl DenseCell {
    /// The cell of `kind` (`None` for [`ActorKind::Mlp`]), `input -> hidden`, with
    /// `rounds` Mogrifier rounds of `rank` (full when `None`), drawn from `rng` in the
    /// order of the burn cells (`crate::nn::recurrent`): each `Linear` by
    /// [`crate::nn::init::uniform`], weights then bias.
    pub fn new(
        kind: ActorKind,
        input: usize,
        hidden: usize,
        rounds: usize,
        rank: Option<usize>,
        rng: &mut ChaCha8Rng,
    ) -> Option<Self> {
        let mut layer = |from: usize, to: usize, bias: bool, out: &mut Vec<Vec<f32>>| {
            let (w, b) = uniform(rng, from, to, 1.0);
            out.push(w);
            if bias {
                out.push(b);
            }
        };
        let mut p = Vec::new();
        match kind {
            ActorKind::Mlp => None,
            ActorKind::Lstm => {
                layer(input, 4 * hidden, true, &mut p);
                layer(hidden, 4 * hidden, false, &mut p);
                Some(Self::Lstm(DenseLstm { input, hidden, p, tape: Default::default() }))
            }
            ActorKind::Gru => {
                layer(input, 3 * hidden, true, &mut p);
                layer(hidden, 3 * hidden, true, &mut p);
                Some(Self::Gru(DenseGru { input, hidden, p, tape: Default::default() }))
            }
            ActorKind::Mogrifier => {
                layer(input, 4 * hidden, true, &mut p);
                layer(hidden, 4 * hidden, false, &mut p);
                // `Q^i` (hidden -> input) for the even rounds, then `R^i`.
                let (n_q, n_r) = (rounds.div_ceil(2), rounds / 2);
                let mut shapes = Vec::with_capacity(rounds);
                for (from, to) in
                    std::iter::repeat_n((hidden, input), n_q).chain(std::iter::repeat_n((input, hidden), n_r))
                {
                    let first = p.len();
                    match rank {
                        Some(k) => {
                            layer(from, k, false, &mut p);
                            layer(k, to, true, &mut p);
                        }
                        None => layer(from, to, true, &mut p),
                    }
                    shapes.push(mogrifier::MogShape { from, to, rank, first });
                }
                let rs = shapes.split_off(n_q);
                let order = (0..rounds).map(|i| if i % 2 == 0 { shapes[i / 2] } else { rs[i / 2] }).collect();
                Some(Self::Mogrifier(DenseMogrifier { input, hidden, p, rounds: order, tape: Default::default() }))
            }
        }
    }

    /// Input width.
    pub fn input(&self) -> usize {
        match self {
            Self::Lstm(c) => c.input,
            Self::Gru(c) => c.input,
            Self::Mogrifier(c) => c.input,
        }
    }

    /// Hidden width.
    pub fn hidden(&self) -> usize {
        match self {
            Self::Lstm(c) => c.hidden,
            Self::Gru(c) => c.hidden,
            Self::Mogrifier(c) => c.hidden,
        }
    }

    /// The parameters, in the burn cell's visiting order.
    pub fn params(&self) -> &[Vec<f32>] {
        match self {
            Self::Lstm(c) => &c.p,
            Self::Gru(c) => &c.p,
            Self::Mogrifier(c) => &c.p,
        }
    }

    /// The parameters, to update in place.
    pub fn params_mut(&mut self) -> &mut [Vec<f32>] {
        match self {
            Self::Lstm(c) => &mut c.p,
            Self::Gru(c) => &mut c.p,
            Self::Mogrifier(c) => &mut c.p,
        }
    }

    /// Forward over `len` steps of `batch` rows: `x` `[len * batch, input]`,
    /// `keep` `[len * batch]`, initial states `h0`, `c0` `[batch, hidden]`. The
    /// outputs are [`DenseCell::hs`] and [`DenseCell::cs`].
    ///
    /// # Panics
    /// If a slice is shorter than its shape.
    pub fn forward(&mut self, x: &[f32], keep: &[f32], h0: &[f32], c0: &[f32], len: usize, batch: usize) {
        match self {
            Self::Lstm(c) => c.forward(x, keep, h0, c0, len, batch),
            Self::Gru(c) => c.forward(x, keep, h0, c0, len, batch),
            Self::Mogrifier(c) => c.forward(x, keep, h0, c0, len, batch),
        }
    }

    /// The hidden states `h_t` of the last forward, `[len * batch, hidden]`.
    pub fn hs(&self) -> &[f32] {
        match self {
            Self::Lstm(c) => &c.tape.hs,
            Self::Gru(c) => &c.tape.hs,
            Self::Mogrifier(c) => &c.tape.lstm.hs,
        }
    }

    /// The cell states `c_t` of the last forward (the GRU's carried state).
    pub fn cs(&self) -> &[f32] {
        match self {
            Self::Lstm(c) => &c.tape.cs,
            Self::Gru(c) => &c.tape.cs,
            Self::Mogrifier(c) => &c.tape.lstm.cs,
        }
    }

    /// Backward of the last forward (`len`, `batch` as it ran).
    pub(crate) fn backward(&mut self, io: BackIo<'_>, len: usize, batch: usize) {
        match self {
            Self::Lstm(c) => c.backward(io, len, batch),
            Self::Gru(c) => c.backward(io, len, batch),
            Self::Mogrifier(c) => c.backward(io, len, batch),
        }
    }
}
