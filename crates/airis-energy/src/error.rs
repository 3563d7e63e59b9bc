//! The error type of airis-energy.

/// Bad propulsion parameters or speeds. Each variant names the field and what is allowed.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum EnergyError {
    /// A parameter or argument is NaN, infinite or out of range.
    #[error("invalid `{field}` = {value}: must be {allowed}")]
    InvalidValue {
        /// The field or argument, e.g. `mass_kg` or `v_h`.
        field: &'static str,
        /// The value given.
        value: f64,
        /// What is allowed.
        allowed: &'static str,
    },
}

impl From<airis_validate::Invalid<'static>> for EnergyError {
    fn from(e: airis_validate::Invalid<'static>) -> Self {
        EnergyError::InvalidValue { field: e.field, value: e.value, allowed: e.allowed }
    }
}
