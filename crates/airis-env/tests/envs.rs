//! Tests of the UAV-IRS env, Pendulum-v1, the vectorised env and the wrappers.

use airis_channel::Fading;
use airis_env::Snapshot;
use airis_env::wrappers::{EpisodeStatistics, NormalizeObservation, RescaleAction, TimeLimit};
use airis_env::{Env, EnvError, Pendulum, PhaseMode, UavIrsConfig, UavIrsEnv, VecEnv, check_env, jain_index};
use airis_geom::Point3;
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn los_only(mut cfg: UavIrsConfig) -> UavIrsConfig {
    cfg.channel.fading = Fading::LosOnly;
    cfg
}

/// A UAV position near the first user's start with line of sight on both hops.
fn clear_spot(env: &UavIrsEnv) -> Point3 {
    let su = Point3::from(env.config().source_m);
    let [ux, uy] = env.config().users_m[0];
    let user = Point3::new(ux, uy, 0.0);
    for dz in [100.0, 110.0, 90.0, 119.0, 81.0] {
        for dx in (-60..=60).step_by(5) {
            for dy in (-60..=60).step_by(5) {
                let p = Point3::new(ux + dx as f64, uy + dy as f64, dz);
                if !env.city().los().is_blocked(&su, &p) && !env.city().los().is_blocked(&user, &p) {
                    return p;
                }
            }
        }
    }
    panic!("no clear spot near the user in this city");
}

#[test]
fn check_env_passes_on_every_env() {
    check_env(&mut Pendulum::new(), 0, 450).unwrap();
    check_env(&mut UavIrsEnv::new(UavIrsConfig::single_user()).unwrap(), 1, 700).unwrap();
    check_env(&mut UavIrsEnv::new(UavIrsConfig::multi_user(5).unwrap()).unwrap(), 2, 400).unwrap();
    let learned = UavIrsConfig { phase_mode: PhaseMode::Learned, ..UavIrsConfig::multi_user(2).unwrap() };
    check_env(&mut UavIrsEnv::new(learned).unwrap(), 3, 400).unwrap();
    // Running statistics carry over between episodes by design; check with them frozen.
    let mut norm = NormalizeObservation::new(Pendulum::new());
    norm.reset(Some(9));
    for _ in 0..50 {
        norm.step(&[0.3]).unwrap();
    }
    norm.training = false;
    check_env(&mut norm, 4, 300).unwrap();
    check_env(&mut RescaleAction::new(TimeLimit::new(Pendulum::new(), 50), -1.0, 1.0).unwrap(), 5, 300).unwrap();
}

#[test]
fn reward_equals_the_hand_computed_value_for_a_fixed_los_geometry() {
    // Deterministic LoS mode; the UAV hovers right above the user's start.
    let mut env =
        UavIrsEnv::new(los_only(UavIrsConfig { user_speed_m_s: 0.0, ..UavIrsConfig::single_user() })).unwrap();
    env.reset(Some(0));
    let p = clear_spot(&env);
    env.set_uav(p);
    let s = env.step(&[0.0, 0.0, 0.0]).unwrap();
    assert!(s.info.source_los && s.info.user_los[0], "this geometry must be LoS on both hops");
    // By hand: Psi(d) = 30 + 22 log10(d), gain M a_SI a_IE with M = 100.
    let d_si = (p - Point3::new(-200.0, 0.0, 25.0)).norm();
    let d_ie = (p - Point3::new(305.0, 205.0, 0.0)).norm();
    let pl = |d: f64| 30.0 + 22.0 * d.log10();
    let gain = 100.0 * 10f64.powf(-pl(d_si) / 20.0) * 10f64.powf(-pl(d_ie) / 20.0);
    let noise = 10f64.powf((-174.0 - 30.0) / 10.0) * 2e6;
    let rate_mbps = 2.0 * (1.0 + 15.0 * gain * gain / noise).log2();
    let hover = 199.4 + 88.66;
    assert!((s.info.rates_mbps[0] - rate_mbps).abs() < 1e-9);
    assert!((s.info.energy_j - hover).abs() < 1e-9);
    assert!((s.reward - rate_mbps / hover).abs() < 1e-12, "{} vs {}", s.reward, rate_mbps / hover);
    assert!(!s.info.violation);
}

#[test]
fn penalty_applies_exactly_when_the_uav_would_leave_the_box() {
    let mut env =
        UavIrsEnv::new(los_only(UavIrsConfig { user_speed_m_s: 0.0, ..UavIrsConfig::single_user() })).unwrap();
    env.reset(Some(0));
    // 10 m below Z_max: a 10 m climb stays inside, a 10.5 m climb leaves.
    let p = clear_spot(&env);
    env.set_uav(Point3::new(p.x, p.y, 110.0));
    let s = env.step(&[0.0, 0.0, 10.0 / 30.0]).unwrap();
    assert!(!s.info.violation);
    let inside = s.info.rate_term;
    assert_eq!(s.reward, inside);
    env.set_uav(Point3::new(p.x, p.y, 110.0));
    let s = env.step(&[0.0, 0.0, 10.5 / 30.0]).unwrap();
    assert!(s.info.violation);
    assert_eq!(s.info.uav_m[2], 120.0, "clipped to Z_max");
    assert!((s.reward - (s.info.rate_term - 0.04)).abs() < 1e-15);
    // Energy is charged for the 10 m actually flown, not the 10.5 asked for.
    assert!((s.info.energy_j - env.energy().power_w(0.0, 10.0).unwrap()).abs() < 1e-9);
}

