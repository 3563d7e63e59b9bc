//! The error type of airis-channel.

/// Bad channel parameters or inputs. Each variant names the field and what is allowed.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum ChannelError {
    /// A scalar field is NaN, infinite or out of range.
    #[error("invalid `{field}` = {value}: must be {allowed}")]
    InvalidValue {
        /// The field, e.g. `carrier_hz`.
        field: &'static str,
        /// The value given.
        value: f64,
        /// What is allowed.
        allowed: &'static str,
    },
    /// A vector has the wrong length.
    #[error("`{field}` has length {got}, expected {expected}")]
    Length {
        /// The argument, e.g. `phases`.
        field: &'static str,
        /// Its length.
        got: usize,
        /// The length required (usually M).
        expected: usize,
    },
}

impl From<airis_validate::Invalid<'static>> for ChannelError {
    fn from(e: airis_validate::Invalid<'static>) -> Self {
        ChannelError::InvalidValue { field: e.field, value: e.value, allowed: e.allowed }
    }
}
