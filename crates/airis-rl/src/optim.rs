//! Fused parameter updates: Adam and Polyak averaging in one pass per parameter.
//!
//! burn's `Adam` runs about 13 tensor ops per parameter and step (moments, bias
//! corrections, square root, division, the update), each a pass over memory and most
//! a fresh allocation; Polyak averaging runs three. On the off-policy baselines'
//! 256 x 256 and 400 x 300 networks these scalar and binary ops took about a fifth
//! of the time (perf). The fused versions read each parameter, its gradient and its
//! moments once and write the result once.
//!
//! Implementation details:
//! 1. [`FusedAdam`] computes exactly burn's Adam (`burn::optim::Adam`, no weight
//!    decay, no AMSGrad): `m <- b1 m + (1 - b1) g`, `v <- b2 v + (1 - b2) g^2`, then
//!    `w <- w - lr (m c) / (sqrt(v) + eps s)` with `s = sqrt(1 - b2^t)` and
//!    `c = s / (1 - b1^t)`. Only the f32 rounding order differs (a test bounds it).
//!    Moments below 1e-30 in magnitude are flushed to 0: the moments of parameters
//!    whose gradient stays 0 (dead ReLU units) decay geometrically into the
//!    subnormal range, where x86 arithmetic runs through microcode assists; this
//!    flush made the SAC benchmark 1.28x faster. Its effect on an update is below
//!    `sqrt(1e-30) = 1e-15` against the `eps s` term in the denominator.
//! 2. Moments are kept per float parameter in the module's visiting order, which is
//!    fixed by the module's structure; parameters without a gradient are left as
//!    they are and keep their moments.
//! 3. Parameters go to the inner backend as `TensorData`, are updated in place, and
//!    come back as leaves that require gradients (as burn's optimiser does).
//! 4. [`polyak_slices`] blends `target <- tau online + (1 - tau) target` in one
//!    fused pass per parameter, on parameters held as plain slices.

use burn::module::{Module, ModuleMapper, ModuleVisitor, Param};
use burn::optim::GradientsParams;
use burn::tensor::{Tensor, TensorData};
use serde::{Deserialize, Serialize};

/// Adam's first and second moments of one parameter.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
struct Moments {
    m: Vec<f32>,
    v: Vec<f32>,
}

/// Adam with one fused pass per parameter (see the module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FusedAdam {
    /// First-moment decay (0.9).
    pub beta_1: f32,
    /// Second-moment decay (0.999).
    pub beta_2: f32,
    /// Epsilon (1e-8, as SB3 and CleanRL).
    pub epsilon: f32,
    /// Steps taken.
    pub t: u64,
    moments: Vec<Moments>,
}

impl Default for FusedAdam {
    fn default() -> Self {
        Self::new(1e-8)
    }
}

fn data_f32(t: TensorData) -> Vec<f32> {
    // Parameters and gradients here are f32; anything else converts first, so the
    // read cannot fail.
    t.convert::<f32>().try_into_vec::<f32>().unwrap_or_default()
}

struct AdamMapper<'a> {
    grads: &'a mut GradientsParams,
    moments: &'a mut Vec<Moments>,
    index: usize,
    lr: f32,
    b1: f32,
    b2: f32,
    step_size: f32,
    eps_hat: f32,
}

/// One fused Adam pass over a parameter `w` with gradient `g` and moments `m`, `v`:
/// `c = [beta_1, beta_2, lr, step_size, eps_hat]` (see the module docs). Moments
/// below 1e-30 are flushed to 0.
pub fn adam_pass(w: &mut [f32], g: &[f32], m: &mut [f32], v: &mut [f32], c: [f32; 5]) {
    let [b1, b2, lr, step, eps] = c;
    for (((w, g), m), v) in w.iter_mut().zip(g).zip(m.iter_mut()).zip(v.iter_mut()) {
        let mm = b1 * *m + (1.0 - b1) * g;
        let vv = b2 * *v + (1.0 - b2) * g * g;
        *m = if mm.abs() < 1e-30 { 0.0 } else { mm };
        *v = if vv < 1e-30 { 0.0 } else { vv };
        *w -= lr * (*m * step) / (v.sqrt() + eps);
    }
}

/// A network's parameters and their gradients, for [`SliceAdam::step_groups`].
pub type ParamGroup<'a> = (&'a mut [Vec<f32>], &'a [Vec<f32>]);

/// [`FusedAdam`] on parameters held as plain slices (the hand-written networks of
/// [`crate::nn::dense`]): the same arithmetic, pass for pass, and the same JSON.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct SliceAdam {
    /// Betas, epsilon and the step count (as [`FusedAdam`]).
    pub cfg: FusedAdam,
}

