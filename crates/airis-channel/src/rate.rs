//! Cascaded gain, SNR and achievable rate, single-user and TDMA multi-user.
//!
//! Implementation details (model.md, "mmWave channel and IRS"):
//! 1. Cascaded gain `c = sum_i g_i exp(j omega_i) h_{u,i}` (paper Eq. 4).
//! 2. `SNR = P |c|^2 / (B sigma^2)` and `R = B log2(1 + SNR)` bit/s (paper Eq. 5,
//!    with its missing modulus squared restored), computed as `B ln_1p(SNR) / ln 2`
//!    so that it stays exact at the tiny SNRs of blocked or far 3GPP links.
//! 3. A cascade over an absent hop ([`crate::Link::exists`], decided by the
//!    path-loss model from the hop's line of sight) gives `R = 0`. There is no
//!    direct SU-user link.
//! 4. TDMA: each slot serves the users in a fixed order; the phases are set per
//!    served user, and `R_u` is that user's rate when served.
//! 5. The mean-gain rate of a planner (model.md Eq. C7, [`ChannelModel::mean_aligned_rate_bps`]):
//!    with phases that align the LoS parts (geometric control) and hops
//!    `a (w_l g_los + w_n g_nlos)`, `E|c|^2 = a_g^2 a_h^2 (M^2 w_lg^2 w_lh^2 +
//!    M (w_lg^2 w_nh^2 + w_ng^2 w_lh^2 + w_ng^2 w_nh^2))`, and the rate is
//!    `B log2(1 + P E|c|^2 / (B sigma^2))` (Jensen: at least the mean rate). It draws
//!    nothing and costs two path losses. On built hardware ([`crate::IrsHardware`])
//!    the LoS term's `M^2` becomes `M^2 mu^2 + M (beta_2 - mu^2)` and the scattered
//!    terms are scaled by `beta_2` ([`crate::IrsHardware::expected_factors`]: the
//!    expected coherent amplitude under quantisation, estimate error and the
//!    practical amplitude, and the amplitude's second moment).

