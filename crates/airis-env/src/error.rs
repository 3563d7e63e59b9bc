//! The error type of airis-env.

use airis_channel::ChannelError;
use airis_energy::EnergyError;
use airis_geom::GeomError;

/// What went wrong building or stepping an environment. Each variant names the
/// field or argument at fault and what is allowed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum EnvError {
    /// An action has the wrong length.
    #[error("action has length {got}, expected {expected} (the action space's dimension)")]
    ActionLength {
        /// Length given.
        got: usize,
        /// Length required.
        expected: usize,
    },
    /// An action entry is NaN or infinite.
    #[error("action[{index}] = {value} is not finite")]
    NonFiniteAction {
        /// Index of the entry.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// `step` was called before `reset`, or after the episode ended.
    #[error("step called {0}: call reset first")]
    NeedsReset(&'static str),
    /// A config field is invalid.
    #[error("invalid `{field}`: {reason}")]
    Config {
        /// The field, e.g. `users_m[1]`.
        field: String,
        /// What is wrong and what is allowed.
        reason: String,
    },
    /// A config file could not be read or parsed.
    #[error("config file {path}: {reason}")]
    File {
        /// The file.
        path: String,
        /// The reader's or parser's message.
        reason: String,
    },
    /// A snapshot does not fit the env it is restored into.
    #[error("snapshot field `{field}`: {reason}")]
    State {
        /// The snapshot field, e.g. `walkers`.
        field: String,
        /// What does not fit.
        reason: String,
    },
    /// A user's own env failed: the variant for envs written outside airis
    /// (docs/architecture.md, "Recipe: your own env"), with the env's name and what
    /// went wrong, in its own words. Build it with [`EnvError::custom`].
    #[error("{env}: {reason}")]
    Custom {
        /// The env, e.g. `"GridWorld"`.
        env: String,
        /// What went wrong and, where it applies, what is allowed.
        reason: String,
    },
    /// The geometry rejected the city.
    #[error(transparent)]
    Geom(#[from] GeomError),
    /// The channel rejected its config.
    #[error(transparent)]
    Channel(#[from] ChannelError),
    /// The propulsion model rejected its config.
    #[error(transparent)]
    Energy(#[from] EnergyError),
}

impl EnvError {
    /// A user's own env's error ([`EnvError::Custom`]).
    ///
    /// ```
    /// use airis_env::EnvError;
    /// let e = EnvError::custom("GridWorld", "goal (9, 9) lies outside the 8 x 8 grid");
    /// assert_eq!(e.to_string(), "GridWorld: goal (9, 9) lies outside the 8 x 8 grid");
    /// ```
    pub fn custom(env: impl Into<String>, reason: impl Into<String>) -> Self {
        EnvError::Custom { env: env.into(), reason: reason.into() }
    }
}

/// Checks an action's length and finiteness.
pub fn check_action(action: &[f64], dim: usize) -> Result<(), EnvError> {
    if action.len() != dim {
        return Err(EnvError::ActionLength { got: action.len(), expected: dim });
    }
    if let Some((index, &value)) = action.iter().enumerate().find(|(_, a)| !a.is_finite()) {
        return Err(EnvError::NonFiniteAction { index, value });
    }
    Ok(())
}

impl From<airis_validate::Invalid<'_>> for EnvError {
    fn from(e: airis_validate::Invalid<'_>) -> Self {
        EnvError::Config { field: e.field.to_string(), reason: format!("{}: must be {}", e.value, e.allowed) }
    }
}
