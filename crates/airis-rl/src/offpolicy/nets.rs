//! The off-policy networks as hand-written dense nets ([`DenseMlp`]): an actor or a
//! set of critics with their caches, gradients and Adam, and the pieces every
//! update shares (critic inputs, TD targets' inputs, tanh and its derivative).
//!
//! Implementation details:
//! 1. Each network is drawn by [`crate::nn::init::mlp`] (PyTorch's default init,
//!    from the seeded stream, layer after layer: the draws of the burn
//!    `crate::nn::ReluMlp` it replaced) and held as plain parameters, which train,
//!    explore, evaluate and are checkpointed.
//! 2. The critics `Q_k` of one algorithm share one input buffer `[obs, action]` and
//!    one Adam ([`SliceAdam::step_groups`]).
//! 3. `tanh` is `1 - 2 / (exp(2x) + 1)` on `[-15, 15]`, the form of
//!    `crate::nn::activation`.

use crate::nn::dense::Activation;
use crate::nn::{DenseCache, DenseMlp};
use crate::optim::{ParamGroup, SliceAdam, polyak_slices};
use rand_chacha::ChaCha8Rng;

/// `tanh(x) = 1 - 2 / (exp(2x) + 1)`, its input clamped to `[-15, 15]`.
#[inline]
pub fn tanh(x: f32) -> f32 {
    1.0 - 2.0 / ((2.0 * x.clamp(-15.0, 15.0)).exp() + 1.0)
}

/// One network: parameters, forward cache and gradients.
#[derive(Debug, Clone)]
pub struct Net {
    /// The parameters.
    pub mlp: DenseMlp,
    /// The last forward's activations.
    pub cache: DenseCache,
    /// The last backward's parameter gradients.
    pub grads: Vec<Vec<f32>>,
}

impl Net {
    /// A ReLU MLP `sizes[0] -> ... -> sizes[L]` (at least one layer), drawn from
    /// `init` by [`crate::nn::init::mlp`].
    pub fn new(sizes: &[usize], init: &mut ChaCha8Rng) -> Self {
        let params = crate::nn::init::mlp(init, sizes, 1.0);
        // The draws are made for these widths, so they always fit.
        let mlp = DenseMlp::new(sizes.to_vec(), params, Activation::Relu, false).expect("the draws fit the widths");
        let grads = mlp.zero_grads();
        Self { mlp, cache: DenseCache::default(), grads }
    }

    /// Forward of the rows of `x`; the output is `self.cache.output()`.
    pub fn forward(&mut self, x: &[f32]) {
        self.mlp.forward(x, &mut self.cache);
    }

    /// The output for one observation (f64), as f32.
    pub fn forward_one(&mut self, obs: &[f64], buf: &mut Vec<f32>) -> &[f32] {
        buf.clear();
        buf.extend(obs.iter().map(|v| *v as f32));
        self.mlp.forward(buf, &mut self.cache);
        self.cache.output()
    }

    /// Backward from `dout`, with parameter gradients if `weights`, the input
    /// gradient (`self.cache.input_grad()`) if `input`.
    pub fn backward(&mut self, dout: &[f32], weights: bool, input: bool) {
        let grads = if weights { Some(&mut self.grads[..]) } else { None };
        self.mlp.backward(&mut self.cache, dout, grads, input);
    }

    /// `self <- tau online + (1 - tau) self`.
    pub fn polyak_from(&mut self, online: &Net, tau: f64) {
        polyak_slices(self.mlp.params_mut(), online.mlp.params(), tau);
    }

    /// The parameters as flat tensors (layer after layer, `[W_0, b_0, ...]`).
    pub fn flatten(&self) -> Vec<Vec<f32>> {
        self.mlp.params().to_vec()
    }

