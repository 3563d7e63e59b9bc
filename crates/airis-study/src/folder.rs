//! A run's folder as a unit: its identity, an exclusive lock, and what state it is in.
//!
//! Rules (docs/architecture.md, "Run folders"):
//! 1. **Identity.** `run.json` holds the run's [`RunSpec`] (variant, scenario, seed,
//!    episodes) and the airis version, written once when the folder is created
//!    (atomically, by a rename). Every later command compares its spec with it
//!    before it touches anything; a mismatch is [`StudyError::Identity`], naming the
//!    first differing field (e.g. `scenario.channel.fading.k`), and leaves every file
//!    as it was. A folder written before versions were recorded has none and is
//!    compared on the rest.
//! 2. **Lock.** The command holds an exclusive OS lock on `.lock` in the folder for
//!    as long as it works there ([`std::fs::File::try_lock`]); a second process gets
//!    [`StudyError::Locked`]. The OS drops the lock when the process dies, so a killed
//!    run can be resumed at once.
//! 3. **State.** A folder with `done.json` is finished: rerunning it is a no-op,
//!    unless `fresh` asks for a new run (every output is then removed first, in a
//!    folder whose `run.json` is an airis identity and whose checkpoints hold only
//!    their envelopes' files: `fresh` never removes what airis did not write). A
//!    folder without it is interrupted: it resumes from `checkpoint/`. A piece that
//!    an interrupted run needs and lacks (the checkpoint once one was written, its
//!    `state.json`, or `episodes.csv` beside a checkpoint), or a finished run's lost
//!    `done.json` (its `trajectory.csv` is there), is [`StudyError::Incomplete`], never
//!    a silent restart. A run killed before its
//!    first checkpoint restarts from its first episode (no checkpoint was promised).
//! 4. **No symlinks.** Outputs are never written through a symlink: an output path in
//!    the folder that is a symlink is an error.
//! 5. **Only its own files.** A new folder's `variant.toml` or `scenario.toml` that is
//!    already there is replaced only if it is the text airis would write; anything
//!    else is [`StudyError::Incomplete`], and the user's file stays.

use crate::error::{StudyError, file_err};
use crate::spec::RunSpec;
use serde::{Deserialize, Serialize};
use std::fs::File;
use std::path::{Path, PathBuf};

/// Every file or folder a run writes in its folder: its identity files
/// ([`IDENTITY_FILES`]), then its logs and checkpoints, then the lock.
pub const OUTPUTS: [&str; 14] = [
    "run.json",
    "variant.toml",
    "scenario.toml",
    "episodes.csv",
    "eval.csv",
    "trajectory.csv",
    "updates.csv",
    "teacher.json",
    "done.json",
    "checkpoint",
    "checkpoint.tmp",
    "checkpoint.old",
    CHECKPOINTED,
    ".lock",
];

/// The files written when a folder is created: `run.json` and the two configs.
pub const IDENTITY_FILES: usize = 3;

/// The checkpoint folders among [`OUTPUTS`].
const CHECKPOINT_DIRS: [&str; 3] = ["checkpoint", "checkpoint.tmp", "checkpoint.old"];

/// The files a transient checkpoint copy may hold without its envelope
/// (`checkpoint.tmp` cut before its envelope was written, `checkpoint.old` cut while
/// it was being removed): [`airis_rl::checkpoint::write`]'s names.
const CHECKPOINT_FILES: [&str; 7] =
    ["state.json", "config.json", "extra.json", "model.bin", "adam.json", "nets.bin", "buffer.bin"];

/// The marker written after a run's first checkpoint: from then on, a missing
/// checkpoint is an error, not a restart.
pub const CHECKPOINTED: &str = "checkpointed";

/// The identity stored in `run.json`.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Identity {
    #[serde(flatten)]
    spec: RunSpec,
    /// The airis version that created the folder.
    #[serde(default)]
    airis_version: Option<String>,
    /// FNV-1a 64 (16 hex digits) of the scenario's buildings file, when it has one:
    /// the city is identified by its content, not by its path.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    buildings_fnv: Option<String>,
}

/// The digest of `spec`'s buildings file (FNV-1a 64 of its bytes, as 16 hex digits),
/// `None` when its scenario draws its buildings.
fn buildings_digest(spec: &RunSpec) -> Result<Option<String>, StudyError> {
    buildings_digest_of(&spec.scenario)
}