#[test]
fn nlos_everywhere_gives_zero_rate_term_but_the_penalty_stays() {
    // Put the SU inside a building: every SU link is blocked.
    let mut env0 = UavIrsEnv::new(UavIrsConfig::single_user()).unwrap();
    let b = env0.city().buildings()[0];
    let inside = [(b.min.x + b.max.x) / 2.0, (b.min.y + b.max.y) / 2.0, b.max.z / 2.0];
    let mut env = UavIrsEnv::new(UavIrsConfig { source_m: inside, ..UavIrsConfig::single_user() }).unwrap();
    env.reset(Some(0));
    env.set_uav(Point3::new(300.0, 300.0, 119.0));
    let s = env.step(&[0.0, 0.0, 1.0]).unwrap();
    assert!(!s.info.source_los);
    assert_eq!(s.info.rate_term, 0.0);
    assert_eq!(s.info.fairness, 0.0);
    assert_eq!(s.reward, -0.04);
    env0.reset(Some(0));
}

#[test]
fn jain_index_edge_cases() {
    assert_eq!(jain_index(&[0.0, 0.0, 0.0]), 0.0);
    assert_eq!(jain_index(&[]), 0.0);
    assert_eq!(jain_index(&[7.5]), 1.0);
    assert!((jain_index(&[1.0, 1.0, 1.0]) - 1.0).abs() < 1e-15);
    assert!((jain_index(&[1.0, 0.0, 0.0]) - 1.0 / 3.0).abs() < 1e-15);
}

fn episode(env: &mut UavIrsEnv, seed: u64) -> Vec<(Vec<f64>, f64)> {
    env.reset(Some(seed));
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::new();
    loop {
        let a = env.action_space().sample(&mut rng);
        let s = env.step(&a).unwrap();
        out.push((s.obs.to_vec(), s.reward));
        if s.truncated {
            return out;
        }
    }
}

#[test]
fn equal_seeds_reproduce_an_episode_and_other_seeds_differ() {
    let mut a = UavIrsEnv::new(UavIrsConfig::multi_user(3).unwrap()).unwrap();
    let mut b = UavIrsEnv::new(UavIrsConfig::multi_user(3).unwrap()).unwrap();
    let (ea, eb) = (episode(&mut a, 11), episode(&mut b, 11));
    assert_eq!(ea.len(), 300);
    assert!(ea == eb);
    assert!(episode(&mut a, 12) != ea);
}

#[test]
fn episodes_truncate_at_t_and_step_after_truncation_is_an_error() {
    let mut env = UavIrsEnv::new(UavIrsConfig { horizon: 5, ..UavIrsConfig::single_user() }).unwrap();
    assert!(matches!(env.step(&[0.0; 3]), Err(EnvError::NeedsReset(_))));
    env.reset(Some(0));
    for t in 1..=5 {
        let s = env.step(&[0.1, 0.0, 0.0]).unwrap();
        assert!(!s.terminated);
        assert_eq!(s.truncated, t == 5);
    }
    assert!(matches!(env.step(&[0.0; 3]), Err(EnvError::NeedsReset(_))));
}

#[test]
fn bad_actions_get_errors_and_never_reach_the_state() {
    let mut env = UavIrsEnv::new(UavIrsConfig::single_user()).unwrap();
    env.reset(Some(0));
    let before = env.uav();
    assert!(matches!(env.step(&[0.0; 2]), Err(EnvError::ActionLength { got: 2, expected: 3 })));
    assert!(matches!(env.step(&[0.0, f64::NAN, 0.0]), Err(EnvError::NonFiniteAction { index: 1, .. })));
    assert!(matches!(env.step(&[f64::INFINITY, 0.0, 0.0]), Err(EnvError::NonFiniteAction { index: 0, .. })));
    assert_eq!(env.uav(), before);
    // Out-of-range entries are clipped, documented: the move stays within D_max.
    let s = env.step(&[5.0, 5.0, 0.0]).unwrap();
    let moved = ((s.info.uav_m[0] - before.x).powi(2) + (s.info.uav_m[1] - before.y).powi(2)).sqrt();
    assert!(moved <= 30.0 + 1e-9);
}

