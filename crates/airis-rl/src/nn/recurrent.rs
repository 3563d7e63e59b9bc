//! Recurrent cells as burn modules: LSTM, GRU and the Mogrifier LSTM.
//!
//! Implementation details:
//! 1. Each cell is built as burn builds its `Lstm`, from `Linear` gate controllers,
//!    but fused: one input `Linear` and one hidden `Linear` produce every gate at
//!    once, and the sigmoid gates share one activation call. burn's fixed cost per
//!    op dominates at these sizes, so fewer, larger ops are faster (burn-notes.md:
//!    about 2x per step).
//! 2. LSTM (Hochreiter and Schmidhuber 1997), gate order `[i, f, o | g]`:
//!    `c' = f * c + i * g`, `h' = o * tanh(c')`.
//! 3. GRU (Cho et al. 2014), PyTorch's form: `[r, z] = sigma(W_x x + W_h h)`,
//!    `n = tanh(W_xn x + r * (W_hn h))`, `h' = (1 - z) * n + z * h`.
//! 4. Mogrifier LSTM (Melis et al. 2020, Eq. 1-2): before the LSTM step, for rounds
//!    `i = 1..=r` (default 5): odd `x = 2 sigma(Q^i h) * x`, even
//!    `h = 2 sigma(R^i x) * h`. Each round has its own matrix and bias, full rank by
//!    default or `Q = Q_a Q_b` of rank k. With zero gate weights `2 sigma(0) = 1`, so
//!    the step equals a plain LSTM step with the same weights (a unit test says so).
//! 5. GRU carries `c` untouched, so every cell has the same state shape.

use super::activation::{sigmoid, tanh};
use super::init::linear;
use burn::module::Module;
use burn::nn::Linear;
use burn::tensor::{Device, Tensor};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// A recurrent state `(h, c)`, each `[batch, hidden]`.
#[derive(Debug, Clone)]
pub struct RnnState {
    /// Hidden state.
    pub h: Tensor<2>,
    /// Cell state (unused by the GRU).
    pub c: Tensor<2>,
}

impl RnnState {
    /// Zeros.
    pub fn zeros(batch: usize, hidden: usize, device: &Device) -> Self {
        Self { h: Tensor::zeros([batch, hidden], device), c: Tensor::zeros([batch, hidden], device) }
    }
}

/// A fused LSTM cell.
#[derive(Module, Debug)]
pub struct LstmCell {
    /// Input to gates, `[input, 4 hidden]`.
    pub input: Linear,
    /// Hidden to gates, `[hidden, 4 hidden]`, no bias.
    pub hidden: Linear,
}

impl LstmCell {
    /// A cell of `input -> hidden`.
    pub fn new(input: usize, hidden: usize, rng: &mut ChaCha8Rng, device: &Device) -> Self {
        Self {
            input: linear(rng, input, 4 * hidden, true, 1.0, device),
            hidden: linear(rng, hidden, 4 * hidden, false, 1.0, device),
        }
    }

    /// Hidden size.
    pub fn hidden_size(&self) -> usize {
        self.hidden.weight.dims()[0]
    }

    /// One step.
    pub fn step(&self, x: Tensor<2>, s: RnnState) -> RnnState {
        let hs = self.hidden_size();
        let gates = self.input.forward(x) + self.hidden.forward(s.h);
        let sig = sigmoid(gates.clone().narrow(1, 0, 3 * hs));
        let g = tanh(gates.narrow(1, 3 * hs, hs));
        let i = sig.clone().narrow(1, 0, hs);
        let f = sig.clone().narrow(1, hs, hs);
        let o = sig.narrow(1, 2 * hs, hs);
        let c = f * s.c + i * g;
        let h = o * tanh(c.clone());
        RnnState { h, c }
    }
}

/// A fused GRU cell.
#[derive(Module, Debug)]
pub struct GruCell {
    /// Input to `[r, z, n]`, `[input, 3 hidden]`.
    pub input: Linear,
    /// Hidden to `[r, z, n]`, `[hidden, 3 hidden]`.
    pub hidden: Linear,
}

impl GruCell {
    /// A cell of `input -> hidden`.
    pub fn new(input: usize, hidden: usize, rng: &mut ChaCha8Rng, device: &Device) -> Self {
        Self {
            input: linear(rng, input, 3 * hidden, true, 1.0, device),
            hidden: linear(rng, hidden, 3 * hidden, true, 1.0, device),
        }
    }

    /// Hidden size.
    pub fn hidden_size(&self) -> usize {
        self.hidden.weight.dims()[0]
    }

    /// One step.
    pub fn step(&self, x: Tensor<2>, s: RnnState) -> RnnState {
        let hs = self.hidden_size();
        let gx = self.input.forward(x);
        let gh = self.hidden.forward(s.h.clone());
        let rz = sigmoid(gx.clone().narrow(1, 0, 2 * hs) + gh.clone().narrow(1, 0, 2 * hs));
        let r = rz.clone().narrow(1, 0, hs);
        let z = rz.narrow(1, hs, hs);
        let n = tanh(gx.narrow(1, 2 * hs, hs) + r * gh.narrow(1, 2 * hs, hs));
        let h = (z.clone().neg().add_scalar(1.0)) * n + z * s.h;
        RnnState { h, c: s.c }
    }
}

