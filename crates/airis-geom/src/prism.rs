//! Footprint buildings: vertical prisms over simple polygons with holes.
//!
//! Implementation details (docs/model.md 1.4, "Prism buildings"):
//! 1. A prism is a closed set: the closed footprint (the outer ring's closed
//!    interior less the open interiors of its holes, so the holes' walls are part of
//!    it) times `[base_m, roof_m]`. Rings are simple, each with at least 3 distinct
//!    vertices, listed once (no repeated closing vertex), in either orientation.
//! 2. A link is blocked when the open segment `a + t (b - a)`, `t` in (0, 1), meets
//!    the prism (model.md 1.2's (G1), with the box replaced by the prism).
//! 3. The test clips the segment to the roof and base planes first: one correctly
//!    rounded division per plane, as the box's slab test does, giving the window
//!    `[lo, hi]` of `t` (its ends open where they are the segment's own ends).
//! 4. Along the ground track's line, the footprint is a union of closed intervals of
//!    `t`. Their ends are the crossings of the line with the rings' edges, found by
//!    the sign of one cross product per vertex (a vertex on the line counts on the
//!    non-positive side, so that every crossing is counted once), plus the vertices
//!    and edges that lie on the line (touches, which a closed footprint holds). The
//!    crossing parameter is one correctly rounded division of exact cross products:
//!    `(p_x - a_x) / d_x` for an edge along y, `(p_y - a_y) / d_y` for one along x,
//!    `cross(p - a, e) / cross(d, e)` otherwise.
//! 5. The first point of the window in the footprint is the window's start, when an
//!    odd number of crossings lies before it (or it is a crossing or a touch), or
//!    else the least crossing or touch after it. Nothing is sorted and nothing is
//!    allocated per query.
//! 6. Exactness: where the inputs, their differences and the products of two
//!    differences are exact in f64 (small integers times a power of two), every sign
//!    and every parameter above is exact or one rounding of an exact rational, so a
//!    touch at an edge or a vertex is decided exactly, as for boxes
//!    (`tests/exact_prism.rs` checks it against a rational reference).
//! 7. A box is a four-vertex prism ([`Prism::from_box`]). Its edges lie along x and
//!    y, so the crossing parameters are the slab test's own quotients: the box's fast
//!    path ([`Building::segment_hit`]) and the prism path give the same answer and
//!    the same `t`, bit for bit (`tests/exact_prism.rs`).

use crate::building::Building;
use crate::error::GeomError;
use crate::math::{Point2, Point3, Real};
use serde::{Deserialize, Serialize};

/// The most vertices one prism may have, all rings together (the simplicity check
/// compares every pair of edges: 4096 vertices take about 0.1 s).
pub const MAX_PRISM_VERTICES: usize = 4096;

/// A building as a vertical prism: a simple polygon footprint, with holes, from its
/// base height to its roof.
///
/// ```
/// use airis_geom::{Point2, Point3, Prism};
/// // An L-shaped building, 30 m tall.
/// let l = [(0.0, 0.0), (20.0, 0.0), (20.0, 10.0), (10.0, 10.0), (10.0, 20.0), (0.0, 20.0)];
/// let outer: Vec<Point2> = l.iter().map(|&(x, y)| Point2::new(x, y)).collect();
/// let p = Prism::new(outer, vec![], 0.0, 30.0).unwrap();
/// assert_eq!(p.area_m2(), 300.0);
/// // Across the notch of the L: clear.
/// assert!(!p.blocks(&Point3::new(12.0, 30.0, 5.0), &Point3::new(30.0, 12.0, 5.0)));
/// // Through the body: blocked, entering at x = 0 (t = 0.25).
/// assert_eq!(p.segment_hit(&Point3::new(-5.0, 5.0, 5.0), &Point3::new(15.0, 5.0, 5.0)), Some(0.25));
/// // Grazing the inner corner (10, 10) counts as blocked (a touch).
/// assert!(p.blocks(&Point3::new(15.0, 15.0, 5.0), &Point3::new(5.0, 5.0, 5.0)));
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "PrismRecord", into = "PrismRecord")]
pub struct Prism {
    /// `rings[0]` is the outer ring, the rest are holes.
    rings: Vec<Vec<Point2>>,
    base_m: Real,
    roof_m: Real,
    /// The footprint's bounding box, from `base_m` to `roof_m`.
    bounds: Building,
}

/// The serialised form: `{"outer": [[x, y], ...], "holes": [[[x, y], ...]], "base_m": 0, "roof_m": 30}`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct PrismRecord {
    outer: Vec<[Real; 2]>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    holes: Vec<Vec<[Real; 2]>>,
    #[serde(default)]
    base_m: Real,
    roof_m: Real,
}

