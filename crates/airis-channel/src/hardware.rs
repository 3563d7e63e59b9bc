//! The IRS as built: discrete phase shifts, a phase-dependent reflection amplitude and
//! phases set from imperfect channel knowledge (`[channel.irs]`). The defaults are the
//! ideal surface of the paper (continuous, lossless, perfect knowledge), and an ideal
//! config is not serialised, so every run's identity and golden log stay as they were.
//!
//! Implementation details (docs/model.md, "The IRS as built"):
//! 1. **Discrete phases** (`bits = b`, 0 for continuous): the `L = 2^b` levels are
//!    `2 pi k / L`, wrapped to `[-pi, pi)`. Every phase the control sets (and every
//!    learned phase) is rounded to the nearest level. For uniform quantisation the
//!    phase error is uniform on `[-pi / L, pi / L]` as M grows, so the received power
//!    falls by `(sinc(pi / L))^2` with `sinc(x) = sin(x) / x`
//!    ([`quantisation_power_factor`]; Wu and Zhang, IEEE Trans. Commun. 2020, and
//!    Zhang et al., "Reconfigurable intelligent surfaces with discrete phase shifts",
//!    2020): 0.405 (-3.9 dB) at 1 bit, 0.811 (-0.91 dB) at 2, 0.950 (-0.22 dB) at 3.
//!    Each term keeps at least `cos(pi / L)` of its modulus on the aligned axis, so the
//!    power never falls below `cos^2(pi / L)` of the continuous one.
//! 2. **Phase-dependent amplitude** (Abeywickrama, Zhang, Wu and Yuen, "Intelligent
//!    reflecting surface: practical phase shift model and beamforming optimization",
//!    IEEE Trans. Commun. 68(9), 2020, Eq. 5): element `i` reflects
//!    `beta(theta_i) exp(j theta_i)` with
//!    `beta(theta) = (1 - beta_min) ((sin(theta - phi) + 1) / 2)^alpha + beta_min`.
//!    Their fitted circuit gives `beta_min = 0.2`, `phi = 0.43 pi`, `alpha = 1.6`,
//!    the defaults of `model = "practical"`. Phase control keeps its closed form (the
//!    phases that align the terms); the power it gets is `|sum_i beta(theta_i) |c_i||^2`,
//!    its loss against the ideal surface is that of the amplitudes the aligned phases
//!    happen to have. With `amplitude_aware = true` the phases are then refined by
//!    element-wise coordinate ascent on `|sum_i beta(theta_i) exp(j theta_i) c_i|`
//!    (the single-user alternating optimisation of the same paper, Section IV): each
//!    element in turn takes the best of the `L` levels (or of a 512-point grid when
//!    continuous) with the others fixed, until a sweep gains nothing; it never ends
//!    below the (quantised) closed form it starts from.
//! 3. **Imperfect channel knowledge** (`csi_error_variance = s`): the control aligns
//!    an estimate `c^_i = c_i + e_i` of the per-element cascaded channel it uses (the
//!    LoS product `[g_los]_i [h_los]_i` for geometric control, the full `g_i h_i` for
//!    CSI-optimal), with `e_i ~ CN(0, s P_c)` i.i.d. and `P_c = (1 / M) sum_i |c_i|^2`
//!    the mean element power (so `s` is the normalised error variance, the inverse of
//!    the estimate's per-element SNR). The errors come from their own seeded stream;
//!    the rate is computed on the true channel. For unit-modulus terms the phase error
//!    `delta = arg(1 + e / c)` has `rho = E[cos delta] = (sqrt(pi K) / 2) exp(-K / 2)
//!    (I_0(K / 2) + I_1(K / 2))` with `K = 1 / s` (the mean phasor of a Rician
//!    variable), and the expected power is `M^2 (rho^2 + (1 - rho^2) / M)` of the
//!    aligned `M^2` ([`csi_power_factor`]). `s = 0` draws nothing and is today's model
//!    bit for bit. Random, zero and external (learned) phases use no channel knowledge.
//! 4. The order: estimate, align, quantise, (refine over the levels), apply the amplitude.

