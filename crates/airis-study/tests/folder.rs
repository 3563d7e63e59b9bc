//! The run folder as a unit: two processes on one folder, a resume under another
//! scenario or seed, a rerun of a finished folder, missing pieces, symlinks, and a
//! study rerun with another budget. Each refused command must leave every file as
//! it was.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

const VARIANT: &str = r#"
name = "PPO-small"
phase_mode = "control"
[learner]
algo = "ppo"
n_envs = 1
n_steps = 60
epochs = 1
minibatch_size = 60
hidden = [16, 16]
"#;

fn scratch(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("airis-folder-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    std::fs::write(d.join("variant.toml"), VARIANT).unwrap();
    for (name, horizon) in [("scenario.toml", 60), ("other.toml", 30)] {
        let s = airis_env::UavIrsConfig { horizon, ..airis_env::UavIrsConfig::single_user() };
        std::fs::write(d.join(name), s.to_toml().unwrap()).unwrap();
    }
    d
}

fn command(root: &Path, out: &Path, extra: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_airis-run"));
    c.arg("--variant").arg(root.join("variant.toml"));
    c.args(["--checkpoint-every", "1"]);
    c.arg("--out").arg(out).stdout(Stdio::null()).stderr(Stdio::piped());
    let has_scenario = extra.contains(&"--scenario");
    if !has_scenario {
        c.arg("--scenario").arg(root.join("scenario.toml"));
    }
    for a in extra {
        c.arg(a);
    }
    c
}

fn run(root: &Path, out: &Path, extra: &[&str]) -> Output {
    command(root, out, extra).output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Every file under `dir` (but the lock) with its bytes.
fn snapshot(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if p.file_name().is_some_and(|n| n != ".lock") {
                out.insert(p.clone(), std::fs::read(&p).unwrap());
            }
        }
    }
    out
}

fn rows(out: &Path) -> usize {
    std::fs::read_to_string(out.join("episodes.csv")).map(|t| t.lines().count().saturating_sub(1)).unwrap_or(0)
}

