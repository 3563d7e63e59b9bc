//! Interruption: `airis-run` is killed with SIGKILL at random points, resumed from
//! its checkpoint each time, and must finish with the same `episodes.csv` (no lost
//! or duplicated episode), the same evaluations (`eval.csv`, every 20 episodes), the
//! same evaluation trajectory and the same `done.json` result as an uninterrupted run
//! of the same seed.
//!
//! Kill points are drawn from a ChaCha RNG (seed `AIRIS_KILL_SEED`, default 7):
//! eight target numbers of logged episodes spread over the run, each followed by a
//! random delay of 0-30 ms, so kills land during rollouts, updates, CSV writes and
//! checkpoint saves. A target already passed when its turn comes is skipped.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const EPISODES: usize = 96;

/// EPPO's structure (Mogrifier actor, NECSA, phase control) at a small size, so a
/// debug-build run takes seconds: every part of the trainer state is exercised.
const VARIANT: &str = r#"
name = "EPPO-small"
phase_mode = "control"
[learner]
algo = "ppo"
n_envs = 2
n_steps = 60
epochs = 2
minibatch_size = 60
norm_reward = true
hidden = [32, 32]
actor = "mogrifier"
rnn_hidden = 16
seq_len = 10
mogrifier_rounds = 3
[learner.necsa]
grid_num = 5
step = 3
weight = 0.2
"#;

/// SAC at a small size, with a buffer smaller than the run so that it wraps, and a
/// checkpoint every 60 env steps.
const SAC_VARIANT: &str = r#"
name = "SAC-small"
phase_mode = "control"
[learner]
algo = "sac"
learning_starts = 200
buffer_size = 2000
batch_size = 32
hidden = [32, 32]
steps_per_iteration = 60
"#;

fn scratch(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("airis-kill-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn command(root: &Path, out: &Path) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_airis-run"));
    c.arg("--variant").arg(root.join("variant.toml"));
    c.arg("--scenario").arg(root.join("scenario.toml"));
    c.args(["--seed", "3", "--episodes", &EPISODES.to_string(), "--checkpoint-every", "1"]);
    c.args(["--eval-every", "20", "--eval-episodes", "2"]);
    c.arg("--out").arg(out).stdout(Stdio::null()).stderr(Stdio::piped());
    c
}

fn rows(out: &Path) -> usize {
    std::fs::read_to_string(out.join("episodes.csv")).map(|t| t.lines().count().saturating_sub(1)).unwrap_or(0)
}

fn run_to_end(root: &Path, out: &Path) {
    let o = command(root, out).output().unwrap();
    assert!(o.status.success(), "airis-run failed: {}", String::from_utf8_lossy(&o.stderr));
}

fn done_result(out: &Path) -> (u64, u64, u64, u64) {
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("done.json")).unwrap()).unwrap();
    let bits = |k: &str| v[k].as_f64().unwrap().to_bits();
    (v["episodes"].as_u64().unwrap(), v["steps"].as_u64().unwrap(), bits("eval_return"), bits("held_out_return"))
}

#[test]
fn sigkill_at_random_points_then_resume_loses_and_duplicates_no_episode() {
    kill_and_resume("ppo", VARIANT, "model.bin");
}

#[test]
fn sigkill_of_an_offpolicy_run_then_resume_ends_identical() {
    kill_and_resume("sac", SAC_VARIANT, "buffer.bin");
}

