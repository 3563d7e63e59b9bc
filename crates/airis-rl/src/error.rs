//! The error type of airis-rl.

use airis_env::EnvError;

/// What went wrong configuring, training, saving or loading an agent.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RlError {
    /// A config field is invalid.
    #[error("invalid `{field}` = {value}: must be {allowed}")]
    Config {
        /// The field, e.g. `clip_coef` or `necsa.weight`.
        field: String,
        /// The value given, as written.
        value: String,
        /// What is allowed.
        allowed: String,
    },
    /// The requested backend was not compiled in.
    #[error("backend `{0}` is not available: build airis-rl with the `{0}` cargo feature")]
    Backend(&'static str),
    /// The environment rejected a step.
    #[error(transparent)]
    Env(#[from] EnvError),
    /// Training produced a non-finite value.
    #[error("non-finite {what} at update {update}; the config values that can cause it: {causes}")]
    NonFinite {
        /// What went non-finite (loss, action, ...).
        what: &'static str,
        /// The update index.
        update: usize,
        /// The config fields whose values can drive it there, e.g. a learning rate that
        /// is too large, or the env's reward scale.
        causes: &'static str,
    },
    /// A learner's state does not fit its own networks, or cannot be serialised (an
    /// internal invariant broke: it is never silently replaced by a default).
    #[error("learner state: {0}")]
    State(String),
    /// A checkpoint could not be written or read, or does not match this config.
    #[error("checkpoint {path}: {reason}")]
    Checkpoint {
        /// The checkpoint directory or file.
        path: String,
        /// What failed.
        reason: String,
    },
}

/// The error for `field` = `value`, which must be `allowed`.
pub(crate) fn cfg_err(field: &str, value: impl std::fmt::Display, allowed: impl Into<String>) -> RlError {
    RlError::Config {
        field: field.to_string(),
        value: airis_validate::clip(&value.to_string()),
        allowed: allowed.into(),
    }
}

impl From<airis_validate::Invalid<'_>> for RlError {
    fn from(e: airis_validate::Invalid<'_>) -> Self {
        cfg_err(e.field, e.value, e.allowed)
    }
}
