//! A study folder's finished runs, read back ([`load_runs`]).

use crate::error::StudyError;
use crate::log::EpisodeRow;
use crate::runner::RunDone;
use crate::spec::RunSpec;
use crate::{error, eval};
use std::path::{Path, PathBuf};

/// A finished run read back from its folder.
#[derive(Debug, Clone)]
pub struct LoadedRun {
    /// Its spec.
    pub spec: RunSpec,
    /// Its completion record.
    pub done: RunDone,
    /// Its episode rows.
    pub rows: Vec<EpisodeRow>,
    /// Its evaluation rows (`eval.csv`; empty for runs made before the protocol).
    pub eval: Vec<eval::EvalRow>,
    /// Its folder.
    pub dir: PathBuf,
}

/// The episode log of the run folder `dir`: `episodes.csv`, or in committed results
/// `episodes.csv.gz`.
pub fn episodes_path(dir: &Path) -> PathBuf {
    let csv = [dir.join("episodes.csv"), dir.join("episodes.csv.gz")].into_iter().find(|c| c.exists());
    csv.unwrap_or_else(|| dir.join("episodes.csv"))
}

/// Reads every finished run under `dir` (folders with `run.json` and `done.json`;
/// the log is `episodes.csv` or, in committed results, `episodes.csv.gz`). A run
/// whose `done.json` records its files' hashes ([`RunDone::files`]) is checked
/// against them: an edited or replaced log, evaluation, trajectory or teacher report
/// is an error naming the file, never a silent summary.
pub fn load_runs(dir: &Path) -> Result<Vec<LoadedRun>, StudyError> {
    let mut out = Vec::new();
    let Ok(entries) = std::fs::read_dir(dir) else { return Ok(out) };
    let mut paths: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).filter(|p| p.is_dir()).collect();
    paths.sort();
    for p in paths {
        let (Ok(spec), Ok(done)) =
            (std::fs::read_to_string(p.join("run.json")), std::fs::read_to_string(p.join("done.json")))
        else {
            continue;
        };
        let spec: RunSpec = serde_json::from_str(&spec).map_err(|e| error::file_err(&p.join("run.json"), e))?;
        let done: RunDone = serde_json::from_str(&done).map_err(|e| error::file_err(&p.join("done.json"), e))?;
        // Every file the summary reads has the text the run finished with.
        crate::folder::check_finished(&p, &done)?;
        let csv = episodes_path(&p);
        let rows = EpisodeRow::read_all(&csv).map_err(|e| error::file_err(&csv, e))?;
        let eval = eval::EvalRow::read_dir(&p)?;
        out.push(LoadedRun { spec, done, rows, eval, dir: p });
    }
    Ok(out)
}
