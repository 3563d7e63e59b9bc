//! Axis-aligned building boxes.

use crate::error::GeomError;
use crate::math::{Point3, Real};
use serde::{Deserialize, Serialize};

/// A building: a closed axis-aligned box standing on the ground.
///
/// `min` and `max` are opposite corners in metres; `min.z` is normally 0 (ground).
/// The box is closed: walls, roof and edges all block a link.
///
/// ```
/// use airis_geom::{Building, Point3};
/// let b = Building::new(Point3::new(0.0, 0.0, 0.0), Point3::new(10.0, 20.0, 30.0)).unwrap();
/// assert_eq!(b.height(), 30.0);
/// assert!(b.contains(&Point3::new(5.0, 5.0, 5.0)));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Building {
    /// The lower corner (x, y, z), in metres.
    pub min: Point3,
    /// The upper corner (x, y, z), in metres.
    pub max: Point3,
}

impl Building {
    /// Builds a box from two corners, checking that every coordinate is finite and
    /// that `min < max` on each axis.
    pub fn new(min: Point3, max: Point3) -> Result<Self, GeomError> {
        let b = Self { min, max };
        b.check(0)?;
        Ok(b)
    }

    /// Checks the box as building number `index` (for the error message).
    pub(crate) fn check(&self, index: usize) -> Result<(), GeomError> {
        for a in 0..3 {
            if !self.min[a].is_finite() || !self.max[a].is_finite() {
                return Err(GeomError::BadBuilding { index, reason: "every corner coordinate must be finite".into() });
            }
            if self.min[a] >= self.max[a] {
                return Err(GeomError::BadBuilding {
                    index,
                    reason: format!(
                        "min[{a}] = {} must be < max[{a}] = {} (sizes must be > 0)",
                        self.min[a], self.max[a]
                    ),
                });
            }
        }
        Ok(())
    }

    /// Roof height above the ground, in metres (`max.z`).
    pub fn height(&self) -> Real {
        self.max.z
    }

    /// Whether `p` lies in the closed box.
    pub fn contains(&self, p: &Point3) -> bool {
        (0..3).all(|a| p[a] >= self.min[a] && p[a] <= self.max[a])
    }

    /// The parameter interval `[t_enter, t_exit]` over which the line
    /// `a + t (b - a)` lies in the closed box, or `None` if it misses.
    ///
    /// This is the slab test; `t` is unbounded here, so callers clip to the
    /// segment themselves. Each slab's parameters are one correctly rounded
    /// division, so equal exact parameters stay equal: where the inputs and their
    /// differences are exact in f64, a touch (an edge or corner) is decided exactly
    /// (`tests/exact_los.rs` checks this against a rational reference).
    #[inline]
    pub fn line_interval(&self, a: &Point3, b: &Point3) -> Option<(Real, Real)> {
        let mut t0 = Real::NEG_INFINITY;
        let mut t1 = Real::INFINITY;
        for ax in 0..3 {
            let o = a[ax];
            let d = b[ax] - o;
            if d == 0.0 {
                if o < self.min[ax] || o > self.max[ax] {
                    return None;
                }
            } else {
                // Divide, not multiply by 1/d: a quotient is rounded once, so two
                // slabs whose exact parameters are equal (a segment through an edge
                // or a corner) get equal floats, and the touch reads as blocked.
                let mut ta = (self.min[ax] - o) / d;
                let mut tb = (self.max[ax] - o) / d;
                if ta > tb {
                    std::mem::swap(&mut ta, &mut tb);
                }
                t0 = t0.max(ta);
                t1 = t1.min(tb);
                if t0 > t1 {
                    return None;
                }
            }
        }
        Some((t0, t1))
    }

    /// The entry parameter `t` in (0, 1) at which the open segment from `a` to `b`
    /// first meets the box (0 if `a` is inside), or `None` if it does not meet it.
    #[inline]
    pub fn segment_hit(&self, a: &Point3, b: &Point3) -> Option<Real> {
        let (t0, t1) = self.line_interval(a, b)?;
        if t1 > 0.0 && t0 < 1.0 { Some(t0.max(0.0)) } else { None }
    }

    /// Whether the open segment from `a` to `b` meets the closed box.
    ///
    /// ```
    /// use airis_geom::{Building, Point3};
    /// let b = Building::new(Point3::new(0.0, 0.0, 0.0), Point3::new(10.0, 10.0, 10.0)).unwrap();
    /// assert!(b.blocks(&Point3::new(-5.0, 5.0, 5.0), &Point3::new(15.0, 5.0, 5.0)));
    /// assert!(!b.blocks(&Point3::new(-5.0, 5.0, 11.0), &Point3::new(15.0, 5.0, 11.0)));
    /// // Grazing the roof edge counts as blocked.
    /// assert!(b.blocks(&Point3::new(-5.0, 5.0, 10.0), &Point3::new(15.0, 5.0, 10.0)));
    /// ```
    #[inline]
    pub fn blocks(&self, a: &Point3, b: &Point3) -> bool {
        self.segment_hit(a, b).is_some()
    }
}