use crate::array::Upa;
use crate::config::ChannelConfig;
use crate::error::ChannelError;
use crate::irs::{PhaseControl, PhaseShifts};
use crate::link::Link;
use crate::pathloss::Hop;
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
    /// The hardware's `(mu^2, beta_2)` for the mean gain (module docs, item 5).
    hw_factors: (f64, f64),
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
        Ok(Self { cfg, upa, noise_w: cfg.noise_w(), hw_factors: cfg.irs.expected_factors() })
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

    /// Sets `theta` by `control` on this model's IRS hardware
    /// ([`PhaseShifts::apply_on`]): channel-estimate errors from `csi_rng`, random
    /// phases from `rng`.
    pub fn set_phases<R: Rng + ?Sized, C: Rng + ?Sized>(
        &self,
        theta: &mut PhaseShifts,
        control: PhaseControl,
        g: &Link,
        h: &Link,
        rng: &mut R,
        csi_rng: &mut C,
    ) {
        theta.apply_on(control, g, h, self.upa.cols, &self.cfg.irs, rng, csi_rng);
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

    /// The achievable rate `B log2(1 + SNR)` in bit/s of a linear SNR, computed as
    /// `B ln_1p(SNR) / ln 2` (module docs, item 2): exact to a few ulps at any SNR,
    /// where `(1 + SNR).log2()` loses the digits of a small SNR (6.9e-6 relative off
    /// at 1.4e-11) and is exactly 0 below about 1e-16 while the link exists.
    ///
    /// ```
    /// use airis_channel::{ChannelConfig, ChannelModel};
    /// let m = ChannelModel::new(ChannelConfig::default())?;
    /// let b = m.config().bandwidth_hz;
    /// // log2(1 + x) = x / ln 2 (1 - x/2 + ...) at tiny x: still positive and exact.
    /// let r = m.rate_of_snr_bps(1e-30);
    /// assert!((r / (b * 1e-30 / std::f64::consts::LN_2) - 1.0).abs() < 1e-15);
    /// # Ok::<(), airis_channel::ChannelError>(())
    /// ```
    #[inline]
    pub fn rate_of_snr_bps(&self, snr: f64) -> f64 {
        self.cfg.bandwidth_hz * (snr.ln_1p() / std::f64::consts::LN_2)
    }

    /// The mean power gain `E|c|^2` (linear) of a cascade whose phases align the LoS
    /// parts of both hops (module docs, item 5): the SU-IRS hop of `d_g_m` metres with
    /// line of sight `los_g`, the IRS-user hop of `d_h_m` metres with `los_h`. `None`
    /// when the path-loss model rules either hop out.
    ///
    /// ```
    /// use airis_channel::{ChannelConfig, ChannelModel, Fading, Hop};
    /// // Deterministic LoS hops: exactly (M a_g a_h)^2, M = 100.
    /// let det = ChannelModel::new(ChannelConfig { fading: Fading::LosOnly, ..Default::default() })?;
    /// let a = |d: f64| 10f64.powf(-(30.0 + 22.0 * d.log10()) / 20.0);
    /// let want = (100.0 * a(500.0) * a(100.0)).powi(2);
    /// assert!((det.mean_aligned_gain(&Hop::level(500.0), true, &Hop::level(100.0), true).unwrap() / want - 1.0).abs() < 1e-12);
    /// assert_eq!(det.mean_aligned_gain(&Hop::level(500.0), true, &Hop::level(100.0), false), None); // blocked: no hop
    /// # Ok::<(), airis_channel::ChannelError>(())
    /// ```
    pub fn mean_aligned_gain(&self, g: &Hop, los_g: bool, h: &Hop, los_h: bool) -> Option<f64> {
        let fc = self.cfg.carrier_hz;
        let a_g = crate::units::loss_db_to_amplitude(self.cfg.pathloss.loss_db(g, los_g, fc)?);
        let a_h = crate::units::loss_db_to_amplitude(self.cfg.pathloss.loss_db(h, los_h, fc)?);
        let (lg, ng) = self.cfg.fading.weights(los_g).unwrap_or((1.0, 0.0));
        let (lh, nh) = self.cfg.fading.weights(los_h).unwrap_or((1.0, 0.0));
        let m = self.elements() as f64;
        let (lg2, ng2, lh2, nh2) = (lg * lg, ng * ng, lh * lh, nh * nh);
        if self.cfg.irs.is_ideal() {
            return Some(a_g * a_g * a_h * a_h * (m * m * lg2 * lh2 + m * (lg2 * nh2 + ng2 * lh2 + ng2 * nh2)));
        }
        let (mu2, b2) = self.hw_factors;
        let coherent = m * m * mu2 + m * (b2 - mu2);
        Some(a_g * a_g * a_h * a_h * (coherent * lg2 * lh2 + m * b2 * (lg2 * nh2 + ng2 * lh2 + ng2 * nh2)))
    }

    /// The rate in bit/s of [`ChannelModel::mean_aligned_gain`]'s mean SNR, 0 when
    /// either hop is absent.
    ///
    /// ```
    /// use airis_channel::{ChannelConfig, ChannelModel, Fading, Hop};
    /// // The paper's geometry of the crate example, deterministic: 18.9 Mbit/s.
    /// let det = ChannelModel::new(ChannelConfig { fading: Fading::LosOnly, ..Default::default() })?;
    /// let d_g = (505.0f64.powi(2) + 205.0f64.powi(2) + 75.0f64.powi(2)).sqrt();
    /// assert!((det.mean_aligned_rate_bps(&Hop::level(d_g), true, &Hop::level(100.0), true) / 1e6 - 18.9).abs() < 0.3);
    /// // Rician k = 10 adds the scattered power: a little more.
    /// let ric = ChannelModel::new(ChannelConfig::default())?;
    /// assert!(ric.mean_aligned_rate_bps(&Hop::level(d_g), true, &Hop::level(100.0), true) > det.mean_aligned_rate_bps(&Hop::level(d_g), true, &Hop::level(100.0), true) * 0.95);
    /// # Ok::<(), airis_channel::ChannelError>(())
    /// ```
    pub fn mean_aligned_rate_bps(&self, g: &Hop, los_g: bool, h: &Hop, los_h: bool) -> f64 {
        self.mean_aligned_gain(g, los_g, h, los_h)
            .map_or(0.0, |g| self.rate_of_snr_bps(self.cfg.tx_power_w * g / self.noise_w))
    }

    /// The rate in bit/s of the cascade, or 0 when either hop is absent.
    #[inline]
    pub fn rate_bps(&self, g: &Link, theta: &PhaseShifts, h: &Link) -> f64 {
        if g.exists() && h.exists() { self.rate_of_snr_bps(self.snr(g, theta, h)) } else { 0.0 }
    }

    /// TDMA rates: serves the users in order; for each, sets `phases[u]` by
    /// `control` on this model's hardware (External keeps them, realised on the
    /// hardware; random phases and channel-estimate errors both from `rng`) and writes
    /// its rate (bit/s) to `rates_bps[u]`, 0 when `g` or `users[u]` is absent.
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
                let hw = &self.cfg.irs;
                if !phases[u].align_on(control, g, &users[u], self.upa.cols, hw, rng) {
                    phases[u].apply(control, g, &users[u], self.upa.cols, rng);
                    phases[u].realise(hw);
                }
            }
            rates_bps[u] = self.rate_bps(g, &phases[u], &users[u]);
        }
        Ok(())
    }
}
