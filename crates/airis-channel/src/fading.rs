//! Small-scale fading models, chosen in the config (`[channel.fading] model = ...`),
//! each with its parameters inside its variant.
//!
//! Implementation details (model.md, "mmWave channel and IRS"):
//! 1. `rician` (the default, paper Eqs. 2-3, model.md Eq. C2): a hop in line of sight
//!    is `a (sqrt(k / (1 + k)) g_los + sqrt(1 / (1 + k)) g_nlos)`, with `g_nlos`
//!    i.i.d. CN(0, 1) per element (real and imaginary parts N(0, 1/2)), drawn fresh
//!    for each update. A hop without line of sight (only a path-loss model with
//!    NLoS links has one) is Rayleigh: `a g_nlos`.
//! 2. `los_only`: the deterministic `a g_los`, no draw, for tests, traces and
//!    noise-free studies (also for an NLoS hop, as a deterministic stand-in).

use crate::error::ChannelError;
use serde::{Deserialize, Serialize};

/// How the small-scale fading is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "snake_case", deny_unknown_fields)]
pub enum Fading {
    /// Rician with factor `k` in line of sight, Rayleigh without.
    Rician {
        /// Rician factor k, linear (default 10).
        #[serde(default = "default_k")]
        k: f64,
    },
    /// Deterministic: the LoS part only, at full amplitude (no draw).
    LosOnly,
}

fn default_k() -> f64 {
    10.0
}

impl Default for Fading {
    fn default() -> Self {
        Self::Rician { k: 10.0 }
    }
}

impl Fading {
    /// The weights `(w_los, w_nlos)` of the LoS steering vector and of the CN(0, 1)
    /// draw for a hop with this line-of-sight state, or `None` for no draw.
    ///
    /// ```
    /// use airis_channel::Fading;
    /// let (l, n) = Fading::Rician { k: 10.0 }.weights(true).unwrap();
    /// assert!((l * l + n * n - 1.0).abs() < 1e-12);
    /// assert_eq!(Fading::Rician { k: 10.0 }.weights(false), Some((0.0, 1.0)));
    /// assert_eq!(Fading::LosOnly.weights(true), None);
    /// ```
    #[inline]
    pub fn weights(&self, los: bool) -> Option<(f64, f64)> {
        match *self {
            Self::Rician { k } if los => Some(((k / (1.0 + k)).sqrt(), (1.0 / (1.0 + k)).sqrt())),
            Self::Rician { .. } => Some((0.0, 1.0)),
            Self::LosOnly => None,
        }
    }

    /// Checks the model's parameters.
    pub fn validate(&self) -> Result<(), ChannelError> {
        if let Self::Rician { k } = *self {
            airis_validate::non_negative("fading.k", k)?;
        }
        Ok(())
    }
}
