//! Checkpoints: written atomically and verified on load.
//!
//! Layout of a PPO checkpoint directory (the off-policy layout is in
//! [`crate::offpolicy::OffPolicy::save_checkpoint`]; both share the atomic write and the
//! checksum below):
//! - `model.bpk`: `ActorCritic::save_file` (burnpack);
//! - `optim.bpk`: the Adam state (`ModuleOptimizer::save`);
//! - `state.json`: format version, the config, the network dimensions, caller
//!   state (training counters, normalisers, RNG position, log) and an FNV-1a 64
//!   checksum over the three payloads.
//!
//! Writes go to `<dir>.tmp` first, then a rename replaces `<dir>`: a crash never
//! leaves a half-written checkpoint in place, and the previous good checkpoint stays
//! readable until the rename. Every file of the new copy and the folder itself are
//! flushed to the disk (`fsync`) before the rename, and the parent folder after it,
//! so the promise holds across a power loss, not only a killed process.
//!
//! Loading checks the version, the checksum and that the config matches, and names
//! what failed. Each file is read only if it is a regular file (not a link, a device or
//! a pipe) of at most the size its config allows ([`read_bounded`]), and every loaded
//! value is checked for shape, range and finiteness, not only its checksum: a
//! checksum guards against accidents, not against a forged or damaged state.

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

pub(crate) fn err(path: &Path, reason: impl Into<String>) -> RlError {
    RlError::Checkpoint { path: airis_validate::clip(&path.display().to_string()), reason: reason.into() }
}

fn checksum(model: &[u8], optim: &[u8], cfg: &str, extra: &str) -> u64 {
    checksum_parts(&[model, optim, cfg.as_bytes(), extra.as_bytes()])
}

/// FNV-1a 64 over each part's length and bytes, in order.
pub(crate) fn checksum_parts(parts: &[&[u8]]) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325;
    for part in parts {
        h = fnv1a(h, &(part.len() as u64).to_le_bytes());
        h = fnv1a(h, part);
    }
    h
}

/// Writes a checkpoint directory atomically: `write` fills `<dir>.tmp`, which then
/// replaces `dir` by two renames (the old copy is `<dir>.old` in between), so one
/// complete checkpoint always exists. The new copy's files and folder are synced to
/// the disk before the renames, and the parent folder after them.
pub(crate) fn write_atomic(dir: &Path, write: impl FnOnce(&Path) -> Result<(), RlError>) -> Result<(), RlError> {
    let tmp = PathBuf::from(format!("{}.tmp", dir.display()));
    let old = PathBuf::from(format!("{}.old", dir.display()));
    // A save cut between its two renames left the good copy in `.old`: put it back.
    if latest(dir) == old {
        let _ = std::fs::remove_dir_all(dir);
        std::fs::rename(&old, dir).map_err(|e| err(dir, e.to_string()))?;
    }
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).map_err(|e| err(&tmp, e.to_string()))?;
    write(&tmp)?;
    sync_tree(&tmp).map_err(|e| err(&tmp, format!("sync: {e}")))?;
    let _ = std::fs::remove_dir_all(&old);
    if dir.exists() {
        std::fs::rename(dir, &old).map_err(|e| err(dir, e.to_string()))?;
    }
    std::fs::rename(&tmp, dir).map_err(|e| err(dir, e.to_string()))?;
    let _ = std::fs::remove_dir_all(&old);
    if let Some(parent) = dir.parent().filter(|p| !p.as_os_str().is_empty()) {
        airis_validate::sync_dir(parent).map_err(|e| err(parent, format!("sync: {e}")))?;
    }
    Ok(())
}

/// Flushes every regular file directly in `dir`, then `dir` itself, to the disk.
fn sync_tree(dir: &Path) -> std::io::Result<()> {
    for entry in std::fs::read_dir(dir)? {
        let entry = entry?;
        if entry.file_type()?.is_file() {
            std::fs::File::open(entry.path())?.sync_all()?;
        }
    }
    airis_validate::sync_dir(dir)
}

/// Reads `dir/name` whole, if it is a regular file (not a link, a device or a pipe) of
/// at most `max_bytes` bytes; otherwise a [`RlError::Checkpoint`] that says which.
/// A checkpoint file linked to `/dev/zero` or an oversized file is refused before a
/// byte is read, so a damaged checkpoint cannot exhaust the memory.
pub fn read_bounded(dir: &Path, name: &str, max_bytes: u64) -> Result<Vec<u8>, RlError> {
    use std::io::Read;
    let path = dir.join(name);
    let meta = std::fs::symlink_metadata(&path).map_err(|e| err(dir, format!("{name}: {e}")))?;
    if !meta.file_type().is_file() {
        return Err(err(dir, format!("{name} is not a regular file (a link, a device or a folder)")));
    }
    if meta.len() > max_bytes {
        return Err(err(dir, format!("{name} has {} bytes, more than the {max_bytes} its config allows", meta.len())));
    }
    let file = std::fs::File::open(&path).map_err(|e| err(dir, format!("{name}: {e}")))?;
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    file.take(max_bytes + 1).read_to_end(&mut bytes).map_err(|e| err(dir, format!("{name}: {e}")))?;
    if bytes.len() as u64 > max_bytes {
        return Err(err(dir, format!("{name} grew past {max_bytes} bytes while it was read")));
    }
    Ok(bytes)
}