#[test]
fn scenario_configs_reject_bad_values_with_the_field_named() {
    let field_of = |r: Result<UavIrsEnv, EnvError>| match r {
        Err(EnvError::Config { field, .. }) => field,
        Err(e) => format!("other: {e}"),
        Ok(_) => "accepted".into(),
    };
    let d = UavIrsConfig::single_user;
    assert_eq!(field_of(UavIrsEnv::new(UavIrsConfig { users_m: vec![[700.0, 205.0]], ..d() })), "users_m[0]");
    assert_eq!(field_of(UavIrsEnv::new(UavIrsConfig { users_m: vec![[300.0, 250.0]], ..d() })), "users_m[0]");
    assert_eq!(field_of(UavIrsEnv::new(UavIrsConfig { users_m: vec![], ..d() })), "users_m");
    assert_eq!(field_of(UavIrsEnv::new(UavIrsConfig { horizon: 0, ..d() })), "horizon");
    assert_eq!(field_of(UavIrsEnv::new(UavIrsConfig { max_displacement_m: f64::NAN, ..d() })), "max_displacement_m");
    assert_eq!(field_of(UavIrsEnv::new(UavIrsConfig { source_m: [f64::NAN, 0.0, 0.0], ..d() })), "source_m");
    let mut c = d();
    c.city.z_min_m = 130.0;
    assert!(matches!(UavIrsEnv::new(c), Err(EnvError::Geom(_))));
    let mut c = d();
    c.channel.rows = 0;
    assert!(matches!(UavIrsEnv::new(c), Err(EnvError::Channel(_))));
    assert!(matches!(UavIrsConfig::from_toml_str("horizon = 10\nbogus = 1\n"), Err(EnvError::File { .. })));
    assert!(matches!(UavIrsConfig::from_toml_str("horizon = \"ten\""), Err(EnvError::File { .. })));
    assert!(matches!(UavIrsConfig::from_json_str("{\"horizon\": 3"), Err(EnvError::File { .. })));
    assert!(matches!(UavIrsConfig::from_json_str(""), Err(EnvError::File { .. })));
    assert!(matches!(UavIrsConfig::multi_user(9), Err(EnvError::Config { .. })));
}

