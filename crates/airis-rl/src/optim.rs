//! Fused parameter updates: Adam and Polyak averaging in one pass per parameter, on
//! parameters held as plain slices (the networks of [`crate::nn::dense`] and
//! [`crate::ppo::kernels`]).
//!
//! burn's `Adam` runs about 13 tensor ops per parameter and step (moments, bias
//! corrections, square root, division, the update), each a pass over memory and most
//! a fresh allocation; Polyak averaging runs three. On the off-policy baselines'
//! 256 x 256 and 400 x 300 networks these scalar and binary ops took about a fifth
//! of the time (perf). The fused versions read each parameter, its gradient and its
//! moments once and write the result once.
//!
//! Implementation details:
//! 1. [`SliceAdam`] computes burn's Adam (`burn::optim::Adam`, no weight decay, no
//!    AMSGrad): `m <- b1 m + (1 - b1) g`, `v <- b2 v + (1 - b2) g^2`, then
//!    `w <- w - lr (m c) / (sqrt(v) + eps s)` with `s = sqrt(1 - b2^t)` and
//!    `c = s / (1 - b1^t)`. Only the f32 rounding order differs (a test with the
//!    `burn` feature bounds it). Moments below 1e-30 in magnitude are flushed to 0:
//!    the moments of parameters whose gradient stays 0 (dead ReLU units) decay
//!    geometrically into the subnormal range, where x86 arithmetic runs through
//!    microcode assists; this flush made the SAC benchmark 1.28x faster. Its effect
//!    on an update is below `sqrt(1e-30) = 1e-15` against the `eps s` term in the
//!    denominator.
//! 2. Moments are kept per parameter tensor in the network's order. A parameter
//!    whose gradient is 0 keeps moments that decay and moves by 0.
//! 3. [`polyak_slices`] blends `target <- tau online + (1 - tau) target` in one
//!    fused pass per parameter.
//! 4. [`ScalarAdam`] is the same rule in f64 on one scalar (SAC's `log_alpha`).

use serde::{Deserialize, Serialize};

/// Adam's first and second moments of one parameter.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
struct Moments {
    m: Vec<f32>,
    v: Vec<f32>,
}

/// The largest first moment a checkpoint may hold: a running mean of gradients
/// this large would already have made the loss non-finite.
pub const MAX_FIRST_MOMENT: f32 = 1e10;
/// The largest second moment a checkpoint may hold (the square of
/// [`MAX_FIRST_MOMENT`]).
pub const MAX_SECOND_MOMENT: f32 = 1e20;
/// The most optimiser steps any run can take (a bound on forged step counts, far
/// past `MAX_RUN_STEPS` times any update-to-data ratio).
pub const MAX_OPTIMISER_STEPS: u64 = 1 << 40;

/// Adam's settings, step count and moments (see the module docs), as
/// [`SliceAdam`] checkpoints them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AdamState {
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

impl Default for AdamState {
    fn default() -> Self {
        SliceAdam::new(1e-8).cfg
    }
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

/// Adam on parameters held as plain slices (see the module docs).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct SliceAdam {
    /// Betas, epsilon, the step count and the moments.
    pub cfg: AdamState,
}

impl SliceAdam {
    /// Checks a state read from a file for parameters of lengths `lens` (in the order
    /// the steps run through them) against `like`, the fresh optimiser of the run's
    /// own config: the same betas and epsilon (a forged epsilon of 1.0, or a beta of 0,
    /// would change every later step), a step count of at most `max_t` that is 0
    /// exactly when there are no moments, and moments of one pair per parameter of
    /// its length, finite, of plausible size (|m| at most [`MAX_FIRST_MOMENT`], the
    /// second moment from 0 to [`MAX_SECOND_MOMENT`]). A forged moment of another
    /// length would otherwise be reset silently, a negative one give NaN steps.
    pub fn check(&self, what: &str, lens: &[usize], like: &SliceAdam, max_t: u64) -> Result<(), String> {
        let (a, want) = (&self.cfg, &like.cfg);
        let bad = |why: String| Err(format!("{what}: {why}"));
        if (a.beta_1, a.beta_2) != (want.beta_1, want.beta_2) {
            return bad(format!(
                "betas ({}, {}), the run's optimiser has ({}, {})",
                a.beta_1, a.beta_2, want.beta_1, want.beta_2
            ));
        }
        if a.epsilon != want.epsilon {
            return bad(format!("epsilon {}, the run's config gives {}", a.epsilon, want.epsilon));
        }
        if a.t > max_t {
            return bad(format!("step count {} past the {max_t} steps the run has taken at most", a.t));
        }
        if (a.t == 0) != a.moments.is_empty() {
            return bad(format!(
                "step count {} with {} moment pairs (moments exist exactly after a step)",
                a.t,
                a.moments.len()
            ));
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
            let m_ok = mo.m.iter().all(|x| x.is_finite() && x.abs() <= MAX_FIRST_MOMENT);
            let v_ok = mo.v.iter().all(|x| (0.0..=MAX_SECOND_MOMENT).contains(x));
            if !(m_ok && v_ok) {
                return bad(format!(
                    "moments of parameter {k}: non-finite, a negative second moment, or past the plausible sizes (|m| <= {MAX_FIRST_MOMENT:e}, v <= {MAX_SECOND_MOMENT:e})"
                ));
            }
        }
        Ok(())
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.cfg.t
    }

    /// Adam with betas (0.9, 0.999) and the given epsilon.
    pub fn new(epsilon: f32) -> Self {
        Self { cfg: AdamState { beta_1: 0.9, beta_2: 0.999, epsilon, t: 0, moments: Vec::new() } }
    }

    /// One step with learning rate `lr` of every parameter `params[k]` by `grads[k]`.
    pub fn step(&mut self, lr: f64, params: &mut [Vec<f32>], grads: &[Vec<f32>]) {
        self.step_groups(lr, &mut [(params, grads)]);
    }

    /// One step of several networks as one optimiser (the moments run through the
    /// groups in order).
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

/// Adam on one scalar (SAC's `log_alpha`), betas (0.9, 0.999), epsilon 1e-8.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct ScalarAdam {
    m: f64,
    v: f64,
    t: i32,
}

impl ScalarAdam {
    /// Checks a state read from a file: moments of plausible size (|m| at most
    /// [`MAX_FIRST_MOMENT`], the second from 0 to [`MAX_SECOND_MOMENT`]), both 0
    /// before the first step, and a step count from 0 to `max_t`.
    pub fn check(&self, what: &str, max_t: u64) -> Result<(), String> {
        let m_ok = self.m.is_finite() && self.m.abs() <= MAX_FIRST_MOMENT as f64;
        let v_ok = (0.0..=MAX_SECOND_MOMENT as f64).contains(&self.v);
        let t_ok = self.t >= 0 && self.t as u64 <= max_t && (self.t > 0 || (self.m == 0.0 && self.v == 0.0));
        if m_ok && v_ok && t_ok {
            Ok(())
        } else {
            Err(format!(
                "{what}: moments ({}, {}) at step {} must be of plausible size (|m| <= {MAX_FIRST_MOMENT:e}, 0 <= v <= {MAX_SECOND_MOMENT:e}), 0 before the first step, with at most {max_t} steps",
                self.m, self.v, self.t
            ))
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
