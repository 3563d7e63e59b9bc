//! Checkpoints: the learner's model and optimiser in burn's burnpack format, plus a
//! JSON state file, written atomically and verified on load.
//!
//! Layout of a checkpoint directory:
//! - `model.bpk`: `ActorCritic::save_file` (burnpack);
//! - `optim.bpk`: the Adam state (`ModuleOptimizer::save`);
//! - `state.json`: format version, the config, the network dimensions, caller
//!   state (training counters, normalisers, RNG position, log) and an FNV-1a 64
//!   checksum over the three payloads.
//!
//! Writes go to `<dir>.tmp` first, then a rename replaces `<dir>`: a crash never
//! leaves a half-written checkpoint in place, and the previous good checkpoint stays
//! readable until the rename. Loading checks the version, the checksum and that the
//! config matches, and names what failed.

use crate::error::RlError;
use crate::policy::ActorCritic;
use crate::ppo::{PpoConfig, PpoLearner};
use burn::module::Module;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The checkpoint format version.
pub const FORMAT_VERSION: u32 = 1;

/// The JSON part of a checkpoint.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CheckpointState {
    /// Format version ([`FORMAT_VERSION`]).
    pub version: u32,
    /// The learner's config.
    pub config: PpoConfig,
    /// Observation width.
    pub obs_dim: usize,
    /// Action width.
    pub act_dim: usize,
    /// Caller state (e.g. the trainer's counters, normalisers and log), as JSON.
    pub extra: serde_json::Value,
    /// FNV-1a 64 over `model.bpk`, `optim.bpk` and the canonical JSON of the other fields.
    pub checksum: u64,
}

fn fnv1a(h: u64, bytes: &[u8]) -> u64 {
    bytes.iter().fold(h, |h, b| (h ^ *b as u64).wrapping_mul(0x100_0000_01b3))
}

fn err(path: &Path, reason: impl Into<String>) -> RlError {
    RlError::Checkpoint { path: path.display().to_string(), reason: reason.into() }
}

fn checksum(model: &[u8], optim: &[u8], cfg: &str, extra: &str) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325;
    for part in [model, optim, cfg.as_bytes(), extra.as_bytes()] {
        h = fnv1a(h, &(part.len() as u64).to_le_bytes());
        h = fnv1a(h, part);
    }
    h
}

/// Saves `learner` and the caller's `extra` state to `dir`, atomically.
pub fn save(
    dir: impl AsRef<Path>,
    learner: &PpoLearner,
    obs_dim: usize,
    act_dim: usize,
    extra: serde_json::Value,
) -> Result<(), RlError> {
    let dir = dir.as_ref();
    let tmp = PathBuf::from(format!("{}.tmp", dir.display()));
    let old = PathBuf::from(format!("{}.old", dir.display()));
    // A save cut between its two renames left the good copy in `.old`: put it back.
    if latest(dir) == old {
        let _ = std::fs::remove_dir_all(dir);
        std::fs::rename(&old, dir).map_err(|e| err(dir, e.to_string()))?;
    }
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).map_err(|e| err(&tmp, e.to_string()))?;
    learner.model.clone().save_file(tmp.join("model.bpk")).map_err(|e| err(&tmp, format!("model: {e:?}")))?;
    learner.optim.save(tmp.join("optim.bpk")).map_err(|e| err(&tmp, format!("optimiser: {e:?}")))?;
    let model = std::fs::read(tmp.join("model.bpk")).map_err(|e| err(&tmp, e.to_string()))?;
    let optim = std::fs::read(tmp.join("optim.bpk")).map_err(|e| err(&tmp, e.to_string()))?;
    let cfg_json = serde_json::to_string(&learner.cfg).map_err(|e| err(&tmp, e.to_string()))?;
    let extra_json = serde_json::to_string(&extra).map_err(|e| err(&tmp, e.to_string()))?;
    let state = CheckpointState {
        version: FORMAT_VERSION,
        config: learner.cfg.clone(),
        obs_dim,
        act_dim,
        checksum: checksum(&model, &optim, &cfg_json, &extra_json),
        extra,
    };
    let text = serde_json::to_string(&state).map_err(|e| err(&tmp, e.to_string()))?;
    std::fs::write(tmp.join("state.json"), text).map_err(|e| err(&tmp, e.to_string()))?;
    // Swap in: the old checkpoint moves aside first, so one complete copy always exists.
    let _ = std::fs::remove_dir_all(&old);
    if dir.exists() {
        std::fs::rename(dir, &old).map_err(|e| err(dir, e.to_string()))?;
    }
    std::fs::rename(&tmp, dir).map_err(|e| err(dir, e.to_string()))?;
    let _ = std::fs::remove_dir_all(&old);
    Ok(())
}

/// The checkpoint to read for `dir`: `dir` itself, or `<dir>.old` when `dir` has
/// no `state.json` and the old copy has (a save cut between its two renames).
pub fn latest(dir: &Path) -> PathBuf {
    let old = PathBuf::from(format!("{}.old", dir.display()));
    if !dir.join("state.json").exists() && old.join("state.json").exists() { old } else { dir.to_path_buf() }
}

/// Loads a checkpoint, verifying version and checksum; when `expect` is given the
/// stored config must equal it. Returns the learner and the state.
pub fn load(dir: impl AsRef<Path>, expect: Option<&PpoConfig>) -> Result<(PpoLearner, CheckpointState), RlError> {
    let dir = dir.as_ref();
    let text = std::fs::read_to_string(dir.join("state.json")).map_err(|e| err(dir, format!("state.json: {e}")))?;
    let state: CheckpointState =
        serde_json::from_str(&text).map_err(|e| err(dir, format!("state.json is corrupt: {e}")))?;
    if state.version != FORMAT_VERSION {
        return Err(err(dir, format!("format version {} (this build reads {FORMAT_VERSION})", state.version)));
    }
    let model_bytes = std::fs::read(dir.join("model.bpk")).map_err(|e| err(dir, format!("model.bpk: {e}")))?;
    let optim_bytes = std::fs::read(dir.join("optim.bpk")).map_err(|e| err(dir, format!("optim.bpk: {e}")))?;
    let cfg_json = serde_json::to_string(&state.config).map_err(|e| err(dir, e.to_string()))?;
    let extra_json = serde_json::to_string(&state.extra).map_err(|e| err(dir, e.to_string()))?;
    if checksum(&model_bytes, &optim_bytes, &cfg_json, &extra_json) != state.checksum {
        return Err(err(dir, "checksum mismatch: the checkpoint is corrupt or truncated"));
    }
    if let Some(c) = expect {
        if c != &state.config {
            return Err(err(dir, "the checkpoint was written by another config"));
        }
    }
    let mut learner = PpoLearner::new(state.config.clone(), state.obs_dim, state.act_dim)?;
    let model: ActorCritic = learner.model.clone();
    learner.model = model.try_load_file(dir.join("model.bpk")).map_err(|e| err(dir, format!("model.bpk: {e:?}")))?;
    let optim = PpoLearner::make_optim(&state.config);
    learner.optim = optim.load(dir.join("optim.bpk")).map_err(|e| err(dir, format!("optim.bpk: {e:?}")))?;
    Ok((learner, state))
}
