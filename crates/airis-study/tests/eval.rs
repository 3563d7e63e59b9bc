//! The evaluation protocol: evaluating during training changes nothing of the
//! training run, `eval.csv` holds every evaluation point, `done.json` the final
//! held-out return, and the planners' files are kept, or recomputed when what they
//! were computed from changes.

use airis_env::UavIrsConfig;
use airis_study::eval::{EvalProtocol, EvalRow, final_rows};
use airis_study::planners::{load_planners, run_planners};
use airis_study::{RunMode, RunSpec, Variant, run_one};
use indicatif::ProgressBar;

fn spec(every: usize) -> RunSpec {
    let variant = Variant::from_toml_str(
        "name = \"t\"\nphase_mode = \"control\"\n[learner]\nalgo = \"ppo\"\nn_envs = 1\nn_steps = 40\nminibatch_size = 20\nhidden = [8]\nactor = \"gru\"\nrnn_hidden = 4\nseq_len = 5\n",
    )
    .unwrap();
    let scenario = UavIrsConfig { horizon: 20, ..UavIrsConfig::single_user() };
    RunSpec {
        variant,
        scenario_name: "s".into(),
        scenario,
        seed: 2,
        episodes: 12,
        eval: EvalProtocol { every, episodes: 3 },
    }
}

