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
//! 3. `gauss_markov` (an airis extension): Rician with factor `k`, whose scattered
//!    term is correlated in time, a first-order Gauss-Markov process per element:
//!    `g_nlos[t] = rho g_nlos[t-1] + sqrt(1 - rho^2) w[t]`, `w[t]` i.i.d. CN(0, 1),
//!    with `rho` the correlation from one slot to the next (Jakes' `J_0(2 pi f_D t_d)`
//!    for a Doppler `f_D`, for instance). The process is stationary CN(0, 1), so the
//!    mean gain is Rician's. It starts afresh (`g_nlos = w`) at an episode's start and
//!    after a slot in which the hop did not exist; the link keeps its state, and the
//!    env's snapshot carries it. It draws exactly what `rician` draws, so `rho = 0`
//!    is `rician` bit for bit.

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
    /// Rician with factor `k`, the scattered term a Gauss-Markov process of
    /// correlation `rho` per slot.
    GaussMarkov {
        /// Rician factor k, linear (default 10).
        #[serde(default = "default_k")]
        k: f64,
        /// The scattered term's correlation from one slot to the next, in [0, 1)
        /// (default 0.9).
        #[serde(default = "default_rho")]
        rho: f64,
    },
}

fn default_rho() -> f64 {
    0.9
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
            Self::Rician { k } | Self::GaussMarkov { k, .. } if los => {
                Some(((k / (1.0 + k)).sqrt(), (1.0 / (1.0 + k)).sqrt()))
            }
            Self::Rician { .. } | Self::GaussMarkov { .. } => Some((0.0, 1.0)),
            Self::LosOnly => None,
        }
    }

    /// The scattered term's correlation from one slot to the next (0 for the models
    /// that draw afresh each slot).
    pub fn correlation(&self) -> f64 {
        match *self {
            Self::GaussMarkov { rho, .. } => rho,
            _ => 0.0,
        }
    }

    /// Whether a link keeps fading state from one slot to the next.
    pub fn has_state(&self) -> bool {
        matches!(self, Self::GaussMarkov { .. })
    }

    /// Checks the model's parameters.
    pub fn validate(&self) -> Result<(), ChannelError> {
        match *self {
            Self::Rician { k } => {
                airis_validate::non_negative("fading.k", k)?;
            }
            Self::GaussMarkov { k, rho } => {
                airis_validate::non_negative("fading.k", k)?;
                if !(rho.is_finite() && (0.0..1.0).contains(&rho)) {
                    return Err(ChannelError::InvalidValue { field: "fading.rho", value: rho, allowed: "in [0, 1)" });
                }
            }
            Self::LosOnly => {}
        }
        Ok(())
    }
}
