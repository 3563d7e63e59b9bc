//! Progress without a terminal (issue 41): `airis-run` with its standard error piped
//! prints one line per `--progress-every` seconds, through the teacher's phase, and a
//! closing line; `--quiet` prints none; `--progress-every 0` is refused.

use std::process::{Command, Stdio};

/// A short AIRIS-PPO-like variant: a causal-planner teacher of 12 episodes (a few seconds), then PPO.
const TEACHER: &str = r#"
name = "taught"
phase_mode = "control"
[teacher]
foresight = "causal"
episodes = 12
[learner]
algo = "ppo"
n_envs = 1
n_steps = 60
minibatch_size = 30
"#;

fn airis_run(dir: &std::path::Path, variant: &str, extra: &[&str]) -> std::process::Output {
    std::fs::write(dir.join("variant.toml"), variant).unwrap();
    let s = airis_env::UavIrsConfig { horizon: 150, ..airis_env::UavIrsConfig::single_user() };
    std::fs::write(dir.join("scenario.toml"), s.to_toml().unwrap()).unwrap();
    Command::new(env!("CARGO_BIN_EXE_airis-run"))
        .arg("--variant")
        .arg(dir.join("variant.toml"))
        .arg("--scenario")
        .arg(dir.join("scenario.toml"))
        .arg("--out")
        .arg(dir.join("run"))
        .args(["--episodes", "2", "--eval-episodes", "1"])
        .args(extra)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .output()
        .unwrap()
}

#[test]
fn without_a_terminal_progress_is_a_line_per_interval_through_the_teacher_phase() {
    let dir = std::env::temp_dir().join(format!("airis-progress-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let out = airis_run(&dir, TEACHER, &["--progress-every", "1"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    // The teacher flies its 12 episodes before the first training episode: the lines say so.
    let lines: Vec<&str> = err.lines().filter(|l| l.starts_with("run: 0/2 episodes (0%), ")).collect();
    assert!(!lines.is_empty(), "no progress line: {err}");
    assert!(lines.iter().any(|l| l.contains(" elapsed, ETA ") && l.contains("teacher, ")), "{err}");
    assert!(err.lines().any(|l| l.starts_with("run: done, 2 episodes in ")), "no closing line: {err}");

    let _ = std::fs::remove_dir_all(dir.join("run"));
    let quiet = airis_run(&dir, TEACHER, &["--progress-every", "1", "--quiet"]);
    assert!(quiet.status.success());
    assert!(!String::from_utf8_lossy(&quiet.stderr).contains("run: "), "--quiet printed progress");

    let bad = airis_run(&dir, TEACHER, &["--progress-every", "0"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--progress-every"));
    let _ = std::fs::remove_dir_all(&dir);
}
