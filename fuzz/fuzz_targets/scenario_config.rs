//! Fuzz target: scenario-config parsing, and what a config that parses drives.
//!
//! Any byte string, read as TOML and as JSON, must give either a typed error or a
//! config that validates, builds an env, resets and steps without a panic and with
//! finite observations and rewards. Configs naming a `buildings_file` are not built
//! (the fuzzer would otherwise read arbitrary paths).
#![no_main]

use airis_env::{Env, UavIrsConfig, UavIrsEnv};
use libfuzzer_sys::fuzz_target;

fn exercise(cfg: UavIrsConfig) {
    if cfg.buildings_file.is_some() {
        return;
    }
    cfg.validate().expect("a parsed config validates");
    let Ok(mut env) = UavIrsEnv::new(cfg) else { return };
    let (obs, _) = env.reset(Some(1));
    assert!(obs.iter().all(|v| v.is_finite()), "non-finite observation after reset");
    let dim = env.action_space().dim();
    let mut act = vec![0.0; dim];
    for k in 0..8 {
        act.iter_mut().enumerate().for_each(|(i, a)| *a = (((k * 7 + i * 3) % 11) as f64 - 5.0) / 4.0);
        let s = env.step(&act).expect("a finite action of the right length steps");
        assert!(s.reward.is_finite(), "non-finite reward");
        assert!(s.obs.iter().all(|v| v.is_finite()), "non-finite observation");
        if s.done() {
            env.reset(None);
        }
    }
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    if let Ok(cfg) = UavIrsConfig::from_toml_str(text) {
        exercise(cfg);
    }
    if let Ok(cfg) = UavIrsConfig::from_json_str(text) {
        exercise(cfg);
    }
});
