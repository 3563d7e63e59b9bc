//! An MLP on plain `f32` slices (ReLU or tanh), with its forward and backward pass
//! written by hand: the off-policy networks and PPO's recurrent actor-critic
//! ([`crate::ppo::kernels`]) without a tensor framework's per-op overhead.
//!
//! At the paper's off-policy sizes (64 x 64, batch 64) a burn step spends about half
//! its time outside the matrix products (`docs/performance.md`, "The floor at the
//! paper's sizes"); this module is the building block that removes that half. It
//! holds exactly the parameters of a `ReluMlp`, in the order
//! `crate::nn::params::flatten` gives them, so the two convert both ways and a
//! test checks that they compute the same outputs and gradients.
//!
//! Implementation details:
//! 1. Parameters `[W_0, b_0, W_1, b_1, ...]`, `W_l` row-major `[in, out]` (burn's
//!    `Linear` layout), `b_l` `[out]`; `y = x W + b`, the [`Activation`] between
//!    layers, and after the last only when `act_last` (PPO's tanh bodies,
//!    `crate::nn::Mlp`). tanh is `1 - 2 / (exp(2x) + 1)` on `[-15, 15]`, the
//!    form of `crate::nn::activation`; its derivative is taken as `1 - y^2`.
//! 2. `y = x W` on gemm, then `+ b` and the ReLU in one pass (burn's order of
//!    operations, so the outputs equal burn's). Forward keeps every layer's output in a [`DenseCache`] (reused between calls:
//!    no allocation once it has grown to the batch).
//! 3. Backward from `dL/dy`: `dW_l = a_l^T d_l`, `db_l = sum_rows d_l`,
//!    `d_{l-1} = (d_l W_l^T) * 1[a_l > 0]`; the input gradient `d_0 = d_1 W_0^T` only
//!    on request (the actor losses that run through a critic need it, the critic
//!    losses do not).
//! 4. Products run on gemm, the kernels burn-flex calls, through [`matmul`], the
//!    one `unsafe` call, behind length checks.

#[cfg(feature = "burn")]
use crate::nn::{ReluMlp, params};

/// `c = a' b'` (`acc`: `c += a' b'`) for row-major `a` (`[m, k]`, or `[k, m]` read
/// transposed when `a_t`) and `b` (`[k, n]`, or `[n, k]` when `b_t`), `c` `[m, n]`.
///
/// # Panics
/// If a slice is shorter than its shape, or a product of the shape overflows `usize`
/// (checked, so that no shape can wrap past the length checks in release builds).
///
/// ```
/// // [[1, 2], [3, 4]] x [[1], [1]] = [[3], [7]]
/// let mut c = [0.0f32; 2];
/// airis_rl::nn::dense::matmul(2, 2, 1, &[1.0, 2.0, 3.0, 4.0], false, &[1.0, 1.0], false, &mut c, false);
/// assert_eq!(c, [3.0, 7.0]);
/// ```
#[allow(clippy::too_many_arguments)]
pub fn matmul(m: usize, k: usize, n: usize, a: &[f32], a_t: bool, b: &[f32], b_t: bool, c: &mut [f32], acc: bool) {
    let fits = |len: usize, rows: usize, cols: usize| rows.checked_mul(cols).is_some_and(|need| len >= need);
    assert!(
        fits(a.len(), m, k) && fits(b.len(), k, n) && fits(c.len(), m, n),
        "matmul: a slice is shorter than its shape (or the shape overflows)"
    );
    if m == 0 || n == 0 {
        return;
    }
    let (a_rs, a_cs) = if a_t { (1, m as isize) } else { (k as isize, 1) };
    let (b_rs, b_cs) = if b_t { (1, k as isize) } else { (n as isize, 1) };
    // The inner dimension runs in fixed blocks of at most K_BLOCK, each added onto
    // the last: gemm splits k by the machine's cache sizes only above 512, so the
    // summation order is then the same on every machine.
    let mut k0 = 0;
    while k0 < k.max(1) {
        let kb = K_BLOCK.min(k - k0);
        let read = acc || k0 > 0;
        #[allow(unsafe_code)]
        // SAFETY: the assert above bounds every element the strides address by the
        // slices' lengths (with checked products: m k, k n and m n fit in usize and in
        // the slices, so each stride below is at most a slice's length, within isize);
        // the block `k0..k0 + kb` of the inner dimension starts `k0` columns into `a`
        // (`k0` rows when `a_t`) and `k0` rows into `b` (`k0` columns when `b_t`), a
        // sub-block of each; `c` is a unique borrow, so it aliases neither `a` nor `b`.
        unsafe {
            gemm::gemm(
                m,
                n,
                kb,
                c.as_mut_ptr(),
                1,
                n as isize,
                read,
                a.as_ptr().add(k0 * a_cs as usize),
                a_cs,
                a_rs,
                b.as_ptr().add(k0 * b_rs as usize),
                b_cs,
                b_rs,
                if read { 1.0 } else { 0.0 },
                1.0,
                false,
                false,
                false,
                gemm::Parallelism::None,
            );
        }
        k0 += kb.max(1);
    }
}

