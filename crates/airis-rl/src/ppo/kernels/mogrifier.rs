//! The Mogrifier LSTM (Melis et al. 2020, Eq. 1-2) on slices over a sequence, with
//! truncated BPTT.
//!
//! Implementation details (as `crate::nn::MogrifierLstm`):
//! 1. Before each LSTM step, rounds `i = 1..=r`: odd `x <- 2 sigma(Q^i h + b) x`,
//!    even `h <- 2 sigma(R^i x + b) h`; `Q = Q_a Q_b` (no bias on `Q_a`) at rank k.
//!    Then the LSTM step of [`super::lstm`] on the mogrified `(x, h)` and the
//!    unchanged `c`.
//! 2. Every version of `x` and `h` and every gate `s = 2 sigma(u)` is kept; the
//!    backward of a round `x' = s x` is `dx = dx' s`, `du = dx' x s (1 - s/2)`, and
//!    `du` flows to the other variable through the round's matrix.
//! 3. The recurrence runs step by step (the rounds make `x W_x` depend on `h`); the
//!    weight gradients of the rounds and the LSTM are one product each over the
//!    whole sequence after it.

use super::lstm::LstmTape;
use super::{BackIo, add_bias, col_sums, mask_in_place, mask_rows, prev_state, sigmoid};
use crate::nn::dense::matmul;

/// One gating matrix's shape: `from -> to`, full rank or rank `k`, and the index of
/// its first parameter.
#[derive(Debug, Clone, Copy)]
pub(crate) struct MogShape {
    pub(crate) from: usize,
    pub(crate) to: usize,
    pub(crate) rank: Option<usize>,
    pub(crate) first: usize,
}

/// A Mogrifier LSTM cell as plain parameters: the LSTM's `[W_x, b, W_h]`, then each
/// `Q^i` and each `R^i` (`[W, b]` full rank, `[A, B, b]` low rank), the order of
/// `crate::nn::MogrifierLstm`.
#[derive(Debug, Clone)]
pub struct DenseMogrifier {
    pub(crate) input: usize,
    pub(crate) hidden: usize,
    pub(crate) p: Vec<Vec<f32>>,
    /// Round `i`'s matrix (`Q^{i/2}` for even `i`, `R^{i/2}` for odd).
    pub(crate) rounds: Vec<MogShape>,
    pub(crate) tape: MogTape,
}

/// The per-step values of the rounds (time-major), reused between calls.
#[derive(Debug, Clone, Default)]
pub(crate) struct MogTape {
    pub(crate) lstm: LstmTape,
    /// The versions of `x` (`xv[0]` the input) and of `h` (`hv[0]` the masked state).
    xv: Vec<Vec<f32>>,
    hv: Vec<Vec<f32>>,
    /// Per round: the gates `s`, the low-rank products `y = in A`, and the
    /// gradients of `u` and `y`.
    sg: Vec<Vec<f32>>,
    y: Vec<Vec<f32>>,
    du: Vec<Vec<f32>>,
    dy: Vec<Vec<f32>>,
    /// The gradient of the step's `x`, `[batch, input]`.
    dxs: Vec<f32>,
}

impl DenseMogrifier {
    fn resize(&mut self, rows: usize, batch: usize) {
        let (n, hd, r) = (self.input, self.hidden, self.rounds.len());
        let t = &mut self.tape;
        t.lstm.resize(rows, n, hd);
        t.xv.resize_with(r.div_ceil(2) + 1, Vec::new);
        t.hv.resize_with(r / 2 + 1, Vec::new);
        t.xv.iter_mut().for_each(|v| v.resize(rows * n, 0.0));
        t.hv.iter_mut().for_each(|v| v.resize(rows * hd, 0.0));
        for v in [&mut t.sg, &mut t.y, &mut t.du, &mut t.dy] {
            v.resize_with(r, Vec::new);
        }
        for (i, m) in self.rounds.iter().enumerate() {
            t.sg[i].resize(rows * m.to, 0.0);
            t.du[i].resize(rows * m.to, 0.0);
            t.y[i].resize(rows * m.rank.unwrap_or(0), 0.0);
            t.dy[i].resize(rows * m.rank.unwrap_or(0), 0.0);
        }
        t.dxs.resize(batch * n, 0.0);
    }