use crate::error::ChannelError;
use num_complex::Complex64;
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// The most phase bits `b` (256 levels).
pub const MAX_BITS: u32 = 8;

/// The largest normalised CSI error variance (an estimate 20 dB below its error).
pub const MAX_CSI_ERROR_VARIANCE: f64 = 100.0;

/// The largest exponent `alpha` of the practical amplitude model.
pub const MAX_ALPHA: f64 = 100.0;

/// Grid points per period of the amplitude-aware refinement with continuous phases.
pub const REFINE_GRID: usize = 512;

/// The IRS hardware (`[channel.irs]`): phase resolution, reflection amplitude and
/// channel knowledge. The default is the ideal surface.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct IrsHardware {
    /// Phase resolution b, in bits: `2^b` levels; 0 (the default) for continuous
    /// phases. At most [`MAX_BITS`].
    #[serde(skip_serializing_if = "is_zero_u32")]
    pub bits: u32,
    /// The reflection amplitude model (default ideal: unit amplitude).
    #[serde(skip_serializing_if = "Reflection::is_ideal")]
    pub reflection: Reflection,
    /// The normalised variance of the per-element channel estimate's error, a ratio
    /// (module docs, item 3); 0 (the default) for perfect knowledge. At most
    /// [`MAX_CSI_ERROR_VARIANCE`].
    #[serde(skip_serializing_if = "is_zero_f64")]
    pub csi_error_variance: f64,
    /// Refine the closed-form phases for the practical amplitude (module docs, item 2;
    /// default false). Allowed only with `reflection.model = "practical"`.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub amplitude_aware: bool,
}

fn is_zero_u32(v: &u32) -> bool {
    *v == 0
}

fn is_zero_f64(v: &f64) -> bool {
    *v == 0.0
}

/// How the reflection amplitude depends on the phase.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(tag = "model", rename_all = "snake_case", deny_unknown_fields)]
pub enum Reflection {
    /// Lossless: unit amplitude at every phase (the paper's).
    #[default]
    Ideal,
    /// Abeywickrama et al. 2020, Eq. 5 (module docs, item 2).
    Practical {
        /// The least amplitude `beta_min`, in [0, 1] (default 0.2).
        #[serde(default = "default_beta_min")]
        beta_min: f64,
        /// The horizontal offset `phi` of the curve, in radians, in [0, 2 pi]
        /// (default 0.43 pi).
        #[serde(default = "default_phi")]
        phi_rad: f64,
        /// The steepness `alpha`, at least 0 and at most [`MAX_ALPHA`] (default 1.6).
        #[serde(default = "default_alpha")]
        alpha: f64,
    },
}

fn default_beta_min() -> f64 {
    0.2
}

fn default_phi() -> f64 {
    0.43 * PI
}

fn default_alpha() -> f64 {
    1.6
}

impl Reflection {
    /// The practical model with Abeywickrama et al.'s fitted parameters.
    pub fn practical() -> Self {
        Self::Practical { beta_min: default_beta_min(), phi_rad: default_phi(), alpha: default_alpha() }
    }

    /// Whether this is the lossless model (the default, not serialised).
    pub fn is_ideal(&self) -> bool {
        *self == Self::Ideal
    }

    /// The amplitude `beta(theta)` (a ratio in [0, 1]) at the phase `theta` in radians.
    ///
    /// ```
    /// use airis_channel::Reflection;
    /// let r = Reflection::practical();
    /// // Least (0.2) where sin(theta - phi) = -1, full (1) where it is +1.
    /// let phi = 0.43 * std::f64::consts::PI;
    /// assert!((r.amplitude(phi - std::f64::consts::FRAC_PI_2) - 0.2).abs() < 1e-12);
    /// assert!((r.amplitude(phi + std::f64::consts::FRAC_PI_2) - 1.0).abs() < 1e-12);
    /// assert_eq!(Reflection::Ideal.amplitude(0.3), 1.0);
    /// ```
    #[inline]
    pub fn amplitude(&self, theta: f64) -> f64 {
        match *self {
            Self::Ideal => 1.0,
            Self::Practical { beta_min, phi_rad, alpha } => {
                (1.0 - beta_min) * ((((theta - phi_rad).sin() + 1.0) * 0.5).powf(alpha)) + beta_min
            }
        }
    }