/// The largest inner dimension one gemm call of [`matmul`] sums over: gemm's
/// cache-derived block is never smaller (`gemm-common`'s `kernel_params`), so no
/// call is split by the machine.
pub const K_BLOCK: usize = 512;

/// The gemm kernel [`matmul`] runs on here, named as gemm's own dispatch chooses it
/// (`gemm-common`'s `init_gemm_fn`): `"gemm-avx512f"` (only with the `avx512`
/// feature, on a CPU with AVX-512F), `"gemm-fma"` (a CPU with FMA, and AVX2 with it
/// on every x86-64 CPU that has FMA), or `"gemm-scalar"`. Two machines on the same
/// kernel compute the same bits.
pub fn kernel_isa() -> &'static str {
    #[cfg(target_arch = "x86_64")]
    {
        if cfg!(feature = "avx512") && std::arch::is_x86_feature_detected!("avx512f") {
            return "gemm-avx512f";
        }
        if std::arch::is_x86_feature_detected!("fma") {
            return "gemm-fma";
        }
    }
    "gemm-scalar"
}

/// The activation of a [`DenseMlp`]'s layers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Activation {
    /// `max(x, 0)`.
    Relu,
    /// `tanh(x)` (in the clamped exp form of `crate::nn::activation`).
    Tanh,
}

impl Activation {
    /// The activation of `z`.
    #[inline]
    pub fn apply(self, z: f32) -> f32 {
        match self {
            Self::Relu => z.max(0.0),
            Self::Tanh => 1.0 - 2.0 / ((2.0 * z.clamp(-15.0, 15.0)).exp() + 1.0),
        }
    }

    /// `tanh(z)` and its derivative `4 e / (e + 1)^2` (`e = exp(2z)`, 0 outside the
    /// clamp), the derivative burn's autodiff takes of this form: `1 - y^2` from the
    /// rounded `y` loses up to 3e-4 of it at saturated units.
    #[inline]
    pub fn tanh_and_slope(z: f32) -> (f32, f32) {
        let e = (2.0 * z.clamp(-15.0, 15.0)).exp();
        let r = 1.0 / (e + 1.0);
        let slope = if (-15.0..=15.0).contains(&z) { 4.0 * e * r * r } else { 0.0 };
        (1.0 - 2.0 * r, slope)
    }

    /// The derivative at the pre-activation whose output is `y`.
    #[inline]
    pub fn grad_from_output(self, y: f32) -> f32 {
        match self {
            Self::Relu => {
                if y > 0.0 {
                    1.0
                } else {
                    0.0
                }
            }
            Self::Tanh => 1.0 - y * y,
        }
    }
}

/// An MLP `sizes[0] -> ... -> sizes[L]` as plain parameter vectors.
#[derive(Debug, Clone, PartialEq)]
pub struct DenseMlp {
    sizes: Vec<usize>,
    params: Vec<Vec<f32>>,
    act: Activation,
    act_last: bool,
}

/// The activations and backward deltas of one batch, reused between calls.
#[derive(Debug, Clone, Default)]
pub struct DenseCache {
    rows: usize,
    /// `acts[0]` the input, `acts[l + 1]` layer `l`'s output (after its ReLU).
    acts: Vec<Vec<f32>>,
    /// `deltas[l]`: the loss gradient with respect to `acts[l]`'s pre-activation
    /// (for `l = 0`, the input).
    deltas: Vec<Vec<f32>>,
    /// A transposed activation, for the weight gradients.
    scratch: Vec<f32>,
    /// tanh layers: `slopes[l + 1]` the derivative at layer `l`'s units.
    slopes: Vec<Vec<f32>>,
}

