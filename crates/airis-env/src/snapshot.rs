//! Exact snapshots of an env's dynamic state, for checkpoints that resume a run
//! bit for bit.
//!
//! Implementation details:
//! 1. A snapshot holds what the future depends on: the RNG (its ChaCha seed, stream
//!    and word position), the positions, the step counter and whether a reset is
//!    due. Static parts (the config, the city, the models) are not in it: restore
//!    into an env built from the same config.
//! 2. Restoring checks the snapshot against the env (user count, horizon, flight
//!    box) and names the field that does not fit; it never panics.
//! 3. After `restore(&snapshot())` on an env built from the same config, every later
//!    `step` gives the same observation, reward and flags as the original would
//!    (a test says so). Info fields that only describe the last step, such as the
//!    last IRS phases, are not restored.
//! 4. Snapshots serialise with serde; floats round-trip exactly through
//!    `serde_json` (its `float_roundtrip` feature).

use crate::env::Env;
use crate::error::EnvError;
use serde::Serialize;
use serde::de::DeserializeOwned;

/// An env whose dynamic state can be saved and restored exactly.
pub trait Snapshot: Env {
    /// The serialisable state.
    type State: Serialize + DeserializeOwned + Clone + std::fmt::Debug;

    /// The current state.
    fn snapshot(&self) -> Self::State;

    /// Puts the env into `state`; the env must be built from the config the state
    /// came from.
    fn restore(&mut self, state: &Self::State) -> Result<(), EnvError>;
}

/// The error for a snapshot field that does not fit the env.
pub(crate) fn state_err(field: &str, reason: impl Into<String>) -> EnvError {
    EnvError::State { field: field.to_string(), reason: reason.into() }
}