/// Kills a run of `variant` at random points, corrupts `corrupt` in its checkpoint
/// once, and checks that the resumed run ends identical to an uninterrupted one.
fn kill_and_resume(tag: &str, variant: &str, corrupt: &str) {
    let root = scratch(&format!("root-{tag}"));
    std::fs::write(root.join("variant.toml"), variant).unwrap();
    let mut scenario = airis_env::UavIrsConfig::single_user();
    scenario.horizon = 60;
    std::fs::write(root.join("scenario.toml"), scenario.to_toml().unwrap()).unwrap();

    let whole = root.join("whole");
    run_to_end(&root, &whole);
    let reference = std::fs::read_to_string(whole.join("episodes.csv")).unwrap();
    assert_eq!(reference.lines().count(), EPISODES + 1);

    let seed = std::env::var("AIRIS_KILL_SEED").ok().and_then(|s| s.parse().ok()).unwrap_or(7u64);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let cut = root.join("cut");
    let mut kills = Vec::new();
    let mut corrupted_once = false;
    // Eight kill targets spread over the run, in order.
    let mut targets: Vec<usize> = (0..8).map(|_| rng.random_range(2..EPISODES - 2)).collect();
    targets.sort_unstable();
    targets.dedup();
    for target in targets {
        if rows(&cut) >= target {
            continue;
        }
        let delay = Duration::from_millis(rng.random_range(0..30));
        let mut child = command(&root, &cut).spawn().unwrap();
        let t0 = Instant::now();
        while rows(&cut) < target && child.try_wait().unwrap().is_none() && t0.elapsed() < Duration::from_secs(300) {
            std::thread::sleep(Duration::from_millis(1));
        }
        std::thread::sleep(delay);
        let finished = child.try_wait().unwrap().is_some();
        child.kill().unwrap(); // SIGKILL on Unix
        child.wait().unwrap();
        assert!(!finished, "the run finished before the kill at {target} rows");
        kills.push((target, rows(&cut)));
        // Once: a corrupted checkpoint is refused with a clear error, not silently
        // restarted; with the byte restored the run resumes.
        let model = cut.join("checkpoint").join(corrupt);
        if !corrupted_once && model.exists() {
            corrupted_once = true;
            let good = std::fs::read(&model).unwrap();
            let mut bad = good.clone();
            let k = bad.len() / 2;
            bad[k] ^= 0x5a;
            std::fs::write(&model, &bad).unwrap();
            let o = command(&root, &cut).output().unwrap();
            let err = String::from_utf8_lossy(&o.stderr);
            assert_eq!(o.status.code(), Some(2), "{err}");
            assert!(err.contains("checksum") && err.contains("checkpoint"), "{err}");
            std::fs::write(&model, &good).unwrap();
        }
    }
    assert!(kills.len() >= 4, "only {} kills landed: {kills:?}", kills.len());
    assert!(corrupted_once, "no checkpoint existed after any kill");
    run_to_end(&root, &cut);
    println!("kill seed {seed}: {} kills (target rows, rows on disk at the kill): {kills:?}", kills.len());

    let resumed = std::fs::read_to_string(cut.join("episodes.csv")).unwrap();
    let index: Vec<usize> = resumed.lines().skip(1).map(|l| l.split(',').next().unwrap().parse().unwrap()).collect();
    assert_eq!(index, (0..EPISODES).collect::<Vec<_>>(), "lost or duplicated episodes");
    assert_eq!(resumed, reference, "episodes.csv differs from the uninterrupted run");
    assert_eq!(
        std::fs::read_to_string(cut.join("trajectory.csv")).unwrap(),
        std::fs::read_to_string(whole.join("trajectory.csv")).unwrap(),
        "the final policy's evaluation differs"
    );
    let eval = std::fs::read_to_string(whole.join("eval.csv")).unwrap();
    // Evaluations at 20, 40, 60 and 80 episodes (the first iteration boundary past
    // each) and at the end, two held-out episodes each.
    assert_eq!(eval.lines().count(), 1 + 5 * 2, "{eval}");
    assert_eq!(std::fs::read_to_string(cut.join("eval.csv")).unwrap(), eval, "eval.csv differs");
    assert_eq!(done_result(&cut), done_result(&whole));
    assert!(!cut.join("checkpoint").exists(), "a finished run keeps no checkpoint");
    let _ = std::fs::remove_dir_all(&root);
}
