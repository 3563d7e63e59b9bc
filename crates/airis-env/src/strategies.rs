//! Proptest strategies for valid scenarios (the `proptest` feature), so that other
//! code (an agent, a wrapper, a planner) can be property-tested on any valid
//! UAV-IRS scenario, and airis's own property tests use the same generator.
//!
//! [`scenario_config`] yields configs that [`UavIrsConfig::validate`] and
//! [`crate::UavIrsEnv::new`] accept: 1 to 8 users at the default starts, phase control
//! or learned phases, a horizon of 1 to 300 slots, a channel of
//! [`airis_channel::strategies::channel_config`] (a small IRS, log-distance or UMi path
//! loss, LoS-only or Rician fading), a user speed of 0 to 5 m/s, with the time
//! in the observation or not. The default city keeps every start on a road.
//!
//! ```
//! use airis_env::{Env, UavIrsEnv, strategies::scenario_config};
//! use proptest::prelude::*;
//! use proptest::test_runner::{Config, TestRunner};
//! // Any valid scenario: the observation stays in its box after a full move.
//! TestRunner::new(Config::with_cases(16))
//!     .run(&scenario_config(), |cfg| {
//!         let mut env = UavIrsEnv::new(cfg).unwrap();
//!         env.reset(Some(1));
//!         let mut action = vec![0.0; env.action_space().dim()];
//!         action[0] = 1.0;
//!         let s = env.step(&action).unwrap();
//!         prop_assert!(s.obs.iter().all(|v| (-1.0..=1.0).contains(v)));
//!         Ok(())
//!     })
//!     .unwrap();
//! ```

use crate::{ActionMode, DEFAULT_USER_STARTS_M, MAX_USERS, PhaseMode, UavIrsConfig};
use proptest::prelude::*;

/// A scenario that may or may not validate: [`scenario_config`]'s ranges widened to
/// every observation option (`obs_relative`, `obs_los`, `obs_velocity`), the
/// velocity action, a user speed of 0 to 60 m/s, a slot of 0.1 to 4 s and a `D_max`
/// of 0.5 to 60 m, on horizons of 1 to 40 slots. It is the generator of the
/// property "any config that validates keeps its observations in the observation
/// space and its rewards finite, at every step" (`tests/ranges.rs`).
pub fn scenario_candidate() -> impl Strategy<Value = UavIrsConfig> {
    let channel = airis_channel::strategies::channel_config();
    let phase_mode = prop_oneof![Just(PhaseMode::Control), Just(PhaseMode::Learned)];
    let action_mode = prop_oneof![Just(ActionMode::Displacement), Just(ActionMode::Velocity)];
    let motion = (0.0f64..60.0, 0.1f64..4.0, 0.5f64..60.0);
    let options = (any::<bool>(), any::<bool>(), any::<bool>(), any::<bool>());
    (1usize..=MAX_USERS, phase_mode, action_mode, 1usize..=40, channel, motion, options).prop_map(
        |(users, phase_mode, action_mode, horizon, channel, (speed, slot, d_max), (rel, los, vel, time))| {
            UavIrsConfig {
                users_m: DEFAULT_USER_STARTS_M[..users].to_vec(),
                phase_mode,
                action_mode,
                horizon,
                channel,
                user_speed_m_s: speed,
                slot_s: slot,
                max_displacement_m: d_max,
                obs_relative: rel,
                obs_los: los,
                obs_velocity: vel,
                time_in_obs: time,
                ..UavIrsConfig::default()
            }
        },
    )
}

/// A valid UAV-IRS scenario (module docs).
pub fn scenario_config() -> impl Strategy<Value = UavIrsConfig> {
    let channel = airis_channel::strategies::channel_config();
    let phase_mode = prop_oneof![Just(PhaseMode::Control), Just(PhaseMode::Learned)];
    (1usize..=MAX_USERS, phase_mode, 1usize..=300, channel, 0.0f64..5.0, any::<bool>()).prop_map(
        |(users, phase_mode, horizon, channel, user_speed_m_s, time_in_obs)| UavIrsConfig {
            users_m: DEFAULT_USER_STARTS_M[..users].to_vec(),
            phase_mode,
            horizon,
            channel,
            user_speed_m_s,
            time_in_obs,
            ..UavIrsConfig::default()
        },
    )
}
