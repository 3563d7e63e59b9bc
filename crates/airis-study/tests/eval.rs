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
