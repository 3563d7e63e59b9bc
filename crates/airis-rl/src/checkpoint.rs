//! Checkpoints: one envelope for every algorithm, written atomically and verified on
//! load.
//!
//! A checkpoint folder holds:
//! - `state.json`: the [`Envelope`]: the format version, the algorithm's tag, the
//!   observation and action widths, and for each payload its name, length and FNV-1a
//!   64 over its bytes as stored;
//! - `config.json`: the learner's config, as JSON;
//! - `extra.json`: the trainer's state (counters, RNG, normalisers, env snapshot, log
//!   and the caller's data), as JSON;
//! - the algorithm's payloads: PPO's `model.bin` (the native actor-critic's
//!   parameter tensors) and `adam.json` (its Adam state), the off-policy learners'
//!   `nets.bin` and `buffer.bin`.
//!
//! Writing ([`write()`]) and verifying ([`Checkpoint`]) are written once, for every
//! algorithm. The hashes are taken over the stored bytes, and the stored config is
//! compared with the run's as a typed value, read with serde's defaults: so adding a
//! defaulted field to a config is a compatible change, and a checkpoint written
//! before it resumes (test `a_checkpoint_written_before_a_new_defaulted_field_resumes`).
//!
//! Writes go to `<dir>.tmp` first, then renames replace `<dir>`
//! ([`airis_validate::write_dir_atomic`]): a crash never leaves a half-written
//! checkpoint in place, and the previous good checkpoint stays readable until the
//! rename. Every file of the new copy and the folder itself are flushed to the disk
//! (`fsync`) before the rename, and the parent folder after it, so the promise holds
//! across a power loss, not only a killed process.
//!
//! Loading checks the version, the algorithm, each payload's length and hash, and
//! that the config matches, and names what failed. Each file is read only if it is a
//! regular file (not a link, a device or a pipe) of at most the size its config allows
//! ([`read_bounded`]), and every loaded value is checked for shape, range and
//! finiteness, not only its hash: a hash guards against accidents, not against a
//! forged or damaged state.

use crate::error::RlError;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The checkpoint format version: 4 is PPO's native network (`model.bin`) and one
/// Adam (`adam.json`), in the envelope of version 3 (PPO's checkpoints were version
/// 1, the off-policy ones version 2). Version 3 held PPO's burn module and burn's
/// Adam (`model.bpk`, `optim.bpk`): this build refuses such a PPO checkpoint with an
/// error naming the version, and still reads an off-policy one, whose files did not
/// change.
pub const FORMAT_VERSION: u32 = 4;

/// The envelope's file: its presence makes a checkpoint copy complete.
pub const ENVELOPE_FILE: &str = "state.json";
/// The config's file.
pub const CONFIG_FILE: &str = "config.json";
/// The trainer state's file.
pub const EXTRA_FILE: &str = "extra.json";

/// The largest envelope or config file a checkpoint may have, in bytes (1 MiB).
const MAX_SMALL_BYTES: u64 = 1 << 20;

/// One stored file of a checkpoint.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Payload {
    /// The file's name in the checkpoint folder.
    pub name: String,
    /// Its length, in bytes.
    pub bytes: u64,
    /// FNV-1a 64 of its bytes, as 16 hex digits.
    pub fnv: String,
}

/// A checkpoint's `state.json`: what every algorithm's checkpoint declares.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Envelope {
    /// Format version ([`FORMAT_VERSION`]).
    pub version: u32,
    /// The algorithm's tag (`ppo`, `ddpg`, `td3`, `sac`, ...).
    pub algo: String,
    /// Observation width.
    pub obs_dim: usize,
    /// Action width.
    pub act_dim: usize,
    /// Every stored file but this one: [`CONFIG_FILE`], [`EXTRA_FILE`] and the
    /// algorithm's payloads.
    pub files: Vec<Payload>,
}

pub(crate) fn err(path: &Path, reason: impl Into<String>) -> RlError {
    RlError::Checkpoint { path: airis_validate::clip(&path.display().to_string()), reason: reason.into() }
}