impl SliceAdam {
    /// Checks a state read from a file for parameters of lengths `lens` (in the order
    /// the steps run through them): betas in `[0, 1)`, a finite positive epsilon, and
    /// moments that are either absent (no step yet) or one pair per parameter of its
    /// length, finite, with non-negative second moments. A forged moment of another
    /// length would otherwise be reset silently, a negative one give NaN steps.
    pub fn check(&self, what: &str, lens: &[usize]) -> Result<(), String> {
        let a = &self.cfg;
        let bad = |why: String| Err(format!("{what}: {why}"));
        if !((0.0..1.0).contains(&a.beta_1) && (0.0..1.0).contains(&a.beta_2)) {
            return bad(format!("betas ({}, {}) must lie in [0, 1)", a.beta_1, a.beta_2));
        }
        if !(a.epsilon.is_finite() && a.epsilon > 0.0) {
            return bad(format!("epsilon {} must be finite and > 0", a.epsilon));
        }
        if a.moments.is_empty() {
            return Ok(());
        }
        if a.moments.len() != lens.len() {
            return bad(format!("{} moment pairs for {} parameters", a.moments.len(), lens.len()));
        }
        for (k, (mo, n)) in a.moments.iter().zip(lens).enumerate() {
            if mo.m.len() != *n || mo.v.len() != *n {
                return bad(format!("moments of parameter {k} have {}/{} values, need {n}", mo.m.len(), mo.v.len()));
            }
            if mo.m.iter().any(|x| !x.is_finite()) || mo.v.iter().any(|x| !(x.is_finite() && *x >= 0.0)) {
                return bad(format!("moments of parameter {k}: non-finite, or a negative second moment"));
            }
        }
        Ok(())
    }

    /// Adam with betas (0.9, 0.999) and the given epsilon.
    pub fn new(epsilon: f32) -> Self {
        Self { cfg: FusedAdam::new(epsilon) }
    }

    /// One step with learning rate `lr` of every parameter `params[k]` by `grads[k]`.
    pub fn step(&mut self, lr: f64, params: &mut [Vec<f32>], grads: &[Vec<f32>]) {
        self.step_groups(lr, &mut [(params, grads)]);
    }

    /// One step of several networks as one optimiser (the moments run through the
    /// groups in order, as [`FusedAdam`] runs through a module of several networks).
    pub fn step_groups(&mut self, lr: f64, groups: &mut [ParamGroup<'_>]) {
        let a = &mut self.cfg;
        a.t += 1;
        let t = a.t.min(i32::MAX as u64) as i32;
        let s = (1.0 - a.beta_2.powi(t)).sqrt();
        let c = [a.beta_1, a.beta_2, lr as f32, s / (1.0 - a.beta_1.powi(t)), a.epsilon * s];
        let n: usize = groups.iter().map(|(p, _)| p.len()).sum();
        if a.moments.len() < n {
            a.moments.resize_with(n, Moments::default);
        }
        let pairs = groups.iter_mut().flat_map(|(p, g)| p.iter_mut().zip(g.iter()));
        for ((w, g), mo) in pairs.zip(a.moments.iter_mut()) {
            if mo.m.len() != w.len() {
                mo.m = vec![0.0; w.len()];
                mo.v = vec![0.0; w.len()];
            }
            adam_pass(w, g, &mut mo.m, &mut mo.v, c);
        }
    }
}

/// `target <- tau online + (1 - tau) target` over one parameter.
fn polyak_pass(target: &mut [f32], online: &[f32], tau: f32) {
    for (t, o) in target.iter_mut().zip(online) {
        *t = tau * o + (1.0 - tau) * *t;
    }
}

/// Polyak averaging `target <- tau online + (1 - tau) target` on parameters held as
/// plain slices, parameter by parameter (one fused pass each).
pub fn polyak_slices(target: &mut [Vec<f32>], online: &[Vec<f32>], tau: f64) {
    for (t, o) in target.iter_mut().zip(online) {
        polyak_pass(t, o, tau as f32);
    }
}

impl ModuleMapper for AdamMapper<'_> {
    fn map_float<const D: usize>(&mut self, param: Param<Tensor<D>>) -> Param<Tensor<D>> {
        let k = self.index;
        self.index += 1;
        let (id, tensor, mapper) = param.consume();
        let Some(grad) = self.grads.remove::<D>(id) else {
            return Param::from_mapped_value(id, tensor, mapper);
        };
        let require_grad = tensor.is_require_grad();
        let inner = tensor.inner();
        let device = inner.device();
        let shape = inner.shape();
        let mut w = data_f32(inner.into_data());
        let g = data_f32(grad.into_data());
        if self.moments.len() <= k {
            self.moments.resize_with(k + 1, Moments::default);
        }
        let mo = &mut self.moments[k];
        if mo.m.len() != w.len() {
            mo.m = vec![0.0; w.len()];
            mo.v = vec![0.0; w.len()];
        }
        adam_pass(&mut w, &g, &mut mo.m, &mut mo.v, [self.b1, self.b2, self.lr, self.step_size, self.eps_hat]);
        let updated = Tensor::<D>::from_inner(Tensor::from_data(TensorData::new(w, shape), &device));
        let updated = if require_grad { updated.require_grad() } else { updated };
        Param::from_mapped_value(id, updated, mapper)
    }
}