#[test]
fn configs_round_trip_through_toml_and_json_files() {
    let dir = std::env::temp_dir().join(format!("airis-env-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let c = UavIrsConfig { horizon: 123, phase_mode: PhaseMode::Learned, ..UavIrsConfig::multi_user(4).unwrap() };
    std::fs::write(dir.join("s.toml"), c.to_toml().unwrap()).unwrap();
    std::fs::write(dir.join("s.json"), serde_json::to_string(&c).unwrap()).unwrap();
    assert_eq!(UavIrsConfig::from_file(dir.join("s.toml")).unwrap(), c);
    assert_eq!(UavIrsConfig::from_file(dir.join("s.json")).unwrap(), c);
    assert!(matches!(UavIrsConfig::from_file(dir.join("missing.toml")), Err(EnvError::File { .. })));
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn learned_phase_mode_has_3_plus_m_actions_and_uses_them() {
    let cfg =
        los_only(UavIrsConfig { phase_mode: PhaseMode::Learned, user_speed_m_s: 0.0, ..UavIrsConfig::single_user() });
    let mut env = UavIrsEnv::new(cfg).unwrap();
    assert_eq!(env.action_space().dim(), 103);
    env.reset(Some(0));
    let p = clear_spot(&env);
    env.set_uav(p);
    let mut a = vec![0.0; 103];
    a[3..].iter_mut().enumerate().for_each(|(i, v)| *v = (i as f64 / 50.0) - 1.0);
    let s = env.step(&a).unwrap();
    for (i, w) in s.info.phases[0].angles().iter().enumerate() {
        let want = airis_channel::wrap_phase(std::f64::consts::PI * ((i as f64 / 50.0) - 1.0));
        assert!((w - want).abs() < 1e-12);
    }
    // Random learned phases do much worse than geometric control here.
    let r_learned = s.info.rates_mbps[0];
    let mut ctl =
        UavIrsEnv::new(los_only(UavIrsConfig { user_speed_m_s: 0.0, ..UavIrsConfig::single_user() })).unwrap();
    ctl.reset(Some(0));
    ctl.set_uav(p);
    assert!(ctl.step(&[0.0; 3]).unwrap().info.rates_mbps[0] > 3.0 * r_learned);
}

#[test]
fn vec_env_auto_resets_and_keeps_the_final_observation() {
    let mut v = VecEnv::new(
        (0..3).map(|_| UavIrsEnv::new(UavIrsConfig { horizon: 4, ..UavIrsConfig::single_user() }).unwrap()).collect(),
    )
    .unwrap();
    v.reset(7);
    for t in 1..=4 {
        v.step(&[0.2; 9]).unwrap();
        assert!(v.truncated().iter().all(|&x| x == (t == 4)));
    }
    let eps = v.drain_episodes();
    assert_eq!(eps.len(), 3);
    assert!(eps.iter().all(|e| e.length == 4));
    assert_eq!(v.metric_names()[0], "rate_sum_mbps");
    assert_ne!(v.obs(), v.final_obs(), "obs is after the auto-reset, final_obs before it");
    assert!(matches!(v.step(&[0.0; 8]), Err(EnvError::ActionLength { got: 8, expected: 9 })));
}

#[test]
fn normalize_observation_stats_save_and_restore() {
    let mut env = NormalizeObservation::new(Pendulum::new());
    env.reset(Some(0));
    for _ in 0..100 {
        env.step(&[1.0]).unwrap();
    }
    let saved = env.stats().clone();
    assert!(saved.count > 100.0);
    let json = serde_json::to_string(&saved).unwrap();
    let mut fresh = NormalizeObservation::new(Pendulum::new());
    fresh.set_stats(serde_json::from_str(&json).unwrap()).unwrap();
    assert_eq!(fresh.stats(), &saved);
    assert!(fresh.set_stats(airis_env::wrappers::RunningMeanStd::new(2)).is_err());
}

#[test]
fn episode_statistics_records_return_and_length() {
    let mut env = EpisodeStatistics::new(TimeLimit::new(Pendulum::new(), 10));
    env.reset(Some(0));
    let mut ret = 0.0;
    for _ in 0..10 {
        ret += env.step(&[0.0]).unwrap().reward;
    }
    assert_eq!(env.last_episode(), Some((ret, 10)));
}

/// Gymnasium 1.x Pendulum-v1 from theta = 1.0, theta_dot = -0.5 with actions
/// 0.5, -2.5 (clipped to -2), 1.0: the reference numbers were produced by
/// `tests/data/pendulum_reference.py`; they are stored in `pendulum_trace.json`.
#[test]
fn pendulum_matches_gymnasium_trace_from_a_set_state() {
    let text = include_str!("data/pendulum_trace.json");
    let trace: Vec<serde_json::Value> = serde_json::from_str(text).unwrap();
    let mut env = Pendulum::new();
    env.reset(Some(0));
    let th0 = trace[0]["theta"].as_f64().unwrap();
    let thd0 = trace[0]["theta_dot"].as_f64().unwrap();
    env.set_state(th0, thd0);
    for row in &trace[1..] {
        let a = row["action"].as_f64().unwrap();
        let s = env.step(&[a]).unwrap();
        let obs: Vec<f64> = row["obs"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
        let r = row["reward"].as_f64().unwrap();
        for (x, y) in s.obs.iter().zip(&obs) {
            assert!((x - y).abs() < 1e-6, "obs {:?} vs {:?}", s.obs, obs); // Gymnasium returns float32
        }
        assert!((s.reward - r).abs() < 1e-9, "reward {} vs {}", s.reward, r);
    }
}

#[test]
fn pendulum_reset_distribution_and_200_step_limit() {
    let mut env = Pendulum::new();
    for seed in 0..200 {
        env.reset(Some(seed));
        let (th, thd) = env.state();
        assert!((-std::f64::consts::PI..=std::f64::consts::PI).contains(&th) && (-1.0..=1.0).contains(&thd));
    }
    env.reset(Some(0));
    let mut n = 0;
    loop {
        n += 1;
        if env.step(&[0.0]).unwrap().truncated {
            break;
        }
    }
    assert_eq!(n, 200);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    #[test]
    fn uav_and_users_stay_in_bounds_under_random_actions(seed in any::<u64>(), users in 1usize..6, scale in 0.5f64..4.0) {
        let cfg = UavIrsConfig { horizon: 150, ..UavIrsConfig::multi_user(users).unwrap() };
        let roads = cfg.city.road_network().unwrap();
        let mut env = UavIrsEnv::new(cfg).unwrap();
        let space = env.observation_space().clone();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        for ep in 0..3 {
            env.reset(Some(seed.wrapping_add(ep)));
            loop {
                let mut a = env.action_space().sample(&mut rng);
                a.iter_mut().for_each(|v| *v *= scale);
                let s = env.step(&a).unwrap();
                prop_assert!(space.contains(s.obs));
                let [x, y, z] = s.info.uav_m;
                prop_assert!((0.0..=620.0).contains(&x) && (0.0..=620.0).contains(&y) && (80.0..=120.0).contains(&z));
                for u in &s.info.users_m {
                    prop_assert!(roads.is_on_road(&airis_geom::Point2::new(u[0], u[1])));
                }
                prop_assert!(s.reward.is_finite());
                if s.truncated { break; }
            }
        }
    }
}

#[test]
fn seed_sequence_gives_every_run_copy_and_evaluation_its_own_stream() {
    use airis_env::{SeedPurpose, child_seed};
    // No two (run seed, purpose, index) triples of a large study grid share a seed.
    let mut seen = std::collections::HashSet::new();
    for run in 0..200u64 {
        for purpose in [
            SeedPurpose::TrainEnv,
            SeedPurpose::Evaluation,
            SeedPurpose::Baseline,
            SeedPurpose::EpisodeStart,
            SeedPurpose::UserMobility,
            SeedPurpose::Fading,
            SeedPurpose::HeldOut,
            SeedPurpose::Demonstration,
            SeedPurpose::CsiError,
        ] {
            for index in 0..32u64 {
                assert!(seen.insert(child_seed(run, purpose, index)), "run {run}, {purpose:?} {index} collides");
            }
        }
    }
    // With `seed + i`, copy 1 of run s and copy 0 of run s + 1 started identically.
    // Now their first episodes differ.
    let make = || (0..2).map(|_| UavIrsEnv::new(UavIrsConfig::single_user()).unwrap()).collect::<Vec<_>>();
    for s in 1..20u64 {
        let mut a = VecEnv::new(make()).unwrap();
        let mut b = VecEnv::new(make()).unwrap();
        let oa = a.reset(s).to_vec();
        let ob = b.reset(s + 1).to_vec();
        let od = oa.len() / 2;
        assert_ne!(oa[od..], ob[..od], "run {s} copy 1 = run {} copy 0", s + 1);
        assert_ne!(oa[..od], oa[od..], "run {s}: its two copies start alike");
    }
}

/// With the 3GPP UMi model a blocked hop is NLoS, not absent: over a random-walk
/// episode, slots with a blocked hop still carry a (smaller) positive rate, while the
/// default model gives them 0.
#[test]
fn umi_pathloss_gives_blocked_slots_a_positive_rate_and_the_default_gives_zero() {
    let mut rates = Vec::new();
    for pathloss in [airis_channel::PathLoss::default(), airis_channel::PathLoss::umi_street_canyon()] {
        let mut cfg = UavIrsConfig::single_user();
        cfg.channel.pathloss = pathloss;
        let mut env = UavIrsEnv::new(cfg).unwrap();
        env.reset(Some(5));
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let (mut blocked, mut blocked_rate, mut clear_rate) = (0usize, 0.0f64, 0.0f64);
        for _ in 0..300 {
            let a = [rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)];
            let s = env.step(&a).unwrap();
            let r = s.info.rates_mbps[0];
            assert!(r.is_finite() && r >= 0.0);
            if s.info.source_los && s.info.user_los[0] {
                clear_rate = clear_rate.max(r);
            } else {
                blocked += 1;
                blocked_rate = blocked_rate.max(r);
            }
        }
        assert!(blocked > 0, "the walk never lost line of sight");
        rates.push((blocked_rate, clear_rate));
    }
    assert_eq!(rates[0].0, 0.0, "log-distance: a blocked slot has rate 0");
    assert!(rates[1].0 > 0.0 && rates[1].0 < rates[1].1, "UMi: blocked {:?}", rates[1]);
}

#[test]
fn user_paths_are_exogenous_two_policies_meet_the_same_users() {
    // A hovering UAV and one that flies about at random (so its blockage, and the
    // fading draws it takes, differ) see the same users at every slot of a seed,
    // over several episodes of one stream (`reset(None)` after the first).
    for users in [1, 3] {
        let cfg = UavIrsConfig::multi_user(users).unwrap();
        let mut hover = UavIrsEnv::new(cfg.clone()).unwrap();
        let mut wander = UavIrsEnv::new(cfg).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let mut served = [0usize; 2];
        for episode in 0..3 {
            let seed = (episode == 0).then_some(17);
            let start = hover.reset(seed).1.users_m.clone();
            assert_eq!(wander.reset(seed).1.users_m, start);
            let future = hover.future_user_paths(300);
            for (t, ahead) in future.iter().enumerate() {
                let a = [rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)];
                let sh = hover.step(&[0.0, 0.0, 0.0]).unwrap();
                served[0] += sh.info.rates_mbps.iter().filter(|r| **r > 0.0).count();
                let hu = sh.info.users_m.clone();
                let sw = wander.step(&a).unwrap();
                served[1] += sw.info.rates_mbps.iter().filter(|r| **r > 0.0).count();
                assert_eq!(hu, sw.info.users_m, "{users} users, episode {episode}, slot {t}");
                let f: Vec<[f64; 3]> = ahead.iter().map(|p| [p.x, p.y, 0.0]).collect();
                assert_eq!(hu, f, "future_user_paths, slot {t}");
            }
        }
        assert_ne!(served[0], served[1], "the two flights should meet different blockage");
    }
}

#[test]
fn relative_positions_and_line_of_sight_flags_extend_the_observation_when_asked() {
    let base = UavIrsConfig::multi_user(2).unwrap();
    // Off by default, and absent from the serialised config: old configs compare equal.
    assert!(!base.to_toml().unwrap().contains("obs_") && !serde_json::to_string(&base).unwrap().contains("obs_"));
    let cfg = UavIrsConfig { obs_relative: true, obs_los: true, time_in_obs: true, ..base.clone() };
    let mut env = UavIrsEnv::new(cfg.clone()).unwrap();
    let mut plain = UavIrsEnv::new(base).unwrap();
    assert_eq!(env.observation_space().dim(), 3 + 2 * 2 + 2 * 2 + (1 + 2) + 1);
    let (lo, hi) = env.city().flight_box();
    let check = |obs: &[f64], info: &airis_env::UavIrsInfo, plain: &[f64]| {
        assert_eq!(&obs[..7], &plain[..7], "the paper's part is unchanged");
        for (k, u) in info.users_m.iter().enumerate() {
            assert_eq!(obs[7 + 2 * k], ((u[0] - info.uav_m[0]) / (hi.x - lo.x)).clamp(-1.0, 1.0));
            assert_eq!(obs[8 + 2 * k], ((u[1] - info.uav_m[1]) / (hi.y - lo.y)).clamp(-1.0, 1.0));
        }
        assert_eq!(obs[11], if info.source_los { 1.0 } else { -1.0 });
        for (k, l) in info.user_los.iter().enumerate() {
            assert_eq!(obs[12 + k], if *l { 1.0 } else { -1.0 });
        }
        assert_eq!(obs[14], info.t as f64 / 300.0);
        assert!(obs.iter().all(|v| (-1.0..=1.0).contains(v)));
    };
    let (o, info) = env.reset(Some(5));
    let (o, info) = (o.to_vec(), info.clone());
    check(&o, &info, plain.reset(Some(5)).0);
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let mut seen = [false; 2];
    for _ in 0..300 {
        let a = [rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)];
        let s = env.step(&a).unwrap();
        let (o, info) = (s.obs.to_vec(), s.info.clone());
        let p = plain.step(&a).unwrap();
        assert!(same_outcome(&info, p.info));
        check(&o, &info, p.obs);
        seen[info.user_los[0] as usize] = true;
    }
    assert_eq!(seen, [true, true], "both flag values occur on a random flight");
}

#[test]
fn the_last_moves_extend_the_observation_and_survive_a_snapshot() {
    let base = UavIrsConfig::multi_user(2).unwrap();
    let cfg = UavIrsConfig { obs_velocity: true, obs_los: true, ..base.clone() };
    assert!(cfg.to_toml().unwrap().contains("obs_velocity") && !base.to_toml().unwrap().contains("obs_velocity"));
    let mut env = UavIrsEnv::new(cfg).unwrap();
    let mut plain = UavIrsEnv::new(base).unwrap();
    // The paper's 7, the LoS flags' 3, then the UAV's move (3) and each user's (2 x 2).
    assert_eq!(env.observation_space().dim(), 7 + 3 + 3 + 4);
    let d = env.config().max_displacement_m;
    assert!(env.reset(Some(9)).0[10..].iter().all(|v| *v == 0.0), "no move before the first slot");
    plain.reset(Some(9));
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let (mut uav, mut users) = (env.uav(), env.user_positions().collect::<Vec<_>>());
    for t in 0..120 {
        let a = [rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)];
        let s = env.step(&a).unwrap();
        let o = s.obs.to_vec();
        assert!(same_outcome(s.info, plain.step(&a).unwrap().info), "slot {t}: the outcome changed");
        let (u2, w2) = (env.uav(), env.user_positions().collect::<Vec<_>>());
        let want = [(u2.x - uav.x) / d, (u2.y - uav.y) / d, (u2.z - uav.z) / d];
        for (k, w) in want.iter().enumerate() {
            assert!((o[10 + k] - w).abs() < 1e-12, "slot {t}: UAV move {k}");
        }
        for (k, (p, q)) in w2.iter().zip(&users).enumerate() {
            assert!((o[13 + 2 * k] - (p.x - q.x) / d).abs() < 1e-12 && (o[14 + 2 * k] - (p.y - q.y) / d).abs() < 1e-12);
        }
        (uav, users) = (u2, w2);
        if t == 60 {
            // A snapshot carries the moves: a restored copy observes the same.
            let snap = env.snapshot();
            let mut copy = UavIrsEnv::new(env.config().clone()).unwrap();
            copy.reset(Some(1));
            copy.restore(&snap).unwrap();
            assert_eq!(snap.moves, o[10..], "the snapshot holds the observed moves");
            let mut twin = env.clone();
            assert_eq!(copy.step(&a).unwrap().obs, twin.step(&a).unwrap().obs);
            let mut bad = snap.clone();
            bad.moves.pop();
            assert!(copy.restore(&bad).unwrap_err().to_string().contains("moves"));
        }
    }
}

