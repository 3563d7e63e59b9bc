//! The real-district scenarios (configs/scenarios/helsinki*.toml): their numbers
//! follow the documented rules, the env runs on them, users stay on the streets, and
//! the same seed gives the same episode.

use airis_env::{Env, UavIrsConfig, UavIrsEnv, check_env};
use airis_geom::osm::District;
use airis_geom::{Point2, Point3};
use std::path::PathBuf;

fn scenario(name: &str) -> UavIrsConfig {
    let p = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../configs/scenarios")).join(name);
    UavIrsConfig::from_file(p).unwrap()
}

/// The rules of docs/model.md 1.5, applied to the scenario's own district.
fn check_rules(cfg: &UavIrsConfig, starts: &[(f64, f64)]) {
    let osm = cfg.city.osm.as_ref().unwrap();
    let d = District::load(osm).unwrap();
    assert_eq!([cfg.city.size_x_m, cfg.city.size_y_m], d.size_m, "the area is the box's size");
    assert_eq!((cfg.city.z_min_m, cfg.city.z_max_m), d.flight_band_m(10.0, 40.0), "the flight band");
    let su = d.base_station_m(250.0, 3.0).unwrap();
    assert_eq!(cfg.source_m, [su.x, su.y, su.z], "the base station");
    let env = UavIrsEnv::new(cfg.clone()).unwrap();
    let g = env.city().roads().graph().unwrap();
    for (u, &(fx, fy)) in cfg.users_m.iter().zip(starts) {
        let j = g.junction_near(&Point2::new(fx * d.size_m[0], fy * d.size_m[1])).unwrap();
        assert_eq!(*u, [j.x, j.y], "a user's start");
    }
}

const STARTS: [(f64, f64); 5] = [(0.5, 0.5), (0.25, 0.25), (0.75, 0.25), (0.25, 0.75), (0.75, 0.75)];

#[test]
fn the_helsinki_scenarios_follow_their_rules() {
    check_rules(&scenario("helsinki.toml"), &STARTS[..1]);
    check_rules(&scenario("helsinki_five_users.toml"), &STARTS);
}

#[test]
fn the_env_runs_on_the_real_district_and_repeats_itself() {
    let cfg = scenario("helsinki_five_users.toml");
    let mut env = UavIrsEnv::new(cfg.clone()).unwrap();
    check_env(&mut env, 5, 300).unwrap();
    let run = |seed: u64| {
        let mut env = UavIrsEnv::new(cfg.clone()).unwrap();
        env.reset(Some(seed));
        let (mut ret, mut blocked, mut steps) = (0.0, 0usize, 0usize);
        let users = loop {
            let s = env.step(&[0.3, 0.2, 0.0]).unwrap();
            ret += s.reward;
            steps += 1;
            blocked += s.info.user_los.iter().filter(|l| !**l).count();
            for u in &s.info.users_m {
                assert!(env_on_street(&cfg, u), "a user left the streets: {u:?}");
            }
            if s.terminated || s.truncated {
                break s.info.users_m.clone();
            }
        };
        (ret, blocked, steps, users)
    };
    let (a, b) = (run(7), run(7));
    assert_eq!(a.0.to_bits(), b.0.to_bits());
    assert_eq!(a.3, b.3);
    assert!(a.0.is_finite());
    // Real buildings block some of the user links, not all of them.
    assert!(a.1 > 0 && a.1 < a.2 * 5, "{} of {} user links blocked", a.1, a.2 * 5);
    assert_ne!(run(8).3, a.3, "another seed walks the users elsewhere");
}

fn env_on_street(cfg: &UavIrsConfig, u: &[f64; 3]) -> bool {
    thread_local!(static ENV: std::cell::OnceCell<UavIrsEnv> = const { std::cell::OnceCell::new() });
    ENV.with(|e| {
        e.get_or_init(|| UavIrsEnv::new(cfg.clone()).unwrap()).city().roads().is_on_road(&Point2::new(u[0], u[1]))
    })
}

#[test]
fn the_base_station_sees_over_the_city() {
    let cfg = scenario("helsinki.toml");
    let env = UavIrsEnv::new(cfg.clone()).unwrap();
    let su = Point3::from(cfg.source_m);
    // From its roof mast, the station sees most of the flight box's floor.
    let mut clear = 0;
    for i in 0..20 {
        for j in 0..20 {
            let p = Point3::new(
                cfg.city.size_x_m * (i as f64 + 0.5) / 20.0,
                cfg.city.size_y_m * (j as f64 + 0.5) / 20.0,
                80.0,
            );
            clear += usize::from(!env.city().los().is_blocked(&su, &p));
        }
    }
    assert!(clear > 300, "{clear} of 400");
}
