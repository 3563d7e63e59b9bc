//! IRS reflection: phase shifts as a type, and the strategies that set them.
//!
//! Implementation details (model.md, "Phase control"):
//! 1. `Theta = diag(exp(j omega_i))`, unit modulus, `omega_i` wrapped to `[-pi, pi)`.
//! 2. Geometric control from positions (paper Eq. 15, corrected):
//!    `omega_i = -(arg [g_los]_i + arg [h_los]_i)`. The steering phases are linear in
//!    the element indices (see [`crate::array`]), so `omega_i` is computed from the
//!    phase slopes without any `atan2`, and `exp(j omega_i) = conj([g_los]_i [h_los]_i)`.
//!    It makes every LoS term of the cascaded sum real and positive, so
//!    `|g_los^T Theta h_los| = M` (times the amplitudes): the M^2 power gain.
//!    The paper's sign and 1-based indices are a typo; this choice is the maximiser.
//! 3. CSI-optimal: `omega_i = -arg(g_i h_i)` on the full (faded) channel; it bounds
//!    every other choice from above.
//! 4. Random: `omega_i ~ U[-pi, pi)` from the caller's RNG. Zero: `omega_i = 0`.
//! 5. External: phases given from outside (the baselines learn them), wrapped.

use crate::error::ChannelError;
use crate::link::Link;
use num_complex::Complex64;
use rand::{Rng, RngExt};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Wraps an angle in radians to `[-pi, pi)`. Non-finite input gives NaN.
///
/// ```
/// use airis_channel::wrap_phase;
/// use std::f64::consts::PI;
/// assert_eq!(wrap_phase(PI), -PI);
/// assert!((wrap_phase(3.0 * PI + 0.5) - (-PI + 0.5)).abs() < 1e-12);
/// ```
#[inline]
pub fn wrap_phase(x: f64) -> f64 {
    let two_pi = 2.0 * PI;
    let mut r = x - two_pi * ((x + PI) / two_pi).floor();
    if r >= PI {
        r -= two_pi;
    }
    if r < -PI {
        r += two_pi;
    }
    r
}

/// How the IRS phases are chosen for a served user.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum PhaseControl {
    /// Closed-form geometric control from positions (paper Eq. 15, corrected).
    #[default]
    Geometric,
    /// CSI-optimal: aligns the full faded channel.
    CsiOptimal,
    /// Uniform random phases.
    Random,
    /// All phases 0.
    Zero,
    /// Keep the phases set from outside with [`PhaseShifts::set_angles`].
    External,
}

/// The IRS reflection `Theta = diag(exp(j omega))`: angles in `[-pi, pi)` and their
/// unit-modulus exponentials. It serialises as the list of angles in radians.
#[derive(Debug, Clone, PartialEq)]
pub struct PhaseShifts {
    angles: Vec<f64>,
    unit: Vec<Complex64>,
}

impl Serialize for PhaseShifts {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.angles.serialize(s)
    }
}

impl PhaseShifts {
    /// `m` phases, all zero.
    pub fn zeros(m: usize) -> Self {
        Self { angles: vec![0.0; m], unit: vec![Complex64::new(1.0, 0.0); m] }
    }

    /// Number of elements M.
    pub fn len(&self) -> usize {
        self.angles.len()
    }

    /// Whether there are no elements.
    pub fn is_empty(&self) -> bool {
        self.angles.is_empty()
    }

    /// The angles `omega_i` in radians, each in `[-pi, pi)`.
    pub fn angles(&self) -> &[f64] {
        &self.angles
    }

    /// The diagonal `exp(j omega_i)` (unit modulus).
    pub fn unit(&self) -> &[Complex64] {
        &self.unit
    }