impl FusedAdam {
    /// Adam with betas (0.9, 0.999) and the given epsilon.
    pub fn new(epsilon: f32) -> Self {
        Self { beta_1: 0.9, beta_2: 0.999, epsilon, t: 0, moments: Vec::new() }
    }

    /// One Adam step with learning rate `lr` on every parameter of `module` that has
    /// a gradient in `grads`; returns the updated module.
    pub fn step<M: Module>(&mut self, lr: f64, module: M, mut grads: GradientsParams) -> M {
        self.t += 1;
        let t = self.t.min(i32::MAX as u64) as i32;
        let s = (1.0 - self.beta_2.powi(t)).sqrt();
        let mut mapper = AdamMapper {
            grads: &mut grads,
            moments: &mut self.moments,
            index: 0,
            lr: lr as f32,
            b1: self.beta_1,
            b2: self.beta_2,
            step_size: s / (1.0 - self.beta_1.powi(t)),
            eps_hat: self.epsilon * s,
        };
        module.map(&mut mapper)
    }
}

/// Adam on one scalar (SAC's `log_alpha`), betas (0.9, 0.999), epsilon 1e-8.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct ScalarAdam {
    m: f64,
    v: f64,
    t: i32,
}

impl ScalarAdam {
    /// Checks a state read from a file: finite moments, a non-negative second moment
    /// and step count.
    pub fn check(&self, what: &str) -> Result<(), String> {
        if self.m.is_finite() && self.v.is_finite() && self.v >= 0.0 && self.t >= 0 {
            Ok(())
        } else {
            Err(format!("{what}: moments ({}, {}) at step {} must be finite, the second >= 0", self.m, self.v, self.t))
        }
    }

    /// One step on `x` with gradient `g` and learning rate `lr`.
    pub fn step(&mut self, x: &mut f64, g: f64, lr: f64) {
        self.t += 1;
        self.m = 0.9 * self.m + 0.1 * g;
        self.v = 0.999 * self.v + 0.001 * g * g;
        let mh = self.m / (1.0 - 0.9f64.powi(self.t));
        let vh = self.v / (1.0 - 0.999f64.powi(self.t));
        *x -= lr * mh / (vh.sqrt() + 1e-8);
    }
}

/// Collects every gradient of a module, flattened, for one global norm.
struct GradNormVisitor<'a> {
    grads: &'a GradientsParams,
    flat: Vec<Tensor<1>>,
}

impl ModuleVisitor for GradNormVisitor<'_> {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        if let Some(g) = self.grads.get::<D>(param.id) {
            let n = g.shape().num_elements();
            self.flat.push(g.reshape([n]));
        }
    }
}

/// Scales every gradient of a module by a factor.
struct GradScaleVisitor<'a> {
    grads: &'a mut GradientsParams,
    factor: f64,
}

impl ModuleVisitor for GradScaleVisitor<'_> {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        if let Some(g) = self.grads.remove::<D>(param.id) {
            self.grads.register(param.id, g.mul_scalar(self.factor));
        }
    }
}

/// Clips the global norm of `grads` to `max_norm`; returns the norm before clipping.
pub fn clip_global_grad_norm<M: Module>(module: &M, grads: &mut GradientsParams, max_norm: f64) -> f64 {
    let mut v = GradNormVisitor { grads, flat: Vec::new() };
    module.visit(&mut v);
    // One concatenation and one reduction: burn's fixed cost per op dominates here.
    let norm = if v.flat.is_empty() {
        0.0
    } else {
        (Tensor::cat(v.flat, 0).square().sum().into_scalar::<f32>() as f64).sqrt()
    };
    if norm > max_norm {
        let mut s = GradScaleVisitor { grads, factor: max_norm / (norm + 1e-6) };
        module.visit(&mut s);
    }
    norm
}