    /// `sg[i]` at step rows `rr` <- `2 sigma(inp M + b)` for round `i`'s matrix.
    fn gate(p: &[Vec<f32>], m: MogShape, t: &mut MogTape, i: usize, inp: &[f32], batch: usize, s: usize) {
        let out = &mut t.sg[i][s * batch * m.to..(s + 1) * batch * m.to];
        let bias = match m.rank {
            None => {
                matmul(batch, m.from, m.to, inp, false, &p[m.first], false, out, false);
                &p[m.first + 1]
            }
            Some(k) => {
                let y = &mut t.y[i][s * batch * k..(s + 1) * batch * k];
                matmul(batch, m.from, k, inp, false, &p[m.first], false, y, false);
                matmul(batch, k, m.to, y, false, &p[m.first + 1], false, out, false);
                &p[m.first + 2]
            }
        };
        add_bias(out, bias);
        out.iter_mut().for_each(|v| *v = 2.0 * sigmoid(*v));
    }

    /// Forward over `len` steps of `batch` rows (see [`super::DenseCell::forward`]).
    pub(crate) fn forward(&mut self, x: &[f32], keep: &[f32], h0: &[f32], c0: &[f32], len: usize, batch: usize) {
        let (n, hd, rows) = (self.input, self.hidden, len * batch);
        self.resize(rows, batch);
        let (bx, bh) = (batch * n, batch * hd);
        let t = &mut self.tape;
        t.xv[0].copy_from_slice(&x[..rows * n]);
        for s in 0..len {
            let (sx, sh) = (s * bx..(s + 1) * bx, s * bh..(s + 1) * bh);
            let k = &keep[s * batch..(s + 1) * batch];
            mask_rows(&mut t.hv[0][sh.clone()], prev_state(s, bh, h0, &t.lstm.hs), k, hd);
            mask_rows(&mut t.lstm.cin[sh.clone()], prev_state(s, bh, c0, &t.lstm.cs), k, hd);
            for (i, m) in self.rounds.iter().copied().enumerate() {
                let j = i / 2;
                if i % 2 == 0 {
                    let inp = std::mem::take(&mut t.hv[j]);
                    Self::gate(&self.p, m, t, i, &inp[sh.clone()], batch, s);
                    t.hv[j] = inp;
                    let (old, new) = t.xv.split_at_mut(j + 1);
                    let g = &t.sg[i][sx.clone()];
                    new[0][sx.clone()].iter_mut().zip(&old[j][sx.clone()]).zip(g).for_each(|((y, x), g)| *y = g * x);
                } else {
                    let inp = std::mem::take(&mut t.xv[j + 1]);
                    Self::gate(&self.p, m, t, i, &inp[sx.clone()], batch, s);
                    t.xv[j + 1] = inp;
                    let (old, new) = t.hv.split_at_mut(j + 1);
                    let g = &t.sg[i][sh.clone()];
                    new[0][sh.clone()].iter_mut().zip(&old[j][sh.clone()]).zip(g).for_each(|((y, h), g)| *y = g * h);
                }
            }
            let (xf, hf) =
                (t.xv.last().map_or(&[][..], |v| &v[sx.clone()]), t.hv.last().map_or(&[][..], |v| &v[sh.clone()]));
            t.lstm.x[sx.clone()].copy_from_slice(xf);
            t.lstm.hin[sh.clone()].copy_from_slice(hf);
            let gates = &mut t.lstm.gates[s * 4 * bh..(s + 1) * 4 * bh];
            matmul(batch, n, 4 * hd, &t.lstm.x[sx], false, &self.p[0], false, gates, false);
            add_bias(gates, &self.p[1]);
            t.lstm.step(s, batch, hd, &self.p[2]);
        }
    }

