//! Box spaces: bounds and shape (a flat vector of `f64`).

use rand::{Rng, RngExt};
use serde::{Deserialize, Serialize};

/// A box `[low, high]` in `R^n`, as Gymnasium's `Box` with a flat shape.
/// Bounds may be infinite; `low[i] <= high[i]`.
///
/// ```
/// use airis_env::BoxSpace;
/// let s = BoxSpace::uniform(3, -1.0, 1.0);
/// assert_eq!(s.dim(), 3);
/// assert!(s.contains(&[0.0, 1.0, -1.0]));
/// assert!(!s.contains(&[0.0, 1.5, 0.0]));
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BoxSpace {
    /// Lower bounds.
    pub low: Vec<f64>,
    /// Upper bounds.
    pub high: Vec<f64>,
}

impl BoxSpace {
    /// A box with per-dimension bounds. Panics never; check [`BoxSpace::is_valid`].
    pub fn new(low: Vec<f64>, high: Vec<f64>) -> Self {
        Self { low, high }
    }

    /// `[lo, hi]^n`.
    pub fn uniform(n: usize, lo: f64, hi: f64) -> Self {
        Self { low: vec![lo; n], high: vec![hi; n] }
    }

    /// The dimension n.
    pub fn dim(&self) -> usize {
        self.low.len()
    }

    /// Equal lengths, no NaN bound, and `low <= high` everywhere.
    pub fn is_valid(&self) -> bool {
        self.low.len() == self.high.len()
            && self.low.iter().zip(&self.high).all(|(l, h)| !l.is_nan() && !h.is_nan() && l <= h)
    }

    /// Whether `x` has the right length, no NaN, and lies within the bounds.
    pub fn contains(&self, x: &[f64]) -> bool {
        x.len() == self.dim() && x.iter().zip(self.low.iter().zip(&self.high)).all(|(v, (l, h))| *v >= *l && *v <= *h)
    }

    /// Clips `x` into the box, in place (NaN entries become `low`).
    pub fn clip(&self, x: &mut [f64]) {
        for (v, (l, h)) in x.iter_mut().zip(self.low.iter().zip(&self.high)) {
            *v = if v.is_nan() { *l } else { v.clamp(*l, *h) };
        }
    }

    /// Samples uniformly into `out` (dimensions with an infinite bound draw N(0, 1)
    /// shifted into the half-line, as Gymnasium does approximately).
    pub fn sample_into<R: Rng + ?Sized>(&self, rng: &mut R, out: &mut [f64]) {
        for (o, (l, h)) in out.iter_mut().zip(self.low.iter().zip(&self.high)) {
            *o = match (l.is_finite(), h.is_finite()) {
                (true, true) if h > l => rng.random_range(*l..=*h),
                (true, true) => *l,
                (true, false) => l + rng.random::<f64>() * 10.0,
                (false, true) => h - rng.random::<f64>() * 10.0,
                (false, false) => (rng.random::<f64>() - 0.5) * 20.0,
            };
        }
    }

    /// A uniform sample, as a new vector.
    pub fn sample<R: Rng + ?Sized>(&self, rng: &mut R) -> Vec<f64> {
        let mut v = vec![0.0; self.dim()];
        self.sample_into(rng, &mut v);
        v
    }
}
