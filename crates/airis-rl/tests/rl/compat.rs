//! Checkpoint compatibility: a checkpoint written before a defaulted config field was
//! added resumes, and the resumed run ends exactly like an uninterrupted one.
//!
//! An older build wrote no line for a field it did not have, and the envelope's hash
//! covers the bytes it stored. Each test writes a checkpoint, removes from its
//! `config.json` every field whose value is the config's default (as though each
//! were added after the checkpoint was written), seals the envelope over the bytes
//! now stored, as that build would have, and resumes it.

use airis_env::Pendulum;
use airis_rl::{LoopConfig, NoCallback, OffPolicy, OffPolicyConfig, PpoConfig, Sac, SacConfig, Trainer};
use serde::Serialize;
use std::path::Path;

/// Rewrites `dir/config.json` without the fields at `C`'s defaults, and its entry in
/// the envelope over the new bytes; returns how many fields were removed.
fn write_as_an_older_build<C: Default + Serialize>(dir: &Path) -> usize {
    let defaults = serde_json::to_value(C::default()).unwrap();
    let mut cfg: serde_json::Value = serde_json::from_slice(&std::fs::read(dir.join("config.json")).unwrap()).unwrap();
    let fields = cfg.as_object_mut().unwrap();
    let before = fields.len();
    fields.retain(|k, v| defaults.get(k) != Some(v));
    let removed = before - fields.len();
    let bytes = serde_json::to_vec(&cfg).unwrap();
    std::fs::write(dir.join("config.json"), &bytes).unwrap();
    let path = dir.join("state.json");
    let mut envelope: serde_json::Value = serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
    let entry = envelope["files"].as_array_mut().unwrap().iter_mut().find(|f| f["name"] == "config.json").unwrap();
    entry["bytes"] = serde_json::json!(bytes.len());
    entry["fnv"] = serde_json::json!(airis_validate::fnv1a_hex(&bytes));
    std::fs::write(&path, serde_json::to_vec(&envelope).unwrap()).unwrap();
    removed
}

fn temp(tag: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("airis-compat-{tag}-{}", std::process::id()))
}

#[test]
fn a_checkpoint_written_before_a_new_defaulted_field_resumes() {
    // PPO.
    let cfg = PpoConfig { total_steps: 3 * 4 * 128, n_steps: 128, ..PpoConfig::pendulum() };
    let envs = || (0..cfg.n_envs).map(|_| Pendulum::new()).collect::<Vec<_>>();
    let mut whole = Trainer::new(envs(), cfg.clone()).unwrap();
    whole.run(&mut NoCallback).unwrap();
    let mut first = Trainer::new(envs(), cfg.clone()).unwrap();
    first.rollout_and_update(&mut NoCallback).unwrap();
    let dir = temp("ppo");
    first.save_checkpoint(&dir, serde_json::Value::Null).unwrap();
    let removed = write_as_an_older_build::<PpoConfig>(&dir);
    assert!(removed >= 10, "only {removed} PPO fields are at their defaults");
    let (mut resumed, _) = Trainer::resume(envs(), cfg, &dir).unwrap();
    resumed.run(&mut NoCallback).unwrap();
    assert_eq!(whole.log.episodes, resumed.log.episodes, "PPO: the resumed run differs");
    std::fs::remove_dir_all(&dir).ok();

    // SAC: the off-policy loop reads the same envelope.
    let run = LoopConfig {
        total_steps: 800,
        learning_starts: 100,
        buffer_size: 1000,
        batch_size: 16,
        steps_per_iteration: 200,
        ..Default::default()
    };
    let cfg = OffPolicyConfig { run, algo: SacConfig { hidden: vec![16, 16], ..Default::default() } };
    let mut whole = OffPolicy::<_, Sac>::new(Pendulum::new(), cfg.clone()).unwrap();
    whole.run(&mut NoCallback).unwrap();
    let mut first = OffPolicy::<_, Sac>::new(Pendulum::new(), cfg.clone()).unwrap();
    first.iterate(&mut NoCallback).unwrap();
    first.iterate(&mut NoCallback).unwrap();
    let dir = temp("sac");
    first.save_checkpoint(&dir, serde_json::Value::Null).unwrap();
    let removed = write_as_an_older_build::<OffPolicyConfig<SacConfig>>(&dir);
    assert!(removed >= 5, "only {removed} off-policy fields are at their defaults");
    // ... and by a build of format 3, whose off-policy files are those of format 4.
    let path = dir.join("state.json");
    let mut envelope: serde_json::Value = serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
    envelope["version"] = serde_json::json!(3);
    std::fs::write(&path, serde_json::to_vec(&envelope).unwrap()).unwrap();
    let (mut resumed, _) = OffPolicy::<_, Sac>::resume(Pendulum::new(), cfg, &dir).unwrap();
    resumed.run(&mut NoCallback).unwrap();
    assert!(!whole.log.episodes.is_empty());
    assert_eq!(whole.log.episodes, resumed.log.episodes, "SAC: the resumed run differs");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_checkpoint_of_the_old_format_or_another_algorithm_is_refused_by_name() {
    let cfg = PpoConfig { n_envs: 1, n_steps: 32, minibatch_size: 32, ..PpoConfig::pendulum() };
    let t = Trainer::new(vec![Pendulum::new()], cfg.clone()).unwrap();
    let dir = temp("refused");
    t.save_checkpoint(&dir, serde_json::Value::Null).unwrap();
    let run = LoopConfig { buffer_size: 100, ..Default::default() };
    let off = OffPolicyConfig { run, algo: SacConfig { hidden: vec![8], ..Default::default() } };
    let e = OffPolicy::<_, Sac>::resume(Pendulum::new(), off, &dir).unwrap_err().to_string();
    assert!(e.contains("written by `ppo`, this run is `sac`"), "{e}");
    // The format before the envelope (PPO's version 1) names its version.
    std::fs::write(dir.join("state.json"), r#"{"version":1,"config":{},"checksum":0}"#).unwrap();
    let e = Trainer::resume(vec![Pendulum::new()], cfg.clone(), &dir).unwrap_err().to_string();
    assert!(e.contains("format version 1 (this build reads 4 for `ppo`)"), "{e}");
    // Format 3 held PPO's burn module (`model.bpk`): refused by its version, while an
    // off-policy checkpoint of format 3 (the same files as 4) is read.
    std::fs::write(dir.join("state.json"), r#"{"version":3,"algo":"ppo"}"#).unwrap();
    let e = Trainer::resume(vec![Pendulum::new()], cfg, &dir).unwrap_err().to_string();
    assert!(e.contains("format version 3 (this build reads 4 for `ppo`)"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}