impl TryFrom<PrismRecord> for Prism {
    type Error = GeomError;
    fn try_from(r: PrismRecord) -> Result<Self, GeomError> {
        let ring = |v: Vec<[Real; 2]>| v.into_iter().map(|[x, y]| Point2::new(x, y)).collect();
        Prism::new(ring(r.outer), r.holes.into_iter().map(ring).collect(), r.base_m, r.roof_m)
    }
}

impl From<Prism> for PrismRecord {
    fn from(p: Prism) -> Self {
        let ring = |v: &[Point2]| v.iter().map(|q| [q.x, q.y]).collect();
        PrismRecord {
            outer: ring(&p.rings[0]),
            holes: p.rings[1..].iter().map(|h| ring(h)).collect(),
            base_m: p.base_m,
            roof_m: p.roof_m,
        }
    }
}

fn bad(reason: impl Into<String>) -> GeomError {
    GeomError::BadBuilding { index: 0, reason: reason.into() }
}

/// `cross(q - p, r - p)`: > 0 when `r` lies left of the line from `p` to `q`.
#[inline]
fn orient(p: &Point2, q: &Point2, r: &Point2) -> Real {
    (q.x - p.x) * (r.y - p.y) - (q.y - p.y) * (r.x - p.x)
}

/// Whether `r`, collinear with `p` and `q`, lies in their closed bounding box.
#[inline]
fn within(p: &Point2, q: &Point2, r: &Point2) -> bool {
    r.x >= p.x.min(q.x) && r.x <= p.x.max(q.x) && r.y >= p.y.min(q.y) && r.y <= p.y.max(q.y)
}

/// Whether the closed segments `p1 q1` and `p2 q2` share a point.
fn segments_meet(p1: &Point2, q1: &Point2, p2: &Point2, q2: &Point2) -> bool {
    let (d1, d2) = (orient(p2, q2, p1), orient(p2, q2, q1));
    let (d3, d4) = (orient(p1, q1, p2), orient(p1, q1, q2));
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0)) && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0)) {
        return true;
    }
    (d1 == 0.0 && within(p2, q2, p1))
        || (d2 == 0.0 && within(p2, q2, q1))
        || (d3 == 0.0 && within(p1, q1, p2))
        || (d4 == 0.0 && within(p1, q1, q2))
}

/// Twice the signed area of a ring (shoelace), in square metres.
fn twice_area(ring: &[Point2]) -> Real {
    let n = ring.len();
    (0..n).map(|i| ring[i].x * ring[(i + 1) % n].y - ring[(i + 1) % n].x * ring[i].y).sum()
}

/// Checks one ring: at least 3 vertices, finite, no zero-length edge, nonzero area,
/// and simple (no two edges meet except neighbours at their shared vertex).
fn check_ring(ring: &[Point2], what: &str) -> Result<(), GeomError> {
    let n = ring.len();
    if n < 3 {
        return Err(bad(format!("{what} has {n} distinct vertices; a ring needs at least 3")));
    }
    if let Some(i) = ring.iter().position(|p| !p.x.is_finite() || !p.y.is_finite()) {
        return Err(bad(format!("{what} vertex {i} is not finite")));
    }
    for i in 0..n {
        if ring[i] == ring[(i + 1) % n] {
            return Err(bad(format!("{what} repeats vertex {i} (a zero-length edge)")));
        }
    }
    if twice_area(ring) == 0.0 {
        return Err(bad(format!("{what} has zero area")));
    }
    for i in 0..n {
        let (p1, q1) = (&ring[i], &ring[(i + 1) % n]);
        for j in i + 1..n {
            let (p2, q2) = (&ring[j], &ring[(j + 1) % n]);
            let adjacent = j == i + 1 || (i == 0 && j == n - 1);
            if adjacent {
                // Neighbours share one vertex; they must not fold back along each other.
                let (shared, a, b) = if j == i + 1 { (q1, p1, q2) } else { (p1, q1, p2) };
                if orient(shared, a, b) == 0.0 && (a - shared).dot(&(b - shared)) > 0.0 {
                    return Err(bad(format!(
                        "{what} folds back on itself at vertex {}",
                        if j == i + 1 { j } else { i }
                    )));
                }
            } else if segments_meet(p1, q1, p2, q2) {
                return Err(bad(format!("{what} intersects itself: edges {i} and {j} meet")));
            }
        }
    }
    Ok(())
}

/// Whether `(x, y)` lies in the closed region that the rings bound by the even-odd
/// rule (on a ring counts as inside).
fn contains_xy(rings: &[Vec<Point2>], x: Real, y: Real) -> bool {
    let r = Point2::new(x, y);
    let mut inside = false;
    for ring in rings {
        let n = ring.len();
        for i in 0..n {
            let (p, q) = (&ring[i], &ring[(i + 1) % n]);
            let cr = orient(p, q, &r);
            if cr == 0.0 && within(p, q, &r) {
                return true;
            }
            // The edge crosses the horizontal ray to +x from r (half-open in y).
            if (p.y > y) != (q.y > y) && (cr > 0.0) == (q.y > p.y) {
                inside = !inside;
            }
        }
    }
    inside
}