    /// The reflection coefficient `beta(theta) exp(j theta)`.
    #[inline]
    pub fn coefficient(&self, theta: f64) -> Complex64 {
        Complex64::from_polar(self.amplitude(theta), theta)
    }

    /// The mean amplitude and mean squared amplitude over a uniform phase (1 and 1
    /// when ideal), by the 4096-point midpoint rule (the curve is smooth and periodic,
    /// so the rule is exact to rounding for moderate `alpha`).
    pub fn moments(&self) -> (f64, f64) {
        if self.is_ideal() {
            return (1.0, 1.0);
        }
        let n = 4096;
        let (mut m1, mut m2) = (0.0, 0.0);
        for k in 0..n {
            let b = self.amplitude(-PI + 2.0 * PI * (k as f64 + 0.5) / n as f64);
            m1 += b;
            m2 += b * b;
        }
        (m1 / n as f64, m2 / n as f64)
    }

    fn validate(&self) -> Result<(), ChannelError> {
        if let Self::Practical { beta_min, phi_rad, alpha } = *self {
            airis_validate::unit_interval("irs.reflection.beta_min", beta_min)?;
            if !(phi_rad.is_finite() && (0.0..=2.0 * PI).contains(&phi_rad)) {
                return Err(ChannelError::InvalidValue {
                    field: "irs.reflection.phi_rad",
                    value: phi_rad,
                    allowed: "in [0, 2 pi] radians",
                });
            }
            if !(alpha.is_finite() && (0.0..=MAX_ALPHA).contains(&alpha)) {
                return Err(ChannelError::InvalidValue {
                    field: "irs.reflection.alpha",
                    value: alpha,
                    allowed: "in [0, 100]",
                });
            }
        }
        Ok(())
    }
}

impl IrsHardware {
    /// Whether this is the paper's ideal surface (continuous, lossless, perfect CSI).
    pub fn is_ideal(&self) -> bool {
        *self == Self::default()
    }

    /// The number of phase levels `2^b`, or 0 for continuous phases.
    pub fn levels(&self) -> u32 {
        if self.bits == 0 { 0 } else { 1 << self.bits.min(MAX_BITS) }
    }

    /// Checks every field; the error names it and what is allowed.
    pub fn validate(&self) -> Result<(), ChannelError> {
        if self.bits > MAX_BITS {
            return Err(ChannelError::InvalidValue {
                field: "irs.bits",
                value: self.bits as f64,
                allowed: "0 (continuous) to 8 bits",
            });
        }
        self.reflection.validate()?;
        let s = self.csi_error_variance;
        if !(s.is_finite() && (0.0..=MAX_CSI_ERROR_VARIANCE).contains(&s)) {
            return Err(ChannelError::InvalidValue {
                field: "irs.csi_error_variance",
                value: s,
                allowed: "in [0, 100] (a normalised variance; 0 for perfect knowledge)",
            });
        }
        if self.amplitude_aware && self.reflection.is_ideal() {
            return Err(ChannelError::InvalidValue {
                field: "irs.amplitude_aware",
                value: 1.0,
                allowed: "false unless reflection.model = \"practical\"",
            });
        }
        Ok(())
    }

    /// The nearest of the `2^b` levels to `theta` (radians), wrapped to `[-pi, pi)`;
    /// `theta` itself, wrapped, when continuous.
    ///
    /// ```
    /// use airis_channel::IrsHardware;
    /// let two = IrsHardware { bits: 2, ..Default::default() };
    /// assert_eq!(two.quantise(0.9), std::f64::consts::FRAC_PI_2);
    /// assert_eq!(two.quantise(0.7), 0.0);
    /// assert_eq!(two.quantise(3.0), -std::f64::consts::PI);
    /// assert_eq!(IrsHardware::default().quantise(0.7), 0.7);
    /// ```
    #[inline]
    pub fn quantise(&self, theta: f64) -> f64 {
        let l = self.levels();
        if l == 0 {
            return crate::wrap_phase(theta);
        }
        let step = 2.0 * PI / l as f64;
        crate::wrap_phase((theta / step).round() * step)
    }

