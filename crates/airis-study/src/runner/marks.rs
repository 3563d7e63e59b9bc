//! The marks a run's checkpoint keeps of its CSV logs: how many rows and bytes of
//! `episodes.csv` (with their FNV-1a 64) and bytes of `eval.csv` the checkpoint
//! covers, and the logs reopened at those marks when the run resumes.

use crate::error::{StudyError, file_err};
use airis_validate::fnv1a;
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::Path;

/// The caller data a run stores in its trainer checkpoint: how much of
/// `episodes.csv` the checkpoint covers.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub(crate) struct CsvMark {
    pub(crate) rows: usize,
    pub(crate) bytes: u64,
    /// Training wall time before this checkpoint, in seconds (over all attempts).
    pub(crate) wall_s: f64,
    /// FNV-1a 64 of the first `bytes` bytes (absent in checkpoints written before it
    /// was recorded).
    #[serde(default)]
    pub(crate) fnv: Option<u64>,
    /// Length of `eval.csv` at the checkpoint, in bytes.
    #[serde(default)]
    pub(crate) eval_bytes: Option<u64>,
    /// FNV-1a 64 of those `eval_bytes` bytes (absent in checkpoints written before
    /// it was recorded).
    #[serde(default)]
    pub(crate) eval_fnv: Option<u64>,
    /// FNV-1a 64 of `teacher.json`, for a run warm-started by a teacher (absent
    /// otherwise, and in checkpoints written before it was recorded).
    #[serde(default)]
    pub(crate) teacher_fnv: Option<u64>,
}

/// The mark of `episodes.csv` as it is now, holding `rows` rows, of `eval.csv`, and
/// of `teacher.json` when `teacher` is `Some` (its path).
pub(crate) fn csv_mark(
    path: &Path,
    eval: &Path,
    teacher: Option<&Path>,
    rows: usize,
    wall_s: f64,
) -> Result<CsvMark, StudyError> {
    let bytes = std::fs::read(path).map_err(|e| file_err(path, e))?;
    let eval_text = std::fs::read(eval).map_err(|e| file_err(eval, e))?;
    let teacher_fnv = match teacher {
        Some(t) => Some(fnv1a(&std::fs::read(t).map_err(|e| file_err(t, e))?)),
        None => None,
    };
    Ok(CsvMark {
        rows,
        bytes: bytes.len() as u64,
        wall_s,
        fnv: Some(fnv1a(&bytes)),
        eval_bytes: Some(eval_text.len() as u64),
        eval_fnv: Some(fnv1a(&eval_text)),
        teacher_fnv,
    })
}

/// Checks, for a resumed run warm-started by a teacher, that `teacher.json` at `path`
/// is the one its checkpoint saw (by its hash; present, for checkpoints written
/// before the hash was recorded).
pub(crate) fn check_teacher(path: &Path, mark: CsvMark) -> Result<(), StudyError> {
    let bytes = match std::fs::read(path) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Err(file_err(
                path,
                "missing: this run was warm-started by a teacher, and its checkpoint needs the report of it (delete the run folder, or `--fresh`, to retrain)",
            ));
        }
        Err(e) => return Err(file_err(path, e)),
    };
    if mark.teacher_fnv.is_some_and(|h| h != fnv1a(&bytes)) {
        return Err(file_err(path, "is not the teacher report its checkpoint saw (the file was edited or replaced)"));
    }
    Ok(())
}

/// Opens `eval.csv` for appending: new, with its header, for a fresh run; cut back to
/// the `mark`'s length for a resumed one (evaluations after the checkpoint are run
/// again, identically).
pub(crate) fn open_eval(path: &Path, mark: Option<CsvMark>) -> Result<std::fs::File, StudyError> {
    crate::folder::refuse_symlink(path)?;
    let Some(mark) = mark else {
        let mut f = std::fs::File::create(path).map_err(|e| file_err(path, e))?;
        writeln!(f, "{}", crate::eval::EVAL_HEADER).map_err(|e| file_err(path, e))?;
        return Ok(f);
    };
    let file = std::fs::OpenOptions::new().read(true).write(true).open(path).map_err(|e| file_err(path, e))?;
    let len = file.metadata().map_err(|e| file_err(path, e))?.len();
    let want = mark.eval_bytes.unwrap_or(0);
    if mark.eval_bytes.is_none() || len < want {
        return Err(file_err(
            path,
            format!("{len} bytes, its checkpoint covers {want}: delete the run folder to restart"),
        ));
    }
    if let Some(h) = mark.eval_fnv {
        let mut prefix = vec![0u8; want as usize];
        std::io::Read::read_exact(&mut &file, &mut prefix).map_err(|e| file_err(path, e))?;
        if fnv1a(&prefix) != h {
            return Err(file_err(
                path,
                format!(
                    "its first {want} bytes are not the evaluations its checkpoint covers (the file was edited or replaced)"
                ),
            ));
        }
    }
    file.set_len(want).map_err(|e| file_err(path, e))?;
    drop(file);
    std::fs::OpenOptions::new().append(true).open(path).map_err(|e| file_err(path, e))
}

/// Opens `episodes.csv` for a resumed run: cuts it back to the `mark` the
/// checkpoint covers (rows logged after the checkpoint are logged again, identically,
/// by the resumed run) and opens it for appending.
pub(crate) fn reopen_csv(path: &Path, mark: CsvMark) -> Result<std::fs::File, StudyError> {
    let file = std::fs::OpenOptions::new().read(true).write(true).open(path).map_err(|e| file_err(path, e))?;
    let len = file.metadata().map_err(|e| file_err(path, e))?.len();
    if len < mark.bytes {
        return Err(file_err(
            path,
            format!(
                "{len} bytes, shorter than the {} its checkpoint covers: delete the run folder to restart",
                mark.bytes
            ),
        ));
    }
    // The cut point must fall on the checkpoint's own rows: a header and `rows` lines,
    // ending in a newline, with the bytes it hashed.
    let mut prefix = vec![0u8; mark.bytes as usize];
    std::io::Read::read_exact(&mut &file, &mut prefix).map_err(|e| file_err(path, e))?;
    let lines = prefix.iter().filter(|b| **b == b'\n').count();
    let hash_ok = mark.fnv.is_none_or(|h| h == fnv1a(&prefix));
    if lines != mark.rows + 1 || prefix.last() != Some(&b'\n') || !hash_ok {
        return Err(file_err(
            path,
            format!(
                "its first {} bytes are not the header and {} rows its checkpoint covers (the file was edited or replaced)",
                mark.bytes, mark.rows
            ),
        ));
    }
    file.set_len(mark.bytes).map_err(|e| file_err(path, e))?;
    drop(file);
    std::fs::OpenOptions::new().append(true).open(path).map_err(|e| file_err(path, e))
}