/// The window of `t` over which `a + t (b - a)` lies between the planes `z = base`
/// and `z = roof`, clipped to [0, 1]: `(lo, hi, lo_open, hi_open)`, an end being open
/// where it is the segment's own end. `None` when the window is empty.
#[inline]
fn z_window(az: Real, bz: Real, base: Real, roof: Real) -> Option<(Real, Real, bool, bool)> {
    let dz = bz - az;
    if dz == 0.0 {
        return (az >= base && az <= roof).then_some((0.0, 1.0, true, true));
    }
    let (mut ta, mut tb) = ((base - az) / dz, (roof - az) / dz);
    if ta > tb {
        std::mem::swap(&mut ta, &mut tb);
    }
    let (lo, lo_open) = if ta <= 0.0 { (0.0, true) } else { (ta, false) };
    let (hi, hi_open) = if tb >= 1.0 { (1.0, true) } else { (tb, false) };
    (lo <= hi).then_some((lo, hi, lo_open, hi_open))
}

impl Prism {
    /// A prism over the footprint `outer` less `holes`, from `base_m` to `roof_m`
    /// (metres above the ground). A repeated closing vertex is dropped. Every ring
    /// must be simple with at least 3 vertices; the holes must lie strictly inside
    /// the outer ring, apart from one another, and no two rings may meet.
    pub fn new(outer: Vec<Point2>, holes: Vec<Vec<Point2>>, base_m: Real, roof_m: Real) -> Result<Self, GeomError> {
        if !base_m.is_finite() || !roof_m.is_finite() || base_m >= roof_m {
            return Err(bad(format!("base_m = {base_m} must be finite and below roof_m = {roof_m}")));
        }
        let mut rings: Vec<Vec<Point2>> = std::iter::once(outer).chain(holes).collect();
        for r in &mut rings {
            if r.len() > 1 && r.first() == r.last() {
                r.pop();
            }
        }
        let total: usize = rings.iter().map(Vec::len).sum();
        if total > MAX_PRISM_VERTICES {
            return Err(bad(format!("{total} vertices: at most {MAX_PRISM_VERTICES} per building")));
        }
        for (k, r) in rings.iter().enumerate() {
            check_ring(r, &if k == 0 { "the outer ring".to_string() } else { format!("hole {}", k - 1) })?;
        }
        for k in 1..rings.len() {
            for l in 0..k {
                let (rk, rl) = (&rings[k], &rings[l]);
                let meet = (0..rk.len()).any(|i| {
                    (0..rl.len())
                        .any(|j| segments_meet(&rk[i], &rk[(i + 1) % rk.len()], &rl[j], &rl[(j + 1) % rl.len()]))
                });
                let name = |r: usize| if r == 0 { "the outer ring".to_string() } else { format!("hole {}", r - 1) };
                if meet {
                    return Err(bad(format!("hole {} meets {}", k - 1, name(l))));
                }
                let inside = contains_xy(std::slice::from_ref(rl), rk[0].x, rk[0].y);
                if l == 0 && !inside {
                    return Err(bad(format!("hole {} lies outside the outer ring", k - 1)));
                }
                if l > 0 && (inside || contains_xy(std::slice::from_ref(rk), rl[0].x, rl[0].y)) {
                    return Err(bad(format!("holes {} and {} are nested", l - 1, k - 1)));
                }
            }
        }
        let (mut lo, mut hi) = (rings[0][0], rings[0][0]);
        for p in &rings[0] {
            lo = Point2::new(lo.x.min(p.x), lo.y.min(p.y));
            hi = Point2::new(hi.x.max(p.x), hi.y.max(p.y));
        }
        let bounds = Building { min: Point3::new(lo.x, lo.y, base_m), max: Point3::new(hi.x, hi.y, roof_m) };
        Ok(Self { rings, base_m, roof_m, bounds })
    }

    /// The box `b` as a four-vertex prism (counter-clockwise from its lower corner).
    pub fn from_box(b: &Building) -> Self {
        let (x0, y0, x1, y1) = (b.min.x, b.min.y, b.max.x, b.max.y);
        let outer = vec![Point2::new(x0, y0), Point2::new(x1, y0), Point2::new(x1, y1), Point2::new(x0, y1)];
        Self { rings: vec![outer], base_m: b.min.z, roof_m: b.max.z, bounds: *b }
    }