    /// The power factor `E|c|^2 / E|c_ideal|^2` of a LoS cascade of `m` elements
    /// whose phases align it, under this hardware's expected losses (for the mean-gain
    /// model of the planners): the coherent amplitude `mu = sinc(pi / L) rho beta_1`
    /// and the second moment `beta_2`, with `beta_1`, `beta_2` the amplitude's moments
    /// over a uniform phase ([`Reflection::moments`]), give
    /// `(m^2 mu^2 + m (beta_2 - mu^2)) / m^2` for the LoS part and `beta_2` for the
    /// scattered parts. Returned as `(mu^2, beta_2)`.
    pub fn expected_factors(&self) -> (f64, f64) {
        let (b1, b2) = self.reflection.moments();
        let q = if self.bits == 0 { 1.0 } else { quantisation_power_factor(self.bits).sqrt() };
        let rho = csi_coherence(self.csi_error_variance);
        let mu = q * rho * b1;
        (mu * mu, b2)
    }
}

/// `(sinc(pi / 2^b))^2`, the asymptotic received-power factor of `b`-bit uniform
/// phase quantisation (module docs, item 1); 1 for `b = 0` (continuous).
///
/// ```
/// use airis_channel::quantisation_power_factor;
/// assert!((quantisation_power_factor(1) - 4.0 / std::f64::consts::PI.powi(2)).abs() < 1e-15);
/// assert!((10.0 * quantisation_power_factor(2).log10() + 0.912).abs() < 1e-3);
/// assert_eq!(quantisation_power_factor(0), 1.0);
/// ```
pub fn quantisation_power_factor(bits: u32) -> f64 {
    if bits == 0 {
        return 1.0;
    }
    let x = PI / f64::from(1u32 << bits.min(MAX_BITS));
    let s = x.sin() / x;
    s * s
}

/// `e^{-x} I_nu(x)` for `nu` in {0, 1} and `x >= 0`: the power series up to
/// `x = 50`, Hankel's asymptotic series (8 terms) beyond.
fn scaled_bessel_i(nu: u32, x: f64) -> f64 {
    if x <= 50.0 {
        let h = 0.5 * x;
        let mut term = if nu == 0 { 1.0 } else { h };
        let mut sum = term;
        let mut k = 1.0;
        while k < 400.0 {
            term *= h * h / (k * (k + f64::from(nu)));
            sum += term;
            if term < sum * 1e-17 {
                break;
            }
            k += 1.0;
        }
        sum * (-x).exp()
    } else {
        let mu = 4.0 * f64::from(nu * nu);
        let mut term = 1.0;
        let mut sum = 1.0;
        for k in 1..=8 {
            let kf = f64::from(k);
            term *= -(mu - (2.0 * kf - 1.0).powi(2)) / (kf * 8.0 * x);
            sum += term;
        }
        sum / (2.0 * PI * x).sqrt()
    }
}

/// `rho = E[cos delta]`, the mean phasor of the phase error of a unit-modulus term
/// estimated with normalised error variance `s` (module docs, item 3); 1 at `s = 0`.
///
/// ```
/// use airis_channel::csi_coherence;
/// assert_eq!(csi_coherence(0.0), 1.0);
/// // Small errors: rho ~ 1 - s / 4.
/// assert!((csi_coherence(1e-3) - (1.0 - 1e-3 / 4.0)).abs() < 1e-6);
/// // A pure-noise estimate (s -> inf): rho -> sqrt(pi / (4 s)).
/// assert!((csi_coherence(100.0) / (std::f64::consts::PI / 400.0).sqrt() - 1.0).abs() < 0.01);
/// ```
pub fn csi_coherence(s: f64) -> f64 {
    if s <= 0.0 {
        return 1.0;
    }
    let k = 1.0 / s;
    let h = 0.5 * k;
    0.5 * (PI * k).sqrt() * (scaled_bessel_i(0, h) + scaled_bessel_i(1, h))
}