impl DenseCache {
    /// The network output of the last forward, `[rows, sizes[L]]`.
    pub fn output(&self) -> &[f32] {
        self.acts.last().map_or(&[], |v| &v[..])
    }

    /// The input gradient of the last backward that asked for it, `[rows, sizes[0]]`.
    pub fn input_grad(&self) -> &[f32] {
        self.deltas.first().map_or(&[], |v| &v[..])
    }

    /// Rows of the last forward.
    pub fn rows(&self) -> usize {
        self.rows
    }
}

impl DenseMlp {
    /// The parameters of `m`, copied; or why they could not be read.
    #[cfg(feature = "burn")]
    pub fn from_relu_mlp(m: &ReluMlp) -> Result<Self, String> {
        let params = params::flatten(m)?;
        let mut sizes = Vec::with_capacity(m.layers.len() + 1);
        for (i, l) in m.layers.iter().enumerate() {
            let [d_in, d_out] = l.weight.val().shape().dims();
            if i == 0 {
                sizes.push(d_in);
            }
            sizes.push(d_out);
        }
        Ok(Self { sizes, params, act: Activation::Relu, act_last: false })
    }

    /// An MLP of layer widths `sizes` (input first) with the parameters `params`
    /// (`[W_0, b_0, ...]`, as the module docs), `act` between layers and after the
    /// last when `act_last`; or why the parameters do not fit the widths.
    pub fn new(sizes: Vec<usize>, params: Vec<Vec<f32>>, act: Activation, act_last: bool) -> Result<Self, String> {
        if sizes.is_empty() || params.len() != 2 * (sizes.len() - 1) {
            return Err(format!("{} parameter tensors for {} layer widths", params.len(), sizes.len()));
        }
        for l in 0..sizes.len() - 1 {
            let (w, b) = (sizes[l] * sizes[l + 1], sizes[l + 1]);
            if params[2 * l].len() != w || params[2 * l + 1].len() != b {
                return Err(format!(
                    "layer {l}: {}/{} values, need {w}/{b}",
                    params[2 * l].len(),
                    params[2 * l + 1].len()
                ));
            }
        }
        Ok(Self { sizes, params, act, act_last })
    }

    /// `template` (a `ReluMlp` of the same sizes) with these parameters.
    #[cfg(feature = "burn")]
    pub fn to_relu_mlp(&self, template: ReluMlp) -> Result<ReluMlp, String> {
        params::load(template, self.params.clone())
    }

    /// The activation between layers.
    pub fn activation(&self) -> Activation {
        self.act
    }

    /// Layer widths, input first.
    pub fn sizes(&self) -> &[usize] {
        &self.sizes
    }

    /// The parameters `[W_0, b_0, W_1, b_1, ...]`.
    pub fn params(&self) -> &[Vec<f32>] {
        &self.params
    }

    /// The parameters, to update in place (an optimiser, Polyak averaging).
    pub fn params_mut(&mut self) -> &mut [Vec<f32>] {
        &mut self.params
    }

    /// Zeroed gradient buffers shaped like the parameters.
    pub fn zero_grads(&self) -> Vec<Vec<f32>> {
        self.params.iter().map(|p| vec![0.0; p.len()]).collect()
    }

