//! Tests of the propulsion model against the paper's and Zeng et al.'s figures.

use airis_energy::{EnergyError, PropulsionConfig, PropulsionModel};
use proptest::prelude::*;

fn model() -> PropulsionModel {
    PropulsionModel::new(PropulsionConfig::default()).unwrap()
}

#[test]
fn hover_power_is_exactly_pb_plus_pi() {
    assert_eq!(model().hover_power_w(), 199.4 + 88.66);
}

#[test]
fn default_power_minimum_is_near_9_8_m_s_at_about_248_w() {
    let (v, p) = model().min_power_speed();
    assert!((v - 9.8).abs() < 0.3, "v* = {v}");
    assert!((p - 248.1).abs() < 0.5, "P* = {p}");
}

#[test]
fn paper_table_area_0_53_gives_about_248_5_w() {
    let m = PropulsionModel::new(PropulsionConfig { rotor_disc_area_m2: 0.53, ..PropulsionConfig::default() }).unwrap();
    let (_, p) = m.min_power_speed();
    assert!((p - 248.5).abs() < 0.3, "P* = {p}");
}

#[test]
fn zeng_constants_hover_168_48_w_and_minimum_near_10_2_m_s() {
    let m = PropulsionModel::new(PropulsionConfig::zeng_2019()).unwrap();
    assert!((m.hover_power_w() - 168.49).abs() < 0.01, "hover = {}", m.hover_power_w());
    let (v, _) = m.min_power_speed();
    assert!((v - 10.2).abs() < 0.3, "v* = {v}");
}

#[test]
fn max_range_speed_is_faster_than_max_endurance_speed() {
    let m = model();
    let (ve, _) = m.min_power_speed();
    let (vr, epm) = m.min_energy_per_metre_speed();
    assert!(vr > ve, "range {vr} vs endurance {ve}");
    // It is a true minimum of P(v)/v.
    for dv in [-0.5, 0.5] {
        assert!(m.power_w(vr + dv, 0.0).unwrap() / (vr + dv) >= epm);
    }
}

#[test]
fn bad_parameters_and_speeds_get_typed_errors() {
    let bad = |c: PropulsionConfig| PropulsionModel::new(c).unwrap_err();
    let d = PropulsionConfig::default;
    assert_eq!(
        bad(PropulsionConfig { mass_kg: -2.0, ..d() }),
        EnergyError::InvalidValue { field: "mass_kg", value: -2.0, allowed: "finite and > 0" }
    );
    assert!(matches!(
        bad(PropulsionConfig { tip_speed_m_s: 0.0, ..d() }),
        EnergyError::InvalidValue { field: "tip_speed_m_s", .. }
    ));
    assert!(matches!(
        bad(PropulsionConfig { air_density_kg_m3: f64::NAN, ..d() }),
        EnergyError::InvalidValue { field: "air_density_kg_m3", .. }
    ));
    let m = model();
    assert!(matches!(m.power_w(f64::NAN, 0.0), Err(EnergyError::InvalidValue { field: "v_h", .. })));
    assert!(matches!(m.power_w(-1.0, 0.0), Err(EnergyError::InvalidValue { field: "v_h", .. })));
    assert!(matches!(m.power_w(1.0, f64::INFINITY), Err(EnergyError::InvalidValue { field: "v_v", .. })));
    assert!(matches!(m.slot_energy_j(1.0, 0.0, 0.0), Err(EnergyError::InvalidValue { field: "t_d", .. })));
}

proptest! {
    #[test]
    fn power_is_positive_and_finite_for_every_finite_speed(v_h in 0.0f64..1e6, v_v in -1e6f64..1e6) {
        let p = model().power_w(v_h, v_v).unwrap();
        prop_assert!(p.is_finite() && p > 0.0);
    }

    #[test]
    fn vertical_term_adds_m_g_abs_v_v(v_h in 0.0f64..50.0, v_v in -20.0f64..20.0) {
        let m = model();
        let d = m.power_w(v_h, v_v).unwrap() - m.power_w(v_h, 0.0).unwrap();
        prop_assert!((d - 2.0 * 9.8 * v_v.abs()).abs() < 1e-9);
    }

    #[test]
    fn slot_energy_is_power_times_duration(v_h in 0.0f64..50.0, v_v in -20.0f64..20.0, t in 0.01f64..10.0) {
        let m = model();
        let e = m.slot_energy_j(v_h, v_v, t).unwrap();
        prop_assert!((e - m.power_w(v_h, v_v).unwrap() * t).abs() < 1e-9 * e);
    }
}
