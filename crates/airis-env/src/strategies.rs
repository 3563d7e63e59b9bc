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

use crate::{DEFAULT_USER_STARTS_M, MAX_USERS, PhaseMode, UavIrsConfig};
use proptest::prelude::*;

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