    /// Forward of the rows of `x` (`[rows, sizes[0]]`); the output is
    /// `cache.output()`.
    ///
    /// # Panics
    /// If `x.len()` is not a multiple of the input width.
    pub fn forward(&self, x: &[f32], cache: &mut DenseCache) {
        let n = self.sizes.len() - 1;
        let rows = x.len() / self.sizes[0];
        assert_eq!(rows * self.sizes[0], x.len(), "forward: input is not a whole number of rows");
        cache.rows = rows;
        cache.acts.resize_with(n + 1, Vec::new);
        cache.deltas.resize_with(n + 1, Vec::new);
        for (l, w) in self.sizes.iter().enumerate() {
            cache.acts[l].resize(rows * w, 0.0);
            cache.deltas[l].resize(rows * w, 0.0);
        }
        cache.acts[0].copy_from_slice(x);
        if self.act == Activation::Tanh {
            cache.slopes.resize_with(n + 1, Vec::new);
            for (l, w) in self.sizes.iter().enumerate() {
                cache.slopes[l].resize(rows * w, 0.0);
            }
        }
        for l in 0..n {
            let (i, o) = (self.sizes[l], self.sizes[l + 1]);
            let (w, b) = (&self.params[2 * l], &self.params[2 * l + 1]);
            let (lo, hi) = cache.acts.split_at_mut(l + 1);
            let y = &mut hi[0];
            // `x W`, then `+ b` (and the ReLU) in one pass, in burn's order.
            matmul(rows, i, o, &lo[l], false, w, false, y, false);
            let act = (l + 1 < n || self.act_last).then_some(self.act);
            match act {
                Some(Activation::Tanh) => {
                    let slope = &mut cache.slopes[l + 1];
                    for (row, srow) in y.chunks_exact_mut(o).zip(slope.chunks_exact_mut(o)) {
                        for ((v, b), sl) in row.iter_mut().zip(b).zip(srow) {
                            (*v, *sl) = Activation::tanh_and_slope(*v + b);
                        }
                    }
                }
                _ => {
                    for row in y.chunks_exact_mut(o) {
                        for (v, b) in row.iter_mut().zip(b) {
                            let z = *v + b;
                            *v = act.map_or(z, |a| a.apply(z));
                        }
                    }
                }
            }
        }
    }

    /// Backward of the last forward from `dout = dL/d output` (`[rows, sizes[L]]`):
    /// writes the parameter gradients into `grads` (as [`DenseMlp::zero_grads`]) if
    /// given, and the input gradient into `cache.input_grad()` if `input`.
    ///
    /// # Panics
    /// If `dout` or `grads` do not fit the last forward.
    pub fn backward(&self, cache: &mut DenseCache, dout: &[f32], mut grads: Option<&mut [Vec<f32>]>, input: bool) {
        let n = self.sizes.len() - 1;
        let rows = cache.rows;
        cache.deltas[n].copy_from_slice(dout);
        if self.act_last && n > 0 {
            match self.act {
                Activation::Tanh => cache.deltas[n].iter_mut().zip(&cache.slopes[n]).for_each(|(d, s)| *d *= s),
                a => cache.deltas[n].iter_mut().zip(&cache.acts[n]).for_each(|(d, y)| *d *= a.grad_from_output(*y)),
            }
        }
        for l in (0..n).rev() {
            let (i, o) = (self.sizes[l], self.sizes[l + 1]);
            if let Some(g) = grads.as_deref_mut() {
                let (gw, gb) = g.split_at_mut(2 * l + 1);
                // dW = a^T d with `a^T` written out contiguous (gemm runs a row-major
                // left operand faster than a transposed view).
                let a = &cache.acts[l];
                cache.scratch.resize(i * rows, 0.0);
                for (r, row) in a.chunks_exact(i).enumerate() {
                    for (c, v) in row.iter().enumerate() {
                        cache.scratch[c * rows + r] = *v;
                    }
                }
                matmul(i, rows, o, &cache.scratch, false, &cache.deltas[l + 1], false, &mut gw[2 * l], false);
                let gb = &mut gb[0];
                gb.fill(0.0);
                for row in cache.deltas[l + 1].chunks_exact(o) {
                    gb.iter_mut().zip(row).for_each(|(g, d)| *g += d);
                }
            }
            if l > 0 || input {
                let (lo, hi) = cache.deltas.split_at_mut(l + 1);
                matmul(rows, o, i, &hi[0], false, &self.params[2 * l], true, &mut lo[l], false);
                if l > 0 && self.act == Activation::Relu {
                    // Through the ReLU that produced acts[l]; a select, not a
                    // branch (a branch mispredicts on about half the units).
                    lo[l].iter_mut().zip(&cache.acts[l]).for_each(|(d, a)| *d = if *a > 0.0 { *d } else { 0.0 });
                } else if l > 0 {
                    lo[l].iter_mut().zip(&cache.slopes[l]).for_each(|(d, s)| *d *= s);
                }
            }
        }
    }
}
