//! One IRS link (SU-IRS `g` or IRS-user `h_u`): its geometry, its LoS steering
//! vector, and its channel vector under the configured path-loss and fading models.
//!
//! Implementation details (model.md, "mmWave channel and IRS"):
//! 1. The hop's line-of-sight state comes from the caller (airis-geom's answer).
//!    The path-loss model ([`crate::PathLoss`]) says whether the hop exists and its
//!    loss `PL` in dB; a hop that does not exist has a zero channel and
//!    [`Link::exists`] false, and draws nothing.
//! 2. The link is scaled by the **amplitude** `a = 10^(-PL / 20)` (the paper
//!    multiplies by Psi itself, a typo).
//! 3. The fading model ([`crate::Fading`]) gives the weights of the LoS steering
//!    vector and of a fresh CN(0, 1) draw per element (paper Eq. 2-3, model.md
//!    Eq. C2): `g = a (w_los g_los + w_nlos g_nlos)`, or `a g_los` with no draw.
//! 4. The buffers are allocated once; an update allocates nothing.

use crate::array::{PhaseSlope, Upa};
use crate::config::ChannelConfig;
use airis_geom::Point3;
use num_complex::Complex64;
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};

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
    /// Whether the hop exists (a path-loss model may rule a blocked hop out).
    exists: bool,
    /// A stateful fading model's last scattered term per element, as its real and
    /// imaginary parts, each N(0, 1) ([`crate::Fading::GaussMarkov`]); meaningful
    /// while `scatter_live`.
    scatter: Vec<Complex64>,
    /// Whether `scatter` continues from the last slot.
    scatter_live: bool,
}

impl Link {
    /// A link of `m` elements, zeroed until the first update.
    pub fn new(m: usize) -> Self {
        let z = Complex64::new(0.0, 0.0);
        Self {
            los: vec![z; m],
            full: vec![z; m],
            amplitude: 0.0,
            distance_m: 0.0,
            slope: PhaseSlope::default(),
            exists: false,
            scatter: vec![z; m],
            scatter_live: false,
        }
    }

    /// Recomputes the link between the IRS at `irs` and the node at `node`, whose
    /// line of sight is `los`, drawing the fading from `rng` as `cfg.fading` says.
    pub fn update<R: Rng + ?Sized>(
        &mut self,
        cfg: &ChannelConfig,
        upa: &Upa,
        irs: &Point3,
        node: &Point3,
        los: bool,
        rng: &mut R,
    ) {
        if !self.update_geometry(cfg, upa, irs, node, los) {
            return;
        }
        if let Some((wl, wn)) = cfg.fading.weights(los) {
            let w_los = self.amplitude * wl;
            if cfg.fading.has_state() {
                self.update_correlated(cfg.fading.correlation(), w_los, self.amplitude * wn, rng);
                return;
            }
            let w_nlos = self.amplitude * wn * std::f64::consts::FRAC_1_SQRT_2;
            for (f, l) in self.full.iter_mut().zip(&self.los) {
                let re: f64 = StandardNormal.sample(rng);
                let im: f64 = StandardNormal.sample(rng);
                *f = l * w_los + Complex64::new(re * w_nlos, im * w_nlos);
            }
        }
    }

    /// Recomputes the geometry, the path loss and the deterministic channel `a g_los`
    /// of a hop with line of sight `los`, drawing nothing; returns whether the hop
    /// exists (if not, the link is marked absent).
    pub fn update_geometry(&mut self, cfg: &ChannelConfig, upa: &Upa, irs: &Point3, node: &Point3, los: bool) -> bool {
        let v = node - irs;
        let hop = crate::pathloss::Hop::between(irs, node);
        let d = hop.d3_m;
        let Some(loss_db) = cfg.pathloss.loss_db(&hop, los, cfg.carrier_hz) else {
            self.mark_absent();
            return false;
        };
        let u = if d > 0.0 { v / d } else { airis_geom::Vector3::new(1.0, 0.0, 0.0) };
        self.distance_m = d;
        self.amplitude = crate::units::loss_db_to_amplitude(loss_db);
        self.slope = upa.slope(&u);
        self.exists = true;
        upa.steering(&u, &mut self.los);
        for (f, l) in self.full.iter_mut().zip(&self.los) {
            *f = l * self.amplitude;
        }
        true
    }

    /// The channel with a Gauss-Markov scattered term (`crate::fading`, item 3). The
    /// state `z` holds the term's real and imaginary parts, each N(0, 1) (the term is
    /// `z / sqrt 2`): `z = rho z + sqrt(1 - rho^2) (re, im)`, or `z = (re, im)` afresh,
    /// and `full = w_los g_los + w_nlos z / sqrt 2`, written as Rician's update so
    /// that a fresh step is Rician's bit for bit.
    fn update_correlated<R: Rng + ?Sized>(&mut self, rho: f64, w_los: f64, w_nlos: f64, rng: &mut R) {
        let (keep, fresh) = if self.scatter_live { (rho, (1.0 - rho * rho).sqrt()) } else { (0.0, 1.0) };
        let w = w_nlos * std::f64::consts::FRAC_1_SQRT_2;
        for ((f, l), z) in self.full.iter_mut().zip(&self.los).zip(self.scatter.iter_mut()) {
            let re: f64 = StandardNormal.sample(rng);
            let im: f64 = StandardNormal.sample(rng);
            *z = Complex64::new(z.re * keep + re * fresh, z.im * keep + im * fresh);
            *f = l * w_los + Complex64::new(z.re * w, z.im * w);
        }
        self.scatter_live = true;
    }

    /// Starts the fading afresh at the next update (an episode's start).
    pub fn reset_fading(&mut self) {
        self.scatter_live = false;
    }

    /// The stateful fading's scattered term, `(re, im)` per element (each N(0, 1)),
    /// or `None` when the next update starts afresh: what a snapshot must carry.
    pub fn fading_state(&self) -> Option<Vec<[f64; 2]>> {
        self.scatter_live.then(|| self.scatter.iter().map(|c| [c.re, c.im]).collect())
    }

    /// Restores what [`Link::fading_state`] returned; an error naming the length when
    /// it does not fit this link, or when a value is not finite.
    pub fn set_fading_state(&mut self, state: Option<&[[f64; 2]]>) -> Result<(), String> {
        match state {
            None => self.scatter_live = false,
            Some(s) if s.len() == self.scatter.len() && s.iter().flatten().all(|v| v.is_finite()) => {
                for (c, v) in self.scatter.iter_mut().zip(s) {
                    *c = Complex64::new(v[0], v[1]);
                }
                self.scatter_live = true;
            }
            Some(s) => return Err(format!("{} finite entries needed, {} given", self.scatter.len(), s.len())),
        }
        Ok(())
    }

    /// [`Link::update_geometry`] for a hop in line of sight.
    pub fn update_los(&mut self, cfg: &ChannelConfig, upa: &Upa, irs: &Point3, node: &Point3) {
        self.update_geometry(cfg, upa, irs, node, true);
    }

    /// Marks the hop absent: zero channel, zero amplitude, [`Link::exists`] false.
    pub fn mark_absent(&mut self) {
        self.exists = false;
        self.scatter_live = false;
        self.amplitude = 0.0;
        self.full.fill(Complex64::new(0.0, 0.0));
    }

    /// Whether the hop exists (see [`crate::PathLoss::link_exists`]).
    pub fn exists(&self) -> bool {
        self.exists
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

    /// Path-loss amplitude `a = 10^(-PL/20)` (0 for an absent hop).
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
