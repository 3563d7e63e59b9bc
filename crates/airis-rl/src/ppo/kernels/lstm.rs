//! The LSTM cell on slices: the step shared with the Mogrifier LSTM, and the plain
//! LSTM over a sequence with truncated BPTT.
//!
//! Implementation details (gate order `[i, f, o | g]`, as [`crate::nn::LstmCell`]):
//! 1. Forward: `a = x W_x + b + h W_h`; `i, f, o = sigma(a)`, `g = tanh(a)`;
//!    `c' = f c + i g`, `h' = o tanh(c')`.
//! 2. Backward from `dh'` and `dc'`: `dc = dc' + dh' o (1 - tanh^2 c')`,
//!    `da = [dc g i(1-i), dc c f(1-f), dh' tanh(c') o(1-o), dc i (1-g^2)]`; the
//!    previous cell state gets `dc f`, the previous hidden state `da W_h^T`.
//! 3. The plain LSTM runs `x W_x + b` for every step of the sequence in one product
//!    before the recurrence, and the weight gradients `X^T dA`, `H^T dA` after it.

use super::{col_sums, mask_rows, prev_state, sigmoid, tanh};
use crate::nn::dense::matmul;

/// One LSTM step for `batch` rows of width `hd`: `gates` holds `x W_x + b` on entry
/// and the activated gates on exit; writes `c'` and `h'`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn forward_step(
    wh: &[f32],
    hd: usize,
    batch: usize,
    hin: &[f32],
    cin: &[f32],
    gates: &mut [f32],
    c_out: &mut [f32],
    tc_out: &mut [f32],
    h_out: &mut [f32],
) {
    matmul(batch, hd, 4 * hd, hin, false, wh, false, gates, true);
    for r in 0..batch {
        let g = &mut gates[r * 4 * hd..(r + 1) * 4 * hd];
        for u in 0..hd {
            let (i, f, o) = (sigmoid(g[u]), sigmoid(g[hd + u]), sigmoid(g[2 * hd + u]));
            let gg = tanh(g[3 * hd + u]);
            (g[u], g[hd + u], g[2 * hd + u], g[3 * hd + u]) = (i, f, o, gg);
            let k = r * hd + u;
            let c = f * cin[k] + i * gg;
            let t = tanh(c);
            (c_out[k], tc_out[k], h_out[k]) = (c, t, o * t);
        }
    }
}

/// The backward of [`forward_step`]: from `dh = dL/dh'` and `dc = dL/dc'` writes the
/// gate pre-activation gradients `dgates` and replaces `dc` by `dL/dc_in`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn backward_step(
    hd: usize,
    batch: usize,
    gates: &[f32],
    cin: &[f32],
    tc: &[f32],
    dh: &[f32],
    dc: &mut [f32],
    dgates: &mut [f32],
) {
    for r in 0..batch {
        let g = &gates[r * 4 * hd..(r + 1) * 4 * hd];
        let d = &mut dgates[r * 4 * hd..(r + 1) * 4 * hd];
        for u in 0..hd {
            let k = r * hd + u;
            let (i, f, o, gg) = (g[u], g[hd + u], g[2 * hd + u], g[3 * hd + u]);
            let t = tc[k];
            let dct = dc[k] + dh[k] * o * (1.0 - t * t);
            d[u] = dct * gg * i * (1.0 - i);
            d[hd + u] = dct * cin[k] * f * (1.0 - f);
            d[2 * hd + u] = dh[k] * t * o * (1.0 - o);
            d[3 * hd + u] = dct * i * (1.0 - gg * gg);
            dc[k] = dct * f;
        }
    }
}

/// The per-step values of an LSTM over a sequence, `[len * batch, width]` each
/// (time-major), kept for the backward and reused between calls.
#[derive(Debug, Clone, Default)]
pub(crate) struct LstmTape {
    /// The inputs `x_t`.
    pub(crate) x: Vec<f32>,
    /// The hidden states entering `W_h` (after the episode-start mask).
    pub(crate) hin: Vec<f32>,
    /// The cell states entering the step (after the mask).
    pub(crate) cin: Vec<f32>,
    /// The activated gates, `4 hidden` wide.
    pub(crate) gates: Vec<f32>,
    /// `tanh(c_t)`.
    pub(crate) tc: Vec<f32>,
    /// The outputs `h_t` and `c_t`.
    pub(crate) hs: Vec<f32>,
    pub(crate) cs: Vec<f32>,
    /// The gate pre-activation gradients.
    pub(crate) dgates: Vec<f32>,
}

impl LstmTape {
    /// Sizes every buffer for `rows` steps of `input -> hd` (no allocation once grown).
    pub(crate) fn resize(&mut self, rows: usize, input: usize, hd: usize) {
        self.x.resize(rows * input, 0.0);
        for v in [&mut self.hin, &mut self.cin, &mut self.tc, &mut self.hs, &mut self.cs] {
            v.resize(rows * hd, 0.0);
        }
        self.gates.resize(rows * 4 * hd, 0.0);
        self.dgates.resize(rows * 4 * hd, 0.0);
    }

