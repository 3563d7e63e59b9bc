#![doc = include_str!("../README.md")]
//!
//! ```
//! use airis_validate::{positive, unit_interval, Invalid};
//! assert_eq!(positive("mass_kg", 2.0), Ok(2.0));
//! let e = positive("mass_kg", f64::NAN).unwrap_err();
//! assert_eq!((e.field, e.allowed), ("mass_kg", "finite and > 0"));
//! assert!(unit_interval("gamma", 1.5).is_err());
//! assert_eq!(e.to_string(), "invalid `mass_kg` = NaN: must be finite and > 0");
//! ```

mod atomic;
mod hash;

pub use atomic::{latest_dir, same_file, sync_dir, write_dir_atomic, write_file_atomic};
pub use hash::{FNV_OFFSET, fnv1a, fnv1a_from, fnv1a_hex};

/// A value that failed a check.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Invalid<'a> {
    /// The field, e.g. `mass_kg` or `pathloss.exponent`.
    pub field: &'a str,
    /// The value given.
    pub value: f64,
    /// What is allowed, e.g. `finite and > 0`.
    pub allowed: &'static str,
}

impl std::fmt::Display for Invalid<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "invalid `{}` = {}: must be {}", self.field, show(self.value), self.allowed)
    }
}

impl std::error::Error for Invalid<'_> {}

/// `v` as a short decimal: Rust's shortest round-trip form where it is short
/// (magnitudes from 1e-5 to below 1e16, and 0), scientific notation otherwise, so that
/// an error never echoes 1e300 as 301 digits.
///
/// ```
/// use airis_validate::show;
/// assert_eq!(show(0.25), "0.25");
/// assert_eq!(show(1e300), "1e300");
/// assert_eq!(show(-5e-324), "-5e-324");
/// assert_eq!(show(f64::NAN), "NaN");
/// ```
pub fn show(v: f64) -> String {
    let a = v.abs();
    if !v.is_finite() || a == 0.0 || (1e-5..1e16).contains(&a) { format!("{v}") } else { format!("{v:e}") }
}

fn check<'a>(field: &'a str, value: f64, ok: bool, allowed: &'static str) -> Result<f64, Invalid<'a>> {
    if ok { Ok(value) } else { Err(Invalid { field, value, allowed }) }
}

/// `value` is finite.
pub fn finite(field: &str, value: f64) -> Result<f64, Invalid<'_>> {
    check(field, value, value.is_finite(), "finite")
}

/// `value` is finite and > 0.
pub fn positive(field: &str, value: f64) -> Result<f64, Invalid<'_>> {
    check(field, value, value.is_finite() && value > 0.0, "finite and > 0")
}

/// `value` is finite and >= 0.
pub fn non_negative(field: &str, value: f64) -> Result<f64, Invalid<'_>> {
    check(field, value, value.is_finite() && value >= 0.0, "finite and >= 0")
}

/// `value` is in `[0, 1]`.
pub fn unit_interval(field: &str, value: f64) -> Result<f64, Invalid<'_>> {
    check(field, value, (0.0..=1.0).contains(&value), "in [0, 1]")
}

/// `value` is in `(0, 1]`.
pub fn fraction(field: &str, value: f64) -> Result<f64, Invalid<'_>> {
    check(field, value, value > 0.0 && value <= 1.0, "in (0, 1]")
}

/// A count is at least 1.
pub fn at_least_one(field: &str, value: usize) -> Result<usize, Invalid<'_>> {
    check(field, value as f64, value >= 1, "at least 1").map(|_| value)
}

/// A count is in `lo..=hi`; `allowed` says so in words (e.g. `in 1..=4096`).
pub fn count_in<'a>(
    field: &'a str,
    value: usize,
    lo: usize,
    hi: usize,
    allowed: &'static str,
) -> Result<usize, Invalid<'a>> {
    check(field, value as f64, (lo..=hi).contains(&value), allowed).map(|_| value)
}

/// The largest input file airis reads, in bytes (256 MiB).
pub const MAX_INPUT_BYTES: u64 = 256 << 20;

/// Reads a config or data file as UTF-8, refusing anything that is not a regular file
/// (a FIFO would block forever, a device never end) or is larger than
/// [`MAX_INPUT_BYTES`], and dropping a leading UTF-8 byte-order mark.
///
/// ```
/// let dir = std::env::temp_dir();
/// assert!(airis_validate::read_input_file(&dir).unwrap_err().to_string().contains("not a regular file"));
/// ```
pub fn read_input_file(path: &std::path::Path) -> std::io::Result<String> {
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "not a regular file (a directory, FIFO, socket or device)",
        ));
    }
    if meta.len() > MAX_INPUT_BYTES {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!("{} bytes: larger than the {MAX_INPUT_BYTES} bytes airis reads", meta.len()),
        ));
    }
    let text = std::fs::read_to_string(path)?;
    Ok(match text.strip_prefix('\u{feff}') {
        Some(rest) => rest.to_string(),
        None => text,
    })
}

/// The most characters of a user's value (a path, a string field, a JSON value) that
/// an error message echoes.
pub const MAX_ECHO_CHARS: usize = 200;

/// `s` as an error message echoes it: whole when it has at most [`MAX_ECHO_CHARS`]
/// characters, otherwise its first [`MAX_ECHO_CHARS`] and how many were left out, so
/// that a 100 MB value never floods a terminal or a log.
///
/// ```
/// assert_eq!(airis_validate::clip("runs/a"), "runs/a");
/// let long = "x".repeat(1_000_000);
/// let c = airis_validate::clip(&long);
/// assert!(c.len() < 300 && c.ends_with("... (999800 more characters)"));
/// ```
pub fn clip(s: &str) -> String {
    match s.char_indices().nth(MAX_ECHO_CHARS) {
        None => s.to_string(),
        Some((cut, _)) => format!("{}... ({} more characters)", &s[..cut], s[cut..].chars().count()),
    }
}
