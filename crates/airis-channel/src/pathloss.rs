//! Path-loss models, chosen in the config (`[channel.pathloss] model = ...`). Each
//! knows whether the hop is in line of sight, and decides whether a hop exists at
//! all: that rule lives here and nowhere else.
//!
//! Implementation details:
//! 1. `log_distance` (the default, paper Eq. 1, model.md Eq. C1):
//!    `Psi(d) = beta(D) + 10 n log10(d / D)` dB, with `d` clamped to at least `D`
//!    (the far-field model does not hold closer, and the clamp keeps the gain
//!    finite). **A hop without line of sight does not exist**: its rate is 0, and no
//!    fading is drawn for it (model.md: buildings block mmWave).
//! 2. `umi_street_canyon`: 3GPP TR 38.901 Table 7.4.1-1, UMi street canyon, with
//!    the carrier `f_c` in GHz and the 3D distance `d` in metres, clamped to at
//!    least `min_distance_m` (10 m, the table's lower bound):
//!    - LoS: `PL_LoS = 32.4 + 21 log10(d) + 20 log10(f_c)`;
//!    - NLoS: `PL_NLoS = max(PL_LoS, 35.3 log10(d) + 22.4 + 21.3 log10(f_c) - 0.3 (h_UT - 1.5))`.
//!
//!    A blocked hop exists at the NLoS loss (its fading is Rayleigh, see
//!    [`crate::Fading`]). Left out, and documented as deviations: the LoS breakpoint
//!    (`d'_BP = 4 h'_BS h'_UT f_c / c`, 1.7 km for the table's heights at 28 GHz,
//!    beyond this city's distances), shadow fading, and the table's height ranges
//!    (the UAV flies at 100 m, above the 10 m base stations the table assumes).
//! 3. The link is scaled by the amplitude `10^(-PL / 20)`.

use crate::error::ChannelError;
use serde::{Deserialize, Serialize};

/// A path-loss model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "snake_case", deny_unknown_fields)]
pub enum PathLoss {
    /// Log-distance with a reference loss; a blocked hop does not exist.
    LogDistance {
        /// Path loss at the reference distance beta(D), in dB (default 30).
        #[serde(default = "default_ref_db")]
        ref_db: f64,
        /// Reference distance D, in metres (default 1).
        #[serde(default = "default_ref_distance")]
        ref_distance_m: f64,
        /// Path-loss exponent n, dimensionless (default 2.2).
        #[serde(default = "default_exponent")]
        exponent: f64,
    },
    /// 3GPP TR 38.901 UMi street canyon, LoS and NLoS.
    UmiStreetCanyon {
        /// The ground node's height `h_UT` in the NLoS formula, in metres (default 1.5).
        #[serde(default = "default_ut_height")]
        ut_height_m: f64,
        /// Distances below this are clamped to it, in metres (default 10).
        #[serde(default = "default_min_distance")]
        min_distance_m: f64,
    },
}

fn default_ref_db() -> f64 {
    30.0
}
fn default_ref_distance() -> f64 {
    1.0
}
fn default_exponent() -> f64 {
    2.2
}
fn default_ut_height() -> f64 {
    1.5
}
fn default_min_distance() -> f64 {
    10.0
}

impl Default for PathLoss {
    fn default() -> Self {
        Self::LogDistance { ref_db: 30.0, ref_distance_m: 1.0, exponent: 2.2 }
    }
}

impl PathLoss {
    /// The 3GPP UMi street-canyon model with the table's heights.
    pub fn umi_street_canyon() -> Self {
        Self::UmiStreetCanyon { ut_height_m: 1.5, min_distance_m: 10.0 }
    }

    /// Whether a hop exists with this line-of-sight state: the one place that
    /// decides "blocked means no link" (log-distance) or "blocked means NLoS" (UMi).
    #[inline]
    pub fn link_exists(&self, los: bool) -> bool {
        match self {
            Self::LogDistance { .. } => los,
            Self::UmiStreetCanyon { .. } => true,
        }
    }

    /// The path loss in dB of a hop of `d_m` metres at carrier `carrier_hz`, or
    /// `None` where the hop does not exist ([`PathLoss::link_exists`]).
    ///
    /// ```
    /// use airis_channel::PathLoss;
    /// assert!((PathLoss::default().loss_db(100.0, true, 28e9).unwrap() - 74.0).abs() < 1e-12);
    /// assert_eq!(PathLoss::default().loss_db(100.0, false, 28e9), None);
    /// let umi = PathLoss::umi_street_canyon();
    /// // 32.4 + 21 log10(100) + 20 log10(28) = 103.34 dB
    /// assert!((umi.loss_db(100.0, true, 28e9).unwrap() - 103.343).abs() < 1e-3);
    /// assert!(umi.loss_db(100.0, false, 28e9).unwrap() > 103.343);
    /// ```
    #[inline]
    pub fn loss_db(&self, d_m: f64, los: bool, carrier_hz: f64) -> Option<f64> {
        if !self.link_exists(los) {
            return None;
        }
        Some(match *self {
            Self::LogDistance { ref_db, ref_distance_m, exponent } => {
                let d = d_m.max(ref_distance_m);
                ref_db + 10.0 * exponent * (d / ref_distance_m).log10()
            }
            Self::UmiStreetCanyon { ut_height_m, min_distance_m } => {
                let (d, fc) = (d_m.max(min_distance_m).log10(), (carrier_hz / 1e9).log10());
                let pl_los = 32.4 + 21.0 * d + 20.0 * fc;
                if los { pl_los } else { pl_los.max(35.3 * d + 22.4 + 21.3 * fc - 0.3 * (ut_height_m - 1.5)) }
            }
        })
    }

    /// Checks the model's parameters.
    pub fn validate(&self) -> Result<(), ChannelError> {
        use airis_validate::{finite, non_negative, positive};
        match *self {
            Self::LogDistance { ref_db, ref_distance_m, exponent } => {
                finite("pathloss.ref_db", ref_db)?;
                positive("pathloss.ref_distance_m", ref_distance_m)?;
                positive("pathloss.exponent", exponent)?;
            }
            Self::UmiStreetCanyon { ut_height_m, min_distance_m } => {
                non_negative("pathloss.ut_height_m", ut_height_m)?;
                positive("pathloss.min_distance_m", min_distance_m)?;
            }
        }
        Ok(())
    }
}