#[test]
fn gauss_markov_fading_at_rho_0_is_rician_and_its_state_survives_a_snapshot() {
    use airis_channel::Fading;
    // No buildings (configs/scenarios/open_city.toml): both hops always in line of sight.
    let with = |fading| {
        let mut c = UavIrsConfig::single_user();
        c.city.buildings_per_block = 0;
        c.channel.fading = fading;
        c
    };
    // Above the user, so that both hops are mostly in line of sight.
    let over_user = |env: &mut UavIrsEnv| {
        let u = env.user_positions().next().unwrap();
        env.set_uav(airis_geom::Point3::new(u.x, u.y, 60.0));
    };
    let fly = |cfg: UavIrsConfig, steps: usize| {
        let mut env = UavIrsEnv::new(cfg).unwrap();
        env.reset(Some(4));
        over_user(&mut env);
        let mut rng = ChaCha8Rng::seed_from_u64(8);
        (0..steps)
            .map(|_| {
                let a = [rng.random_range(-0.2..0.2), rng.random_range(-0.2..0.2), 0.0];
                env.step(&a).unwrap().reward.to_bits()
            })
            .collect::<Vec<_>>()
    };
    let rician = fly(with(Fading::Rician { k: 10.0 }), 120);
    assert!(rician.iter().filter(|r| **r != 0).count() > 60, "the flight keeps a link");
    assert_eq!(fly(with(Fading::GaussMarkov { k: 10.0, rho: 0.0 }), 120), rician, "rho = 0 draws as Rician");
    assert_ne!(fly(with(Fading::GaussMarkov { k: 10.0, rho: 0.95 }), 120), rician);
    // A snapshot carries the scattered terms: a restored copy continues identically.
    let cfg = with(Fading::GaussMarkov { k: 1.0, rho: 0.95 });
    let mut env = UavIrsEnv::new(cfg.clone()).unwrap();
    env.reset(Some(4));
    over_user(&mut env);
    for _ in 0..40 {
        env.step(&[0.0, 0.0, 0.0]).unwrap();
    }
    let snap = env.snapshot();
    assert_eq!(snap.fading.len(), 2);
    assert!(snap.fading.iter().all(Option::is_some), "both hops carry a live state");
    let mut copy = UavIrsEnv::new(cfg).unwrap();
    copy.reset(Some(9));
    copy.restore(&snap).unwrap();
    for _ in 0..30 {
        let (a, b) =
            (env.step(&[0.0, 0.0, 0.0]).unwrap().info.clone(), copy.step(&[0.0, 0.0, 0.0]).unwrap().info.clone());
        assert_eq!(a.rates_mbps, b.rates_mbps);
    }
    let mut bad = snap.clone();
    bad.fading.pop();
    assert!(copy.restore(&bad).unwrap_err().to_string().contains("fading"));
    // Without the stateful model, snapshots have no fading part (old ones read the same).
    let mut plain = UavIrsEnv::new(UavIrsConfig::single_user()).unwrap();
    plain.reset(Some(1));
    assert!(plain.snapshot().fading.is_empty());
}

