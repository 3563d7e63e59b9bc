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
//! 3. `uma`: 3GPP TR 38.901 Table 7.4.1-1, UMa, the model that needs the hop's whole
//!    geometry ([`Hop`]): `d_3D`, `d_2D` and both heights, the higher endpoint as the
//!    base station (`h_BS`, the UAV) and the lower as the user terminal (`h_UT`, at
//!    least `min_ut_height_m`, 1.5 m, the table's lower bound), `f_c` in GHz:
//!    - breakpoint `d'_BP = 4 h'_BS h'_UT f_c / c`, `h' = h - h_E`, `h_E = 1 m`, with
//!      `c = 3.0 x 10^8 m/s` as the table's note 1 states (not 299,792,458 m/s);
//!    - LoS: `PL_1 = 28.0 + 22 log10(d_3D) + 20 log10(f_c)` for `d_2D <= d'_BP`, else
//!      `PL_2 = 28.0 + 40 log10(d_3D) + 20 log10(f_c) - 9 log10(d'_BP^2 + (h_BS - h_UT)^2)`;
//!    - NLoS: `max(PL_LoS, 13.54 + 39.08 log10(d_3D) + 20 log10(f_c) - 0.6 (h_UT - 1.5))`.
//!
//!    `d_3D` is clamped to at least `min_distance_m` (10 m). Kept deviations: no shadow
//!    fading, `h_E = 1 m` always (the table draws it for `h_UT` above 13 m), and the
//!    UAV's height used as `h_BS` beyond the table's 25 m. A blocked hop exists at the
//!    NLoS loss, as for UMi.
//! 4. `free_space` (an airis addition, issue 41): the log-distance model with its
//!    reference loss derived from the carrier, Friis's free space at `D`:
//!    `Psi(d) = 20 log10(4 pi D / lambda) + 10 n log10(d / D)` dB, `lambda = c / f_c`,
//!    `c = 299,792,458 m/s`, exponent `n` 2 by default (so Friis at every distance);
//!    61.39 dB at 1 m and 28 GHz, 40.05 dB at 2.4 GHz. As under `log_distance`, a
//!    blocked hop does not exist.
//! 5. The link is scaled by the amplitude `10^(-PL / 20)`.
//! 6. The carrier must mean something. UMi and UMa hold for carriers from 0.5 to
//!    100 GHz (TR 38.901 Table 7.4.1-1): a carrier outside that range is a config
//!    error ([`crate::ChannelConfig::validate`]), never a path gain. `free_space` reads
//!    any positive carrier. The `log_distance` model does not read the carrier (its
//!    loss at `D` is `ref_db`, the paper's 30 dB at its 28 GHz), so a carrier other
//!    than the paper's [`crate::PAPER_CARRIER_HZ`] under it is refused rather than
//!    silently ignored: the error names `free_space`, UMi and UMa, which read it.

use crate::error::ChannelError;
use airis_geom::Point3;
use serde::{Deserialize, Serialize};

/// A hop's geometry as the path-loss models read it: TR 38.901's `d_3D`, `d_2D`,
/// `h_BS` (the higher endpoint) and `h_UT` (the lower), in metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hop {
    /// The 3-D distance, in metres.
    pub d3_m: f64,
    /// The horizontal distance, in metres.
    pub d2_m: f64,
    /// The higher endpoint's height, in metres.
    pub high_m: f64,
    /// The lower endpoint's height, in metres.
    pub low_m: f64,
}

impl Hop {
    /// The hop between `a` and `b`.
    ///
    /// ```
    /// use airis_channel::Hop;
    /// use airis_geom::Point3;
    /// let h = Hop::between(&Point3::new(0.0, 0.0, 100.0), &Point3::new(30.0, 40.0, 0.0));
    /// assert_eq!((h.d2_m, h.high_m, h.low_m), (50.0, 100.0, 0.0));
    /// assert!((h.d3_m - (50f64 * 50.0 + 100.0 * 100.0).sqrt()).abs() < 1e-12);
    /// ```
    pub fn between(a: &Point3, b: &Point3) -> Self {
        let v = b - a;
        Self { d3_m: v.norm(), d2_m: v.x.hypot(v.y), high_m: a.z.max(b.z), low_m: a.z.min(b.z) }
    }

