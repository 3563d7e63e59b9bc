//! The error type of airis-rl.

use airis_env::EnvError;

/// What went wrong configuring, training, saving or loading an agent.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RlError {
    /// A config field is invalid.
    #[error("invalid `{field}`: {reason}")]
    Config {
        /// The field, e.g. `ppo.clip_coef`.
        field: String,
        /// What is wrong and what is allowed.
        reason: String,
    },
    /// The requested backend was not compiled in.
    #[error("backend `{0}` is not available: build airis-rl with the `{0}` cargo feature")]
    Backend(&'static str),
    /// The environment rejected a step.
    #[error(transparent)]
    Env(#[from] EnvError),
    /// Training produced a non-finite value.
    #[error("non-finite {what} at update {update}")]
    NonFinite {
        /// What went non-finite (loss, action, ...).
        what: &'static str,
        /// The update index.
        update: usize,
    },
    /// A checkpoint could not be written or read, or does not match this config.
    #[error("checkpoint {path}: {reason}")]
    Checkpoint {
        /// The checkpoint directory or file.
        path: String,
        /// What failed.
        reason: String,
    },
}

pub(crate) fn cfg_err(field: &str, reason: impl Into<String>) -> RlError {
    RlError::Config { field: field.to_string(), reason: reason.into() }
}
