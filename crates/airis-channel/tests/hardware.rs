//! The IRS as built: phase quantisation against its bound, the practical amplitude's
//! optimiser against brute force, the CSI-error loss against its closed form, and
//! the ideal surface unchanged bit for bit.

use airis_channel::hardware::{perturb_estimate, refine_for_amplitude};
use airis_channel::{
    ChannelConfig, ChannelError, ChannelModel, Fading, Hop, IrsHardware, Link, PhaseControl, Reflection,
    csi_power_factor, quantisation_power_factor, wrap_phase,
};
use airis_geom::Point3;
use num_complex::Complex64;
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

fn los_model(side: usize, irs: IrsHardware) -> ChannelModel {
    ChannelModel::new(ChannelConfig { rows: side, cols: side, fading: Fading::LosOnly, irs, ..Default::default() })
        .unwrap()
}

fn los_links(m: &ChannelModel, (su, irs, user): (Point3, Point3, Point3)) -> (Link, Link) {
    let (mut g, mut h) = (m.link(), m.link());
    g.update_los(m.config(), m.upa(), &irs, &su);
    h.update_los(m.config(), m.upa(), &irs, &user);
    (g, h)
}

/// The power of `bits`-bit geometric control over the continuous one, on one geometry.
fn quantised_ratio(side: usize, bits: u32, geo: (Point3, Point3, Point3)) -> f64 {
    let ideal = los_model(side, IrsHardware::default());
    let built = los_model(side, IrsHardware { bits, ..Default::default() });
    let (g, h) = los_links(&ideal, geo);
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let (mut a, mut b) = (ideal.phases(), built.phases());
    ideal.set_phases(&mut a, PhaseControl::Geometric, &g, &h, &mut rng.clone(), &mut rng);
    built.set_phases(&mut b, PhaseControl::Geometric, &g, &h, &mut rng.clone(), &mut rng);
    let levels = f64::from(1u32 << bits);
    for w in b.angles() {
        let k = w / (2.0 * PI / levels);
        assert!((k - k.round()).abs() < 1e-9, "{w} is not one of the {levels} levels");
    }
    built.snr(&g, &b, &h) / ideal.snr(&g, &a, &h)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]
    /// Each aligned term keeps at least cos(pi / L) of its modulus, so the power stays
    /// within [cos^2(pi / L), 1] of the continuous control's, for M from 16 to 144.
    #[test]
    fn quantised_power_lies_between_cos_squared_and_one(side in 4usize..=12, bits in 1u32..=3,
                                                       geo in airis_channel::strategies::link_geometry()) {
        let r = quantised_ratio(side, bits, geo);
        let lo = (PI / f64::from(1u32 << bits)).cos().powi(2);
        prop_assert!(r >= lo - 1e-12 && r <= 1.0 + 1e-12, "M = {}, b = {bits}: {r} outside [{lo}, 1]", side * side);
    }
}

/// Over many geometries the loss meets the asymptotic (sinc(pi / 2^b))^2 bound, more
/// closely as M grows (measured: 0.444, 0.413, 0.410 at 1 bit for M = 16, 64, 144
/// against 0.405).
#[test]
fn the_mean_quantisation_loss_approaches_sinc_squared_as_m_grows() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for bits in 1..=3u32 {
        for side in [4usize, 8, 12] {
            let rs: Vec<f64> = (0..200)
                .map(|_| {
                    let su = Point3::new(rng.random_range(-400.0..-50.0), rng.random_range(-100.0..100.0), 25.0);
                    let irs = Point3::new(
                        rng.random_range(0.0..620.0),
                        rng.random_range(0.0..620.0),
                        rng.random_range(80.0..120.0),
                    );
                    let user = Point3::new(rng.random_range(0.0..620.0), rng.random_range(0.0..620.0), 0.0);
                    quantised_ratio(side, bits, (su, irs, user))
                })
                .collect();
            let mean = rs.iter().sum::<f64>() / rs.len() as f64;
            let m = (side * side) as f64;
            let bound = quantisation_power_factor(bits);
            assert!((mean - bound).abs() <= 0.7 / m + 0.01, "b = {bits}, M = {m}: mean {mean} against {bound}");
        }
    }
}

/// All phase combinations on a candidate set: the best `|sum beta e^{j theta} c|^2`.
fn brute_force(r: &Reflection, c: &[Complex64], cand: &[f64]) -> f64 {
    let (m, n) = (c.len(), cand.len());
    let coef: Vec<Complex64> = cand.iter().map(|&t| r.coefficient(t)).collect();
    let mut idx = vec![0usize; m];
    let mut best = 0.0f64;
    loop {
        let s: Complex64 = idx.iter().zip(c).map(|(&k, ci)| coef[k] * ci).sum();
        best = best.max(s.norm_sqr());
        let mut i = 0;
        while i < m {
            idx[i] += 1;
            if idx[i] < n {
                break;
            }
            idx[i] = 0;
            i += 1;
        }
        if i == m {
            return best;
        }
    }
}