/// The digest of `cfg`'s buildings file (FNV-1a 64 of its bytes, as 16 hex digits),
/// `None` when it draws its buildings.
pub(crate) fn buildings_digest_of(cfg: &airis_env::UavIrsConfig) -> Result<Option<String>, StudyError> {
    if let Some(o) = &cfg.city.osm {
        // A real district: the OpenStreetMap or GeoJSON file's bytes name the city.
        let bytes = std::fs::read(&o.file).map_err(|e| file_err(&o.file, e))?;
        return Ok(Some(airis_validate::fnv1a_hex(&bytes)));
    }
    let Some(path) = &cfg.buildings_file else { return Ok(None) };
    let bytes = airis_validate::read_input_file(path).map_err(|e| file_err(path, e))?;
    Ok(Some(airis_validate::fnv1a_hex(bytes.as_bytes())))
}

/// `v` as pretty JSON, or an error naming `path` (never an empty file in its place).
pub(crate) fn to_json_text(path: &Path, v: &impl Serialize) -> Result<String, StudyError> {
    serde_json::to_string_pretty(v).map_err(|e| file_err(path, e))
}

/// What `done.json` records.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunDone {
    /// Wall time of training, in seconds.
    pub wall_s: f64,
    /// Episodes logged.
    pub episodes: usize,
    /// Env steps trained.
    pub steps: usize,
    /// Return of the deterministic evaluation episode (`trajectory.csv`).
    pub eval_return: f64,
    /// Mean return of the final policy on the protocol's held-out episodes
    /// (`None` for runs made before the protocol).
    #[serde(default)]
    pub held_out_return: Option<f64>,
    /// The git commit the running binary was built from (`git rev-parse HEAD` in the
    /// working directory when the study or run started, with `-dirty` when the tree
    /// had uncommitted changes to tracked files), or `None` outside a git checkout.
    #[serde(default)]
    pub commit: Option<String>,
    /// FNV-1a 64 (16 hex digits) of the text of each file a summary reads, taken when
    /// the run finished: `episodes.csv`, `eval.csv`, `trajectory.csv` and, for a run
    /// with a teacher, `teacher.json` ([`FINISHED_FILES`]). [`crate::load_runs`]
    /// refuses a run whose file no longer has its hash. Empty for runs finished
    /// before it was recorded.
    #[serde(default, skip_serializing_if = "std::collections::BTreeMap::is_empty")]
    pub files: std::collections::BTreeMap<String, String>,
}

/// The files of a finished run whose text `done.json` identifies (where present).
pub const FINISHED_FILES: [&str; 4] = ["episodes.csv", "eval.csv", "trajectory.csv", "teacher.json"];

/// The hashes of the finished run's files in `dir` ([`RunDone::files`]): the FNV-1a
/// 64 of each one's text (a compressed log's decompressed text), for the files of
/// [`FINISHED_FILES`] that exist.
pub fn finished_hashes(dir: &Path) -> Result<std::collections::BTreeMap<String, String>, StudyError> {
    let mut out = std::collections::BTreeMap::new();
    for name in FINISHED_FILES {
        let Some(found) = [dir.join(name), dir.join(format!("{name}.gz"))].into_iter().find(|p| p.exists()) else {
            continue;
        };
        let text = crate::log::read_text(&found).map_err(|e| file_err(&found, e))?;
        out.insert(name.to_string(), airis_validate::fnv1a_hex(text.as_bytes()));
    }
    Ok(out)
}

/// Checks a finished run's files in `dir` against the hashes its `done.json`
/// recorded; an error names the first file that differs or is gone.
pub fn check_finished(dir: &Path, done: &RunDone) -> Result<(), StudyError> {
    if done.files.is_empty() {
        return Ok(());
    }
    let now = finished_hashes(dir)?;
    for (name, fnv) in &done.files {
        match now.get(name) {
            Some(h) if h == fnv => {}
            Some(h) => {
                return Err(file_err(
                    &dir.join(name),
                    format!(
                        "its FNV-1a 64 is {h}, `done.json` records {fnv}: the file was edited or replaced after the run finished"
                    ),
                ));
            }
            None => return Err(file_err(&dir.join(name), "missing: `done.json` records it")),
        }
    }
    Ok(())
}