/// The same slot outcome: the extension changes the observation only.
fn same_outcome(a: &airis_env::UavIrsInfo, b: &airis_env::UavIrsInfo) -> bool {
    a.rates_mbps == b.rates_mbps && a.energy_j.to_bits() == b.energy_j.to_bits() && a.users_m == b.users_m
}

#[test]
fn the_velocity_action_flies_heading_speed_and_climb_with_zero_at_the_speed_of_least_power() {
    let cfg = UavIrsConfig { action_mode: airis_env::ActionMode::Velocity, ..UavIrsConfig::single_user() };
    assert!(cfg.to_toml().unwrap().contains("action_mode = \"velocity\""));
    assert!(!UavIrsConfig::single_user().to_toml().unwrap().contains("action_mode"), "the default is not serialised");
    let (v_star, p_star) = airis_energy::PropulsionModel::new(cfg.energy).unwrap().min_power_speed();
    let mut env = UavIrsEnv::new(cfg).unwrap();
    // Start in the middle of the box so that no move is clipped.
    env.reset(Some(3));
    let mut s0 = airis_env::Snapshot::snapshot(&env);
    s0.info.uav_m = [310.0, 310.0, 100.0];
    airis_env::Snapshot::restore(&mut env, &s0).unwrap();
    let s = env.step(&[0.0, 0.0, 0.0]).unwrap();
    assert!((s.info.speed_m_s - v_star).abs() < 1e-9, "zero action: {} m/s", s.info.speed_m_s);
    assert!((s.info.energy_j - p_star).abs() < 1e-6, "at the least power: {} J", s.info.energy_j);
    assert!((s.info.uav_m[0] - (310.0 + v_star)).abs() < 1e-9 && (s.info.uav_m[1] - 310.0).abs() < 1e-9);
    // Heading pi/2 (a_0 = 0.5) flies north; a_1 = -1 hovers; a_2 = 1 climbs D_max / 3.
    let y = env.step(&[0.5, 0.0, 0.0]).unwrap().info.uav_m;
    assert!((y[1] - (310.0 + v_star)).abs() < 1e-9);
    let h = env.step(&[0.3, -1.0, 1.0]).unwrap().info.uav_m;
    assert!((h[0] - y[0]).abs() < 1e-9 && (h[1] - y[1]).abs() < 1e-9 && (h[2] - 110.0).abs() < 1e-9);
    // The planners fly displacements: they refuse this mode with a typed error.
    use airis_env::uav_irs::planner::{Foresight, Planner, SearchConfig};
    let p = Planner::new(Foresight::Causal, SearchConfig::default()).unwrap();
    assert!(p.fly(&mut env, 1, |_, _| {}).unwrap_err().to_string().contains("action_mode"));
}

