//! dB and linear, dBm and watts: every conversion in one place.

/// Speed of light in vacuum, in m/s.
pub const SPEED_OF_LIGHT_M_S: f64 = 299_792_458.0;

/// A power ratio in dB to linear: `10^(db / 10)`.
#[inline]
pub fn db_to_linear(db: f64) -> f64 {
    10f64.powf(db / 10.0)
}

/// A linear power ratio to dB: `10 log10(x)`.
#[inline]
pub fn linear_to_db(x: f64) -> f64 {
    10.0 * x.log10()
}

/// A power ratio in dB to an amplitude factor: `10^(-db / 20)` for a loss of `db`.
#[inline]
pub fn loss_db_to_amplitude(db: f64) -> f64 {
    10f64.powf(-db / 20.0)
}

/// A power in dBm to watts: `10^((dbm - 30) / 10)`.
///
/// ```
/// assert!((airis_channel::units::dbm_to_w(30.0) - 1.0).abs() < 1e-12);
/// ```
#[inline]
pub fn dbm_to_w(dbm: f64) -> f64 {
    db_to_linear(dbm - 30.0)
}

/// A power in watts to dBm.
#[inline]
pub fn w_to_dbm(w: f64) -> f64 {
    linear_to_db(w) + 30.0
}