    /// Backward (see [`super::DenseCell::backward`]).
    pub(crate) fn backward(&mut self, io: BackIo<'_>, len: usize, batch: usize) {
        let (n, hd, rows) = (self.input, self.hidden, len * batch);
        let BackIo { dhs, grads, dx, dh, dc, keep } = io;
        let (bx, bh) = (batch * n, batch * hd);
        dh.fill(0.0);
        dc.fill(0.0);
        for s in (0..len).rev() {
            let (sx, sh) = (s * bx..(s + 1) * bx, s * bh..(s + 1) * bh);
            dh.iter_mut().zip(&dhs[sh.clone()]).for_each(|(d, a)| *d += a);
            let t = &mut self.tape;
            t.lstm.back_step(s, batch, hd, dh, dc);
            let g = &t.lstm.dgates[s * 4 * bh..(s + 1) * 4 * bh];
            matmul(batch, 4 * hd, n, g, false, &self.p[0], true, &mut t.dxs, false);
            matmul(batch, 4 * hd, hd, g, false, &self.p[2], true, dh, false);
            for (i, m) in self.rounds.iter().copied().enumerate().rev() {
                let j = i / 2;
                // The updated variable's gradient and old value, and the other's gradient.
                let (dnew, old, dother) = if i % 2 == 0 {
                    (&mut t.dxs[..], &t.xv[j][sx.clone()], &mut dh[..])
                } else {
                    (&mut dh[..], &t.hv[j][sh.clone()], &mut t.dxs[..])
                };
                let rr = s * batch * m.to..(s + 1) * batch * m.to;
                let (sg, du) = (&t.sg[i][rr.clone()], &mut t.du[i][rr]);
                for (((d, u), o), g) in dnew.iter_mut().zip(du.iter_mut()).zip(old).zip(sg) {
                    *u = *d * o * g * (1.0 - 0.5 * g);
                    *d *= g;
                }
                match m.rank {
                    None => matmul(batch, m.to, m.from, du, false, &self.p[m.first], true, dother, true),
                    Some(k) => {
                        let dy = &mut t.dy[i][s * batch * k..(s + 1) * batch * k];
                        matmul(batch, m.to, k, du, false, &self.p[m.first + 1], true, dy, false);
                        matmul(batch, k, m.from, dy, false, &self.p[m.first], true, dother, true);
                    }
                }
            }
            dx[sx].copy_from_slice(&t.dxs);
            mask_in_place(dh, dc, &keep[s * batch..(s + 1) * batch], hd);
        }
        self.weight_grads(rows, grads);
    }

    /// The LSTM's and every round's weight gradients, one product each over all rows.
    fn weight_grads(&self, rows: usize, grads: &mut [Vec<f32>]) {
        let t = &self.tape;
        t.lstm.weight_grads(rows, self.input, self.hidden, grads);
        for (i, m) in self.rounds.iter().enumerate() {
            let inp = if i % 2 == 0 { &t.hv[i / 2] } else { &t.xv[i / 2 + 1] };
            match m.rank {
                None => {
                    matmul(m.from, rows, m.to, inp, true, &t.du[i], false, &mut grads[m.first], false);
                    col_sums(&t.du[i], m.to, &mut grads[m.first + 1]);
                }
                Some(k) => {
                    matmul(m.from, rows, k, inp, true, &t.dy[i], false, &mut grads[m.first], false);
                    matmul(k, rows, m.to, &t.y[i], true, &t.du[i], false, &mut grads[m.first + 1], false);
                    col_sums(&t.du[i], m.to, &mut grads[m.first + 2]);
                }
            }
        }
    }
}
