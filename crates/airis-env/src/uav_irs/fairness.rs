//! Jain's fairness index.

/// Jain's index `(sum x)^2 / (n sum x^2)` over non-negative rates, in `[1/n, 1]`.
/// It is 1 for one user with a positive rate, and 0 (never NaN) when every rate
/// is 0 or the slice is empty.
///
/// ```
/// use airis_env::jain_index;
/// assert_eq!(jain_index(&[3.0]), 1.0);
/// assert_eq!(jain_index(&[0.0, 0.0]), 0.0);
/// assert_eq!(jain_index(&[1.0, 0.0]), 0.5);
/// ```
pub fn jain_index(x: &[f64]) -> f64 {
    let (s, s2) = x.iter().fold((0.0, 0.0), |(s, s2), v| (s + v, s2 + v * v));
    if s2 > 0.0 { s * s / (x.len() as f64 * s2) } else { 0.0 }
}