fn scratch(tag: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("airis-eval-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn evaluating_during_training_changes_nothing_and_eval_csv_has_every_point() {
    let bar = ProgressBar::hidden();
    let (a, b) = (scratch("every5"), scratch("end"));
    let done_a = run_one(&spec(5), &a, &bar, None, RunMode::default()).unwrap();
    let done_b = run_one(&spec(0), &b, &bar, None, RunMode::default()).unwrap();
    for f in ["episodes.csv", "trajectory.csv"] {
        assert_eq!(std::fs::read(a.join(f)).unwrap(), std::fs::read(b.join(f)).unwrap(), "{f} changed");
    }
    let rows = EvalRow::read_dir(&a).unwrap();
    // Two episodes per PPO update: evaluations after 6 and 10 episodes (the first
    // boundaries past 5 and 10), then at the end (12), three episodes each.
    let points: Vec<usize> = rows.iter().map(|r| r.train_episode).collect();
    assert_eq!(points, [6, 6, 6, 10, 10, 10, 12, 12, 12]);
    assert_eq!(rows.iter().map(|r| r.episode).collect::<Vec<_>>(), [0, 1, 2, 0, 1, 2, 0, 1, 2]);
    let last = final_rows(&rows);
    let mean = last.iter().map(|r| r.m.ret).sum::<f64>() / 3.0;
    assert_eq!(done_a.held_out_return, Some(mean));
    // The final evaluation is the same with or without the earlier ones.
    assert_eq!(final_rows(&EvalRow::read_dir(&b).unwrap()), last);
    assert_eq!(done_a.held_out_return, done_b.held_out_return);
    for d in [a, b] {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn planners_files_are_kept_or_recomputed_by_their_identity() {
    let dir = scratch("planners");
    let sc = UavIrsConfig { horizon: 15, ..UavIrsConfig::single_user() };
    let p = EvalProtocol { every: 0, episodes: 2 };
    assert!(run_planners(&dir, "one user", &sc, p, 2).unwrap() > 0.0);
    let first = load_planners(&dir, "one user").unwrap();
    assert_eq!(first.iter().map(|r| r.name.as_str()).collect::<Vec<_>>(), ["clairvoyant", "causal"]);
    assert!(first.iter().all(|r| r.rows.len() == 2 && r.rows.iter().all(|e| e.m.ret > 0.0 && e.m.violations == 0.0)));
    assert_eq!(run_planners(&dir, "one user", &sc, p, 1).unwrap(), 0.0, "kept: nothing changed");
    let three = EvalProtocol { episodes: 3, ..p };
    assert!(run_planners(&dir, "one user", &sc, three, 1).unwrap() > 0.0, "recomputed for another protocol");
    let again = load_planners(&dir, "one user").unwrap();
    assert_eq!(again[0].rows[..2], first[0].rows[..], "the same episodes give the same rows");
    assert!(load_planners(&dir, "another").unwrap().is_empty());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_edited_or_stale_planners_csv_never_reaches_a_summary() {
    use airis_study::planners::load_planners_for;
    let dir = scratch("planners-stale");
    let sc = UavIrsConfig { horizon: 15, ..UavIrsConfig::single_user() };
    let p = EvalProtocol { every: 0, episodes: 2 };
    assert!(run_planners(&dir, "one", &sc, p, 2).unwrap() > 0.0);
    let csv = dir.join("planners/one.csv");
    let good = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(load_planners_for(&dir, "one", &sc, p).unwrap(), load_planners(&dir, "one").unwrap());
    // An edited row (a clairvoyant return of 510.44): refused on reading, recomputed on running.
    let line = good.lines().nth(1).unwrap();
    let cells: Vec<&str> = line.split(',').collect();
    let edited = good.replacen(line, &line.replacen(cells[3], "510.44", 1), 1);
    assert_ne!(edited, good);
    std::fs::write(&csv, &edited).unwrap();
    let e = load_planners(&dir, "one").unwrap_err().to_string();
    assert!(e.contains("edited or replaced") && e.contains("one.csv"), "{e}");
    assert!(run_planners(&dir, "one", &sc, p, 2).unwrap() > 0.0, "an edited csv is recomputed, not kept");
    assert_eq!(std::fs::read_to_string(&csv).unwrap(), good);
    // A 3-episode csv beside the 2-episode json.
    let json = dir.join("planners/one.json");
    let two_json = std::fs::read_to_string(&json).unwrap();
    assert!(run_planners(&dir, "one", &sc, EvalProtocol { episodes: 3, ..p }, 2).unwrap() > 0.0);
    std::fs::write(&json, &two_json).unwrap();
    assert!(load_planners(&dir, "one").unwrap_err().to_string().contains("edited or replaced"));
    assert!(run_planners(&dir, "one", &sc, p, 2).unwrap() > 0.0, "the pair is recomputed");
    // Read for another protocol or scenario (as `--plot-only` does): refused, naming why.
    let e = load_planners_for(&dir, "one", &sc, EvalProtocol { episodes: 3, ..p }).unwrap_err().to_string();
    assert!(e.contains("2 held-out episodes, the runs 3"), "{e}");
    let other = UavIrsConfig { horizon: 16, ..sc.clone() };
    assert!(load_planners_for(&dir, "one", &other, p).unwrap_err().to_string().contains("another scenario"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_planners_identity_holds_the_buildings_files_content_not_its_path() {
    let dir = scratch("planners-city");
    std::fs::create_dir_all(&dir).unwrap();
    let city = airis_geom::City::generate(&airis_geom::CityConfig::default()).unwrap();
    let blocks = dir.join("blocks.json");
    std::fs::write(&blocks, city.to_json()).unwrap();
    let sc = UavIrsConfig { horizon: 10, buildings_file: Some(blocks.clone()), ..UavIrsConfig::single_user() };
    let p = EvalProtocol { every: 0, episodes: 1 };
    assert!(run_planners(&dir, "city", &sc, p, 2).unwrap() > 0.0);
    assert_eq!(run_planners(&dir, "city", &sc, p, 2).unwrap(), 0.0, "kept");
    // Another city in the same file: recomputed, not kept with the old city's rows.
    let mut other = airis_geom::CityConfig::default();
    other.seed += 1;
    std::fs::write(&blocks, airis_geom::City::generate(&other).unwrap().to_json()).unwrap();
    let e = airis_study::planners::load_planners_for(&dir, "city", &sc, p).unwrap_err().to_string();
    assert!(e.contains("another buildings file's content"), "{e}");
    assert!(run_planners(&dir, "city", &sc, p, 2).unwrap() > 0.0, "recomputed for the new city");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_fifo_at_a_planners_file_is_an_error_not_a_hang() {
    let dir = scratch("planners-fifo");
    std::fs::create_dir_all(dir.join("planners")).unwrap();
    let fifo = dir.join("planners/one.json");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status().unwrap();
    assert!(made.success());
    std::fs::write(dir.join("planners/one.csv"), "x").unwrap();
    let e = load_planners(&dir, "one").unwrap_err().to_string();
    assert!(e.contains("one.json"), "{e}");
    // Running the planners replaces the pair (the FIFO is never opened).
    let sc = UavIrsConfig { horizon: 10, ..UavIrsConfig::single_user() };
    assert!(run_planners(&dir, "one", &sc, EvalProtocol { every: 0, episodes: 1 }, 1).unwrap() > 0.0);
    assert!(std::fs::metadata(&fifo).unwrap().is_file());
    let _ = std::fs::remove_dir_all(&dir);
}