/// What a locked folder holds.
#[derive(Debug, Clone, PartialEq)]
pub enum FolderState {
    /// Nothing yet (the identity files are now written).
    New,
    /// A finished run.
    Finished(RunDone),
    /// An interrupted run with a checkpoint to resume from.
    Resume,
    /// An interrupted run killed before its first checkpoint: it restarts.
    Restart,
}

/// A run folder, locked for this process while the value lives.
#[derive(Debug)]
pub struct RunFolder {
    dir: PathBuf,
    _lock: File,
}

/// The first path at which two JSON values differ, as `a.b[2].c`.
fn first_diff(a: &serde_json::Value, b: &serde_json::Value, path: &str) -> Option<String> {
    use serde_json::Value::{Array, Object};
    let join = |k: &str| if path.is_empty() { k.to_string() } else { format!("{path}.{k}") };
    match (a, b) {
        (Object(x), Object(y)) => {
            let mut keys: Vec<&String> = x.keys().chain(y.keys()).collect();
            keys.sort();
            keys.dedup();
            keys.into_iter().find_map(|k| match (x.get(k), y.get(k)) {
                (Some(u), Some(v)) => first_diff(u, v, &join(k)),
                _ => Some(join(k)),
            })
        }
        (Array(x), Array(y)) if x.len() == y.len() => {
            x.iter().zip(y).enumerate().find_map(|(i, (u, v))| first_diff(u, v, &format!("{path}[{i}]")))
        }
        _ if a == b => None,
        _ => Some(if path.is_empty() { "run".into() } else { path.to_string() }),
    }
}

/// The JSON text of `v`'s value at `field` (`a.b[2].c`, as [`first_diff`] names it),
/// `null` where it has none.
fn at_path(v: &serde_json::Value, field: &str) -> String {
    let mut cur = v;
    for part in field.split('.') {
        let (key, idx) = match part.split_once('[') {
            Some((k, i)) => (k, i.trim_end_matches(']').parse::<usize>().ok()),
            None => (part, None),
        };
        cur = cur.get(key).unwrap_or(&serde_json::Value::Null);
        if let Some(i) = idx {
            cur = cur.get(i).unwrap_or(&serde_json::Value::Null);
        }
    }
    cur.to_string()
}

fn json(v: &impl Serialize) -> serde_json::Value {
    // A RunSpec is plain data with string keys: it always has a JSON form.
    serde_json::to_value(v).unwrap_or(serde_json::Value::Null)
}

/// Writes `text` to `path` atomically ([`airis_validate::write_file_atomic`]: after a
/// crash `path` holds the old text or the new, whole), or an error naming the path.
pub(crate) fn write_atomic(path: &Path, text: &str) -> Result<(), StudyError> {
    airis_validate::write_file_atomic(path, text.as_bytes()).map_err(|e| file_err(path, e))
}

/// Compares the identity stored in `dir/run.json` with `spec`, without locking or
/// writing: `Ok(false)` when there is none, `Ok(true)` when it matches.
pub fn check_identity(dir: &Path, spec: &RunSpec) -> Result<bool, StudyError> {
    let path = dir.join("run.json");
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(false),
        Err(e) => return Err(file_err(&path, e)),
    };
    let stored: Identity = serde_json::from_str(&text).map_err(|e| file_err(&path, e))?;
    if let Some(v) = &stored.airis_version
        && v != env!("CARGO_PKG_VERSION")
    {
        return Err(StudyError::Identity {
            dir: dir.display().to_string(),
            field: "airis_version".into(),
            stored: v.clone(),
            requested: env!("CARGO_PKG_VERSION").into(),
        });
    }
    let (mut a, mut b) = (json(&stored.spec), json(spec));
    if let Some(stored_fnv) = &stored.buildings_fnv {
        let now = buildings_digest(spec)?;
        if now.as_ref() != Some(stored_fnv) {
            return Err(StudyError::Identity {
                dir: dir.display().to_string(),
                field: "scenario.buildings_file (its content, FNV-1a 64)".into(),
                stored: stored_fnv.clone(),
                requested: now.unwrap_or_else(|| "no buildings file".into()),
            });
        }
        // The same city: its path may be spelt differently (another working directory).
        for v in [&mut a, &mut b] {
            if let Some(s) = v.get_mut("scenario").and_then(|s| s.as_object_mut()) {
                s.remove("buildings_file");
            }
        }
    }
    match first_diff(&a, &b, "") {
        None => Ok(true),
        Some(field) => Err(StudyError::Identity {
            dir: airis_validate::clip(&dir.display().to_string()),
            stored: airis_validate::clip(&at_path(&a, &field)),
            requested: airis_validate::clip(&at_path(&b, &field)),
            field,
        }),
    }
}

