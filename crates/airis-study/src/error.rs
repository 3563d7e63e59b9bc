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
    #[error("invalid `{field}`: {reason}")]
    Invalid {
        /// The flag or field.
        field: String,
        /// What is wrong and what is allowed.
        reason: String,
    },
    /// The env rejected its config.
    #[error(transparent)]
    Env(#[from] EnvError),
    /// Training failed.
    #[error(transparent)]
    Rl(#[from] RlError),
}

pub(crate) fn file_err(path: &std::path::Path, e: impl std::fmt::Display) -> StudyError {
    StudyError::File { path: path.display().to_string(), reason: e.to_string() }
}