    /// Sets the phases from angles in radians (wrapped to `[-pi, pi)`). The length
    /// must be M and every angle finite.
    pub fn set_angles(&mut self, angles: &[f64]) -> Result<(), ChannelError> {
        if angles.len() != self.len() {
            return Err(ChannelError::Length { field: "phases", got: angles.len(), expected: self.len() });
        }
        if let Some(&bad) = angles.iter().find(|a| !a.is_finite()) {
            return Err(ChannelError::InvalidValue { field: "phases", value: bad, allowed: "finite (radians)" });
        }
        for ((w, u), &a) in self.angles.iter_mut().zip(self.unit.iter_mut()).zip(angles) {
            *w = wrap_phase(a);
            *u = Complex64::from_polar(1.0, *w);
        }
        Ok(())
    }

    /// Sets the phases from an iterator of finite angles in radians (wrapped to
    /// `[-pi, pi)`), without allocating. Extra items are ignored; missing ones
    /// leave their elements unchanged. Use [`PhaseShifts::set_angles`] to have the
    /// length and finiteness checked.
    pub fn set_angles_iter(&mut self, angles: impl IntoIterator<Item = f64>) {
        for ((w, u), a) in self.angles.iter_mut().zip(self.unit.iter_mut()).zip(angles) {
            *w = wrap_phase(a);
            *u = Complex64::from_polar(1.0, *w);
        }
    }

    /// Copies `other`'s phases into `self` without allocating (the lengths must
    /// match; extra elements of either are left alone).
    pub fn copy_from(&mut self, other: &PhaseShifts) {
        let n = self.len().min(other.len());
        self.angles[..n].copy_from_slice(&other.angles[..n]);
        self.unit[..n].copy_from_slice(&other.unit[..n]);
    }

    /// All phases zero.
    pub fn set_zero(&mut self) {
        self.angles.fill(0.0);
        self.unit.fill(Complex64::new(1.0, 0.0));
    }

    /// Uniform random phases from `rng`.
    pub fn set_random<R: Rng + ?Sized>(&mut self, rng: &mut R) {
        for (w, u) in self.angles.iter_mut().zip(self.unit.iter_mut()) {
            *w = rng.random_range(-PI..PI);
            *u = Complex64::from_polar(1.0, *w);
        }
    }

    /// Geometric control from the LoS parts of `g` (SU-IRS) and `h` (IRS-user), with
    /// `cols` = M_c (see the module docs).
    pub fn set_geometric(&mut self, g: &Link, h: &Link, cols: usize) {
        let (sg, sh) = (g.slope(), h.slope());
        let (alpha, beta) = (sg.alpha + sh.alpha, sg.beta + sh.beta);
        for (i, ((w, u), (gl, hl))) in
            self.angles.iter_mut().zip(self.unit.iter_mut()).zip(g.los().iter().zip(h.los())).enumerate()
        {
            let (m_r, m_c) = (i / cols, i % cols);
            *w = wrap_phase(-(alpha * m_c as f64 + beta * m_r as f64));
            *u = (gl * hl).conj();
        }
    }

    /// CSI-optimal phases `omega_i = -arg(g_i h_i)` on the full channels.
    pub fn set_csi_optimal(&mut self, g: &Link, h: &Link) {
        for ((w, u), (gi, hi)) in
            self.angles.iter_mut().zip(self.unit.iter_mut()).zip(g.channel().iter().zip(h.channel()))
        {
            let p = gi * hi;
            *w = wrap_phase(-p.arg());
            *u = Complex64::from_polar(1.0, *w);
        }
    }

    /// Applies `control` for the user link `h` (External leaves the phases as set).
    pub fn apply<R: Rng + ?Sized>(&mut self, control: PhaseControl, g: &Link, h: &Link, cols: usize, rng: &mut R) {
        match control {
            PhaseControl::Geometric => self.set_geometric(g, h, cols),
            PhaseControl::CsiOptimal => self.set_csi_optimal(g, h),
            PhaseControl::Random => self.set_random(rng),
            PhaseControl::Zero => self.set_zero(),
            PhaseControl::External => {}
        }
    }
}