    /// Writes the masked previous state of step `s` into `hin`, `cin` (from `h0`,
    /// `c0` at `s = 0`).
    pub(crate) fn masked_state(&mut self, s: usize, batch: usize, hd: usize, keep: &[f32], h0: &[f32], c0: &[f32]) {
        let n = batch * hd;
        let cur = s * n..(s + 1) * n;
        let k = &keep[s * batch..(s + 1) * batch];
        mask_rows(&mut self.hin[cur.clone()], prev_state(s, n, h0, &self.hs), k, hd);
        mask_rows(&mut self.cin[cur], prev_state(s, n, c0, &self.cs), k, hd);
    }

    /// Runs [`forward_step`] on step `s` (its gates already hold `x W_x + b`).
    pub(crate) fn step(&mut self, s: usize, batch: usize, hd: usize, wh: &[f32]) {
        let (n, g) = (batch * hd, batch * 4 * hd);
        let (a, b) = (s * n..(s + 1) * n, s * g..(s + 1) * g);
        forward_step(
            wh,
            hd,
            batch,
            &self.hin[a.clone()],
            &self.cin[a.clone()],
            &mut self.gates[b],
            &mut self.cs[a.clone()],
            &mut self.tc[a.clone()],
            &mut self.hs[a],
        );
    }

    /// Runs [`backward_step`] on step `s`.
    pub(crate) fn back_step(&mut self, s: usize, batch: usize, hd: usize, dh: &[f32], dc: &mut [f32]) {
        let (n, g) = (batch * hd, batch * 4 * hd);
        let (a, b) = (s * n..(s + 1) * n, s * g..(s + 1) * g);
        backward_step(
            hd,
            batch,
            &self.gates[b.clone()],
            &self.cin[a.clone()],
            &self.tc[a],
            dh,
            dc,
            &mut self.dgates[b],
        );
    }

    /// The weight gradients `[dW_x, db, dW_h]` from the stored inputs and gate
    /// gradients of all `rows` steps: `X^T dA`, `sum_rows dA`, `H_in^T dA`.
    pub(crate) fn weight_grads(&self, rows: usize, input: usize, hd: usize, g: &mut [Vec<f32>]) {
        matmul(input, rows, 4 * hd, &self.x, true, &self.dgates, false, &mut g[0], false);
        col_sums(&self.dgates, 4 * hd, &mut g[1]);
        matmul(hd, rows, 4 * hd, &self.hin, true, &self.dgates, false, &mut g[2], false);
    }
}

/// An LSTM cell as plain parameters `[W_x [in, 4H], b [4H], W_h [H, 4H]]`
/// (`crate::nn::LstmCell`'s order and layout), with its tape.
#[derive(Debug, Clone)]
pub struct DenseLstm {
    pub(crate) input: usize,
    pub(crate) hidden: usize,
    pub(crate) p: Vec<Vec<f32>>,
    pub(crate) tape: LstmTape,
}

impl DenseLstm {
    /// Forward over `len` steps of `batch` rows (see [`super::DenseCell::forward`]).
    pub(crate) fn forward(&mut self, x: &[f32], keep: &[f32], h0: &[f32], c0: &[f32], len: usize, batch: usize) {
        let (n, hd, rows) = (self.input, self.hidden, len * batch);
        let t = &mut self.tape;
        t.resize(rows, n, hd);
        t.x.copy_from_slice(&x[..rows * n]);
        matmul(rows, n, 4 * hd, &t.x, false, &self.p[0], false, &mut t.gates, false);
        super::add_bias(&mut t.gates, &self.p[1]);
        for s in 0..len {
            t.masked_state(s, batch, hd, keep, h0, c0);
            t.step(s, batch, hd, &self.p[2]);
        }
    }

    /// Backward (see [`super::DenseCell::backward`]).
    pub(crate) fn backward(&mut self, io: super::BackIo<'_>, len: usize, batch: usize) {
        let (n, hd, rows) = (self.input, self.hidden, len * batch);
        let super::BackIo { dhs, grads, dx, dh, dc, keep } = io;
        dh.fill(0.0);
        dc.fill(0.0);
        for s in (0..len).rev() {
            let cur = s * batch * hd..(s + 1) * batch * hd;
            dh.iter_mut().zip(&dhs[cur]).for_each(|(d, a)| *d += a);
            self.tape.back_step(s, batch, hd, dh, dc);
            let g = &self.tape.dgates[s * batch * 4 * hd..(s + 1) * batch * 4 * hd];
            matmul(batch, 4 * hd, hd, g, false, &self.p[2], true, dh, false);
            super::mask_in_place(dh, dc, &keep[s * batch..(s + 1) * batch], hd);
        }
        self.tape.weight_grads(rows, n, hd, grads);
        matmul(rows, 4 * hd, n, &self.tape.dgates, false, &self.p[0], true, dx, false);
    }
}
