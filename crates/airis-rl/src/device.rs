//! The one place that picks the compute backend.
//!
//! burn 0.22 modules and tensors carry no backend type: the runtime [`Device`] picks
//! it, and `device.autodiff()` turns on training. Algorithm code takes a
//! [`BackendKind`] from its config and never names a backend itself.

use crate::error::RlError;
use burn::tensor::Device;
use serde::{Deserialize, Serialize};

/// Which CPU backend to run on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum BackendKind {
    /// burn's pure-Rust `flex` CPU backend (default: fastest on these small networks).
    #[default]
    Flex,
    /// burn-ndarray (needs the `ndarray` cargo feature; deprecated in burn 0.22).
    Ndarray,
}

impl BackendKind {
    /// Parses `"flex"` or `"ndarray"`.
    pub fn parse(s: &str) -> Result<Self, RlError> {
        match s {
            "flex" => Ok(Self::Flex),
            "ndarray" => Ok(Self::Ndarray),
            other => Err(crate::error::cfg_err("device", format!("`{other}`"), "`flex` or `ndarray`")),
        }
    }

    /// The inference device (no autodiff).
    pub fn device(self) -> Result<Device, RlError> {
        match self {
            Self::Flex => Ok(Device::flex()),
            #[cfg(feature = "ndarray")]
            Self::Ndarray => {
                #[allow(deprecated)] // burn 0.22.1 deprecates the ndarray device; it stays supported here.
                Ok(Device::ndarray())
            }
            #[cfg(not(feature = "ndarray"))]
            Self::Ndarray => Err(RlError::Backend("ndarray")),
        }
    }

    /// The training device: [`BackendKind::device`] with autodiff.
    pub fn train_device(self) -> Result<Device, RlError> {
        Ok(self.device()?.autodiff())
    }
}
