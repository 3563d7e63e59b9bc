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
//! 6. On built hardware ([`crate::IrsHardware`], [`PhaseShifts::apply_on`]): the
//!    geometric and CSI-optimal controls align an estimate of the per-element cascade
//!    (`[g_los]_i [h_los]_i` or `g_i h_i`) drawn with the configured error, every phase
//!    is rounded to the surface's levels, and each diagonal entry is
//!    `beta(omega_i) exp(j omega_i)` (see [`crate::hardware`]). On the ideal surface
//!    `apply_on` is [`PhaseShifts::apply`] exactly.

use crate::error::ChannelError;
use crate::hardware::{IrsHardware, perturb_estimate, refine_for_amplitude};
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

/// The IRS reflection `Theta = diag(beta(omega) exp(j omega))`: angles in `[-pi, pi)`
/// and the diagonal's entries (unit modulus on the ideal surface). It serialises as
/// the list of angles in radians; two are equal when their angles and entries are.
#[derive(Debug, Clone)]
pub struct PhaseShifts {
    angles: Vec<f64>,
    unit: Vec<Complex64>,
    /// The channel estimate that built hardware aligns (sized on first use).
    estimate: Vec<Complex64>,
}

impl PartialEq for PhaseShifts {
    fn eq(&self, other: &Self) -> bool {
        self.angles == other.angles && self.unit == other.unit
    }
}

impl Serialize for PhaseShifts {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.angles.serialize(s)
    }
}

impl PhaseShifts {
    /// `m` phases, all zero.
    pub fn zeros(m: usize) -> Self {
        Self { angles: vec![0.0; m], unit: vec![Complex64::new(1.0, 0.0); m], estimate: Vec::new() }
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

    /// The diagonal `beta(omega_i) exp(j omega_i)` (unit modulus on the ideal surface).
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

    /// Realises the angles on `hw`: rounds each to the surface's levels and sets each
    /// entry to `beta(omega_i) exp(j omega_i)`; nothing on a continuous lossless
    /// surface.
    pub fn realise(&mut self, hw: &IrsHardware) {
        if hw.bits == 0 && hw.reflection.is_ideal() {
            return;
        }
        for (w, u) in self.angles.iter_mut().zip(self.unit.iter_mut()) {
            *w = hw.quantise(*w);
            *u = hw.reflection.coefficient(*w);
        }
    }

    /// Applies `control` on the hardware `hw` (module docs, item 6), drawing the
    /// channel-estimate errors from `csi_rng` (only when `hw.csi_error_variance > 0`)
    /// and random phases from `rng`. Allocates only on its first aligned call.
    ///
    /// ```
    /// use airis_channel::{ChannelConfig, ChannelModel, Fading, IrsHardware, PhaseControl, quantisation_power_factor};
    /// use airis_geom::Point3;
    /// use rand::SeedableRng;
    /// let model = ChannelModel::new(ChannelConfig { fading: Fading::LosOnly, ..Default::default() })?;
    /// let (irs, su, user) = (Point3::new(305.0, 205.0, 100.0), Point3::new(-200.0, 0.0, 25.0), Point3::new(300.0, 190.0, 0.0));
    /// let (mut g, mut h) = (model.link(), model.link());
    /// g.update_los(model.config(), model.upa(), &irs, &su);
    /// h.update_los(model.config(), model.upa(), &irs, &user);
    /// let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
    /// let (mut ideal, mut one_bit) = (model.phases(), model.phases());
    /// ideal.apply(PhaseControl::Geometric, &g, &h, 10, &mut rng);
    /// let hw = IrsHardware { bits: 1, ..Default::default() };
    /// let mut csi = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    /// one_bit.apply_on(PhaseControl::Geometric, &g, &h, 10, &hw, &mut rng, &mut csi);
    /// assert!(one_bit.angles().iter().all(|&w| w == 0.0 || w == -std::f64::consts::PI));
    /// let loss = model.snr(&g, &one_bit, &h) / model.snr(&g, &ideal, &h);
    /// // Near the asymptotic (sinc(pi / 2))^2 = 0.405, never below cos^2(pi / 2) = 0.
    /// assert!((loss - quantisation_power_factor(1)).abs() < 0.1, "{loss}");
    /// # Ok::<(), airis_channel::ChannelError>(())
    /// ```
    #[allow(clippy::too_many_arguments)]
    pub fn apply_on<R: Rng + ?Sized, C: Rng + ?Sized>(
        &mut self,
        control: PhaseControl,
        g: &Link,
        h: &Link,
        cols: usize,
        hw: &IrsHardware,
        rng: &mut R,
        csi_rng: &mut C,
    ) {
        if !self.align_on(control, g, h, cols, hw, csi_rng) {
            self.apply(control, g, h, cols, rng);
            self.realise(hw);
        }
    }

    /// The aligning controls (geometric and CSI-optimal) on the hardware `hw` (module
    /// docs, item 6), estimate errors from `csi_rng`; returns false, changing nothing,
    /// for the other controls. On the ideal surface it is [`PhaseShifts::apply`].
    pub fn align_on<C: Rng + ?Sized>(
        &mut self,
        control: PhaseControl,
        g: &Link,
        h: &Link,
        cols: usize,
        hw: &IrsHardware,
        csi_rng: &mut C,
    ) -> bool {
        let (a, b) = match control {
            PhaseControl::Geometric if hw.is_ideal() => {
                self.set_geometric(g, h, cols);
                return true;
            }
            PhaseControl::CsiOptimal if hw.is_ideal() => {
                self.set_csi_optimal(g, h);
                return true;
            }
            PhaseControl::Geometric => (g.los(), h.los()),
            PhaseControl::CsiOptimal => (g.channel(), h.channel()),
            PhaseControl::Random | PhaseControl::Zero | PhaseControl::External => return false,
        };
        self.estimate.clear();
        self.estimate.extend(a.iter().zip(b).map(|(x, y)| x * y));
        perturb_estimate(&mut self.estimate, hw.csi_error_variance, csi_rng);
        for (w, c) in self.angles.iter_mut().zip(&self.estimate) {
            *w = hw.quantise(-c.arg());
        }
        if hw.amplitude_aware {
            refine_for_amplitude(hw, &self.estimate, &mut self.angles);
        }
        for (w, u) in self.angles.iter().zip(self.unit.iter_mut()) {
            *u = hw.reflection.coefficient(*w);
        }
        true
    }
}
