//! Snapshots restore an env exactly: after `restore(snapshot)` (through JSON) a
//! fresh env built from the same config steps exactly as the original does.

use airis_env::{Env, EnvError, Pendulum, PhaseMode, Snapshot, UavIrsConfig, UavIrsEnv, VecEnv};
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn through_json<S: serde::Serialize + serde::de::DeserializeOwned>(s: &S) -> S {
    serde_json::from_str(&serde_json::to_string(s).unwrap()).unwrap()
}

/// Steps `a` and `b` with the same random actions and asserts identical output.
fn assert_same_future<E: Env>(a: &mut E, b: &mut E, steps: usize, seed: u64) {
    let dim = a.action_space().dim();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut act = vec![0.0; dim];
    for k in 0..steps {
        act.iter_mut().for_each(|v| *v = rng.random_range(-1.2..1.2));
        let (oa, ra, da) = {
            let s = a.step(&act).unwrap();
            (s.obs.to_vec(), s.reward, s.done())
        };
        let s = b.step(&act).unwrap();
        assert_eq!(oa, s.obs, "observation differs at step {k}");
        assert_eq!(ra.to_bits(), s.reward.to_bits(), "reward differs at step {k}");
        assert_eq!(da, s.done());
        if da {
            let o1 = a.reset(None).0.to_vec();
            assert_eq!(o1, b.reset(None).0, "reset differs after step {k}");
        }
    }
}

fn uav_cfg(users: usize, learned: bool) -> UavIrsConfig {
    let mut cfg = UavIrsConfig::multi_user(users).unwrap();
    if learned {
        cfg.phase_mode = PhaseMode::Learned;
    }
    cfg
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]

    #[test]
    fn uav_irs_restored_snapshot_steps_identically(
        cfg in airis_env::strategies::scenario_config(), seed in 0u64..1000, before in 0usize..700,
    ) {
        let mut a = UavIrsEnv::new(cfg.clone()).unwrap();
        a.reset(Some(seed));
        let mut b = UavIrsEnv::new(cfg).unwrap();
        b.reset(Some(seed + 1)); // a different state, to be overwritten
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut act = vec![0.0; a.action_space().dim()];
        for _ in 0..before {
            act.iter_mut().for_each(|v| *v = rng.random_range(-1.0..1.0));
            if a.step(&act).unwrap().done() {
                a.reset(None);
            }
        }
        b.restore(&through_json(&a.snapshot())).unwrap();
        // Equal apart from the last step's phases, which snapshots do not restore.
        let strip = |mut s: airis_env::UavIrsState| { s.info.phases.clear(); s };
        prop_assert_eq!(strip(a.snapshot()), strip(b.snapshot()));
        assert_same_future(&mut a, &mut b, 400, seed ^ 7);
    }

    #[test]
    fn pendulum_restored_snapshot_steps_identically(seed in 0u64..1000, before in 0usize..199) {
        let mut a = Pendulum::new();
        a.reset(Some(seed));
        for k in 0..before {
            a.step(&[((k as f64) * 0.37).sin() * 2.0]).unwrap();
        }
        let mut b = Pendulum::new();
        b.restore(&through_json(&a.snapshot())).unwrap();
        assert_same_future(&mut a, &mut b, 450, seed);
    }
}

#[test]
fn vec_env_restored_snapshot_steps_identically() {
    let make = || VecEnv::new((0..3).map(|_| UavIrsEnv::new(uav_cfg(2, false)).unwrap()).collect()).unwrap();
    let mut a = make();
    a.reset(5);
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut act = vec![0.0; 9];
    for _ in 0..450 {
        act.iter_mut().for_each(|v| *v = rng.random_range(-1.0..1.0));
        a.step(&act).unwrap();
    }
    let mut b = make();
    b.reset(99);
    b.restore(&through_json(&a.snapshot())).unwrap();
    assert_eq!(a.obs(), b.obs());
    for _ in 0..700 {
        act.iter_mut().for_each(|v| *v = rng.random_range(-1.0..1.0));
        a.step(&act).unwrap();
        b.step(&act).unwrap();
        assert_eq!(a.obs(), b.obs());
        assert_eq!(a.rewards(), b.rewards());
        assert_eq!(a.drain_episodes(), b.drain_episodes());
    }
}

#[test]
fn snapshot_from_another_config_is_rejected_with_its_field() {
    let mut one = UavIrsEnv::new(uav_cfg(1, false)).unwrap();
    one.reset(Some(0));
    let mut three = UavIrsEnv::new(uav_cfg(3, false)).unwrap();
    let err = three.restore(&one.snapshot()).unwrap_err();
    assert!(matches!(&err, EnvError::State { field, .. } if field == "walkers"), "{err}");
    let mut s = one.snapshot();
    s.info.uav_m[2] = f64::NAN;
    let err = one.restore(&s).unwrap_err();
    assert!(err.to_string().contains("uav_m"), "{err}");
    let mut s = one.snapshot();
    s.t = 10_000;
    assert!(one.restore(&s).unwrap_err().to_string().contains("`t`"));
}
