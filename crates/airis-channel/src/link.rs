//! Path loss and Rician fading of one IRS link (SU-IRS `g` or IRS-user `h_u`).
//!
//! Implementation details (model.md, "mmWave channel and IRS"):
//! 1. `Psi(d) = beta(D) + 10 n log10(d / D)` dB (paper Eq. 1, model.md Eq. C1).
//! 2. The link is scaled by the **amplitude** `a = 10^(-Psi / 20)` (the paper
//!    multiplies by Psi itself, a typo).
//! 3. Rician: `g = a (sqrt(k / (1 + k)) g_los + sqrt(1 / (1 + k)) g_nlos)`, with
//!    `g_nlos` i.i.d. CN(0, 1) per element, drawn fresh for each update from the
//!    caller's RNG (paper Eq. 2-3, model.md Eq. C2). Real and imaginary parts are
//!    N(0, 1/2).
//! 4. In [`Fading::LosOnly`] mode the link is `a g_los`: no draw, full LoS amplitude.
//! 5. Distances below the reference distance D are clamped to D: the far-field
//!    model does not hold there, and the clamp keeps the gain finite.
//! 6. The buffers are allocated once; an update allocates nothing.

use crate::array::{PhaseSlope, Upa};
use crate::config::{ChannelConfig, Fading};
use airis_geom::Point3;
use num_complex::Complex64;
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};

/// Path loss `Psi(d)` in dB at distance `d_m` metres (Eq. C1).
///
/// ```
/// let cfg = airis_channel::ChannelConfig::default();
/// assert!((airis_channel::pathloss_db(&cfg, 100.0) - 74.0).abs() < 1e-12);
/// ```
#[inline]
pub fn pathloss_db(cfg: &ChannelConfig, d_m: f64) -> f64 {
    let d = d_m.max(cfg.ref_distance_m);
    cfg.pathloss_ref_db + 10.0 * cfg.pathloss_exponent * (d / cfg.ref_distance_m).log10()
}

/// The amplitude factor `10^(-Psi(d) / 20)` of a link of `d_m` metres.
#[inline]
pub fn pathloss_amplitude(cfg: &ChannelConfig, d_m: f64) -> f64 {
    crate::units::loss_db_to_amplitude(pathloss_db(cfg, d_m))
}

/// One IRS link: its geometry, its LoS steering vector and its full channel vector.
#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    /// The LoS steering vector `g_los` (unit modulus per element).
    los: Vec<Complex64>,
    /// The channel vector including path loss and fading.
    full: Vec<Complex64>,
    /// Path-loss amplitude `a`.
    amplitude: f64,
    /// Link length, in metres.
    distance_m: f64,
    /// Phase slopes of `los`.
    slope: PhaseSlope,
}

impl Link {
    /// A link of `m` elements, zeroed until the first update.
    pub fn new(m: usize) -> Self {
        let z = Complex64::new(0.0, 0.0);
        Self { los: vec![z; m], full: vec![z; m], amplitude: 0.0, distance_m: 0.0, slope: PhaseSlope::default() }
    }

    /// Recomputes the link between the IRS at `irs` and the node at `node`, drawing
    /// the NLoS part from `rng` when `cfg.fading` is Rician.
    pub fn update<R: Rng + ?Sized>(
        &mut self,
        cfg: &ChannelConfig,
        upa: &Upa,
        irs: &Point3,
        node: &Point3,
        rng: &mut R,
    ) {
        self.update_los(cfg, upa, irs, node);
        if cfg.fading == Fading::Rician {
            let k = cfg.rician_k;
            let w_los = self.amplitude * (k / (1.0 + k)).sqrt();
            let w_nlos = self.amplitude * (1.0 / (1.0 + k)).sqrt() * std::f64::consts::FRAC_1_SQRT_2;
            for (f, l) in self.full.iter_mut().zip(&self.los) {
                let re: f64 = StandardNormal.sample(rng);
                let im: f64 = StandardNormal.sample(rng);
                *f = l * w_los + Complex64::new(re * w_nlos, im * w_nlos);
            }
        }
    }

    /// Recomputes the geometry and LoS part only; the full vector becomes `a g_los`.
    pub fn update_los(&mut self, cfg: &ChannelConfig, upa: &Upa, irs: &Point3, node: &Point3) {
        let v = node - irs;
        let d = v.norm();
        let u = if d > 0.0 { v / d } else { airis_geom::Vector3::new(1.0, 0.0, 0.0) };
        self.distance_m = d;
        self.amplitude = pathloss_amplitude(cfg, d);
        self.slope = upa.slope(&u);
        upa.steering(&u, &mut self.los);
        for (f, l) in self.full.iter_mut().zip(&self.los) {
            *f = l * self.amplitude;
        }
    }

    /// The LoS steering vector `g_los`.
    pub fn los(&self) -> &[Complex64] {
        &self.los
    }

    /// The channel vector (path loss and fading included).
    pub fn channel(&self) -> &[Complex64] {
        &self.full
    }

    /// Mutable access to the channel vector, for callers that bring their own CSI.
    pub fn channel_mut(&mut self) -> &mut [Complex64] {
        &mut self.full
    }

    /// Path-loss amplitude `a = 10^(-Psi/20)`.
    pub fn amplitude(&self) -> f64 {
        self.amplitude
    }

    /// Link length, in metres.
    pub fn distance_m(&self) -> f64 {
        self.distance_m
    }

    /// Phase slopes of the LoS steering vector.
    pub fn slope(&self) -> PhaseSlope {
        self.slope
    }

    /// Number of elements M.
    pub fn len(&self) -> usize {
        self.los.len()
    }

    /// Whether the link has no elements.
    pub fn is_empty(&self) -> bool {
        self.los.is_empty()
    }
}