    /// Loads tensors that [`Net::flatten`] wrote, or says what does not fit.
    pub fn load(&mut self, data: Vec<Vec<f32>>) -> Result<(), String> {
        let (sizes, act) = (self.mlp.sizes().to_vec(), self.mlp.activation());
        self.mlp = DenseMlp::new(sizes, data, act, false)?;
        Ok(())
    }

    /// Number of parameter tensors.
    pub fn tensors(&self) -> usize {
        self.mlp.params().len()
    }

    /// The length of each parameter tensor, in the optimiser's order.
    pub fn param_lens(&self) -> Vec<usize> {
        self.mlp.params().iter().map(Vec::len).collect()
    }
}

/// The critics `Q_k(obs, action)` of an algorithm, their input buffer and Adam.
#[derive(Debug, Clone)]
pub struct DenseCritics {
    /// The critics.
    pub q: Vec<Net>,
    /// The shared input rows `[obs, action]`.
    pub x: Vec<f32>,
    /// One Adam over every critic.
    pub adam: SliceAdam,
    /// Per-row loss gradients (a buffer).
    dq: Vec<f32>,
}

impl DenseCritics {
    /// The length of each critic's parameter tensors, critic after critic (the order
    /// of their one Adam).
    pub fn param_lens(&self) -> Vec<usize> {
        self.q.iter().flat_map(Net::param_lens).collect()
    }

    /// `n` critics `obs + act -> hidden -> out` (`out` 1 for a Q value, the number of
    /// quantiles for a distributional critic), drawn from `init` one after another.
    pub fn new(n: usize, obs_dim: usize, act_dim: usize, hidden: &[usize], out: usize, init: &mut ChaCha8Rng) -> Self {
        let mut sizes = vec![obs_dim + act_dim];
        sizes.extend(hidden);
        sizes.push(out);
        let q = (0..n).map(|_| Net::new(&sizes, init)).collect();
        Self { q, x: Vec::new(), adam: SliceAdam::new(1e-8), dq: Vec::new() }
    }

    /// Writes the input rows `[obs, act]`.
    pub fn set_input(&mut self, obs: &[f32], act: &[f32], od: usize, ad: usize) {
        let rows = obs.len() / od.max(1);
        self.x.resize(rows * (od + ad), 0.0);
        for ((row, o), a) in self.x.chunks_exact_mut(od + ad).zip(obs.chunks_exact(od)).zip(act.chunks_exact(ad)) {
            row[..od].copy_from_slice(o);
            row[od..].copy_from_slice(a);
        }
    }

    /// Forward of every critic on the input rows.
    pub fn forward(&mut self) {
        for q in &mut self.q {
            q.mlp.forward(&self.x, &mut q.cache);
        }
    }

    /// Forward of critic `k` alone on the input rows.
    pub fn forward_critic(&mut self, k: usize) {
        let q = &mut self.q[k];
        q.mlp.forward(&self.x, &mut q.cache);
    }

    /// Critic `k`'s outputs of its last forward.
    pub fn output(&self, k: usize) -> &[f32] {
        self.q[k].cache.output()
    }

    /// `min_k Q_k` of the last forward, per row, into `out`.
    pub fn min_into(&self, out: &mut Vec<f32>) {
        out.clear();
        out.extend_from_slice(self.q[0].cache.output());
        for q in &self.q[1..] {
            out.iter_mut().zip(q.cache.output()).for_each(|(m, v)| *m = m.min(*v));
        }
    }

    /// One Adam step of every critic towards `y` (rows of the last [`set_input`]):
    /// loss `sum_k mean((Q_k - y)^2)`. Returns the loss and the first critic's mean Q,
    /// both before the step.
    ///
    /// [`set_input`]: DenseCritics::set_input
    pub fn step(&mut self, y: &[f32], lr: f64) -> (f64, f64) {
        self.forward();
        let b = y.len() as f32;
        let n = y.len().max(1) as f64;
        let loss = self
            .q
            .iter()
            .map(|q| q.cache.output().iter().zip(y).map(|(q, y)| ((q - y) as f64).powi(2)).sum::<f64>() / n)
            .sum();
        let q_mean = self.q[0].cache.output().iter().map(|v| *v as f64).sum::<f64>() / n;
        self.step_by(lr, |_, out, dq| dq.extend(out.iter().zip(y).map(|(q, y)| 2.0 * (q - y) / b)));
        (loss, q_mean)
    }