    /// A level hop of `d_m` metres with both ends at height 0 (the distance-only
    /// models read nothing else).
    pub fn level(d_m: f64) -> Self {
        Self { d3_m: d_m, d2_m: d_m, high_m: 0.0, low_m: 0.0 }
    }
}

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
    /// Log-distance with the reference loss of free space at the carrier,
    /// `20 log10(4 pi D / lambda)` (module docs, item 4); a blocked hop does not exist.
    FreeSpace {
        /// Reference distance D, in metres (default 1).
        #[serde(default = "default_ref_distance")]
        ref_distance_m: f64,
        /// Path-loss exponent n beyond D, dimensionless (default 2: Friis).
        #[serde(default = "default_free_space_exponent")]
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
    /// 3GPP TR 38.901 UMa, LoS (with its breakpoint) and NLoS, from the hop's geometry.
    Uma {
        /// The lowest user-terminal height `h_UT`, in metres (default 1.5).
        #[serde(default = "default_ut_height")]
        min_ut_height_m: f64,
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
fn default_free_space_exponent() -> f64 {
    2.0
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
            Self::LogDistance { .. } | Self::FreeSpace { .. } => los,
            Self::UmiStreetCanyon { .. } | Self::Uma { .. } => true,
        }
    }

    /// The path loss in dB of the hop `hop` at carrier `carrier_hz`, or `None` where
    /// the hop does not exist ([`PathLoss::link_exists`]). The log-distance and UMi
    /// models read only its 3-D distance; UMa reads its whole geometry.
    ///
    /// ```
    /// use airis_channel::{Hop, PathLoss};
    /// use airis_geom::Point3;
    /// let hop = Hop::between(&Point3::new(0.0, 0.0, 0.0), &Point3::new(100.0, 0.0, 0.0));
    /// assert!((PathLoss::default().loss_db(&hop, true, 28e9).unwrap() - 74.0).abs() < 1e-12);
    /// assert_eq!(PathLoss::default().loss_db(&hop, false, 28e9), None);
    /// let umi = PathLoss::umi_street_canyon();
    /// // 32.4 + 21 log10(100) + 20 log10(28) = 103.34 dB
    /// assert!((umi.loss_db(&hop, true, 28e9).unwrap() - 103.343).abs() < 1e-3);
    /// assert!(umi.loss_db(&hop, false, 28e9).unwrap() > 103.343);
    /// ```
    #[inline]
    pub fn loss_db(&self, hop: &Hop, los: bool, carrier_hz: f64) -> Option<f64> {
        if !self.link_exists(los) {
            return None;
        }
        let d_m = hop.d3_m;
        Some(match *self {
            Self::LogDistance { ref_db, ref_distance_m, exponent } => {
                let d = d_m.max(ref_distance_m);
                ref_db + 10.0 * exponent * (d / ref_distance_m).log10()
            }
            Self::FreeSpace { ref_distance_m, exponent } => {
                let d = d_m.max(ref_distance_m);
                free_space_db(ref_distance_m, carrier_hz) + 10.0 * exponent * (d / ref_distance_m).log10()
            }
            Self::UmiStreetCanyon { ut_height_m, min_distance_m } => {
                let (d, fc) = (d_m.max(min_distance_m).log10(), (carrier_hz / 1e9).log10());
                let pl_los = 32.4 + 21.0 * d + 20.0 * fc;
                if los { pl_los } else { pl_los.max(35.3 * d + 22.4 + 21.3 * fc - 0.3 * (ut_height_m - 1.5)) }
            }
            Self::Uma { min_ut_height_m, min_distance_m } => {
                uma_db(hop, los, carrier_hz, min_ut_height_m, min_distance_m)
            }
        })
    }

    /// Whether the model reads the carrier (free space, UMi and UMa do; the
    /// log-distance model's loss at its reference distance is given).
    pub fn reads_carrier(&self) -> bool {
        !matches!(self, Self::LogDistance { .. })
    }

    /// Whether the carrier must lie in TR 38.901's 0.5 to 100 GHz (UMi and UMa).
    pub fn is_tr38901(&self) -> bool {
        matches!(self, Self::UmiStreetCanyon { .. } | Self::Uma { .. })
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
            Self::FreeSpace { ref_distance_m, exponent } => {
                positive("pathloss.ref_distance_m", ref_distance_m)?;
                positive("pathloss.exponent", exponent)?;
            }
            Self::UmiStreetCanyon { ut_height_m, min_distance_m } => {
                non_negative("pathloss.ut_height_m", ut_height_m)?;
                positive("pathloss.min_distance_m", min_distance_m)?;
            }
            Self::Uma { min_ut_height_m, min_distance_m } => {
                if !(min_ut_height_m.is_finite() && min_ut_height_m > 1.0) {
                    return Err(ChannelError::InvalidValue {
                        field: "pathloss.min_ut_height_m",
                        value: min_ut_height_m,
                        allowed: "finite and above h_E = 1 m",
                    });
                }
                positive("pathloss.min_distance_m", min_distance_m)?;
            }
        }
        Ok(())
    }
}

/// TR 38.901 UMa's loss in dB (module docs, item 3).
/// Friis's free-space loss at `d_m` metres and carrier `carrier_hz`, in dB:
/// `20 log10(4 pi d / lambda)`, `lambda = c / f` (module docs, item 4).
///
/// ```
/// use airis_channel::free_space_db;
/// assert!((free_space_db(1.0, 28e9) - 61.3909).abs() < 1e-4);
/// assert!((free_space_db(1.0, 2.4e9) - 40.0520).abs() < 1e-4);
/// ```
pub fn free_space_db(d_m: f64, carrier_hz: f64) -> f64 {
    20.0 * (4.0 * std::f64::consts::PI * d_m * carrier_hz / crate::units::SPEED_OF_LIGHT_M_S).log10()
}

fn uma_db(hop: &Hop, los: bool, carrier_hz: f64, min_ut_m: f64, min_d_m: f64) -> f64 {
    const H_E: f64 = 1.0;
    // TR 38.901 Table 7.4.1-1, note 1: the breakpoint takes c = 3.0 x 10^8 m/s.
    const C: f64 = 3.0e8;
    let (fc_ghz, d3) = (carrier_hz / 1e9, hop.d3_m.max(min_d_m));
    let (h_bs, h_ut) = (hop.high_m.max(min_ut_m), hop.low_m.max(min_ut_m));
    let d_bp = 4.0 * (h_bs - H_E) * (h_ut - H_E) * carrier_hz / C;
    let f = 20.0 * fc_ghz.log10();
    let pl_los = if hop.d2_m <= d_bp {
        28.0 + 22.0 * d3.log10() + f
    } else {
        28.0 + 40.0 * d3.log10() + f - 9.0 * (d_bp * d_bp + (h_bs - h_ut) * (h_bs - h_ut)).log10()
    };
    if los { pl_los } else { pl_los.max(13.54 + 39.08 * d3.log10() + f - 0.6 * (h_ut - 1.5)) }
}
