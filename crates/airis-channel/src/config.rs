//! The channel config: carrier, array, the path-loss and fading models, power, noise
//! and bandwidth.

use crate::error::ChannelError;
use crate::fading::Fading;
use crate::hardware::IrsHardware;
use crate::pathloss::PathLoss;
use crate::units::{SPEED_OF_LIGHT_M_S, dbm_to_w};
use serde::{Deserialize, Serialize};

/// The carriers, in Hz, for which TR 38.901's UMi and UMa path losses hold
/// (Table 7.4.1-1: 0.5 to 100 GHz).
pub const TR38901_CARRIER_HZ: (f64, f64) = (0.5e9, 100e9);

/// The paper's carrier, in Hz (28 GHz): the only one the `log_distance` path loss
/// accepts, since it does not read the carrier (`pathloss.rs`, item 6).
pub const PAPER_CARRIER_HZ: f64 = 28e9;

/// The largest element spacing, in wavelengths: beyond it the steering phases of
/// a large array lose their meaning (and at 1e308 overflow into NaN).
pub const MAX_SPACING_WAVELENGTHS: f64 = 1e3;

/// The most IRS elements `M = rows x cols` a config may have.
pub const MAX_ELEMENTS: usize = 65_536;

/// Channel parameters. Defaults follow model.md.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ChannelConfig {
    /// Carrier frequency f, in Hz (default 28e9). Read by the `free_space`, UMi and
    /// UMa path losses; under `log_distance`, which does not read it, it must stay
    /// [`PAPER_CARRIER_HZ`].
    pub carrier_hz: f64,
    /// IRS element spacing l, in wavelengths (default 0.5; at most
    /// [`MAX_SPACING_WAVELENGTHS`]).
    pub spacing_wavelengths: f64,
    /// IRS rows M_r, along z (default 10; 1 to 4096, and `rows x cols` at most
    /// [`MAX_ELEMENTS`]).
    pub rows: usize,
    /// IRS columns M_c, along y (default 10).
    pub cols: usize,
    /// The path-loss model (default log-distance, 30 dB at 1 m, exponent 2.2; a
    /// blocked hop has no link).
    pub pathloss: PathLoss,
    /// Transmit power of the SU P, in watts (default 15).
    pub tx_power_w: f64,
    /// Noise power spectral density sigma^2, in dBm/Hz (default -174).
    pub noise_psd_dbm_hz: f64,
    /// Bandwidth B, in Hz (default 2e6).
    pub bandwidth_hz: f64,
    /// The small-scale fading model (default Rician, k = 10).
    pub fading: Fading,
    /// The IRS hardware (`[channel.irs]`): phase bits, reflection amplitude and
    /// channel-estimate error (default the ideal surface, which is not serialised).
    #[serde(skip_serializing_if = "IrsHardware::is_ideal")]
    pub irs: IrsHardware,
}

impl Default for ChannelConfig {
    fn default() -> Self {
        Self {
            carrier_hz: PAPER_CARRIER_HZ,
            spacing_wavelengths: 0.5,
            rows: 10,
            cols: 10,
            pathloss: PathLoss::default(),
            tx_power_w: 15.0,
            noise_psd_dbm_hz: -174.0,
            bandwidth_hz: 2e6,
            fading: Fading::default(),
            irs: IrsHardware::default(),
        }
    }
}

impl ChannelConfig {
    /// Number of IRS elements M = M_r M_c.
    pub fn elements(&self) -> usize {
        self.rows * self.cols
    }

    /// Wavelength lambda = c / f, in metres.
    pub fn wavelength_m(&self) -> f64 {
        SPEED_OF_LIGHT_M_S / self.carrier_hz
    }

    /// Noise power B sigma^2, in watts.
    pub fn noise_w(&self) -> f64 {
        dbm_to_w(self.noise_psd_dbm_hz) * self.bandwidth_hz
    }

    /// Checks every field; returns the first problem found. Under the TR 38.901 path
    /// losses the carrier must lie in [`TR38901_CARRIER_HZ`].
    pub fn validate(&self) -> Result<(), ChannelError> {
        let pos = airis_validate::positive;
        pos("carrier_hz", self.carrier_hz)?;
        pos("spacing_wavelengths", self.spacing_wavelengths)?;
        if self.spacing_wavelengths > MAX_SPACING_WAVELENGTHS {
            // The steering phases 2 pi d k u would overflow into NaN.
            return Err(ChannelError::InvalidValue {
                field: "spacing_wavelengths",
                value: self.spacing_wavelengths,
                allowed: "at most 1e3 wavelengths",
            });
        }
        airis_validate::count_in("rows", self.rows, 1, 4096, "in 1..=4096")?;
        airis_validate::count_in("cols", self.cols, 1, 4096, "in 1..=4096")?;
        airis_validate::count_in("rows", self.rows * self.cols, 1, MAX_ELEMENTS, "with cols, at most 65536 elements")?;
        self.pathloss.validate()?;
        if !self.pathloss.reads_carrier() && self.carrier_hz != PAPER_CARRIER_HZ {
            // The loss at the reference distance is `ref_db` whatever the carrier
            // (pathloss.rs, item 6): a changed carrier would change nothing, silently.
            return Err(ChannelError::InvalidValue {
                field: "carrier_hz",
                value: self.carrier_hz,
                allowed: "28e9 (the paper's) under the log_distance path loss, which does not read the carrier \
                          (its loss at 1 m is ref_db); choose pathloss.model = \"free_space\" (derived from the \
                          carrier), \"umi_street_canyon\" or \"uma\" to study another carrier",
            });
        }
        if self.pathloss.is_tr38901() && !(TR38901_CARRIER_HZ.0..=TR38901_CARRIER_HZ.1).contains(&self.carrier_hz) {
            return Err(ChannelError::InvalidValue {
                field: "carrier_hz",
                value: self.carrier_hz,
                allowed: "0.5e9 to 100e9 Hz under the TR 38.901 path losses (umi_street_canyon, uma)",
            });
        }
        self.fading.validate()?;
        pos("tx_power_w", self.tx_power_w)?;
        if !(self.noise_psd_dbm_hz.is_finite() && self.noise_psd_dbm_hz < 30.0) {
            return Err(ChannelError::InvalidValue {
                field: "noise_psd_dbm_hz",
                value: self.noise_psd_dbm_hz,
                allowed: "finite and < 30 dBm/Hz",
            });
        }
        pos("bandwidth_hz", self.bandwidth_hz)?;
        self.irs.validate()?;
        Ok(())
    }
}
