//! The trace format and the small-input fixes: reset lines, a BOM, row numbers for
//! bad actions, the city dump loading back, buildings-file errors naming the field,
//! and a FIFO refused instead of read forever.

use airis::env::{UavIrsConfig, UavIrsEnv};
use airis::trace::{Actions, read_actions, trace};

fn scratch(tag: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("airis-trace-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn a_bom_does_not_drop_the_first_action_row_and_bad_rows_are_named() {
    let d = scratch("csv");
    let p = d.join("a.csv");
    std::fs::write(&p, "\u{feff}0.5,0.25,-1\n0,0,0\n").unwrap();
    assert_eq!(read_actions(&p, 3).unwrap(), vec![vec![0.5, 0.25, -1.0], vec![0.0, 0.0, 0.0]]);
    std::fs::write(&p, "dx,dy,dz\n0,0,0\n\n0,nan,0\n").unwrap();
    let e = read_actions(&p, 3).unwrap_err();
    assert!(e.contains("row 2 (line 4), value 2: NaN is not finite"), "{e}");
    std::fs::write(&p, "0,0\n").unwrap();
    assert!(read_actions(&p, 3).unwrap_err().contains("row 1 (line 1) has 2 values"));
    let j = d.join("a.json");
    std::fs::write(&j, "[[0,0,0],[0,1e999,0]]").unwrap();
    assert!(read_actions(&j, 3).is_err(), "JSON 1e999 must not pass as a finite action");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn every_episode_starts_with_a_reset_line_holding_the_start_state() {
    let mut env = UavIrsEnv::new(UavIrsConfig { horizon: 2, ..UavIrsConfig::single_user() }).unwrap();
    let mut out = Vec::new();
    let n = trace(&mut env, &Actions::Random, 5, 3, &mut out).unwrap();
    assert_eq!(n, 5);
    let lines: Vec<serde_json::Value> =
        String::from_utf8(out).unwrap().lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    let ts: Vec<u64> = lines.iter().map(|l| l["t"].as_u64().unwrap()).collect();
    assert_eq!(ts, [0, 1, 2, 0, 1, 2, 0, 1]);
    for l in lines.iter().filter(|l| l["t"] == 0) {
        assert_eq!(l["reset"], true);
        assert!(l["info"]["uav_m"].is_array(), "the reset line carries the UAV's start: {l}");
        assert_eq!(l["obs"].as_array().unwrap().len(), 5);
    }
    // The same seed gives the same trace.
    let (mut a, mut b) = (Vec::new(), Vec::new());
    trace(&mut UavIrsEnv::new(UavIrsConfig::single_user()).unwrap(), &Actions::Random, 20, 9, &mut a).unwrap();
    trace(&mut UavIrsEnv::new(UavIrsConfig::single_user()).unwrap(), &Actions::Random, 20, 9, &mut b).unwrap();
    assert_eq!(a, b);
}

#[test]
fn the_city_dump_loads_back_as_a_buildings_file() {
    let d = scratch("city");
    let env = UavIrsEnv::new(UavIrsConfig::single_user()).unwrap();
    let p = d.join("city.json");
    std::fs::write(&p, env.city().to_json()).unwrap();
    let back = UavIrsEnv::new(UavIrsConfig { buildings_file: Some(p), ..UavIrsConfig::single_user() }).unwrap();
    assert_eq!(back.city().buildings(), env.city().buildings());
    // A bad buildings file names the building and the field.
    let cfg = airis::geom::CityConfig::default();
    let e =
        airis::geom::City::from_json_str(&cfg, r#"{"buildings": [{"min": [0, 0], "max": [1, 1, 1]}]}"#).unwrap_err();
    assert!(e.to_string().contains("buildings[0]"), "{e}");
    let e = airis::geom::City::from_json_str(&cfg, r#"{"buildings": [], "roads": 1}"#).unwrap_err();
    assert!(e.to_string().contains("unknown field `roads`"), "{e}");
    let _ = std::fs::remove_dir_all(&d);
}

#[cfg(unix)]
#[test]
fn a_fifo_is_refused_instead_of_read_forever() {
    let d = scratch("fifo");
    let fifo = d.join("scenario.toml");
    let ok = std::process::Command::new("mkfifo").arg(&fifo).status().map(|s| s.success()).unwrap_or(false);
    if !ok {
        eprintln!("mkfifo unavailable: skipped");
        return;
    }
    let e = UavIrsConfig::from_file(&fifo).unwrap_err();
    assert!(e.to_string().contains("not a regular file"), "{e}");
    assert!(airis::study::Variant::from_file(&fifo).unwrap_err().to_string().contains("not a regular file"));
    assert!(read_actions(&fifo, 3).unwrap_err().contains("not a regular file"));
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn the_random_policy_has_its_own_stream_and_reset_lines_hold_the_start_line_of_sight() {
    use airis::env::Env;
    let cfg = UavIrsConfig::multi_user(3).unwrap();
    let mut env = UavIrsEnv::new(cfg.clone()).unwrap();
    let mut out = Vec::new();
    trace(&mut env, &Actions::Random, 1, 4, &mut out).unwrap();
    let lines: Vec<serde_json::Value> =
        String::from_utf8(out).unwrap().lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    let (reset, step) = (&lines[0], &lines[1]);
    // The first action is the policy stream's own draw, not the env's start draw
    // (the scaled start position).
    let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(airis::env::child_seed(
        4,
        airis::env::SeedPurpose::Baseline,
        0,
    ));
    let mut want = vec![0.0; 3];
    env.action_space().sample_into(&mut rng, &mut want);
    let action: Vec<f64> = step["action"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    assert_eq!(action, want);
    let start: Vec<f64> = reset["obs"].as_array().unwrap()[..3].iter().map(|v| v.as_f64().unwrap()).collect();
    assert_ne!(action, start);
    // The reset line's line-of-sight flags are the start state's, from the geometry.
    let mut fresh = UavIrsEnv::new(cfg).unwrap();
    let info = fresh.reset(Some(4)).1.clone();
    let uav = airis::geom::Point3::new(info.uav_m[0], info.uav_m[1], info.uav_m[2]);
    let los = fresh.city().los();
    for (k, u) in info.users_m.iter().enumerate() {
        let clear = !los.is_blocked(&airis::geom::Point3::new(u[0], u[1], 0.0), &uav);
        assert_eq!(reset["info"]["user_los"][k], clear, "user {k}");
    }
    assert_eq!(reset["info"]["rates_mbps"], serde_json::json!([0.0, 0.0, 0.0]), "no slot served yet");
}
