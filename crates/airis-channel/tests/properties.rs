//! Property and unit tests of the channel model.

use airis_channel::{
    ChannelConfig, ChannelError, ChannelModel, Fading, Hop, Link, PathLoss, PhaseControl, PhaseShifts, cascaded_gain,
    wrap_phase,
};
use airis_geom::{Point3, Vector3};
use num_complex::Complex64;
use proptest::prelude::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

fn model(rows: usize, cols: usize, fading: Fading) -> ChannelModel {
    ChannelModel::new(ChannelConfig { rows, cols, fading, ..ChannelConfig::default() }).unwrap()
}

fn point() -> impl Strategy<Value = Point3> {
    (-300.0f64..900.0, -300.0f64..900.0, 0.0f64..150.0).prop_map(|(x, y, z)| Point3::new(x, y, z))
}

fn links(m: &ChannelModel, irs: &Point3, su: &Point3, user: &Point3, seed: u64) -> (Link, Link) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut g, mut h) = (m.link(), m.link());
    m.update_link(&mut g, irs, su, true, &mut rng);
    m.update_link(&mut h, irs, user, true, &mut rng);
    (g, h)
}

proptest! {
    #[test]
    fn every_steering_entry_has_modulus_one(upa in airis_channel::strategies::upa(), u in airis_channel::strategies::unit_direction()) {
        let mut a = vec![Complex64::new(0.0, 0.0); upa.rows * upa.cols];
        upa.steering(&u, &mut a);
        for c in &a {
            prop_assert!((c.norm() - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn steering_phase_matches_the_closed_form(rows in 1usize..20, cols in 1usize..20, theta in 0.0f64..PI, phi in -PI..PI) {
        let u = Vector3::new(theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos());
        let m = model(rows, cols, Fading::LosOnly);
        let mut a = vec![Complex64::new(0.0, 0.0); rows * cols];
        m.upa().steering(&u, &mut a);
        for (i, c) in a.iter().enumerate() {
            let (mr, mc) = ((i / cols) as f64, (i % cols) as f64);
            let want = Complex64::from_polar(1.0, 2.0 * PI * 0.5 * (mc * u.y + mr * u.z));
            prop_assert!((c - want).norm() < 1e-10);
        }
    }

    #[test]
    fn geometric_control_reaches_m_a_si_a_ie_the_m_squared_gain(rows in 1usize..16, cols in 1usize..16, irs in point(), su in point(), user in point()) {
        let m = model(rows, cols, Fading::LosOnly);
        let (g, h) = links(&m, &irs, &su, &user, 0);
        let mut th = m.phases();
        th.set_geometric(&g, &h, cols);
        let c = cascaded_gain(g.los(), th.unit(), h.los());
        let mm = (rows * cols) as f64;
        prop_assert!((c.norm() - mm).abs() < 1e-9 * mm);
        let full = cascaded_gain(g.channel(), th.unit(), h.channel());
        prop_assert!((full.norm() - mm * g.amplitude() * h.amplitude()).abs() < 1e-9 * full.norm());
        // The stored angles agree with the stored exponentials.
        for (w, u) in th.angles().iter().zip(th.unit()) {
            prop_assert!((Complex64::from_polar(1.0, *w) - u).norm() < 1e-9);
        }
    }

    #[test]
    fn csi_optimal_phases_beat_or_equal_any_other_phases(irs in point(), su in point(), user in point(), seed in any::<u64>(), other in prop::collection::vec(-PI..PI, 64)) {
        let m = model(8, 8, Fading::default());
        let (g, h) = links(&m, &irs, &su, &user, seed);
        let mut best = m.phases();
        best.set_csi_optimal(&g, &h);
        let top = m.snr(&g, &best, &h);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut th = m.phases();
        th.set_angles(&other).unwrap();
        prop_assert!(m.snr(&g, &th, &h) <= top * (1.0 + 1e-12));
        for c in [PhaseControl::Geometric, PhaseControl::Random, PhaseControl::Zero] {
            th.apply(c, &g, &h, 8, &mut rng);
            prop_assert!(m.snr(&g, &th, &h) <= top * (1.0 + 1e-12), "{:?}", c);
        }
    }

    #[test]
    fn under_aligned_phases_rate_rises_with_power_and_with_m(irs in point(), su in point(), user in point(), p in 0.01f64..100.0, n in 1usize..12) {
        let rate = |rows: usize, p: f64| {
            let m = ChannelModel::new(ChannelConfig { rows, cols: 4, tx_power_w: p, fading: Fading::LosOnly, ..Default::default() }).unwrap();
            let (g, h) = links(&m, &irs, &su, &user, 0);
            let mut th = m.phases();
            th.set_geometric(&g, &h, 4);
            m.rate_bps(&g, &th, &h)
        };
        prop_assert!(rate(n, p * 1.5) > rate(n, p));
        prop_assert!(rate(n + 1, p) > rate(n, p));
    }

    #[test]
    fn phases_wrap_into_minus_pi_to_pi(x in -1e6f64..1e6) {
        let w = wrap_phase(x);
        prop_assert!((-PI..PI).contains(&w));
        prop_assert!(((x - w) / (2.0 * PI)).fract().abs() < 1e-6 || (1.0 - ((x - w) / (2.0 * PI)).fract().abs()) < 1e-6);
    }

    #[test]
    fn path_loss_matches_the_db_formula(d in 1.0f64..1e4, beta in 0.0f64..60.0, n in 1.5f64..4.0) {
        let pl = PathLoss::LogDistance { ref_db: beta, ref_distance_m: 1.0, exponent: n };
        let cfg = ChannelConfig { pathloss: pl, fading: Fading::LosOnly, ..Default::default() };
        let db = pl.loss_db(&Hop::level(d), true, cfg.carrier_hz).unwrap();
        prop_assert!((db - (beta + 10.0 * n * d.log10())).abs() < 1e-9);
        // The link's amplitude is 10^(-PL/20); a blocked hop has no link.
        let m = ChannelModel::new(cfg).unwrap();
        let (irs, node) = (Point3::new(0.0, 0.0, 0.0), Point3::new(d, 0.0, 0.0));
        let mut link = m.link();
        link.update_los(m.config(), m.upa(), &irs, &node);
        prop_assert!((-20.0 * link.amplitude().log10() - db).abs() < 1e-9);
        prop_assert!(pl.loss_db(&Hop::level(d), false, cfg.carrier_hz).is_none());
        prop_assert!(!link.update_geometry(m.config(), m.upa(), &irs, &node, false) && !link.exists());
    }
}

#[test]
fn paper_geometry_gives_28_5_db_and_18_9_mbit_s_with_m_100() {
    let m = model(10, 10, Fading::LosOnly);
    let su = Point3::new(-200.0, 0.0, 25.0);
    let irs = Point3::new(305.0, 205.0, 100.0);
    let user = Point3::new(305.0, 205.0, 0.0);
    let (g, h) = links(&m, &irs, &su, &user, 0);
    assert!((g.distance_m() - 550.16).abs() < 0.01);
    assert_eq!(h.distance_m(), 100.0);
    let mut th = m.phases();
    th.set_geometric(&g, &h, 10);
    let snr_db = 10.0 * m.snr(&g, &th, &h).log10();
    let rate = m.rate_bps(&g, &th, &h) / 1e6;
    // P = 15 W, B sigma^2 = -111 dBm, Psi = 90.29 + 74 dB, M^2 = 40 dB.
    assert!((snr_db - 28.46).abs() < 0.02, "snr {snr_db} dB");
    assert!((rate - 18.92).abs() < 0.02, "rate {rate} Mbit/s");
    let mut blocked = h.clone();
    blocked.mark_absent();
    assert_eq!(m.rate_bps(&g, &th, &blocked), 0.0);
}

#[test]
fn rician_draws_are_reproducible_and_have_unit_nlos_power() {
    let m = model(32, 32, Fading::default());
    let (su, irs, user) = (Point3::new(0.0, 0.0, 0.0), Point3::new(100.0, 0.0, 0.0), Point3::new(100.0, 0.0, 50.0));
    let (g1, _) = links(&m, &irs, &su, &user, 7);
    let (g2, _) = links(&m, &irs, &su, &user, 7);
    assert_eq!(g1.channel(), g2.channel());
    // E|g_i - a sqrt(k/(1+k)) g_los,i|^2 = a^2 / (1 + k).
    let a = g1.amplitude();
    let w = a * (10.0f64 / 11.0).sqrt();
    let p: f64 = g1.channel().iter().zip(g1.los()).map(|(f, l)| (f - l * w).norm_sqr()).sum::<f64>() / 1024.0;
    let want = a * a / 11.0;
    assert!((p / want - 1.0).abs() < 0.1, "nlos power ratio {}", p / want);
}

#[test]
fn tdma_gives_each_user_its_own_aligned_rate_and_zero_when_blocked() {
    let m = model(10, 10, Fading::LosOnly);
    let su = Point3::new(-200.0, 0.0, 25.0);
    let irs = Point3::new(305.0, 205.0, 100.0);
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let mut g = m.link();
    m.update_link(&mut g, &irs, &su, true, &mut rng);
    let users: Vec<Link> =
        [Point3::new(305.0, 205.0, 0.0), Point3::new(305.0, 405.0, 0.0), Point3::new(305.0, 105.0, 0.0)]
            .iter()
            .zip([true, false, true])
            .map(|(p, los)| {
                let mut h = m.link();
                m.update_link(&mut h, &irs, p, los, &mut rng);
                h
            })
            .collect();
    let mut phases = vec![m.phases(); 3];
    let mut rates = [0.0; 3];
    m.tdma_rates(&g, &users, PhaseControl::Geometric, &mut phases, &mut rng, &mut rates).unwrap();
    assert_eq!(rates[1], 0.0);
    assert!(rates[0] > rates[2] && rates[2] > 0.0, "{rates:?}");
    assert!(matches!(
        m.tdma_rates(&g, &users, PhaseControl::Zero, &mut phases[..1], &mut rng, &mut rates),
        Err(ChannelError::Length { field: "phases", .. })
    ));
}

#[test]
fn bad_configs_and_phases_get_typed_errors() {
    let bad = |c: ChannelConfig| ChannelModel::new(c).unwrap_err();
    let d = ChannelConfig::default;
    assert!(matches!(
        bad(ChannelConfig { carrier_hz: 0.0, ..d() }),
        ChannelError::InvalidValue { field: "carrier_hz", .. }
    ));
    assert!(matches!(bad(ChannelConfig { rows: 0, ..d() }), ChannelError::InvalidValue { field: "rows", .. }));
    assert!(matches!(
        bad(ChannelConfig { fading: Fading::Rician { k: -1.0 }, ..d() }),
        ChannelError::InvalidValue { field: "fading.k", .. }
    ));
    assert!(matches!(
        bad(ChannelConfig { bandwidth_hz: f64::NAN, ..d() }),
        ChannelError::InvalidValue { field: "bandwidth_hz", .. }
    ));
    assert!(matches!(
        bad(ChannelConfig { noise_psd_dbm_hz: f64::INFINITY, ..d() }),
        ChannelError::InvalidValue { field: "noise_psd_dbm_hz", .. }
    ));
    let mut p = PhaseShifts::zeros(4);
    assert!(matches!(p.set_angles(&[0.0; 3]), Err(ChannelError::Length { field: "phases", got: 3, expected: 4 })));
    assert!(matches!(
        p.set_angles(&[0.0, f64::NAN, 0.0, 0.0]),
        Err(ChannelError::InvalidValue { field: "phases", .. })
    ));
}

#[test]
fn umi_street_canyon_gives_a_blocked_hop_an_nlos_link_weaker_than_los() {
    let cfg = ChannelConfig { pathloss: PathLoss::umi_street_canyon(), fading: Fading::LosOnly, ..Default::default() };
    let m = ChannelModel::new(cfg).unwrap();
    let su = Point3::new(-200.0, 0.0, 25.0);
    let irs = Point3::new(305.0, 205.0, 100.0);
    let user = Point3::new(305.0, 205.0, 0.0);
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let (mut g, mut h_los, mut h_nlos) = (m.link(), m.link(), m.link());
    m.update_link(&mut g, &irs, &su, true, &mut rng);
    m.update_link(&mut h_los, &irs, &user, true, &mut rng);
    m.update_link(&mut h_nlos, &irs, &user, false, &mut rng);
    assert!(g.exists() && h_los.exists() && h_nlos.exists());
    // TR 38.901 UMi LoS at 550.16 m and 28 GHz: 32.4 + 21 log10(d) + 20 log10(28).
    let want = 32.4 + 21.0 * 550.16f64.log10() + 20.0 * 28.0f64.log10();
    assert!((-20.0 * g.amplitude().log10() - want).abs() < 1e-2);
    // NLoS at 100 m: max(PL_LoS, 35.3 log10(100) + 22.4 + 21.3 log10(28)) = 123.83 dB.
    assert!((-20.0 * h_nlos.amplitude().log10() - 123.825).abs() < 0.01);
    assert!(h_nlos.amplitude() < h_los.amplitude());
    let mut th = m.phases();
    th.set_geometric(&g, &h_los, 10);
    let (r_los, r_nlos) = (m.rate_bps(&g, &th, &h_los), m.rate_bps(&g, &th, &h_nlos));
    assert!(r_los > r_nlos && r_nlos > 0.0, "{r_los} {r_nlos}");
    // The default model has no link through a blocked hop.
    let d = model(10, 10, Fading::LosOnly);
    let mut h = d.link();
    d.update_link(&mut h, &irs, &user, false, &mut rng);
    assert!(!h.exists() && d.rate_bps(&g, &th, &h) == 0.0);
    assert!(matches!(
        ChannelModel::new(ChannelConfig {
            pathloss: PathLoss::UmiStreetCanyon { ut_height_m: 1.5, min_distance_m: 0.0 },
            ..Default::default()
        }),
        Err(ChannelError::InvalidValue { field: "pathloss.min_distance_m", .. })
    ));
}

#[test]
fn mean_aligned_gain_is_the_monte_carlo_mean_of_the_geometric_cascade() {
    // Rician hops (both in LoS), and the UMi model with a blocked (NLoS, Rayleigh) user
    // hop: the closed form the planner uses equals the sample mean of |c|^2 under
    // geometric control to within the Monte Carlo error.
    let su = Point3::new(-200.0, 0.0, 25.0);
    let irs = Point3::new(300.0, 190.0, 95.0);
    let user = Point3::new(305.0, 230.0, 0.0);
    let umi = ChannelConfig { pathloss: PathLoss::umi_street_canyon(), ..ChannelConfig::default() };
    for (cfg, los_h) in
        [(ChannelConfig::default(), true), (umi, false), (ChannelConfig { rows: 4, cols: 6, ..umi }, true)]
    {
        let m = ChannelModel::new(cfg).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let (mut g, mut h, mut theta) = (m.link(), m.link(), m.phases());
        let n = 20_000;
        let mut sum = 0.0;
        for _ in 0..n {
            m.update_link(&mut g, &irs, &su, true, &mut rng);
            m.update_link(&mut h, &irs, &user, los_h, &mut rng);
            theta.apply(PhaseControl::Geometric, &g, &h, m.upa().cols, &mut rng);
            sum += cascaded_gain(g.channel(), theta.unit(), h.channel()).norm_sqr();
        }
        let mc = sum / n as f64;
        let want = m.mean_aligned_gain(&Hop::between(&su, &irs), true, &Hop::between(&irs, &user), los_h).unwrap();
        assert!((mc / want - 1.0).abs() < 0.03, "{cfg:?}: Monte Carlo {mc:e}, closed form {want:e}");
    }
}

/// `log2(1 + x)` by an independent route: `u = 1 + x` rounded, then Goldberg's
/// correction `ln(1 + x) = ln(u) + (x - (u - 1)) / u` for the rounding of `u`, with
/// the series `x - x^2/2 + x^3/3` where `u` rounds to exactly 1.
fn exact_log2_1p(x: f64) -> f64 {
    let u = 1.0 + x;
    let ln = if u == 1.0 { x - x * x / 2.0 + x * x * x / 3.0 } else { u.ln() + (x - (u - 1.0)) / u };
    ln / std::f64::consts::LN_2
}

proptest! {
    /// The rate is exact (1e-14 relative) at every SNR from 1e-30 to 1e6, positive
    /// wherever the SNR is, and monotone.
    #[test]
    fn the_rate_is_exact_at_tiny_snr(log_snr in -30.0f64..6.0, dlog in 0.0f64..0.1) {
        let m = model(10, 10, Fading::LosOnly);
        let b = m.config().bandwidth_hz;
        let snr = 10f64.powf(log_snr);
        let r = m.rate_of_snr_bps(snr);
        let want = b * exact_log2_1p(snr);
        prop_assert!(r > 0.0);
        prop_assert!((r / want - 1.0).abs() < 1e-14, "snr {snr:e}: rate {r:e}, exact {want:e}");
        prop_assert!(m.rate_of_snr_bps(10f64.powf(log_snr + dlog)) >= r);
    }
}

#[test]
fn the_rate_keeps_its_digits_where_one_plus_snr_rounds_them_away() {
    let m = model(10, 10, Fading::LosOnly);
    let b = m.config().bandwidth_hz;
    // The case: 1.4e-11 was 6.9e-6 relative off with (1 + snr).log2().
    for snr in [1.4e-11, 1e-16, 1e-20, 1e-30] {
        let r = m.rate_of_snr_bps(snr);
        assert!((r / (b * exact_log2_1p(snr)) - 1.0).abs() < 1e-15, "snr {snr:e}");
    }
    assert_eq!(m.rate_of_snr_bps(0.0), 0.0);
}

proptest! {
    /// Over the public strategies' configs and hops: the geometric phases align the
    /// cascade's LoS parts, so with LoS-only fading the gain is the sum of the moduli
    /// (|c| = sum |g_i| |h_i|), and the rate is finite and non-negative for any config.
    #[test]
    fn geometric_phases_reach_the_aligned_gain_on_any_config((m, g, h) in airis_channel::strategies::links()) {
        let rate = {
            let mut theta = m.phases();
            theta.set_geometric(&g, &h, m.upa().cols);
            m.rate_bps(&g, &theta, &h)
        };
        prop_assert!(rate.is_finite() && rate >= 0.0);
        if m.config().fading == Fading::LosOnly {
            let mut theta = m.phases();
            theta.set_geometric(&g, &h, m.upa().cols);
            let c = cascaded_gain(g.channel(), theta.unit(), h.channel()).norm();
            let want: f64 = g.channel().iter().zip(h.channel()).map(|(a, b)| a.norm() * b.norm()).sum();
            prop_assert!((c - want).abs() <= 1e-9 * want, "|c| {c:e}, aligned {want:e}");
        }
    }
}

#[test]
fn uma_follows_tr_38_901_with_its_breakpoint_and_height_terms() {
    let uma = PathLoss::Uma { min_ut_height_m: 1.5, min_distance_m: 10.0 };
    let fc = 28e9;
    let f = 20.0 * 28f64.log10();
    // Below the breakpoint: PL_1 = 28 + 22 log10(d_3D) + 20 log10(f_c).
    let hop = Hop { d3_m: 100.0, d2_m: 60.0, high_m: 81.5, low_m: 1.5 };
    assert!((uma.loss_db(&hop, true, fc).unwrap() - (28.0 + 44.0 + f)).abs() < 1e-9);
    // NLoS: max(PL_LoS, 13.54 + 39.08 log10(d) + 20 log10(f_c) - 0.6 (h_UT - 1.5)).
    let nlos = 13.54 + 39.08 * 2.0 + f;
    assert!((uma.loss_db(&hop, false, fc).unwrap() - nlos).abs() < 1e-9);
    // The height term: a higher user terminal loses less without line of sight.
    let high_ut = Hop { low_m: 11.5, ..hop };
    assert!((uma.loss_db(&high_ut, false, fc).unwrap() - (nlos - 6.0)).abs() < 1e-9);
    // The breakpoint d'_BP = 4 h'_BS h'_UT f_c / c, where PL_1 meets PL_2.
    let (h_bs, h_ut) = (25.0, 1.5);
    let d_bp = 4.0 * (h_bs - 1.0) * (h_ut - 1.0) * fc / 3.0e8;
    let at = |d2: f64| {
        let hop = Hop { d3_m: d2.hypot(h_bs - h_ut), d2_m: d2, high_m: h_bs, low_m: h_ut };
        uma.loss_db(&hop, true, fc).unwrap()
    };
    assert!((at(d_bp * (1.0 - 1e-9)) - at(d_bp * (1.0 + 1e-9))).abs() < 1e-6, "PL_1 and PL_2 meet at d'_BP");
    // Beyond it the loss grows as 40 log10(d): doubling the distance adds about 12 dB.
    assert!((at(4.0 * d_bp) - at(2.0 * d_bp) - 40.0 * 2f64.log10()).abs() < 0.01);
    // Every hop exists (blocked means NLoS), and a bad height is refused by name.
    assert!(uma.link_exists(false));
    let bad = PathLoss::Uma { min_ut_height_m: 0.5, min_distance_m: 10.0 };
    assert!(bad.validate().unwrap_err().to_string().contains("pathloss.min_ut_height_m"));
}

#[test]
fn gauss_markov_fading_is_correlated_in_time_and_stationary() {
    use rand::SeedableRng;
    let rho = 0.8;
    let cfg = ChannelConfig { fading: Fading::GaussMarkov { k: 1.0, rho }, ..Default::default() };
    let m = ChannelModel::new(cfg).unwrap();
    let (irs, node) = (Point3::new(0.0, 0.0, 100.0), Point3::new(50.0, 20.0, 0.0));
    let mut link = m.link();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    let (wl, wn) = cfg.fading.weights(true).unwrap();
    // The scattered term of element 0, recovered from the channel: (full - a wl g_los) / (a wn).
    let mut prev: Option<Complex64> = None;
    let (mut lag1, mut power, n) = (Complex64::new(0.0, 0.0), 0.0, 20_000);
    for _ in 0..n {
        m.update_link(&mut link, &irs, &node, true, &mut rng);
        let a = link.amplitude();
        let s = (link.channel()[0] - link.los()[0] * (a * wl)) / (a * wn);
        if let Some(p) = prev {
            lag1 += s * p.conj();
        }
        power += s.norm_sqr();
        prev = Some(s);
    }
    let (lag1, power) = (lag1 / (n - 1) as f64, power / n as f64);
    assert!((power - 1.0).abs() < 0.05, "stationary CN(0, 1): power {power}");
    assert!((lag1.re - rho).abs() < 0.05 && lag1.im.abs() < 0.05, "lag-1 correlation {lag1}");
    // It starts afresh after a reset, and a bad rho is refused by name.
    link.reset_fading();
    assert!(link.fading_state().is_none());
    let bad = Fading::GaussMarkov { k: 1.0, rho: 1.0 };
    assert!(bad.validate().unwrap_err().to_string().contains("fading.rho"));
}

#[test]
fn uma_takes_the_breakpoint_with_c_of_3e8_as_tr_38_901_states() {
    // Issue 45's case: TR 38.901 Table 7.4.1-1 (note 1: c = 3.0e8 m/s) gives
    // 104.522681 dB at 0.5 GHz for a 2 m high end 200 m from the ground; c =
    // 299,792,458 m/s gave 104.517390 dB.
    let hop = Hop::between(&Point3::new(0.0, 0.0, 2.0), &Point3::new(200.0, 0.0, 0.0));
    let loss = PathLoss::Uma { min_ut_height_m: 1.5, min_distance_m: 10.0 }.loss_db(&hop, true, 0.5e9).unwrap();
    assert!((loss - 104.522681).abs() < 5e-7, "{loss}");
}

#[test]
fn the_tr_38_901_path_losses_refuse_a_carrier_outside_half_to_100_ghz() {
    for pathloss in [PathLoss::Uma { min_ut_height_m: 1.5, min_distance_m: 10.0 }, PathLoss::umi_street_canyon()] {
        for carrier_hz in [1e-300, 1e-20, 0.49e9, 100.1e9] {
            let c = ChannelConfig { pathloss, carrier_hz, ..Default::default() };
            let e = c.validate().unwrap_err().to_string();
            assert!(e.contains("carrier_hz"), "{e}");
        }
        for carrier_hz in [0.5e9, 28e9, 100e9] {
            ChannelConfig { pathloss, carrier_hz, ..Default::default() }.validate().unwrap();
        }
    }
}

#[test]
fn a_carrier_the_path_loss_does_not_read_is_refused_and_free_space_reads_it() {
    // The log-distance model's loss at 1 m is ref_db: a carrier other than the paper's
    // would be silently unused (issue 41), so it is refused, naming the models that read it.
    for carrier_hz in [2.4e9, 60e9] {
        let e = ChannelConfig { carrier_hz, ..Default::default() }.validate().unwrap_err().to_string();
        assert!(e.contains("carrier_hz") && e.contains("free_space") && e.contains("uma"), "{e}");
    }
    ChannelConfig::default().validate().unwrap();
    // Free space reads it: Friis (4 pi d / lambda)^2, whatever the distance, with n = 2.
    let fs = PathLoss::FreeSpace { ref_distance_m: 1.0, exponent: 2.0 };
    let hop = Hop::level(100.0);
    for carrier_hz in [2.4e9, 28e9, 60e9, 300e9] {
        ChannelConfig { carrier_hz, pathloss: fs, ..Default::default() }.validate().unwrap();
        let lambda = 299_792_458.0 / carrier_hz;
        let friis = 20.0 * (4.0 * std::f64::consts::PI * 100.0 / lambda).log10();
        assert!((fs.loss_db(&hop, true, carrier_hz).unwrap() - friis).abs() < 1e-9);
        assert_eq!(fs.loss_db(&hop, false, carrier_hz), None, "a blocked hop has no link, as under log_distance");
    }
    // So the rate depends on the carrier: 20 log10(60 / 2.4) = 27.96 dB less gain per hop.
    let rate = |carrier_hz| {
        let m = ChannelModel::new(ChannelConfig {
            carrier_hz,
            pathloss: fs,
            fading: Fading::LosOnly,
            ..Default::default()
        })
        .unwrap();
        m.mean_aligned_gain(&Hop::level(200.0), true, &Hop::level(100.0), true).unwrap()
    };
    let db = 10.0 * (rate(2.4e9) / rate(60e9)).log10();
    assert!((db - 2.0 * 20.0 * (60.0f64 / 2.4).log10()).abs() < 1e-9, "{db}");
}