/// Writes a checkpoint folder atomically: the envelope for `algo` and `widths`
/// (observation, action), `config` and `extra` as JSON, and each named payload.
pub fn write(
    dir: &Path,
    algo: &str,
    widths: (usize, usize),
    config: &impl Serialize,
    extra: &impl Serialize,
    payloads: &[(&str, &[u8])],
) -> Result<(), RlError> {
    let ser = |what: &str, e: serde_json::Error| err(dir, format!("{what}: {e}"));
    let config = serde_json::to_vec(config).map_err(|e| ser("config", e))?;
    let extra = serde_json::to_vec(extra).map_err(|e| ser("state", e))?;
    let mut files: Vec<(&str, &[u8])> = vec![(CONFIG_FILE, &config), (EXTRA_FILE, &extra)];
    files.extend_from_slice(payloads);
    let envelope = Envelope {
        version: FORMAT_VERSION,
        algo: algo.into(),
        obs_dim: widths.0,
        act_dim: widths.1,
        files: files
            .iter()
            .map(|(name, bytes)| Payload {
                name: (*name).into(),
                bytes: bytes.len() as u64,
                fnv: airis_validate::fnv1a_hex(bytes),
            })
            .collect(),
    };
    let text = serde_json::to_vec_pretty(&envelope).map_err(|e| ser("envelope", e))?;
    files.push((ENVELOPE_FILE, &text));
    airis_validate::write_dir_atomic(
        dir,
        ENVELOPE_FILE,
        |tmp| {
            for (name, bytes) in &files {
                std::fs::write(tmp.join(name), bytes).map_err(|e| err(tmp, format!("{name}: {e}")))?;
            }
            Ok(())
        },
        |p, e| err(p, e.to_string()),
    )
}

/// The checkpoint to read for `dir`: `dir` itself, or `<dir>.old` when `dir` has
/// no `state.json` and the old copy has (a save cut between its two renames).
pub fn latest(dir: &Path) -> PathBuf {
    airis_validate::latest_dir(dir, ENVELOPE_FILE)
}

/// An opened checkpoint whose envelope has been read and checked; its files are read
/// and verified one by one.
#[derive(Debug, Clone)]
pub struct Checkpoint {
    dir: PathBuf,
    envelope: Envelope,
}

impl Checkpoint {
    /// Opens the checkpoint in `dir` (or its `.old` copy, see [`latest`]) and checks
    /// that its format version is this build's and that `algo` wrote it.
    pub fn open(dir: &Path, algo: &str) -> Result<Self, RlError> {
        Self::open_since(dir, algo, FORMAT_VERSION)
    }

    /// [`Checkpoint::open`], accepting the versions from `oldest` to this build's
    /// (those in which `algo`'s files are unchanged).
    pub fn open_since(dir: &Path, algo: &str, oldest: u32) -> Result<Self, RlError> {
        let dir = latest(dir);
        let text = read_bounded(&dir, ENVELOPE_FILE, MAX_SMALL_BYTES)?;
        #[derive(Deserialize)]
        struct Version {
            version: u32,
        }
        let corrupt = |e: serde_json::Error| err(&dir, format!("{ENVELOPE_FILE} is corrupt: {e}"));
        let Version { version } = serde_json::from_slice(&text).map_err(corrupt)?;
        if !(oldest..=FORMAT_VERSION).contains(&version) {
            let reads =
                if oldest == FORMAT_VERSION { format!("{oldest}") } else { format!("{oldest} to {FORMAT_VERSION}") };
            return Err(err(&dir, format!("format version {version} (this build reads {reads} for `{algo}`)")));
        }
        let envelope: Envelope = serde_json::from_slice(&text).map_err(corrupt)?;
        if envelope.algo != algo {
            return Err(err(&dir, format!("written by `{}`, this run is `{algo}`", envelope.algo)));
        }
        Ok(Self { dir, envelope })
    }

    /// The folder read (the given one, or its `.old` copy).
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The envelope.
    pub fn envelope(&self) -> &Envelope {
        &self.envelope
    }

    /// Refuses a checkpoint written for other observation or action widths.
    pub fn check_widths(&self, obs_dim: usize, act_dim: usize) -> Result<(), RlError> {
        let e = &self.envelope;
        if (e.obs_dim, e.act_dim) == (obs_dim, act_dim) {
            return Ok(());
        }
        Err(err(
            &self.dir,
            format!("written for obs/action widths {}/{}, the env has {obs_dim}/{act_dim}", e.obs_dim, e.act_dim),
        ))
    }