    /// The outer ring, in metres (no repeated closing vertex).
    pub fn outer(&self) -> &[Point2] {
        &self.rings[0]
    }

    /// The holes' rings, in metres.
    pub fn holes(&self) -> &[Vec<Point2>] {
        &self.rings[1..]
    }

    /// The base height above the ground, in metres.
    pub fn base_m(&self) -> Real {
        self.base_m
    }

    /// The roof height above the ground, in metres.
    pub fn roof_m(&self) -> Real {
        self.roof_m
    }

    /// The bounding box of the prism, in metres.
    pub fn bounds(&self) -> &Building {
        &self.bounds
    }

    /// The footprint's area (outer ring less holes), in square metres.
    pub fn area_m2(&self) -> Real {
        let outer = twice_area(&self.rings[0]).abs();
        let holes: Real = self.rings[1..].iter().map(|h| twice_area(h).abs()).sum();
        0.5 * (outer - holes)
    }

    /// Whether the ground point `(x, y)` lies in the closed footprint.
    pub fn footprint_contains(&self, x: Real, y: Real) -> bool {
        contains_xy(&self.rings, x, y)
    }

    /// Whether `p` lies in the closed prism.
    pub fn contains(&self, p: &Point3) -> bool {
        p.z >= self.base_m && p.z <= self.roof_m && self.footprint_contains(p.x, p.y)
    }

    /// The entry parameter `t` in [0, 1) at which the open segment from `a` to `b`
    /// first meets the prism (0 if it starts inside or on it), or `None` if it does
    /// not meet it. See the module docs for the method and its exactness.
    pub fn segment_hit(&self, a: &Point3, b: &Point3) -> Option<Real> {
        self.bounds.segment_hit(a, b)?;
        let (lo, hi, lo_open, hi_open) = z_window(a.z, b.z, self.base_m, self.roof_m)?;
        let (dx, dy) = (b.x - a.x, b.y - a.y);
        if dx == 0.0 && dy == 0.0 {
            let open = lo < hi || !(lo_open || hi_open);
            return (open && self.footprint_contains(a.x, a.y)).then_some(lo);
        }
        // The side of the ground track's line each vertex lies on, and the parameter
        // of a point on that line (one division on the dominant axis).
        let side = |p: &Point2| dx * (p.y - a.y) - dy * (p.x - a.x);
        let on_x = dx.abs() >= dy.abs();
        let along = |p: &Point2| if on_x { (p.x - a.x) / dx } else { (p.y - a.y) / dy };
        let mut before = 0usize; // crossings with t < lo
        let mut through = 0usize; // crossings with t <= lo
        let mut at_lo = false; // lo is a crossing or on a touch
        let mut onward = false; // a touch interval runs on past lo
        let mut next = Real::INFINITY; // the least crossing or touch after lo
        for ring in &self.rings {
            let n = ring.len();
            let mut sp = side(&ring[n - 1]);
            let mut p = &ring[n - 1];
            for q in ring {
                let sq = side(q);
                if (sp > 0.0) != (sq > 0.0) {
                    let t = if sp == 0.0 {
                        along(p)
                    } else if sq == 0.0 {
                        along(q)
                    } else if q.x == p.x {
                        (p.x - a.x) / dx
                    } else if q.y == p.y {
                        (p.y - a.y) / dy
                    } else {
                        let (ex, ey) = (q.x - p.x, q.y - p.y);
                        ((p.x - a.x) * ey - (p.y - a.y) * ex) / (dx * ey - dy * ex)
                    };
                    if t < lo {
                        before += 1;
                        through += 1;
                    } else if t == lo {
                        through += 1;
                        at_lo = true;
                    } else {
                        next = next.min(t);
                    }
                }
                if sq == 0.0 {
                    // q lies on the line: a touch (and, with p, an edge along it).
                    let tq = along(q);
                    if tq == lo {
                        at_lo = true;
                    } else if tq > lo {
                        next = next.min(tq);
                    }
                    if sp == 0.0 {
                        let tp = along(p);
                        let (u, v) = if tp <= tq { (tp, tq) } else { (tq, tp) };
                        if u <= lo && lo <= v {
                            at_lo = true;
                            onward |= lo < v;
                        }
                    }
                }
                sp = sq;
                p = q;
            }
        }
        let in_footprint = before % 2 == 1 || at_lo;
        onward |= through % 2 == 1;
        if in_footprint && ((!lo_open && (lo < hi || !hi_open)) || (onward && lo < hi)) {
            return Some(lo);
        }
        (next < hi || (next == hi && !hi_open)).then_some(next)
    }

    /// Whether the open segment from `a` to `b` meets the closed prism.
    #[inline]
    pub fn blocks(&self, a: &Point3, b: &Point3) -> bool {
        self.segment_hit(a, b).is_some()
    }
}