/// The practical amplitude: the closed form's power is `|sum beta(theta_i) |c_i||^2`
/// exactly; the amplitude-aware refinement never loses against it, and reaches at
/// least 0.85 of the brute-force optimum (0.97 on average) for M = 3 and 4.
#[test]
fn the_amplitude_aware_phases_come_near_the_brute_force_optimum() {
    let r = Reflection::practical();
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    for bits in [0u32, 2, 3] {
        let (m, n) = if bits == 0 { (3, 64) } else { (4, 1usize << bits) };
        let cand: Vec<f64> = (0..n).map(|k| wrap_phase(-PI + 2.0 * PI * k as f64 / n as f64)).collect();
        let hw = IrsHardware { bits, reflection: r, amplitude_aware: true, ..Default::default() };
        let (mut worst, mut sum) = (1.0f64, 0.0);
        for _ in 0..100 {
            let c: Vec<Complex64> =
                (0..m).map(|_| Complex64::from_polar(rng.random_range(0.2..1.0), rng.random_range(-PI..PI))).collect();
            let mut ang: Vec<f64> = c.iter().map(|z| hw.quantise(-z.arg())).collect();
            let closed: Complex64 = ang.iter().zip(&c).map(|(&a, ci)| r.coefficient(a) * ci).sum();
            if bits == 0 {
                let want: f64 = ang.iter().zip(&c).map(|(&a, ci)| r.amplitude(a) * ci.norm()).sum();
                assert!((closed.norm() - want).abs() < 1e-12 * want);
            }
            refine_for_amplitude(&hw, &c, &mut ang);
            let refined: f64 = ang.iter().zip(&c).map(|(&a, ci)| r.coefficient(a) * ci).sum::<Complex64>().norm_sqr();
            let best = brute_force(&r, &c, &cand);
            assert!(refined >= closed.norm_sqr() * (1.0 - 1e-12), "refinement lost against the closed form");
            if bits > 0 {
                assert!(refined <= best * (1.0 + 1e-12), "beat an exhaustive search over the same levels");
            }
            worst = worst.min(refined / best);
            sum += refined / best;
        }
        assert!(worst >= 0.85 && sum / 100.0 >= 0.97, "b = {bits}: worst {worst}, mean {}", sum / 100.0);
    }
}

/// The expected loss of aligning estimates with normalised error variance s follows
/// rho(s)^2 + (1 - rho^2) / M (docs/model.md), against 4000 Monte Carlo draws.
#[test]
fn the_csi_error_loss_follows_its_closed_form() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let m = 64;
    for s in [0.01, 0.1, 0.5, 1.0, 4.0] {
        let n = 4000;
        let mut acc = 0.0;
        for _ in 0..n {
            let truth: Vec<Complex64> = (0..m).map(|_| Complex64::from_polar(1.0, rng.random_range(-PI..PI))).collect();
            let mut est = truth.clone();
            perturb_estimate(&mut est, s, &mut rng);
            let c: Complex64 = truth.iter().zip(&est).map(|(t, e)| t * Complex64::from_polar(1.0, -e.arg())).sum();
            acc += c.norm_sqr() / (m * m) as f64;
        }
        let (mc, closed) = (acc / n as f64, csi_power_factor(s, m));
        assert!((mc - closed).abs() < 3e-3, "s = {s}: Monte Carlo {mc}, closed form {closed}");
    }
}

/// Through the model, with LoS-only hops: the CSI-optimal control from estimates loses
/// what the closed form says, on average over the error stream.
#[test]
fn imperfect_csi_through_the_model_matches_the_closed_form() {
    let s = 0.3;
    let (ideal, built) = (
        los_model(10, IrsHardware::default()),
        los_model(10, IrsHardware { csi_error_variance: s, ..Default::default() }),
    );
    let geo = (Point3::new(-200.0, 0.0, 25.0), Point3::new(305.0, 205.0, 100.0), Point3::new(300.0, 190.0, 0.0));
    let (g, h) = los_links(&ideal, geo);
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let mut csi = ChaCha8Rng::seed_from_u64(5);
    let (mut a, mut b) = (ideal.phases(), built.phases());
    ideal.set_phases(&mut a, PhaseControl::CsiOptimal, &g, &h, &mut rng, &mut csi);
    let perfect = ideal.snr(&g, &a, &h);
    let n = 3000;
    let mean = (0..n)
        .map(|_| {
            built.set_phases(&mut b, PhaseControl::CsiOptimal, &g, &h, &mut rng, &mut csi);
            built.snr(&g, &b, &h) / perfect
        })
        .sum::<f64>()
        / n as f64;
    assert!((mean - csi_power_factor(s, 100)).abs() < 4e-3, "{mean} against {}", csi_power_factor(s, 100));
}