#[test]
fn the_velocity_action_caps_the_horizontal_move_then_the_whole_move() {
    // docs/model.md 4.2: first the horizontal distance min(v* (1 + a_1) t_d, D_max),
    // then the 3-D move scaled to D_max. Issue 45's case: (0, 1, 1) at t_d = 2 s and
    // D_max = 30 m flies (28.4605, 0, 9.4868) m (a one-stage cap would give
    // (29.0689, 0, 7.4161)).
    let cfg = UavIrsConfig { action_mode: airis_env::ActionMode::Velocity, slot_s: 2.0, ..UavIrsConfig::single_user() };
    let mut env = UavIrsEnv::new(cfg).unwrap();
    env.reset(Some(3));
    let mut s0 = airis_env::Snapshot::snapshot(&env);
    s0.info.uav_m = [310.0, 310.0, 100.0];
    airis_env::Snapshot::restore(&mut env, &s0).unwrap();
    let u = env.step(&[0.0, 1.0, 1.0]).unwrap().info.uav_m;
    let flown = [u[0] - 310.0, u[1] - 310.0, u[2] - 100.0];
    let want = [30.0 * 3.0 / 10f64.sqrt(), 0.0, 30.0 / 10f64.sqrt()];
    for k in 0..3 {
        assert!((flown[k] - want[k]).abs() < 1e-9, "{flown:?}");
    }
    assert!((flown[0] - 28.4605).abs() < 1e-4 && (flown[2] - 9.4868).abs() < 1e-4);
}

