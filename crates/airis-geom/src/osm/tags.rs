//! Building heights from OpenStreetMap tags.
//!
//! Implementation details (docs/model.md 1.5):
//! 1. The roof is `height` when it is tagged, parsed with its unit: a bare number or
//!    one with `m`, `metre(s)`, `meter(s)` is in metres; `ft`, `feet`, `foot` or `'`
//!    is in feet (0.3048 m); `12'6"` is feet and inches. A decimal comma is read as a
//!    point.
//! 2. Failing that, `building:levels` times the level height (3 m by default).
//! 3. Failing both, the stated default height (9 m by default, three levels).
//! 4. The base is `min_height` (parsed as `height`), or `building:min_level` times
//!    the level height, or 0.
//! 5. A tag that is present but unreadable (`"tall"`, `"3;4"`, a negative or
//!    non-finite value) is an error naming the element; it never falls back silently.

use crate::math::Real;

/// One foot, in metres.
pub const FOOT_M: Real = 0.3048;

/// Parses a length such as `"12"`, `"12.5 m"`, `"40 ft"`, `"12'6\""`, in metres.
/// `None` when it is not a finite non-negative length.
///
/// ```
/// use airis_geom::osm::parse_length_m;
/// assert_eq!(parse_length_m("12.5"), Some(12.5));
/// assert_eq!(parse_length_m("12 m"), Some(12.0));
/// assert_eq!(parse_length_m("10 ft"), Some(3.048));
/// assert_eq!(parse_length_m("10'6\""), Some(10.5 * 0.3048));
/// assert_eq!(parse_length_m("tall"), None);
/// ```
pub fn parse_length_m(s: &str) -> Option<Real> {
    let s = s.trim().replace(',', ".");
    if let Some((ft, rest)) = s.split_once('\'') {
        let feet: Real = ft.trim().parse().ok()?;
        let rest = rest.trim().trim_end_matches('"').trim();
        let inches: Real = if rest.is_empty() { 0.0 } else { rest.parse().ok()? };
        return finite_non_negative((feet + inches / 12.0) * FOOT_M);
    }
    let split = s.find(|c: char| !(c.is_ascii_digit() || c == '.' || c == '-' || c == '+')).unwrap_or(s.len());
    let (num, unit) = s.split_at(split);
    let v: Real = num.parse().ok()?;
    let scale = match unit.trim() {
        "" | "m" | "metre" | "metres" | "meter" | "meters" => 1.0,
        "ft" | "feet" | "foot" => FOOT_M,
        _ => return None,
    };
    finite_non_negative(v * scale)
}

/// Parses a level count such as `"5"` or `"2.5"`. `None` when unreadable or negative.
pub fn parse_levels(s: &str) -> Option<Real> {
    finite_non_negative(s.trim().replace(',', ".").parse().ok()?)
}

fn finite_non_negative(v: Real) -> Option<Real> {
    (v.is_finite() && v >= 0.0).then_some(v)
}