/// Starts a long run and kills it once it has a checkpoint and some rows.
fn interrupted(root: &Path, out: &Path) {
    let mut child = command(root, out, &["--episodes", "3000"]).spawn().unwrap();
    let t0 = Instant::now();
    while !(rows(out) >= 4 && out.join("checkpointed").exists()) && t0.elapsed() < Duration::from_secs(120) {
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(out.join("checkpoint/state.json").exists(), "no checkpoint before the kill");
}

#[test]
fn a_second_process_on_a_locked_folder_gets_a_clear_error() {
    let root = scratch("lock");
    let out = root.join("run");
    let mut a = command(&root, &out, &["--episodes", "3000"]).spawn().unwrap();
    let t0 = Instant::now();
    while rows(&out) < 2 && t0.elapsed() < Duration::from_secs(120) {
        std::thread::sleep(Duration::from_millis(5));
    }
    let b = run(&root, &out, &["--episodes", "3000"]);
    let still_running = a.try_wait().unwrap().is_none();
    a.kill().unwrap();
    a.wait().unwrap();
    assert!(still_running, "the first process ended before the second started");
    assert_eq!(b.status.code(), Some(2), "{}", stderr(&b));
    assert!(stderr(&b).contains("locked by another process"), "{}", stderr(&b));
    // The lock dies with its process: the run resumes at once.
    let c = run(&root, &out, &["--episodes", "8"]);
    assert_eq!(c.status.code(), Some(2), "a changed budget must be refused: {}", stderr(&c));
    assert!(stderr(&c).contains("`episodes`"), "{}", stderr(&c));
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn resuming_under_another_scenario_or_seed_is_refused_and_changes_nothing() {
    let root = scratch("identity");
    let out = root.join("run");
    interrupted(&root, &out);
    let before = snapshot(&out);
    let other = root.join("other.toml");
    let o = run(&root, &out, &["--episodes", "3000", "--scenario", other.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("holds another run") && stderr(&o).contains("scenario"), "{}", stderr(&o));
    assert_eq!(snapshot(&out), before, "a refused resume changed a file");
    let o = run(&root, &out, &["--episodes", "3000", "--seed", "9"]);
    assert!(stderr(&o).contains("`seed` is 1 there, 9 here"), "{}", stderr(&o));
    assert_eq!(snapshot(&out), before, "a refused resume (another seed) changed a file");
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn missing_pieces_of_an_interrupted_run_are_errors_not_restarts() {
    let root = scratch("pieces");
    let out = root.join("run");
    interrupted(&root, &out);
    let backup = root.join("backup");
    copy_dir(&out, &backup);
    for (remove, says) in [
        ("checkpoint/state.json", "without its `state.json`"),
        ("episodes.csv", "without `episodes.csv`"),
        ("checkpoint", "the checkpoint this run wrote is gone"),
    ] {
        let p = out.join(remove);
        if p.is_dir() {
            std::fs::remove_dir_all(&p).unwrap();
        } else {
            std::fs::remove_file(&p).unwrap();
        }
        let before = snapshot(&out);
        let o = run(&root, &out, &["--episodes", "3000"]);
        assert_eq!(o.status.code(), Some(2), "{remove}: {}", stderr(&o));
        assert!(stderr(&o).contains(says), "{remove}: {}", stderr(&o));
        assert_eq!(snapshot(&out), before, "{remove}: a refused resume changed a file");
        std::fs::remove_dir_all(&out).unwrap();
        copy_dir(&backup, &out);
    }
    // An episodes.csv edited under the checkpoint is caught at the cut point.
    let csv = out.join("episodes.csv");
    let mut text = std::fs::read(&csv).unwrap();
    let k = text.iter().position(|b| *b == b'\n').unwrap() + 3;
    text[k] = if text[k] == b'9' { b'8' } else { b'9' };
    std::fs::write(&csv, &text).unwrap();
    let o = run(&root, &out, &["--episodes", "3000"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("edited or replaced"), "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(&root);
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let p = e.unwrap().path();
        let q = to.join(p.file_name().unwrap());
        if p.is_dir() { copy_dir(&p, &q) } else { std::fs::copy(&p, &q).map(|_| ()).unwrap() }
    }
}

#[test]
fn rerunning_a_finished_folder_is_a_no_op_unless_fresh() {
    let root = scratch("finished");
    let out = root.join("run");
    let o = run(&root, &out, &["--episodes", "6"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let before = snapshot(&out);
    assert!(before.contains_key(&out.join("done.json")));
    let o = run(&root, &out, &["--episodes", "6"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(snapshot(&out), before, "a rerun of a finished folder changed a file");
    // --fresh retrains; the same seed gives the same run.
    let done = out.join("done.json");
    std::fs::write(&done, std::fs::read_to_string(&done).unwrap().replace("\"episodes\": 6", "\"episodes\": 6 "))
        .unwrap();
    let o = run(&root, &out, &["--episodes", "6", "--fresh"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let after = snapshot(&out);
    assert_eq!(after.get(&out.join("episodes.csv")), before.get(&out.join("episodes.csv")));
    assert!(!std::fs::read_to_string(&done).unwrap().contains("\"episodes\": 6 "), "--fresh kept the old done.json");
    let _ = std::fs::remove_dir_all(&root);
}

#[cfg(unix)]
#[test]
fn outputs_are_never_written_through_a_symlink() {
    let root = scratch("symlink");
    let out = root.join("run");
    std::fs::create_dir_all(&out).unwrap();
    let outside = root.join("outside.csv");
    std::fs::write(&outside, "keep me").unwrap();
    std::os::unix::fs::symlink(&outside, out.join("episodes.csv")).unwrap();
    let o = run(&root, &out, &["--episodes", "4"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("symlink"), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&outside).unwrap(), "keep me");
    let _ = std::fs::remove_dir_all(&root);
}

#[cfg(unix)]
#[test]
fn a_link_planted_at_an_atomic_writes_temporary_file_is_not_followed() {
    // `run.json` and `done.json` are written through `run.tmp-write` and
    // `done.tmp-write`: links planted there must be replaced, not written through.
    let root = scratch("tmp-link");
    let out = root.join("run");
    std::fs::create_dir_all(&out).unwrap();
    let outside = root.join("outside.json");
    std::fs::write(&outside, "keep me").unwrap();
    for tmp in ["run.tmp-write", "done.tmp-write"] {
        std::os::unix::fs::symlink(&outside, out.join(tmp)).unwrap();
    }
    let o = run(&root, &out, &["--episodes", "2"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&outside).unwrap(), "keep me");
    assert!(std::fs::read_to_string(out.join("run.json")).unwrap().contains("\"seed\""));
    assert!(out.join("done.json").exists() && !out.join("run.tmp-write").exists());
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn a_study_rerun_with_another_budget_names_the_runs_and_changes_nothing() {
    let root = scratch("budget");
    let variant = airis_study::Variant::from_toml_str(VARIANT).unwrap();
    let scenario = airis_env::UavIrsConfig { horizon: 60, ..airis_env::UavIrsConfig::single_user() };
    let grid = |episodes| {
        airis_study::grid(std::slice::from_ref(&variant), &[("s".into(), scenario.clone())], &[1, 2], episodes)
    };
    let opts = airis_study::RunOptions {
        out: root.join("study"),
        jobs: 2,
        shard: (0, 1),
        progress: false,
        checkpoint_every: 0,
        fresh: false,
    };
    assert_eq!(airis_study::run_study(&grid(3), &opts).unwrap().len(), 2);
    let before = snapshot(&opts.out);
    let err = airis_study::run_study(&grid(5), &opts).unwrap_err().to_string();
    assert!(err.contains("2 run folders hold other runs") && err.contains("`episodes` is 3 there, 5 here"), "{err}");
    assert_eq!(snapshot(&opts.out), before);
    let fresh = airis_study::RunOptions { fresh: true, ..opts.clone() };
    let done = airis_study::run_study(&grid(5), &fresh).unwrap();
    assert!(done.iter().all(|(_, d)| d.episodes == 5));
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn exporting_a_study_onto_itself_or_through_a_link_to_it_is_refused_and_changes_nothing() {
    let root = scratch("export-self");
    let variant = airis_study::Variant::from_toml_str(VARIANT).unwrap();
    let scenario = airis_env::UavIrsConfig { horizon: 30, ..airis_env::UavIrsConfig::single_user() };
    let def = airis_study::StudyDef {
        name: "s".into(),
        variants: vec![variant.clone()],
        scenarios: vec![("one".into(), scenario.clone())],
        quick_episodes: 2,
        first_seed: 1,
        only: vec![],
    };
    let opts = airis_study::RunOptions {
        out: root.join("study"),
        jobs: 1,
        shard: (0, 1),
        progress: false,
        checkpoint_every: 0,
        fresh: false,
    };
    airis_study::run_study(&def.runs(1, 2), &opts).unwrap();
    let before = snapshot(&opts.out);
    let err = airis_study::export(&def, &opts.out, &opts.out).unwrap_err().to_string();
    assert!(err.contains("--export") && err.contains("other than the study folder"), "{err}");
    assert_eq!(snapshot(&opts.out), before, "nothing changed");
    #[cfg(unix)]
    {
        let link = root.join("link");
        std::os::unix::fs::symlink(&opts.out, &link).unwrap();
        let err = airis_study::export(&def, &opts.out, &root.join("link/.")).unwrap_err().to_string();
        assert!(err.contains("other than the study folder"), "{err}");
        assert_eq!(snapshot(&opts.out), before, "nothing changed through the link");
    }
    // A real export elsewhere still works, and holds the evaluations.
    assert_eq!(airis_study::export(&def, &opts.out, &root.join("exported")).unwrap(), 1);
    let run = std::fs::read_dir(root.join("exported")).unwrap().flatten().find(|e| e.path().join("run.json").exists());
    assert!(run.unwrap().path().join("eval.csv").exists());
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn fresh_on_a_folder_airis_did_not_create_is_refused_and_changes_nothing() {
    // A user's folder with a `checkpoint/` and an `episodes.csv` of its own, and no
    // `run.json`: `--fresh` must not remove them.
    let root = scratch("fresh-foreign");
    let out = root.join("mine");
    std::fs::create_dir_all(out.join("checkpoint")).unwrap();
    std::fs::write(out.join("checkpoint/precious.bin"), "data").unwrap();
    std::fs::write(out.join("episodes.csv"), "my own log").unwrap();
    let before = snapshot(&out);
    for extra in [&["--episodes", "2", "--fresh"][..], &["--episodes", "2"][..]] {
        let o = run(&root, &out, extra);
        assert_eq!(o.status.code(), Some(2), "{extra:?}");
        assert!(stderr(&o).contains("without `run.json`"), "{}", stderr(&o));
        assert_eq!(snapshot(&out), before, "{extra:?} changed the folder");
    }
    // A folder airis wrote is still retrained from scratch by `--fresh`.
    let ours = root.join("ours");
    assert!(run(&root, &ours, &["--episodes", "2"]).status.success());
    assert!(run(&root, &ours, &["--episodes", "3", "--fresh"]).status.success());
    assert!(std::fs::read_to_string(ours.join("done.json")).unwrap().contains("\"episodes\": 3"));
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn a_finished_run_that_lost_its_done_json_is_an_error_not_a_silent_retrain() {
    let root = scratch("lost-done");
    let out = root.join("run");
    assert!(run(&root, &out, &["--episodes", "2"]).status.success());
    std::fs::remove_file(out.join("done.json")).unwrap();
    let before = snapshot(&out);
    let o = run(&root, &out, &["--episodes", "2"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("lost its `done.json`"), "{}", stderr(&o));
    assert_eq!(snapshot(&out), before, "nothing changed");
    assert!(run(&root, &out, &["--episodes", "2", "--fresh"]).status.success(), "--fresh retrains it");
    let _ = std::fs::remove_dir_all(&root);
}

/// A scenario in `root/city/` naming its buildings file by a relative path.
fn city_scenario(root: &Path) -> PathBuf {
    let dir = root.join("city");
    std::fs::create_dir_all(&dir).unwrap();
    let city = airis_geom::City::generate(&airis_geom::CityConfig::default()).unwrap();
    std::fs::write(dir.join("blocks.json"), city.to_json()).unwrap();
    let s = airis_env::UavIrsConfig {
        horizon: 60,
        buildings_file: Some("blocks.json".into()),
        ..airis_env::UavIrsConfig::single_user()
    };
    std::fs::write(dir.join("scenario.toml"), s.to_toml().unwrap()).unwrap();
    dir.join("scenario.toml")
}

#[test]
fn a_buildings_file_is_found_beside_its_config_and_identified_by_its_content() {
    let root = scratch("buildings");
    let out = root.join("run");
    let scenario = city_scenario(&root);
    // The relative `blocks.json` resolves beside the scenario, from any working folder.
    let mut c = command(&root, &out, &["--scenario", scenario.to_str().unwrap(), "--episodes", "6"]);
    let o = c.current_dir("/").output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    // Interrupt it, then edit the city: the resume is refused, naming the content.
    std::fs::remove_file(out.join("done.json")).unwrap();
    std::fs::remove_file(out.join("trajectory.csv")).unwrap();
    let blocks = root.join("city/blocks.json");
    let text = std::fs::read_to_string(&blocks).unwrap();
    std::fs::write(&blocks, text.replacen("\"buildings\"", "\"buildings\" ", 1)).unwrap();
    let before = snapshot(&out);
    let o = run(&root, &out, &["--scenario", scenario.to_str().unwrap(), "--episodes", "6"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("buildings_file (its content"), "{}", stderr(&o));
    assert_eq!(snapshot(&out), before, "nothing changed");
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn another_shard_with_another_budget_or_seeds_cannot_mix_into_a_study() {
    let root = scratch("shard-budget");
    let variant = airis_study::Variant::from_toml_str(VARIANT).unwrap();
    let scenario = airis_env::UavIrsConfig { horizon: 30, ..airis_env::UavIrsConfig::single_user() };
    let grid = |seeds: &[u64], episodes| {
        airis_study::grid(std::slice::from_ref(&variant), &[("s".into(), scenario.clone())], seeds, episodes)
    };
    let opts = |shard| airis_study::RunOptions {
        out: root.join("study"),
        jobs: 1,
        shard,
        progress: false,
        checkpoint_every: 0,
        fresh: false,
    };
    // Shard 0 of 2 trains seed 1 at 3 episodes.
    assert_eq!(airis_study::run_study(&grid(&[1, 2], 3), &opts((0, 2))).unwrap().len(), 1);
    let before = snapshot(&root.join("study"));
    // Shard 1 of 2 at another budget, or with other seeds, is refused before it trains.
    let e = airis_study::run_study(&grid(&[1, 2], 5), &opts((1, 2))).unwrap_err().to_string();
    assert!(e.contains("another shard's run") && e.contains("`episodes` is 3 there, 5 here"), "{e}");
    let e = airis_study::run_study(&grid(&[2, 3], 3), &opts((1, 2))).unwrap_err().to_string();
    assert!(e.contains("a run of another grid"), "{e}");
    assert_eq!(snapshot(&root.join("study")), before, "nothing changed");
    // The same budget and seeds complete the study.
    assert_eq!(airis_study::run_study(&grid(&[1, 2], 3), &opts((1, 2))).unwrap().len(), 1);
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn done_json_records_the_commit_the_binary_was_built_from_wherever_it_runs() {
    let root = scratch("commit");
    let out = root.join("run");
    let o = command(&root, &out, &["--episodes", "2"]).current_dir("/").output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let done: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("done.json")).unwrap()).unwrap();
    let built = env!("AIRIS_BUILD_COMMIT");
    let want = if built.is_empty() { serde_json::Value::Null } else { serde_json::json!(built) };
    assert_eq!(done["commit"], want, "run from /, the build's own commit");
    let _ = std::fs::remove_dir_all(&root);
}

/// A study definition of the small variant on one short scenario.
fn small_def() -> airis_study::StudyDef {
    airis_study::StudyDef {
        name: "s".into(),
        variants: vec![airis_study::Variant::from_toml_str(VARIANT).unwrap()],
        scenarios: vec![(
            "one".into(),
            airis_env::UavIrsConfig { horizon: 30, ..airis_env::UavIrsConfig::single_user() },
        )],
        quick_episodes: 2,
        first_seed: 1,
        only: vec![],
    }
}

fn small_opts(out: PathBuf) -> airis_study::RunOptions {
    airis_study::RunOptions { out, jobs: 1, shard: (0, 1), progress: false, checkpoint_every: 0, fresh: false }
}

/// `cp -al from to`: the same tree, every file a hard link.
fn hard_link_copy(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let p = e.unwrap().path();
        let q = to.join(p.file_name().unwrap());
        if p.is_dir() { hard_link_copy(&p, &q) } else { std::fs::hard_link(&p, &q).unwrap() }
    }
}

#[test]
fn exporting_into_a_hard_linked_copy_empties_nothing() {
    let root = scratch("export-hardlink");
    let def = small_def();
    let committed = root.join("st");
    airis_study::run_study(&def.runs(1, 2), &small_opts(committed.clone())).unwrap();
    airis_study::report(&def, &committed).unwrap();
    let snap = root.join("snap");
    hard_link_copy(&committed, &snap);
    let (before_c, before_s) = (snapshot(&committed), snapshot(&snap));
    assert!(before_c.values().all(|b| !b.is_empty()));
    // Export the hard-linked copy back onto the folder it was linked from.
    airis_study::export(&def, &snap, &committed).unwrap();
    // Every file of both folders keeps its bytes (the export may add files, such as
    // the compressed logs).
    for (dir, before) in [(&snap, before_s), (&committed, before_c)] {
        let after = snapshot(dir);
        let changed: Vec<_> = before.iter().filter(|(p, b)| after.get(*p) != Some(b)).map(|(p, _)| p).collect();
        assert!(changed.is_empty(), "changed or emptied: {changed:?}");
    }
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn fresh_removes_nothing_airis_did_not_write() {
    let root = scratch("fresh-not-ours");
    // A user's folder with a `run.json` of its own and notes in `checkpoint/`.
    let out = root.join("webapp");
    std::fs::create_dir_all(out.join("checkpoint")).unwrap();
    std::fs::write(out.join("run.json"), r#"{"name": "my web app"}"#).unwrap();
    std::fs::write(out.join("checkpoint/notes.txt"), "notes").unwrap();
    let before = snapshot(&out);
    let o = run(&root, &out, &["--episodes", "2", "--fresh"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("not a run identity airis wrote"), "{}", stderr(&o));
    assert_eq!(snapshot(&out), before, "nothing removed");
    // A run folder airis wrote, with a user's file added to its checkpoint.
    let ours = root.join("ours");
    interrupted(&root, &ours);
    std::fs::write(ours.join("checkpoint/notes.txt"), "notes").unwrap();
    let before = snapshot(&ours);
    let o = run(&root, &ours, &["--episodes", "2", "--fresh"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("`checkpoint/notes.txt` is not a file of the checkpoint"), "{}", stderr(&o));
    assert_eq!(snapshot(&ours), before, "nothing removed");
    std::fs::remove_file(ours.join("checkpoint/notes.txt")).unwrap();
    let o = run(&root, &ours, &["--episodes", "2", "--fresh"]);
    assert!(o.status.success(), "without it, --fresh retrains: {}", stderr(&o));
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn a_users_own_configs_in_the_run_folder_are_never_overwritten() {
    // The scratch folder holds the user's own `scenario.toml` and `variant.toml`
    // (with a comment): `--out` there must not replace them with airis's dump.
    let root = scratch("own-configs");
    let text = std::fs::read_to_string(root.join("scenario.toml")).unwrap();
    std::fs::write(root.join("scenario.toml"), format!("# my scenario\n{text}")).unwrap();
    let before = snapshot(&root);
    let o = run(&root, &root, &["--episodes", "2"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("never overwrites a file it did not write"), "{}", stderr(&o));
    assert_eq!(snapshot(&root), before, "the configs kept their comments");
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn fresh_removes_the_teacher_report_of_the_run_it_replaces() {
    let root = scratch("fresh-teacher");
    let out = root.join("run");
    assert!(run(&root, &out, &["--episodes", "2"]).status.success());
    // A report an earlier, teacher-started run of this folder left.
    std::fs::write(out.join("teacher.json"), "{}").unwrap();
    assert!(run(&root, &out, &["--episodes", "2", "--fresh"]).status.success());
    assert!(!out.join("teacher.json").exists(), "a plain PPO run has no teacher report");
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn an_edited_eval_csv_is_refused_on_resume() {
    let root = scratch("eval-edit");
    let out = root.join("run");
    let mut child =
        command(&root, &out, &["--episodes", "3000", "--eval-every", "2", "--eval-episodes", "1"]).spawn().unwrap();
    let t0 = Instant::now();
    let eval_rows = |o: &Path| std::fs::read_to_string(o.join("eval.csv")).map(|t| t.lines().count()).unwrap_or(0);
    while !(eval_rows(&out) >= 3 && out.join("checkpointed").exists()) && t0.elapsed() < Duration::from_secs(120) {
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let eval = out.join("eval.csv");
    let text = std::fs::read_to_string(&eval).unwrap();
    // One digit of the first row changed, the length kept.
    let row = text.lines().nth(1).unwrap();
    let at = row.rfind(|c: char| c.is_ascii_digit()).unwrap();
    let d = row.as_bytes()[at];
    let mut edited_row = row.to_string();
    edited_row.replace_range(at..=at, if d == b'1' { "2" } else { "1" });
    std::fs::write(&eval, text.replacen(row, &edited_row, 1)).unwrap();
    let before = snapshot(&out);
    let o = run(&root, &out, &["--episodes", "3000", "--eval-every", "2", "--eval-episodes", "1"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("eval.csv") && stderr(&o).contains("edited or replaced"), "{}", stderr(&o));
    assert_eq!(snapshot(&out), before, "nothing changed");
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn a_summary_refuses_runs_of_mixed_budgets_and_names_them() {
    let root = scratch("mixed");
    let def = small_def();
    let (a, b) = (root.join("a"), root.join("b"));
    let runs = |seeds: u64, episodes| def.runs(seeds, episodes);
    // Seed 1 at 1 episode in `a`, seeds 1 and 2 at 2 episodes in `b`.
    airis_study::run_study(&runs(1, 1), &small_opts(a.clone())).unwrap();
    airis_study::run_study(&runs(2, 2), &small_opts(b.clone())).unwrap();
    // Export of `a`, then of `b` into the same folder: refused before writing.
    let e = root.join("exported");
    airis_study::export(&def, &a, &e).unwrap();
    let before = snapshot(&e);
    let err = airis_study::export(&def, &b, &e).unwrap_err().to_string();
    assert!(err.contains("`episodes` is 1 there, 2 here"), "{err}");
    assert_eq!(snapshot(&e), before, "nothing changed");
    // A folder that holds both (as two shards started at once, or a copy, leave it).
    let name = runs(2, 2)[1].dir_name();
    copy_dir(&b.join(&name), &a.join(&name));
    let err = airis_study::report(&def, &a).unwrap_err().to_string();
    assert!(err.contains(&name) && err.contains("2 episodes") && err.contains("other runs have 1 episodes"), "{err}");
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn a_config_refused_at_start_leaves_no_folder_behind() {
    let root = scratch("refused");
    let out = root.join("run");
    let o = run(&root, &out, &["--episodes", "2", "--eval-episodes", "0"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("eval.episodes"), "{}", stderr(&o));
    assert!(!out.exists(), "nothing was written");
    // A teacher on a scenario the planners cannot fly (the velocity action).
    std::fs::write(root.join("variant.toml"), format!("{VARIANT}\n[teacher]\nepisodes = 2\n")).unwrap();
    let s = airis_env::UavIrsConfig {
        horizon: 60,
        action_mode: airis_env::ActionMode::Velocity,
        ..airis_env::UavIrsConfig::single_user()
    };
    std::fs::write(root.join("velocity.toml"), s.to_toml().unwrap()).unwrap();
    let mut c = command(&root, &out, &["--scenario", root.join("velocity.toml").to_str().unwrap(), "--episodes", "2"]);
    let o = c.output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("action_mode"), "{}", stderr(&o));
    assert!(!out.exists(), "nothing was written");
    std::fs::write(root.join("variant.toml"), VARIANT).unwrap();
    // The corrected command starts clean.
    let o = run(&root, &out, &["--episodes", "2", "--eval-episodes", "2"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn a_finished_run_is_read_back_without_its_lock() {
    // Where `.lock` cannot be opened for writing (a read-only file system; here, a
    // folder planted in its place), a finished run is still its `done.json`.
    let root = scratch("no-lock");
    let out = root.join("run");
    assert!(run(&root, &out, &["--episodes", "2"]).status.success());
    std::fs::remove_file(out.join(".lock")).unwrap();
    std::fs::create_dir(out.join(".lock")).unwrap();
    let before = snapshot(&out);
    let o = run(&root, &out, &["--episodes", "2"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(snapshot(&out), before, "nothing changed");
    let o = run(&root, &out, &["--episodes", "3"]);
    assert_eq!(o.status.code(), Some(2), "another budget still needs the folder");
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn an_unreadable_trajectory_is_named_not_dropped_and_results_re_export() {
    let root = scratch("trajectory");
    let def = small_def();
    let st = root.join("st");
    airis_study::run_study(&def.runs(1, 2), &small_opts(st.clone())).unwrap();
    // Committed results (compressed logs) export again, as they are.
    let committed = root.join("committed");
    airis_study::export(&def, &st, &committed).unwrap();
    assert_eq!(airis_study::export(&def, &committed, &root.join("again")).unwrap(), 1);
    let run = def.runs(1, 2)[0].dir_name();
    std::fs::write(st.join(&run).join("trajectory.csv"), "not,a\ntrajectory").unwrap();
    // A run finished before `done.json` recorded its files' hashes (those catch the
    // edit first): its unreadable trajectory is named.
    let done_path = st.join(&run).join("done.json");
    let mut done: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&done_path).unwrap()).unwrap();
    done.as_object_mut().unwrap().remove("files");
    std::fs::write(&done_path, serde_json::to_string_pretty(&done).unwrap()).unwrap();
    airis_study::report(&def, &st).unwrap();
    let md = std::fs::read_to_string(st.join("summary.md")).unwrap();
    assert!(md.contains("Left out of the trajectory figure") && md.contains(&run), "{md}");
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn a_resumed_teacher_run_needs_the_teacher_report_its_checkpoint_saw() {
    let root = scratch("teacher-resume");
    let teacher = "\n[teacher]\nepisodes = 1\n[teacher.search]\nbeam = 2\nheadings = 4\nclimb_m_s = 0.0\ncell_m = 8.0\nhorizon = 2\n";
    std::fs::write(root.join("variant.toml"), format!("{VARIANT}{teacher}")).unwrap();
    let out = root.join("run");
    interrupted(&root, &out);
    assert!(out.join("teacher.json").exists());
    // Edited: refused, naming it.
    let report = std::fs::read_to_string(out.join("teacher.json")).unwrap();
    std::fs::write(out.join("teacher.json"), report.replacen('1', "2", 1)).unwrap();
    let before = snapshot(&out);
    let o = run(&root, &out, &["--episodes", "3000"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("teacher.json") && stderr(&o).contains("edited or replaced"), "{}", stderr(&o));
    assert_eq!(snapshot(&out), before, "nothing changed");
    // Deleted: refused, never finished without it.
    std::fs::remove_file(out.join("teacher.json")).unwrap();
    let before = snapshot(&out);
    let o = run(&root, &out, &["--episodes", "3000"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("teacher.json") && stderr(&o).contains("missing"), "{}", stderr(&o));
    assert_eq!(snapshot(&out), before, "nothing changed");
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn a_finished_runs_files_are_checked_against_the_hashes_done_json_recorded() {
    let root = scratch("finished-hashes");
    let def = small_def();
    let st = root.join("st");
    airis_study::run_study(&def.runs(1, 2), &small_opts(st.clone())).unwrap();
    let run = st.join(def.runs(1, 2)[0].dir_name());
    let done = std::fs::read_to_string(run.join("done.json")).unwrap();
    for f in ["episodes.csv", "eval.csv", "trajectory.csv"] {
        assert!(done.contains(&format!("\"{f}\"")), "{done}");
    }
    // The export keeps them (the compressed log's text hashes the same).
    airis_study::export(&def, &st, &root.join("exported")).unwrap();
    for f in ["eval.csv", "trajectory.csv", "episodes.csv"] {
        let p = run.join(f);
        let text = std::fs::read_to_string(&p).unwrap();
        // One digit changed, the length kept.
        let at = text.rfind(|c: char| c.is_ascii_digit()).unwrap();
        let mut edited = text.clone();
        edited.replace_range(at..=at, if &text[at..=at] == "1" { "2" } else { "1" });
        std::fs::write(&p, &edited).unwrap();
        let e = airis_study::report(&def, &st).unwrap_err().to_string();
        assert!(e.contains(f) && e.contains("edited or replaced after the run finished"), "{e}");
        std::fs::write(&p, &text).unwrap();
    }
    airis_study::report(&def, &st).unwrap();
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn a_scheduled_study_runs_one_manifest_line_per_task_and_reports_only_when_complete() {
    use clap::Parser;
    let root = scratch("manifest");
    let def = small_def();
    let out = root.join("out");
    let args = |extra: &[&str]| {
        let mut v = vec!["study", "--episodes", "2", "--seeds", "2", "--quiet", "--eval-episodes", "2"];
        v.extend(["--out", out.to_str().unwrap()]);
        v.extend(extra);
        airis_study::StudyArgs::parse_from(v)
    };
    let m = airis_study::manifest(&def, &args(&[])).unwrap();
    let lines: Vec<&str> = m.lines().collect();
    assert_eq!(lines.len(), 3, "{m}");
    assert!(lines[0].starts_with("run\t0\tppo_small__one__s1\tPPO-small\tone\t1\t2"), "{m}");
    assert!(lines[2].starts_with("planners\t0\tone"), "{m}");
    // One task: run 1 only.
    airis_study::run_cli(&def, &args(&["--run", "1"])).unwrap();
    let study = out.join("s");
    assert!(study.join("ppo_small__one__s2/done.json").exists());
    assert!(!study.join("ppo_small__one__s1").exists(), "only the task's run");
    // The merge job refuses a partial study, naming what is missing.
    let e = airis_study::run_cli(&def, &args(&["--plot-only", "--complete"])).unwrap_err().to_string();
    assert!(e.contains("ppo_small__one__s1: not finished") && e.contains("planners of `one`"), "{e}");
    assert!(!study.join("summary.md").exists(), "nothing summarised");
    airis_study::run_cli(&def, &args(&["--run", "0"])).unwrap();
    airis_study::run_cli(&def, &args(&["--planners", "0"])).unwrap();
    airis_study::run_cli(&def, &args(&["--plot-only", "--complete"])).unwrap();
    assert!(study.join("summary.md").exists());
    // Indexes outside the manifest are errors naming the flag.
    assert!(airis_study::run_cli(&def, &args(&["--run", "2"])).unwrap_err().to_string().contains("--run"));
    assert!(airis_study::run_cli(&def, &args(&["--planners", "1"])).unwrap_err().to_string().contains("--planners"));
    let _ = std::fs::remove_dir_all(&root);
}

#[cfg(unix)]
#[test]
fn a_stop_signal_checkpoints_and_the_resumed_run_equals_an_uninterrupted_one() {
    let root = scratch("signal");
    let (out, whole) = (root.join("stopped"), root.join("whole"));
    let budget = ["--episodes", "300", "--eval-every", "50", "--eval-episodes", "1"];
    assert!(run(&root, &whole, &budget).status.success());
    let child = command(&root, &out, &budget).spawn().unwrap();
    let t0 = Instant::now();
    while rows(&out) < 60 && t0.elapsed() < Duration::from_secs(120) {
        std::thread::sleep(Duration::from_millis(2));
    }
    let kill = Command::new("kill").args(["-USR1", &child.id().to_string()]).status().unwrap();
    assert!(kill.success());
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(75), "{}", stderr(&o));
    assert!(stderr(&o).contains("stopped by a signal"), "{}", stderr(&o));
    assert!(out.join("checkpoint/state.json").exists() && !out.join("done.json").exists());
    let at = rows(&out);
    assert!(at < 300, "stopped mid-run, at {at} episodes");
    let o = run(&root, &out, &budget);
    assert!(o.status.success(), "{}", stderr(&o));
    for f in ["episodes.csv", "eval.csv", "trajectory.csv"] {
        assert_eq!(std::fs::read(out.join(f)).unwrap(), std::fs::read(whole.join(f)).unwrap(), "{f} differs");
    }
    let _ = std::fs::remove_dir_all(&root);
}