    /// One Adam step of every critic on a loss whose gradient with respect to critic
    /// `k`'s outputs of the last forward (`[rows, out]`) `grad(k, outputs, dq)`
    /// writes into the emptied `dq`.
    pub fn step_by(&mut self, lr: f64, mut grad: impl FnMut(usize, &[f32], &mut Vec<f32>)) {
        for (k, q) in self.q.iter_mut().enumerate() {
            self.dq.clear();
            grad(k, q.cache.output(), &mut self.dq);
            q.mlp.backward(&mut q.cache, &self.dq, Some(&mut q.grads), false);
        }
        let mut groups: Vec<ParamGroup<'_>> = self.q.iter_mut().map(|n| (n.mlp.params_mut(), &n.grads[..])).collect();
        self.adam.step_groups(lr, &mut groups);
    }

    /// `dL/d action` rows (`[B, ad]`) of a loss that is `coef` times the sum of every
    /// output of every critic (the critics frozen; the last forward's input).
    pub fn action_grad_all(&mut self, coef: f32, od: usize, ad: usize, out: &mut [f32]) {
        out.fill(0.0);
        for q in &mut self.q {
            self.dq.clear();
            self.dq.resize(q.cache.output().len(), coef);
            q.mlp.backward(&mut q.cache, &self.dq, None, true);
            for (o, g) in out.chunks_exact_mut(ad).zip(q.cache.input_grad().chunks_exact(od + ad)) {
                o.iter_mut().zip(&g[od..]).for_each(|(o, g)| *o += g);
            }
        }
    }

    /// `dL/d action` rows (`[B, ad]`) of a loss that is `coef` times `Q_k` for the
    /// rows where `pick(row) == k` (the critics frozen; the last forward's input).
    pub fn action_grad(&mut self, coef: f32, pick: &[usize], od: usize, ad: usize, out: &mut [f32]) {
        out.fill(0.0);
        for (k, q) in self.q.iter_mut().enumerate() {
            self.dq.clear();
            self.dq.extend(pick.iter().map(|p| if *p == k { coef } else { 0.0 }));
            if self.dq.iter().all(|v| *v == 0.0) {
                continue;
            }
            q.mlp.backward(&mut q.cache, &self.dq, None, true);
            for (o, g) in out.chunks_exact_mut(ad).zip(q.cache.input_grad().chunks_exact(od + ad)) {
                o.iter_mut().zip(&g[od..]).for_each(|(o, g)| *o += g);
            }
        }
    }

    /// `self <- tau online + (1 - tau) self`, critic by critic.
    pub fn polyak_from(&mut self, online: &DenseCritics, tau: f64) {
        for (t, o) in self.q.iter_mut().zip(&online.q) {
            t.polyak_from(o, tau);
        }
    }

    /// Every critic's tensors, critic after critic.
    pub fn flatten(&self) -> Vec<Vec<f32>> {
        self.q.iter().flat_map(Net::flatten).collect()
    }

    /// Loads what [`DenseCritics::flatten`] wrote.
    pub fn load(&mut self, data: Vec<Vec<f32>>) -> Result<(), String> {
        let counts: Vec<usize> = self.q.iter().map(Net::tensors).collect();
        for (q, d) in self.q.iter_mut().zip(crate::checkpoint::split_tensors(data, &counts)?) {
            q.load(d)?;
        }
        Ok(())
    }

    /// Number of parameter tensors of all critics.
    pub fn tensors(&self) -> usize {
        self.q.iter().map(Net::tensors).sum()
    }
}