#[test]
fn each_slots_fading_is_keyed_by_episode_slot_and_link_whatever_the_uav_did_before() {
    use airis_env::Snapshot;
    let cfg = UavIrsConfig::single_user();
    let source = airis_geom::Point3::from(cfg.source_m);
    let (mut a, mut b) = (UavIrsEnv::new(cfg.clone()).unwrap(), UavIrsEnv::new(cfg).unwrap());
    // A position whose source hop is blocked (no link: no draw) and one in the clear.
    let (lo, hi) = a.city().flight_box();
    let grid = (0..=30).flat_map(|i| (0..=30).map(move |j| (i, j)));
    let at = |(i, j): (i32, i32)| {
        airis_geom::Point3::new(lo.x + (hi.x - lo.x) * i as f64 / 30.0, lo.y + (hi.y - lo.y) * j as f64 / 30.0, lo.z)
    };
    a.reset(Some(7));
    let u = b.reset(Some(7)).1.users_m[0];
    let user = airis_geom::Point3::new(u[0], u[1], 0.0);
    let los = a.city().los();
    let blocked = grid.clone().map(at).find(|p| los.is_blocked(&source, p)).unwrap();
    let clear = grid
        .map(at)
        .map(|p| airis_geom::Point3::new(p.x, p.y, hi.z))
        .find(|p| !los.is_blocked(&source, p) && !los.is_blocked(&user, p))
        .unwrap();
    let place = |env: &mut UavIrsEnv, p: airis_geom::Point3| {
        let mut s = env.snapshot();
        s.info.uav_m = [p.x, p.y, p.z];
        env.restore(&s).unwrap();
    };
    place(&mut a, blocked);
    place(&mut b, clear);
    let sa = a.step(&[0.0, 0.0, 0.0]).unwrap().info.rates_mbps.clone();
    let sb = b.step(&[0.0, 0.0, 0.0]).unwrap().info.rates_mbps.clone();
    assert_eq!(sa, [0.0], "no link at the blocked position");
    assert!(sb[0] > 0.0, "a link in the clear");
    // Different histories (one slot drew, one did not), the same fading key.
    let (ka, kb) = (a.snapshot(), b.snapshot());
    assert_eq!(ka.fading_rng, kb.fading_rng);
    // So from the same state, the next slot's draws and rates are the same.
    a.restore(&kb).unwrap();
    let (ra, rb) = (
        a.step(&[0.3, -0.2, 0.1]).unwrap().info.rates_mbps.clone(),
        b.step(&[0.3, -0.2, 0.1]).unwrap().info.rates_mbps.clone(),
    );
    assert!(rb[0] > 0.0);
    assert_eq!(ra[0].to_bits(), rb[0].to_bits());
    // A continued episode (reset without a seed) gets a new key.
    let before = b.snapshot().fading_rng;
    b.reset(None);
    assert_ne!(b.snapshot().fading_rng, before);
    // A snapshot whose key advanced (written before the keyed draws) is refused.
    let mut old = kb.clone();
    rand::RngExt::random::<u64>(&mut old.fading_rng);
    assert!(a.restore(&old).unwrap_err().to_string().contains("fading_rng"));
}
