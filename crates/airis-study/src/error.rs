//! The error type of airis-study.

use airis_env::EnvError;
use airis_rl::RlError;

/// What went wrong in a study.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum StudyError {
    /// A file could not be read, written or parsed.
    #[error("{path}: {reason}")]
    File {
        /// The file.
        path: String,
        /// What failed.
        reason: String,
    },
    /// A command-line or spec value is invalid.
    #[error("invalid `{field}` = {value}: must be {allowed}")]
    Invalid {
        /// The flag or field, e.g. `--shard`.
        field: String,
        /// The value given, as written.
        value: String,
        /// What is allowed.
        allowed: String,
    },
    /// A variant document does not parse.
    #[error("variant: {reason}")]
    Parse {
        /// The parser's message (line, column, field).
        reason: String,
    },
    /// `--plot-only` found no finished run.
    #[error("no finished runs under {dir}")]
    NoRuns {
        /// The study folder.
        dir: String,
    },
    /// A run's evaluation episode produced a non-finite value.
    #[error("non-finite {what} in the evaluation episode")]
    NonFinite {
        /// The quantity (reward or an info scalar).
        what: String,
    },
    /// A run folder holds another run: its `run.json` differs from the requested spec.
    #[error(
        "{dir} holds another run: `{field}` is {stored} there, {requested} here (nothing was changed; use another --out, or --fresh to retrain it)"
    )]
    Identity {
        /// The run folder.
        dir: String,
        /// The first differing field, e.g. `scenario.horizon`.
        field: String,
        /// Its value in the folder, as JSON.
        stored: String,
        /// The requested value, as JSON.
        requested: String,
    },
    /// Several run folders of a study hold other runs (another budget, scenario or
    /// variant, or another shard's grid).
    #[error("{} run folders hold other runs (nothing was changed; use another --out, the folder's own --episodes and --seeds, or --fresh to retrain this shard's runs):\n{}", .runs.len(), .runs.join("\n"))]
    Mismatch {
        /// One line per folder: its identity error.
        runs: Vec<String>,
    },
    /// Another process holds the run folder's lock.
    #[error("{dir} is locked by another process (another airis-run or study on the same folder)")]
    Locked {
        /// The run folder.
        dir: String,
    },
    /// A signal (`SIGTERM`, `SIGUSR1`) stopped the run after it wrote its checkpoint:
    /// rerun or requeue it to resume ([`crate::runner::stop`]).
    #[error(
        "{dir}: stopped by a signal after {episodes} episodes; its checkpoint is written: rerun (or requeue) to resume"
    )]
    Stopped {
        /// The run folder.
        dir: String,
        /// Episodes logged so far.
        episodes: usize,
    },
    /// An interrupted run lacks a piece it needs to resume.
    #[error("{dir}: {reason}; the run is not restarted silently: restore the piece, or rerun with --fresh")]
    Incomplete {
        /// The run folder.
        dir: String,
        /// What is missing.
        reason: String,
    },
    /// A worker thread panicked (a bug: please report it).
    #[error("a worker thread panicked")]
    Worker,
    /// The env rejected its config.
    #[error(transparent)]
    Env(#[from] EnvError),
    /// Training failed.
    #[error(transparent)]
    Rl(#[from] RlError),
}

pub(crate) fn file_err(path: &std::path::Path, e: impl std::fmt::Display) -> StudyError {
    StudyError::File {
        path: airis_validate::clip(&path.display().to_string()),
        reason: airis_validate::clip(&e.to_string()),
    }
}

/// The error for `field` = `value`, which must be `allowed`.
pub(crate) fn invalid(field: &str, value: impl std::fmt::Display, allowed: impl Into<String>) -> StudyError {
    StudyError::Invalid {
        field: field.to_string(),
        value: airis_validate::clip(&value.to_string()),
        allowed: allowed.into(),
    }
}