    /// Reads the payload `name`, of at most `max_bytes` bytes, and checks its length
    /// and hash against the envelope.
    pub fn read(&self, name: &str, max_bytes: u64) -> Result<Vec<u8>, RlError> {
        let Some(p) = self.envelope.files.iter().find(|p| p.name == name) else {
            return Err(err(&self.dir, format!("the envelope lists no `{name}`")));
        };
        let bytes = read_bounded(&self.dir, name, max_bytes)?;
        if bytes.len() as u64 != p.bytes || airis_validate::fnv1a_hex(&bytes) != p.fnv {
            return Err(err(&self.dir, format!("{name}: checksum mismatch: the checkpoint is corrupt or truncated")));
        }
        Ok(bytes)
    }

    /// Reads the config, with serde's defaults for the fields it lacks; when `expect`
    /// is given, the stored config must equal it.
    pub fn config<C: DeserializeOwned + PartialEq>(&self, expect: Option<&C>) -> Result<C, RlError> {
        let bytes = self.read(CONFIG_FILE, MAX_SMALL_BYTES)?;
        let cfg: C = serde_json::from_slice(&bytes).map_err(|e| err(&self.dir, format!("{CONFIG_FILE}: {e}")))?;
        match expect {
            Some(c) if c != &cfg => Err(err(&self.dir, "the checkpoint was written by another config")),
            _ => Ok(cfg),
        }
    }

    /// Reads the trainer state.
    pub fn extra<T: DeserializeOwned>(&self) -> Result<T, RlError> {
        let bytes = self.read(EXTRA_FILE, MAX_STATE_BYTES)?;
        serde_json::from_slice(&bytes).map_err(|e| err(&self.dir, format!("trainer state: {e}")))
    }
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

/// Parameter tensors as bytes: a little-endian `u64` count, then each tensor as
/// [`put_f32s`] writes it (`nets.bin`, `model.bin`).
pub(crate) fn tensors_to_bytes(tensors: &[Vec<f32>]) -> Vec<u8> {
    let mut out = Vec::with_capacity(8 + tensors.iter().map(|t| 8 + 4 * t.len()).sum::<usize>());
    out.extend_from_slice(&(tensors.len() as u64).to_le_bytes());
    for t in tensors {
        put_f32s(&mut out, t);
    }
    out
}

/// The largest file [`tensors_to_bytes`] writes for tensors of `lens`.
pub(crate) fn tensors_max_bytes(lens: impl IntoIterator<Item = usize>) -> u64 {
    8 + lens.into_iter().map(|n| 8 + 4 * n as u64).sum::<u64>()
}

/// Reads what [`tensors_to_bytes`] wrote in the payload `name`: every tensor, each
/// checked finite, and the bytes used up exactly; or why not.
pub(crate) fn tensors_from_bytes(bytes: &[u8], name: &str) -> Result<Vec<Vec<f32>>, String> {
    let mut pos = 0;
    let n = get_u64(bytes, &mut pos).ok_or_else(|| format!("{name} ends early"))? as usize;
    let tensors = (0..n.min(1 << 16))
        .map(|_| get_f32s(bytes, &mut pos).ok_or_else(|| format!("{name} ends early")))
        .collect::<Result<Vec<_>, _>>()?;
    if tensors.len() != n || pos != bytes.len() {
        return Err(format!("{name}: {n} tensors declared, {} bytes left over", bytes.len().saturating_sub(pos)));
    }
    if let Some(i) = tensors.iter().position(|v| !all_finite(v)) {
        return Err(format!("{name}: tensor {i} holds a non-finite value"));
    }
    Ok(tensors)
}

/// Reads a little-endian `u64` at `*pos`, advancing it.
pub(crate) fn get_u64(bytes: &[u8], pos: &mut usize) -> Option<u64> {
    let b = bytes.get(*pos..*pos + 8)?;
    *pos += 8;
    Some(u64::from_le_bytes(b.try_into().ok()?))
}

/// Splits checkpointed tensors into consecutive groups of `counts[i]` tensors (one
/// group per network), or says that the total does not fit.
pub(crate) fn split_tensors(tensors: Vec<Vec<f32>>, counts: &[usize]) -> Result<Vec<Vec<Vec<f32>>>, String> {
    let want: usize = counts.iter().sum();
    if tensors.len() != want {
        return Err(format!("{} parameter tensors, the networks have {want}", tensors.len()));
    }
    let mut it = tensors.into_iter();
    Ok(counts.iter().map(|&n| it.by_ref().take(n).collect()).collect())
}