/// Zero error variance (and the whole default hardware) is today's model bit for bit,
/// and draws nothing from the CSI stream.
#[test]
fn the_ideal_surface_is_todays_model_bit_for_bit() {
    let mut cfg = ChannelConfig::default();
    let plain = ChannelModel::new(cfg).unwrap();
    cfg.irs = IrsHardware { csi_error_variance: 0.0, bits: 0, ..Default::default() };
    let zero = ChannelModel::new(cfg).unwrap();
    let geo = (Point3::new(-200.0, 0.0, 25.0), Point3::new(305.0, 205.0, 100.0), Point3::new(300.0, 190.0, 0.0));
    for control in [PhaseControl::Geometric, PhaseControl::CsiOptimal, PhaseControl::Random] {
        let mut r1 = ChaCha8Rng::seed_from_u64(6);
        let (mut g, mut h) = (plain.link(), plain.link());
        plain.update_link(&mut g, &geo.1, &geo.0, true, &mut r1);
        plain.update_link(&mut h, &geo.1, &geo.2, true, &mut r1);
        let mut a = plain.phases();
        a.apply(control, &g, &h, 10, &mut r1.clone());
        let mut b = zero.phases();
        let mut csi = ChaCha8Rng::seed_from_u64(7);
        let before = csi.clone();
        zero.set_phases(&mut b, control, &g, &h, &mut r1.clone(), &mut csi);
        assert_eq!(a.angles(), b.angles());
        assert_eq!(a.unit(), b.unit());
        assert_eq!(csi, before, "the CSI stream must not move");
        assert_eq!(plain.rate_bps(&g, &a, &h).to_bits(), zero.rate_bps(&g, &b, &h).to_bits());
    }
    assert_eq!(
        serde_json::to_string(&zero.config()).unwrap(),
        serde_json::to_string(&ChannelConfig::default()).unwrap()
    );
}

/// The planners' mean gain under built hardware: LoS-only, quantised and erroneous
/// hardware scale the coherent term as its factors say.
#[test]
fn the_mean_gain_carries_the_hardware_factors() {
    let hw = IrsHardware { bits: 2, csi_error_variance: 0.1, ..Default::default() };
    let (ideal, built) = (los_model(10, IrsHardware::default()), los_model(10, hw));
    let (hg, hh) = (Hop::level(500.0), Hop::level(100.0));
    let ratio =
        built.mean_aligned_gain(&hg, true, &hh, true).unwrap() / ideal.mean_aligned_gain(&hg, true, &hh, true).unwrap();
    let mu2 = quantisation_power_factor(2) * airis_channel::csi_coherence(0.1).powi(2);
    assert!((ratio - (mu2 + (1.0 - mu2) / 100.0)).abs() < 1e-12, "{ratio}");
}

/// Every hardware field refuses bad input with a typed error naming it.
#[test]
fn bad_hardware_fields_are_refused_by_name() {
    let bad = |irs: IrsHardware| ChannelModel::new(ChannelConfig { irs, ..Default::default() }).unwrap_err();
    let field = |e: ChannelError| match e {
        ChannelError::InvalidValue { field, .. } => field,
        other => panic!("{other:?}"),
    };
    let p = |beta_min, phi_rad, alpha| Reflection::Practical { beta_min, phi_rad, alpha };
    assert_eq!(field(bad(IrsHardware { bits: 9, ..Default::default() })), "irs.bits");
    for v in [f64::NAN, -0.1, f64::INFINITY, 101.0] {
        assert_eq!(field(bad(IrsHardware { csi_error_variance: v, ..Default::default() })), "irs.csi_error_variance");
    }
    for (r, f) in [
        (p(f64::NAN, 1.0, 1.0), "irs.reflection.beta_min"),
        (p(-0.1, 1.0, 1.0), "irs.reflection.beta_min"),
        (p(1.5, 1.0, 1.0), "irs.reflection.beta_min"),
        (p(0.2, f64::NAN, 1.0), "irs.reflection.phi_rad"),
        (p(0.2, -1.0, 1.0), "irs.reflection.phi_rad"),
        (p(0.2, 1.0, -1.0), "irs.reflection.alpha"),
        (p(0.2, 1.0, f64::INFINITY), "irs.reflection.alpha"),
    ] {
        assert_eq!(field(bad(IrsHardware { reflection: r, ..Default::default() })), f);
    }
    assert_eq!(field(bad(IrsHardware { amplitude_aware: true, ..Default::default() })), "irs.amplitude_aware");
    // From TOML: a negative or fractional bit count names its key.
    for text in ["[irs]\nbits = -1\n", "[irs]\nbits = 1.5\n", "[irs]\nphases = 2\n"] {
        let e = toml::from_str::<ChannelConfig>(text).unwrap_err().to_string();
        assert!(e.contains("bits") || e.contains("phases"), "{e}");
    }
}
