//! The GRU cell on slices over a sequence, with truncated BPTT.
//!
//! Implementation details (PyTorch's form, as [`crate::nn::GruCell`]):
//! 1. Forward: `a = x W_x + b_x`, `e = h W_h + b_h` (each `[r, z, n]`);
//!    `r, z = sigma(a + e)`, `n = tanh(a_n + r e_n)`, `h' = (1 - z) n + z h`.
//! 2. Backward from `dh'`: `dn = dh' (1 - z)(1 - n^2)`, `dz = dh' (h - n) z(1-z)`,
//!    `dr = dn e_n r(1-r)`; `da = [dr, dz, dn]`, `de = [dr, dz, dn r]`; the previous
//!    hidden state gets `dh' z + de W_h^T`.
//! 3. The cell state is carried untouched (the interface of [`super::DenseCell`]),
//!    so its gradient is zero.
//! 4. `x W_x + b_x` runs for the whole sequence in one product before the
//!    recurrence; the weight gradients `X^T dA`, `H^T dE` and the input gradient
//!    `dA W_x^T` after it.

use super::{BackIo, add_bias, col_sums, mask_in_place, mask_rows, prev_state, sigmoid, tanh};
use crate::nn::dense::matmul;

/// A GRU cell as plain parameters `[W_x [in, 3H], b_x [3H], W_h [H, 3H], b_h [3H]]`
/// (`crate::nn::GruCell`'s order and layout), with its tape.
#[derive(Debug, Clone)]
pub struct DenseGru {
    pub(crate) input: usize,
    pub(crate) hidden: usize,
    pub(crate) p: Vec<Vec<f32>>,
    pub(crate) tape: GruTape,
}

/// The per-step values of a GRU over a sequence (time-major), reused between calls.
#[derive(Debug, Clone, Default)]
pub(crate) struct GruTape {
    x: Vec<f32>,
    /// `x W_x + b_x`, then its gradient.
    gx: Vec<f32>,
    /// `h W_h + b_h`, then its gradient.
    gh: Vec<f32>,
    /// The activated `[r, z, n]`.
    act: Vec<f32>,
    /// The masked hidden states entering each step.
    hin: Vec<f32>,
    pub(crate) hs: Vec<f32>,
    pub(crate) cs: Vec<f32>,
    dgx: Vec<f32>,
    dgh: Vec<f32>,
}

impl DenseGru {
    /// Forward over `len` steps of `batch` rows (see [`super::DenseCell::forward`]).
    pub(crate) fn forward(&mut self, x: &[f32], keep: &[f32], h0: &[f32], c0: &[f32], len: usize, batch: usize) {
        let (n, hd, rows) = (self.input, self.hidden, len * batch);
        let t = &mut self.tape;
        t.x.resize(rows * n, 0.0);
        t.x.copy_from_slice(&x[..rows * n]);
        for v in [&mut t.gx, &mut t.gh, &mut t.act, &mut t.dgx, &mut t.dgh] {
            v.resize(rows * 3 * hd, 0.0);
        }
        for v in [&mut t.hin, &mut t.hs, &mut t.cs] {
            v.resize(rows * hd, 0.0);
        }
        matmul(rows, n, 3 * hd, &t.x, false, &self.p[0], false, &mut t.gx, false);
        add_bias(&mut t.gx, &self.p[1]);
        let (bn, b3) = (batch * hd, batch * 3 * hd);
        for s in 0..len {
            let (cur, cur3) = (s * bn..(s + 1) * bn, s * b3..(s + 1) * b3);
            let k = &keep[s * batch..(s + 1) * batch];
            mask_rows(&mut t.hin[cur.clone()], prev_state(s, bn, h0, &t.hs), k, hd);
            // The carried c: from the previous step of the same buffer.
            let (cdone, crest) = t.cs.split_at_mut(cur.start);
            mask_rows(&mut crest[..bn], prev_state(s, bn, c0, cdone), k, hd);
            let gh = &mut t.gh[cur3.clone()];
            matmul(batch, hd, 3 * hd, &t.hin[cur.clone()], false, &self.p[2], false, gh, false);
            add_bias(gh, &self.p[3]);
            for r in 0..batch {
                let o3 = s * b3 + r * 3 * hd;
                for u in 0..hd {
                    let (a, e) = (&t.gx[o3..o3 + 3 * hd], &t.gh[o3..o3 + 3 * hd]);
                    let rr = sigmoid(a[u] + e[u]);
                    let z = sigmoid(a[hd + u] + e[hd + u]);
                    let nn = tanh(a[2 * hd + u] + rr * e[2 * hd + u]);
                    let k = s * bn + r * hd + u;
                    t.hs[k] = (1.0 - z) * nn + z * t.hin[k];
                    let act = &mut t.act[o3..o3 + 3 * hd];
                    (act[u], act[hd + u], act[2 * hd + u]) = (rr, z, nn);
                }
            }
        }
    }

    /// Backward (see [`super::DenseCell::backward`]).
    pub(crate) fn backward(&mut self, io: BackIo<'_>, len: usize, batch: usize) {
        let (n, hd, rows) = (self.input, self.hidden, len * batch);
        let BackIo { dhs, grads, dx, dh, dc, keep } = io;
        let t = &mut self.tape;
        dh.fill(0.0);
        dc.fill(0.0);
        let (bn, b3) = (batch * hd, batch * 3 * hd);
        for s in (0..len).rev() {
            dh.iter_mut().zip(&dhs[s * bn..(s + 1) * bn]).for_each(|(d, a)| *d += a);
            for r in 0..batch {
                let o3 = s * b3 + r * 3 * hd;
                for u in 0..hd {
                    let k = s * bn + r * hd + u;
                    let act = &t.act[o3..o3 + 3 * hd];
                    let (rr, z, nn) = (act[u], act[hd + u], act[2 * hd + u]);
                    let d = dh[r * hd + u];
                    let dn = d * (1.0 - z) * (1.0 - nn * nn);
                    let dz = d * (t.hin[k] - nn) * z * (1.0 - z);
                    let dr = dn * t.gh[o3 + 2 * hd + u] * rr * (1.0 - rr);
                    (t.dgx[o3 + u], t.dgx[o3 + hd + u], t.dgx[o3 + 2 * hd + u]) = (dr, dz, dn);
                    (t.dgh[o3 + u], t.dgh[o3 + hd + u], t.dgh[o3 + 2 * hd + u]) = (dr, dz, dn * rr);
                    dh[r * hd + u] = d * z;
                }
            }
            matmul(batch, 3 * hd, hd, &t.dgh[s * b3..(s + 1) * b3], false, &self.p[2], true, dh, true);
            mask_in_place(dh, dc, &keep[s * batch..(s + 1) * batch], hd);
        }
        matmul(n, rows, 3 * hd, &t.x, true, &t.dgx, false, &mut grads[0], false);
        col_sums(&t.dgx, 3 * hd, &mut grads[1]);
        matmul(hd, rows, 3 * hd, &t.hin, true, &t.dgh, false, &mut grads[2], false);
        col_sums(&t.dgh, 3 * hd, &mut grads[3]);
        matmul(rows, 3 * hd, n, &t.dgx, false, &self.p[0], true, dx, false);
    }
}