/// The largest `state.json` a checkpoint may have, in bytes (1 GiB): the log of a run
/// at the largest allowed budget fits many times over.
pub const MAX_STATE_BYTES: u64 = 1 << 30;

/// Whether every value is finite.
pub(crate) fn all_finite(xs: &[f32]) -> bool {
    xs.iter().all(|x| x.is_finite())
}

/// Appends `xs` as a little-endian `u64` length and `f32` values.
pub(crate) fn put_f32s(buf: &mut Vec<u8>, xs: &[f32]) {
    buf.extend_from_slice(&(xs.len() as u64).to_le_bytes());
    buf.reserve(4 * xs.len());
    for x in xs {
        buf.extend_from_slice(&x.to_le_bytes());
    }
}

/// Reads what [`put_f32s`] wrote at `*pos`, advancing it; `None` if the bytes end early.
pub(crate) fn get_f32s(bytes: &[u8], pos: &mut usize) -> Option<Vec<f32>> {
    let n = get_u64(bytes, pos)? as usize;
    let end = pos.checked_add(n.checked_mul(4)?)?;
    let body = bytes.get(*pos..end)?;
    *pos = end;
    Some(body.chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect())
}

/// Reads a little-endian `u64` at `*pos`, advancing it.
pub(crate) fn get_u64(bytes: &[u8], pos: &mut usize) -> Option<u64> {
    let b = bytes.get(*pos..*pos + 8)?;
    *pos += 8;
    Some(u64::from_le_bytes(b.try_into().ok()?))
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
    write_atomic(dir, |tmp| {
        learner.model.clone().save_file(tmp.join("model.bpk")).map_err(|e| err(tmp, format!("model: {e:?}")))?;
        learner.optim.save(tmp.join("optim.bpk")).map_err(|e| err(tmp, format!("optimiser: {e:?}")))?;
        let model = std::fs::read(tmp.join("model.bpk")).map_err(|e| err(tmp, e.to_string()))?;
        let optim = std::fs::read(tmp.join("optim.bpk")).map_err(|e| err(tmp, e.to_string()))?;
        let cfg_json = serde_json::to_string(&learner.cfg).map_err(|e| err(tmp, e.to_string()))?;
        let extra_json = serde_json::to_string(&extra).map_err(|e| err(tmp, e.to_string()))?;
        let state = CheckpointState {
            version: FORMAT_VERSION,
            config: learner.cfg.clone(),
            obs_dim,
            act_dim,
            checksum: checksum(&model, &optim, &cfg_json, &extra_json),
            extra,
        };
        let text = serde_json::to_string(&state).map_err(|e| err(tmp, e.to_string()))?;
        std::fs::write(tmp.join("state.json"), text).map_err(|e| err(tmp, e.to_string()))
    })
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
    let text = read_bounded(dir, "state.json", MAX_STATE_BYTES)?;
    let state: CheckpointState =
        serde_json::from_slice(&text).map_err(|e| err(dir, format!("state.json is corrupt: {e}")))?;
    if state.version != FORMAT_VERSION {
        return Err(err(dir, format!("format version {} (this build reads {FORMAT_VERSION})", state.version)));
    }
    if let Some(c) = expect
        && c != &state.config
    {
        return Err(err(dir, "the checkpoint was written by another config"));
    }
    let mut learner = PpoLearner::new(state.config.clone(), state.obs_dim, state.act_dim)?;
    // burnpack stores each float once (4 bytes), Adam two moments per float; the
    // allowance covers the headers and names.
    let floats = learner.model.num_params() as u64;
    let model_bytes = read_bounded(dir, "model.bpk", (1 << 20) + 8 * floats)?;
    let optim_bytes = read_bounded(dir, "optim.bpk", (1 << 20) + 16 * floats)?;
    let cfg_json = serde_json::to_string(&state.config).map_err(|e| err(dir, e.to_string()))?;
    let extra_json = serde_json::to_string(&state.extra).map_err(|e| err(dir, e.to_string()))?;
    if checksum(&model_bytes, &optim_bytes, &cfg_json, &extra_json) != state.checksum {
        return Err(err(dir, "checksum mismatch: the checkpoint is corrupt or truncated"));
    }
    let model: ActorCritic = learner.model.clone();
    learner.model = model.try_load_file(dir.join("model.bpk")).map_err(|e| err(dir, format!("model.bpk: {e:?}")))?;
    if let Some(i) = crate::nn::params::flatten(&learner.model).iter().position(|t| !all_finite(t)) {
        return Err(err(dir, format!("model.bpk: parameter tensor {i} holds a non-finite value")));
    }
    let optim = PpoLearner::make_optim(&state.config);
    learner.optim = optim.load(dir.join("optim.bpk")).map_err(|e| err(dir, format!("optim.bpk: {e:?}")))?;
    Ok((learner, state))
}
