//! The committed results: their summary tables equal what the code computes from the
//! committed logs (so figures and tables cannot drift from the data), and a study run
//! in shards and merged gives the same tables as the unsharded run.

use airis::study::{RunOptions, StudyDef, Variant, load_runs, run_study, summary_markdown};
use std::path::{Path, PathBuf};

fn results() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("results")
}

#[test]
fn committed_summaries_equal_what_the_committed_logs_give() {
    let mut checked = 0;
    for def in airis::studies::all().unwrap() {
        let dir = results().join(&def.name);
        let Ok(want) = std::fs::read_to_string(dir.join("summary.md")) else { continue };
        let runs = load_runs(&dir).unwrap();
        assert!(!runs.is_empty(), "{}: a summary without runs", def.name);
        for r in &runs {
            assert!(r.dir.join("episodes.csv.gz").exists(), "{}: logs are committed compressed", r.dir.display());
            assert_eq!(r.rows.len(), r.done.episodes, "{}: the log has every episode", r.dir.display());
            assert!(r.done.commit.is_some(), "{}: done.json names its commit", r.dir.display());
        }
        assert_eq!(
            summary_markdown(&def, &dir, &runs).unwrap(),
            want,
            "{}: summary.md drifted from its logs",
            def.name
        );
        checked += 1;
    }
    assert!(checked >= 1, "no committed study under results/");
}

/// Drops the last cell (the wall time) of every table row.
fn without_wall_time(md: &str) -> String {
    md.lines()
        .map(|l| {
            if l.starts_with('|') {
                l.trim_end_matches('|').rsplit_once('|').map_or(l, |(a, _)| a).to_string()
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

fn tiny_def() -> StudyDef {
    let v = |name: &str, actor: &str| {
        Variant::from_toml_str(&format!(
            "name = \"{name}\"\nphase_mode = \"control\"\n[learner]\nalgo = \"ppo\"\nn_envs = 1\nn_steps = 20\nminibatch_size = 20\nhidden = [8]\nactor = \"{actor}\"\nrnn_hidden = 4\nseq_len = 10\n"
        ))
        .unwrap()
    };
    let scenario = airis::env::UavIrsConfig { horizon: 20, ..airis::env::UavIrsConfig::single_user() };
    StudyDef {
        name: "tiny".into(),
        variants: vec![v("A", "mlp"), v("B", "gru")],
        scenarios: vec![("one".into(), scenario)],
        quick_episodes: 4,
        first_seed: 1,
        only: vec![],
    }
}

fn copy_runs(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let p = e.unwrap().path();
        let q = to.join(p.file_name().unwrap());
        std::fs::create_dir_all(&q).unwrap();
        for f in std::fs::read_dir(&p).unwrap() {
            let f = f.unwrap().path();
            if f.is_file() {
                std::fs::copy(&f, q.join(f.file_name().unwrap())).unwrap();
            }
        }
    }
}

#[test]
fn three_shards_merged_give_the_unsharded_tables() {
    let root = std::env::temp_dir().join(format!("airis-shards-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let def = tiny_def();
    let runs = def.runs(3, 4);
    let opts =
        |out: PathBuf, shard| RunOptions { out, jobs: 1, shard, progress: false, checkpoint_every: 0, fresh: false };
    run_study(&runs, &opts(root.join("whole"), (0, 1))).unwrap();
    let merged = root.join("merged");
    for i in 0..3 {
        let out = root.join(format!("shard{i}"));
        let done = run_study(&runs, &opts(out.clone(), (i, 3))).unwrap();
        assert_eq!(done.len(), 2, "shard {i} of 6 runs");
        copy_runs(&out, &merged);
    }
    let (whole_dir, merged_dir) = (root.join("whole"), merged);
    let (whole, merged) = (load_runs(&whole_dir).unwrap(), load_runs(&merged_dir).unwrap());
    assert_eq!(whole.len(), 6);
    assert_eq!(merged.len(), 6);
    for (a, b) in whole.iter().zip(&merged) {
        assert_eq!(a.rows, b.rows, "{}: the shard's log differs", a.dir.display());
    }
    let a = summary_markdown(&def, &whole_dir, &whole).unwrap();
    let b = summary_markdown(&def, &merged_dir, &merged).unwrap();
    assert!(a.contains("| A |") && a.contains("| B |"), "{a}");
    assert_eq!(without_wall_time(&a), without_wall_time(&b));
    let _ = std::fs::remove_dir_all(&root);
}

/// Every committed run of a shipped variant still reads as that variant: its stored
/// `run.json` (the off-policy ones in the flat shape of airis 0.1, with every
/// algorithm's fields) parses, and equals what `configs/` gives now, so re-running a
/// study over `results/` recognises its finished runs.
#[test]
fn committed_runs_still_match_their_shipped_variants() {
    let mut checked = std::collections::BTreeMap::new();
    for study in std::fs::read_dir(results()).unwrap() {
        let study = study.unwrap().path();
        let Ok(runs) = std::fs::read_dir(&study) else { continue };
        for run in runs {
            let run = run.unwrap().path();
            let Ok(text) = std::fs::read_to_string(run.join("run.json")) else { continue };
            let name = run.file_name().unwrap().to_string_lossy().into_owned();
            let stem = name.split("__").next().unwrap();
            if !airis::variants::FILES.iter().any(|(s, _)| *s == stem) {
                continue;
            }
            let json: serde_json::Value = serde_json::from_str(&text).unwrap();
            let stored: Variant =
                serde_json::from_value(json["variant"].clone()).unwrap_or_else(|e| panic!("{}: {e}", run.display()));
            let now = airis::variants::get(stem).unwrap();
            assert_eq!(stored.learner, now.learner, "{}: the learner differs from configs/{stem}.toml", run.display());
            *checked.entry(stored.learner.name()).or_insert(0) += 1;
        }
    }
    for algo in ["ppo", "sac", "td3", "ddpg"] {
        assert!(checked.get(algo).is_some_and(|n| *n >= 3), "too few committed {algo} runs: {checked:?}");
    }
}