/// An error if `path` is a symlink: outputs are never written through one.
pub fn refuse_symlink(path: &Path) -> Result<(), StudyError> {
    if std::fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_symlink()) {
        return Err(file_err(path, "is a symlink: outputs are never written through one"));
    }
    Ok(())
}

impl RunFolder {
    /// Creates `dir` if needed and takes its exclusive lock.
    pub fn lock(dir: &Path) -> Result<Self, StudyError> {
        std::fs::create_dir_all(dir).map_err(|e| file_err(dir, e))?;
        for name in OUTPUTS {
            refuse_symlink(&dir.join(name))?;
        }
        let path = dir.join(".lock");
        let lock = std::fs::OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(&path)
            .map_err(|e| file_err(&path, e))?;
        match lock.try_lock() {
            Ok(()) => Ok(Self { dir: dir.to_path_buf(), _lock: lock }),
            Err(std::fs::TryLockError::WouldBlock) => Err(StudyError::Locked { dir: dir.display().to_string() }),
            Err(std::fs::TryLockError::Error(e)) => Err(file_err(&path, e)),
        }
    }

    /// The folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Checks the folder against `spec` and says what it holds; a new folder gets
    /// its identity files (`run.json`, `variant.toml`, `scenario.toml`). With `fresh`,
    /// every output is removed first, whatever run the folder held, in a folder with a
    /// `run.json`; a folder that holds outputs without one (airis did not create it) is
    /// [`StudyError::Incomplete`], with or without `fresh`, and is left as it was.
    pub fn open(&self, spec: &RunSpec, fresh: bool) -> Result<FolderState, StudyError> {
        let dir = &self.dir;
        // `fresh` removes only what airis wrote: a folder whose `run.json` is an
        // identity airis wrote, whose checkpoints hold only their envelopes' files.
        if fresh && dir.join("run.json").exists() {
            self.check_ours()?;
            self.clear()?;
        } else if !fresh && check_identity(dir, spec)? {
            return self.state();
        }
        let logs = &OUTPUTS[IDENTITY_FILES..OUTPUTS.len() - 1];
        if let Some(name) = logs.iter().find(|n| dir.join(n).exists()) {
            return Err(StudyError::Incomplete {
                dir: dir.display().to_string(),
                reason: format!(
                    "`{name}` without `run.json`: not a run folder this command created (`--fresh` removes only what airis wrote)"
                ),
            });
        }
        let id = Identity {
            spec: spec.clone(),
            airis_version: Some(env!("CARGO_PKG_VERSION").into()),
            buildings_fnv: buildings_digest(spec)?,
        };
        let (variant, run) = (dir.join("variant.toml"), dir.join("run.json"));
        let variant_text = toml::to_string_pretty(&spec.variant).map_err(|e| file_err(&variant, e))?;
        let run_text = to_json_text(&run, &id)?;
        let (scenario, scenario_text) = (dir.join("scenario.toml"), spec.env_config().to_toml()?);
        // A config already there is replaced only if it is the one airis would write
        // (a creation cut before `run.json`): a user's own file is never overwritten.
        for (path, text) in [(&variant, &variant_text), (&scenario, &scenario_text)] {
            match std::fs::read_to_string(path) {
                Ok(t) if t != *text => {
                    return Err(StudyError::Incomplete {
                        dir: dir.display().to_string(),
                        reason: format!(
                            "`{}` is there without `run.json` and is not the config airis writes: airis never overwrites a file it did not write (use another --out, or move it)",
                            path.file_name().map(|n| n.to_string_lossy()).unwrap_or_default()
                        ),
                    });
                }
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(file_err(path, e)),
                _ => {}
            }
        }
        write_atomic(&variant, &variant_text)?;
        write_atomic(&scenario, &scenario_text)?;
        write_atomic(&run, &run_text)?;
        Ok(FolderState::New)
    }