/// The expected power of `m` unit-modulus terms aligned from estimates with
/// normalised error variance `s`, over that of perfect alignment:
/// `rho^2 + (1 - rho^2) / m` (module docs, item 3).
pub fn csi_power_factor(s: f64, m: usize) -> f64 {
    let r = csi_coherence(s);
    r * r + (1.0 - r * r) / m.max(1) as f64
}

/// Adds the estimation error of normalised variance `s` to the per-element cascaded
/// channel `c` in place (module docs, item 3), drawing `2 M` normals from `rng`.
pub fn perturb_estimate<R: Rng + ?Sized>(c: &mut [Complex64], s: f64, rng: &mut R) {
    if s <= 0.0 || c.is_empty() {
        return;
    }
    let p = c.iter().map(|z| z.norm_sqr()).sum::<f64>() / c.len() as f64;
    let sd = (0.5 * s * p).sqrt();
    for z in c.iter_mut() {
        let re: f64 = StandardNormal.sample(rng);
        let im: f64 = StandardNormal.sample(rng);
        *z += Complex64::new(re * sd, im * sd);
    }
}

/// Refines `angles` (radians, aligned to `c` on entry) for the practical amplitude
/// (module docs, item 2), in two stages. First the common phase: the gain
/// `|sum_i beta(theta_i) exp(j theta_i) c_i|` does not change when every term turns
/// by the same angle, so the aligned phases `psi - arg(c_i)` are tried for 64
/// offsets `psi` (each rounded to the levels) and the best kept, which moves the
/// elements towards the high-amplitude part of the curve (Abeywickrama et al.,
/// Section IV). Then element-wise coordinate ascent over the hardware's levels (or a
/// [`REFINE_GRID`]-point grid when continuous), at most 20 sweeps. The result is never
/// worse than the start.
pub fn refine_for_amplitude(hw: &IrsHardware, c: &[Complex64], angles: &mut [f64]) {
    let r = hw.reflection;
    let gain = |f: &dyn Fn(usize, Complex64) -> f64| -> Complex64 {
        c.iter().enumerate().map(|(i, ci)| r.coefficient(f(i, *ci)) * ci).sum()
    };
    let mut best_psi = None;
    let mut best = gain(&|i, _| angles[i]).norm_sqr();
    for k in 0..64 {
        let psi = 2.0 * PI * k as f64 / 64.0;
        let v = gain(&|_, ci| hw.quantise(psi - ci.arg())).norm_sqr();
        if v > best {
            (best, best_psi) = (v, Some(psi));
        }
    }
    if let Some(psi) = best_psi {
        for (a, ci) in angles.iter_mut().zip(c) {
            *a = hw.quantise(psi - ci.arg());
        }
    }
    let l = hw.levels();
    let n = if l == 0 { REFINE_GRID } else { l as usize };
    let cand = |k: usize| crate::wrap_phase(-PI + 2.0 * PI * k as f64 / n as f64);
    let mut total = gain(&|i, _| angles[i]);
    for _ in 0..20 {
        let before = total.norm_sqr();
        for (ci, a) in c.iter().zip(angles.iter_mut()) {
            let rest = total - r.coefficient(*a) * ci;
            let (mut pick, mut pick_v) = (*a, (rest + r.coefficient(*a) * ci).norm_sqr());
            for k in 0..n {
                let t = cand(k);
                let v = (rest + r.coefficient(t) * ci).norm_sqr();
                if v > pick_v {
                    (pick, pick_v) = (t, v);
                }
            }
            *a = pick;
            total = rest + r.coefficient(pick) * ci;
        }
        if total.norm_sqr() <= before * (1.0 + 1e-12) {
            break;
        }
    }
}