/// One Mogrifier gating matrix: full rank, or the product of two rank-k factors.
#[derive(Module, Debug)]
pub struct MogMatrix {
    /// First factor (the whole matrix when full rank).
    pub a: Linear,
    /// Second factor, for low rank.
    pub b: Option<Linear>,
}

impl MogMatrix {
    fn new(from: usize, to: usize, rank: Option<usize>, scale: f32, rng: &mut ChaCha8Rng, device: &Device) -> Self {
        match rank {
            Some(k) => {
                Self { a: linear(rng, from, k, false, scale, device), b: Some(linear(rng, k, to, true, scale, device)) }
            }
            None => Self { a: linear(rng, from, to, true, scale, device), b: None },
        }
    }

    fn forward(&self, x: Tensor<2>) -> Tensor<2> {
        let y = self.a.forward(x);
        match &self.b {
            Some(b) => b.forward(y),
            None => y,
        }
    }
}

/// The Mogrifier LSTM cell (see the module docs).
#[derive(Module, Debug)]
pub struct MogrifierLstm {
    /// The LSTM step after the gating rounds.
    pub lstm: LstmCell,
    /// `Q^i` for odd rounds (hidden -> input).
    pub q: Vec<MogMatrix>,
    /// `R^i` for even rounds (input -> hidden).
    pub r: Vec<MogMatrix>,
}

impl MogrifierLstm {
    /// A cell with `rounds` gating rounds, full rank (`rank = None`) or rank k.
    pub fn new(
        input: usize,
        hidden: usize,
        rounds: usize,
        rank: Option<usize>,
        rng: &mut ChaCha8Rng,
        device: &Device,
    ) -> Self {
        Self::build(input, hidden, rounds, rank, 1.0, rng, device)
    }

    /// As [`MogrifierLstm::new`], with every gating matrix and bias zero: the cell
    /// then behaves exactly as its inner LSTM.
    pub fn new_zero_gates(
        input: usize,
        hidden: usize,
        rounds: usize,
        rank: Option<usize>,
        seed: u64,
        device: &Device,
    ) -> Self {
        Self::build(input, hidden, rounds, rank, 0.0, &mut ChaCha8Rng::seed_from_u64(seed), device)
    }

    fn build(
        input: usize,
        hidden: usize,
        rounds: usize,
        rank: Option<usize>,
        scale: f32,
        rng: &mut ChaCha8Rng,
        device: &Device,
    ) -> Self {
        let n_q = rounds.div_ceil(2);
        let n_r = rounds / 2;
        Self {
            lstm: LstmCell::new(input, hidden, rng, device),
            q: (0..n_q).map(|_| MogMatrix::new(hidden, input, rank, scale, rng, device)).collect(),
            r: (0..n_r).map(|_| MogMatrix::new(input, hidden, rank, scale, rng, device)).collect(),
        }
    }

    /// Number of gating rounds.
    pub fn rounds(&self) -> usize {
        self.q.len() + self.r.len()
    }

    /// The gating rounds only: returns the mogrified `(x, h)`.
    pub fn mogrify(&self, mut x: Tensor<2>, mut h: Tensor<2>) -> (Tensor<2>, Tensor<2>) {
        for i in 0..self.rounds() {
            if i % 2 == 0 {
                x = sigmoid(self.q[i / 2].forward(h.clone())).mul_scalar(2.0) * x;
            } else {
                h = sigmoid(self.r[i / 2].forward(x.clone())).mul_scalar(2.0) * h;
            }
        }
        (x, h)
    }

    /// One step: mogrify, then the LSTM step.
    pub fn step(&self, x: Tensor<2>, s: RnnState) -> RnnState {
        let (x, h) = self.mogrify(x, s.h);
        self.lstm.step(x, RnnState { h, c: s.c })
    }
}

/// Any of the recurrent cells.
#[derive(Module, Debug)]
pub enum Rnn {
    /// LSTM.
    Lstm(LstmCell),
    /// GRU.
    Gru(GruCell),
    /// Mogrifier LSTM.
    Mogrifier(MogrifierLstm),
}

impl Rnn {
    /// One step.
    pub fn step(&self, x: Tensor<2>, s: RnnState) -> RnnState {
        match self {
            Rnn::Lstm(c) => c.step(x, s),
            Rnn::Gru(c) => c.step(x, s),
            Rnn::Mogrifier(c) => c.step(x, s),
        }
    }

    /// Hidden size.
    pub fn hidden_size(&self) -> usize {
        match self {
            Rnn::Lstm(c) => c.hidden_size(),
            Rnn::Gru(c) => c.hidden_size(),
            Rnn::Mogrifier(c) => c.lstm.hidden_size(),
        }
    }
}