    /// The state of a folder whose identity matches.
    fn state(&self) -> Result<FolderState, StudyError> {
        let dir = &self.dir;
        let incomplete =
            |reason: &str| StudyError::Incomplete { dir: dir.display().to_string(), reason: reason.into() };
        let done = dir.join("done.json");
        if done.exists() {
            let text = std::fs::read_to_string(&done).map_err(|e| file_err(&done, e))?;
            return Ok(FolderState::Finished(serde_json::from_str(&text).map_err(|e| file_err(&done, e))?));
        }
        let ckpt = dir.join("checkpoint");
        let has_state = airis_rl::checkpoint::latest(&ckpt).join("state.json").exists();
        let has_csv = dir.join("episodes.csv").exists();
        match (has_state, has_csv) {
            (true, true) => Ok(FolderState::Resume),
            (true, false) => Err(incomplete("a checkpoint without `episodes.csv`")),
            (false, _) if ckpt.exists() => Err(incomplete("`checkpoint/` without its `state.json`")),
            (false, _) if dir.join(CHECKPOINTED).exists() => {
                Err(incomplete("the checkpoint this run wrote is gone (`checkpointed` is there, `checkpoint/` not)"))
            }
            // `trajectory.csv` is written after training, just before `done.json`.
            (false, _) if dir.join("trajectory.csv").exists() => Err(incomplete(
                "`trajectory.csv` without `done.json`: a finished run lost its `done.json` (restore it, or retrain with `--fresh`)",
            )),
            (false, _) => Ok(FolderState::Restart),
        }
    }

    /// Checks, before `fresh` removes anything, that airis wrote what it would remove:
    /// `run.json` is an identity of airis's format (with its version), and each
    /// checkpoint folder holds only the files its envelope lists (or, for a transient
    /// copy, `checkpoint.tmp` or `checkpoint.old`, without its envelope, only
    /// checkpoint files). Anything else is
    /// [`StudyError::Incomplete`], naming it, and nothing is removed.
    fn check_ours(&self) -> Result<(), StudyError> {
        let dir = &self.dir;
        let refuse = |reason: String| StudyError::Incomplete { dir: dir.display().to_string(), reason };
        let run = dir.join("run.json");
        let text = std::fs::read_to_string(&run).map_err(|e| file_err(&run, e))?;
        match serde_json::from_str::<Identity>(&text) {
            Ok(id) if id.airis_version.is_some() => {}
            _ => {
                return Err(refuse(
                    "`run.json` is not a run identity airis wrote: `--fresh` removes only what airis wrote".into(),
                ));
            }
        }
        for name in CHECKPOINT_DIRS {
            let ck = dir.join(name);
            if !ck.exists() {
                continue;
            }
            let envelope = std::fs::read_to_string(ck.join(airis_rl::checkpoint::ENVELOPE_FILE))
                .ok()
                .and_then(|t| serde_json::from_str::<airis_rl::checkpoint::Envelope>(&t).ok());
            let listed: Vec<String> = match &envelope {
                Some(env) => std::iter::once(airis_rl::checkpoint::ENVELOPE_FILE.to_string())
                    .chain(env.files.iter().map(|f| f.name.clone()))
                    .collect(),
                None if name != "checkpoint" => CHECKPOINT_FILES.iter().map(|s| s.to_string()).collect(),
                None => {
                    return Err(refuse(format!(
                        "`{name}/` has no checkpoint envelope airis wrote: `--fresh` removes only what airis wrote"
                    )));
                }
            };
            for e in std::fs::read_dir(&ck).map_err(|e| file_err(&ck, e))? {
                let e = e.map_err(|e| file_err(&ck, e))?;
                let fname = e.file_name().to_string_lossy().into_owned();
                let is_file = e.file_type().map_err(|err| file_err(&e.path(), err))?.is_file();
                if !is_file || !listed.contains(&fname) {
                    return Err(refuse(format!(
                        "`{name}/{fname}` is not a file of the checkpoint airis wrote: `--fresh` removes only what airis wrote (move it first)"
                    )));
                }
            }
        }
        Ok(())
    }

    /// Removes every output except the lock.
    fn clear(&self) -> Result<(), StudyError> {
        for name in &OUTPUTS[..OUTPUTS.len() - 1] {
            let p = self.dir.join(name);
            let r = if p.is_dir() { std::fs::remove_dir_all(&p) } else { std::fs::remove_file(&p) };
            match r {
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(file_err(&p, e)),
                _ => {}
            }
        }
        Ok(())
    }
}
