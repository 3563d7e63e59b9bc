//! Any scenario that validates stays in the model's ranges: its observations in the
//! observation space and its rewards finite, at every step, whatever the actions
//! (issue 45, class C). The generator widens the public strategy to every
//! observation option, the velocity action, fast users and short slots.

use airis_env::strategies::scenario_candidate;
use airis_env::{Env, UavIrsConfig, UavIrsEnv};
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn a_config_that_validates_keeps_its_observations_in_the_box_and_rewards_finite(
        cfg in scenario_candidate(),
        seed in 0u64..1000,
    ) {
        prop_assume!(cfg.validate().is_ok());
        let mut env = UavIrsEnv::new(cfg).unwrap();
        let space = env.observation_space().clone();
        let inside = |obs: &[f64]| obs.iter().all(|v| v.is_finite()) && space.contains(obs);
        let obs = env.reset(Some(seed)).0.to_vec();
        prop_assert!(inside(&obs), "reset: {obs:?}");
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let dim = env.action_space().dim();
        loop {
            // Extreme and random actions: the corners move the most.
            let a: Vec<f64> = (0..dim).map(|_| if rng.random_bool(0.5) { rng.random_range(-1.0..=1.0) } else if rng.random_bool(0.5) { 1.0 } else { -1.0 }).collect();
            let s = env.step(&a).unwrap();
            prop_assert!(s.reward.is_finite(), "reward {}", s.reward);
            prop_assert!(inside(s.obs), "obs {:?}", s.obs);
            if s.done() {
                break;
            }
        }
    }
}

#[test]
fn the_attacks_configs_are_refused_naming_their_fields() {
    let base = UavIrsConfig::single_user;
    let cases: Vec<(UavIrsConfig, &str)> = vec![
        (UavIrsConfig { obs_velocity: true, user_speed_m_s: 40.0, ..base() }, "user_speed_m_s"),
        (UavIrsConfig { obs_velocity: true, user_speed_m_s: 1000.0, ..base() }, "user_speed_m_s"),
        (UavIrsConfig { obs_velocity: true, max_displacement_m: 1e-300, ..base() }, "max_displacement_m"),
        (UavIrsConfig { obs_velocity: true, max_displacement_m: 5e-324, ..base() }, "max_displacement_m"),
        (UavIrsConfig { slot_s: 1e-10, ..base() }, "slot_s"),
    ];
    for (cfg, field) in cases {
        let e = cfg.validate().unwrap_err().to_string();
        assert!(e.contains(field), "{e}");
    }
    // The tiny-slot case: slot 1e-10 s and rotor powers of 1e-300 W (the UAV would
    // fly at 3e11 m/s).
    let mut tiny = base();
    tiny.slot_s = 1e-10;
    tiny.energy.blade_profile_power_w = 1e-300;
    tiny.energy.induced_power_w = 1e-300;
    let e = tiny.validate().unwrap_err().to_string();
    assert!(e.contains("max_displacement_m, slot_s") && e.contains("at most 343 m/s"), "{e}");
}
