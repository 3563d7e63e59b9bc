//! Cascaded gain, SNR and achievable rate, single-user and TDMA multi-user.
//!
//! Implementation details (model.md, "mmWave channel and IRS"):
//! 1. Cascaded gain `c = sum_i g_i exp(j omega_i) h_{u,i}` (paper Eq. 4).
//! 2. `SNR = P |c|^2 / (B sigma^2)` and `R = B log2(1 + SNR)` bit/s (paper Eq. 5,
//!    with its missing modulus squared restored).
//! 3. A cascade over an absent hop ([`crate::Link::exists`], decided by the
//!    path-loss model from the hop's line of sight) gives `R = 0`. There is no
//!    direct SU-user link.
//! 4. TDMA: each slot serves the users in a fixed order; the phases are set per
//!    served user, and `R_u` is that user's rate when served.

use crate::array::Upa;
use crate::config::ChannelConfig;
use crate::error::ChannelError;
use crate::irs::{PhaseControl, PhaseShifts};
use crate::link::Link;
use num_complex::Complex64;
use rand::Rng;

/// The cascaded gain `sum_i g_i theta_i h_i` of the channel vectors `g`, `h` and the
/// diagonal `theta` (all length M).
///
/// ```
/// use num_complex::Complex64;
/// let one = [Complex64::new(1.0, 0.0); 4];
/// assert_eq!(airis_channel::cascaded_gain(&one, &one, &one), Complex64::new(4.0, 0.0));
/// ```
#[inline]
pub fn cascaded_gain(g: &[Complex64], theta: &[Complex64], h: &[Complex64]) -> Complex64 {
    let mut acc = Complex64::new(0.0, 0.0);
    for ((gi, ti), hi) in g.iter().zip(theta).zip(h) {
        acc += gi * ti * hi;
    }
    acc
}

/// A validated channel model: config, array and link budget. It owns no per-link
/// state; [`Link`] and [`PhaseShifts`] hold that, so one model serves many users.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChannelModel {
    cfg: ChannelConfig,
    upa: Upa,
    noise_w: f64,
}

impl ChannelModel {
    /// Validates `cfg`.
    ///
    /// ```
    /// use airis_channel::{ChannelConfig, ChannelModel, Fading, Link, PhaseShifts};
    /// use airis_geom::Point3;
    /// let model = ChannelModel::new(ChannelConfig { fading: Fading::LosOnly, ..Default::default() })?;
    /// let (su, irs, user) = (Point3::new(-200.0, 0.0, 25.0), Point3::new(305.0, 205.0, 100.0), Point3::new(305.0, 205.0, 0.0));
    /// let (mut g, mut h) = (model.link(), model.link());
    /// g.update_los(model.config(), model.upa(), &irs, &su);
    /// h.update_los(model.config(), model.upa(), &irs, &user);
    /// let mut theta = model.phases();
    /// theta.set_geometric(&g, &h, model.upa().cols);
    /// let snr_db = 10.0 * model.snr(&g, &theta, &h).log10();
    /// assert!((snr_db - 28.5).abs() < 0.5);
    /// # Ok::<(), airis_channel::ChannelError>(())
    /// ```
    pub fn new(cfg: ChannelConfig) -> Result<Self, ChannelError> {
        cfg.validate()?;
        let upa = Upa { rows: cfg.rows, cols: cfg.cols, spacing_wavelengths: cfg.spacing_wavelengths };
        Ok(Self { cfg, upa, noise_w: cfg.noise_w() })
    }

    /// The config.
    pub fn config(&self) -> &ChannelConfig {
        &self.cfg
    }

    /// The IRS array.
    pub fn upa(&self) -> &Upa {
        &self.upa
    }

    /// Number of IRS elements M.
    pub fn elements(&self) -> usize {
        self.upa.len()
    }

    /// Noise power `B sigma^2`, in watts.
    pub fn noise_w(&self) -> f64 {
        self.noise_w
    }

    /// A fresh link buffer of M elements.
    pub fn link(&self) -> Link {
        Link::new(self.elements())
    }

    /// A fresh phase vector of M zeros.
    pub fn phases(&self) -> PhaseShifts {
        PhaseShifts::zeros(self.elements())
    }

    /// Updates `link` between the IRS and `node`, whose line of sight is `los`, with
    /// this model's path loss and fading.
    pub fn update_link<R: Rng + ?Sized>(
        &self,
        link: &mut Link,
        irs: &airis_geom::Point3,
        node: &airis_geom::Point3,
        los: bool,
        rng: &mut R,
    ) {
        link.update(&self.cfg, &self.upa, irs, node, los, rng);
    }

    /// Whether a hop with line of sight `los` exists under this model's path loss.
    pub fn link_exists(&self, los: bool) -> bool {
        self.cfg.pathloss.link_exists(los)
    }

    /// The SNR (linear) of the cascade `g -> theta -> h`.
    #[inline]
    pub fn snr(&self, g: &Link, theta: &PhaseShifts, h: &Link) -> f64 {
        self.snr_of_gain(cascaded_gain(g.channel(), theta.unit(), h.channel()))
    }

    /// The SNR (linear) of a cascaded gain `c`: `P |c|^2 / (B sigma^2)`.
    #[inline]
    pub fn snr_of_gain(&self, c: Complex64) -> f64 {
        self.cfg.tx_power_w * c.norm_sqr() / self.noise_w
    }

    /// The achievable rate `B log2(1 + SNR)` in bit/s of a linear SNR.
    #[inline]
    pub fn rate_of_snr_bps(&self, snr: f64) -> f64 {
        self.cfg.bandwidth_hz * (1.0 + snr).log2()
    }

    /// The rate in bit/s of the cascade, or 0 when either hop is absent.
    #[inline]
    pub fn rate_bps(&self, g: &Link, theta: &PhaseShifts, h: &Link) -> f64 {
        if g.exists() && h.exists() { self.rate_of_snr_bps(self.snr(g, theta, h)) } else { 0.0 }
    }

    /// TDMA rates: serves the users in order; for each, sets `phases[u]` by
    /// `control` (External keeps them) and writes its rate (bit/s) to `rates_bps[u]`,
    /// 0 when `g` or `users[u]` is absent.
    pub fn tdma_rates<R: Rng + ?Sized>(
        &self,
        g: &Link,
        users: &[Link],
        control: PhaseControl,
        phases: &mut [PhaseShifts],
        rng: &mut R,
        rates_bps: &mut [f64],
    ) -> Result<(), ChannelError> {
        let n = users.len();
        for (field, got) in [("phases", phases.len()), ("rates_bps", rates_bps.len())] {
            if got != n {
                return Err(ChannelError::Length { field, got, expected: n });
            }
        }
        for u in 0..n {
            if g.exists() && users[u].exists() {
                phases[u].apply(control, g, &users[u], self.upa.cols, rng);
            }
            rates_bps[u] = self.rate_bps(g, &phases[u], &users[u]);
        }
        Ok(())
    }
}
