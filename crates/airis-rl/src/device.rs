//! The one place that picks burn's backend, for what runs on burn (the `burn`
//! feature): the conversions between the native networks and burn modules, and the
//! gradient oracle of the tests.
//!
//! The learners train, roll out and evaluate on the native engine
//! ([`crate::ppo::kernels`], [`crate::nn::dense`]) whatever `backend` says; the
//! field stays in the configs so that every run's identity (its serialised config)
//! is unchanged. A config naming `ndarray` in a build without that feature is
//! refused by the config's validation ([`BackendKind::check`]).
//!
//! burn 0.22 modules and tensors carry no backend type: the runtime device picks it,
//! and `device.autodiff()` turns on training.

use crate::error::RlError;
#[cfg(feature = "burn")]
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

    /// Whether this build has the backend: `flex` always, `ndarray` only with that
    /// feature (otherwise a typed error naming the feature).
    pub fn check(self) -> Result<(), RlError> {
        match self {
            Self::Flex => Ok(()),
            Self::Ndarray if cfg!(feature = "ndarray") => Ok(()),
            Self::Ndarray => Err(RlError::Backend("ndarray")),
        }
    }

    /// The inference device (no autodiff).
    #[cfg(feature = "burn")]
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
    #[cfg(feature = "burn")]
    pub fn train_device(self) -> Result<Device, RlError> {
        Ok(self.device()?.autodiff())
    }
}
