//! The env on built IRS hardware (`[channel.irs]`): the defaults change nothing, a
//! quantised surface sets its levels, learned phases are rounded, the CSI-error stream
//! resumes exactly, and bad fields are refused by name.

use airis_channel::{IrsHardware, Reflection};
use airis_env::{Env, PhaseMode, Snapshot, UavIrsConfig, UavIrsEnv};
use std::f64::consts::PI;

fn with_irs(irs: IrsHardware) -> UavIrsConfig {
    let mut cfg = UavIrsConfig::single_user();
    cfg.channel.irs = irs;
    cfg
}

/// The single-user scenario with no buildings: both hops always in line of sight.
fn open(irs: IrsHardware) -> UavIrsConfig {
    let mut cfg = with_irs(irs);
    cfg.city.buildings_per_block = 0;
    cfg
}

/// Runs `steps` seeded random-ish moves (a fixed sweep) and returns the rewards and
/// the rates, as bits.
fn roll(cfg: UavIrsConfig, steps: usize) -> Vec<u64> {
    let mut env = UavIrsEnv::new(cfg).unwrap();
    env.reset(Some(11));
    let dim = env.action_space().dim();
    let mut out = Vec::new();
    for t in 0..steps {
        let mut a = vec![0.0; dim];
        a[0] = ((t as f64) * 0.37).sin();
        a[1] = ((t as f64) * 0.23).cos();
        a[2] = -0.2;
        for (i, v) in a.iter_mut().enumerate().skip(3) {
            *v = ((t * 7 + i) as f64 * 0.11).sin();
        }
        let s = env.step(&a).unwrap();
        out.push(s.reward.to_bits());
        out.extend(s.info.rates_mbps.iter().map(|r| r.to_bits()));
    }
    out
}

#[test]
fn zero_csi_error_and_the_default_hardware_are_todays_env_bit_for_bit() {
    let base = roll(UavIrsConfig::single_user(), 200);
    assert_eq!(roll(with_irs(IrsHardware { csi_error_variance: 0.0, ..Default::default() }), 200), base);
    // The serialised scenario is unchanged, so run identities are too.
    let text = toml::to_string(&with_irs(IrsHardware::default())).unwrap();
    assert_eq!(text, toml::to_string(&UavIrsConfig::single_user()).unwrap());
    assert!(!text.contains("irs"), "{text}");
}

#[test]
fn a_quantised_surface_sets_only_its_levels_and_loses_rate() {
    let mut env = UavIrsEnv::new(open(IrsHardware { bits: 2, ..Default::default() })).unwrap();
    let mut ideal = UavIrsEnv::new(open(IrsHardware::default())).unwrap();
    env.reset(Some(3));
    ideal.reset(Some(3));
    let (mut sum_q, mut sum_i) = (0.0, 0.0);
    for _ in 0..300 {
        let s = env.step(&[0.0, 0.0, 0.0]).unwrap();
        for w in s.info.phases[0].angles() {
            let k = w / (PI / 2.0);
            assert!((k - k.round()).abs() < 1e-9, "{w}");
        }
        sum_q += s.info.rates_mbps[0];
        sum_i += ideal.step(&[0.0, 0.0, 0.0]).unwrap().info.rates_mbps[0];
    }
    assert!(sum_i > 0.0 && sum_q < sum_i, "{sum_q} against {sum_i}");
}

#[test]
fn learned_phases_are_rounded_to_the_levels() {
    let mut cfg = with_irs(IrsHardware { bits: 1, ..Default::default() });
    cfg.phase_mode = PhaseMode::Learned;
    let mut env = UavIrsEnv::new(cfg).unwrap();
    env.reset(Some(0));
    let m = env.action_space().dim() - 3;
    let mut a = vec![0.0; 3 + m];
    a[3] = 0.4; // pi 0.4 rounds to 0
    a[4] = 0.6; // pi 0.6 rounds to pi, wrapped to -pi
    let s = env.step(&a).unwrap();
    assert_eq!(&s.info.phases[0].angles()[..2], &[0.0, -PI]);
}

#[test]
fn the_csi_error_stream_is_seeded_and_resumes_exactly() {
    let cfg = open(IrsHardware { csi_error_variance: 0.5, reflection: Reflection::practical(), ..Default::default() });
    assert_eq!(roll(cfg.clone(), 100), roll(cfg.clone(), 100), "the same seed gives the same episode");
    let perfect = roll(open(IrsHardware { reflection: Reflection::practical(), ..Default::default() }), 100);
    assert_ne!(roll(cfg.clone(), 100), perfect);
    let mut env = UavIrsEnv::new(cfg.clone()).unwrap();
    env.reset(Some(5));
    for _ in 0..20 {
        env.step(&[0.3, 0.1, 0.0]).unwrap();
    }
    let snap = env.snapshot();
    assert!(snap.csi_rng.is_some());
    let ahead: Vec<f64> = (0..30).map(|_| env.step(&[0.3, 0.1, 0.0]).unwrap().reward).collect();
    let mut other = UavIrsEnv::new(cfg).unwrap();
    other.restore(&snap).unwrap();
    let again: Vec<f64> = (0..30).map(|_| other.step(&[0.3, 0.1, 0.0]).unwrap().reward).collect();
    assert_eq!(ahead, again);
    // A snapshot without the stream does not restore into an env that needs one, nor
    // the other way round.
    let mut bare = snap.clone();
    bare.csi_rng = None;
    assert!(other.restore(&bare).unwrap_err().to_string().contains("csi_rng"));
    let mut plain = UavIrsEnv::new(UavIrsConfig::single_user()).unwrap();
    assert!(plain.restore(&snap).unwrap_err().to_string().contains("csi_rng"));
}

#[test]
fn bad_irs_fields_in_a_scenario_name_the_field() {
    for (text, field) in [
        ("[channel.irs]\nbits = 12\n", "irs.bits"),
        ("[channel.irs]\nbits = -1\n", "bits"),
        ("[channel.irs]\ncsi_error_variance = -0.5\n", "irs.csi_error_variance"),
        ("[channel.irs]\ncsi_error_variance = nan\n", "irs.csi_error_variance"),
        ("[channel.irs.reflection]\nmodel = \"practical\"\nbeta_min = 1.5\n", "irs.reflection.beta_min"),
        ("[channel.irs.reflection]\nmodel = \"practical\"\nalpha = -2\n", "irs.reflection.alpha"),
        ("[channel.irs.reflection]\nmodel = \"lossy\"\n", "lossy"),
        ("[channel.irs]\namplitude_aware = true\n", "irs.amplitude_aware"),
    ] {
        let e = UavIrsConfig::from_toml_str(text).and_then(UavIrsEnv::new).unwrap_err().to_string();
        assert!(e.contains(field), "{text}: {e}");
    }
}
