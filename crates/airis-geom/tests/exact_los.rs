//! Line of sight against an exact reference: on inputs that are small integers times
//! a power of two, every f64 the slab test sees is exact, and a rational reference
//! (cross-multiplied in i128) decides touches exactly. model.md counts a touch (a
//! segment meeting a building only on its boundary: a wall, an edge, a corner, the
//! roof) as blocked; the float query must agree on random segments and on segments
//! constructed to pass exactly through a box's edge or corner.

use airis_geom::strategies::segment_through_boundary;
use airis_geom::{Building, LineOfSight, Point3};
use proptest::prelude::*;
use std::cmp::Ordering;

/// A rational `n / d` with `d > 0`.
#[derive(Debug, Clone, Copy)]
struct Q(i128, i128);

impl Q {
    fn new(n: i128, d: i128) -> Self {
        if d < 0 { Q(-n, -d) } else { Q(n, d) }
    }
    fn cmp(self, o: Q) -> Ordering {
        (self.0 * o.1).cmp(&(o.0 * self.1))
    }
}

/// Whether the open segment `a -> b` meets the closed box `[lo, hi]`, exactly.
fn exact_blocks(lo: [i64; 3], hi: [i64; 3], a: [i64; 3], b: [i64; 3]) -> bool {
    let (mut t0, mut t1): (Option<Q>, Option<Q>) = (None, None);
    for ax in 0..3 {
        let d = (b[ax] - a[ax]) as i128;
        if d == 0 {
            if a[ax] < lo[ax] || a[ax] > hi[ax] {
                return false;
            }
            continue;
        }
        let (ta, tb) = (Q::new((lo[ax] - a[ax]) as i128, d), Q::new((hi[ax] - a[ax]) as i128, d));
        let (enter, exit) = if ta.cmp(tb) == Ordering::Greater { (tb, ta) } else { (ta, tb) };
        t0 = Some(match t0 {
            Some(t) if t.cmp(enter) != Ordering::Less => t,
            _ => enter,
        });
        t1 = Some(match t1 {
            Some(t) if t.cmp(exit) != Ordering::Greater => t,
            _ => exit,
        });
    }
    let (zero, one) = (Q(0, 1), Q(1, 1));
    match (t0, t1) {
        (Some(t0), Some(t1)) => {
            t0.cmp(t1) != Ordering::Greater && t1.cmp(zero) == Ordering::Greater && t0.cmp(one) == Ordering::Less
        }
        // Every axis constant: the (degenerate) segment is a point in the box.
        _ => true,
    }
}

fn p(v: [i64; 3], scale: f64) -> Point3 {
    Point3::new(v[0] as f64 * scale, v[1] as f64 * scale, v[2] as f64 * scale)
}

fn boxed(c: [i64; 6]) -> ([i64; 3], [i64; 3]) {
    let lo = [c[0].min(c[3]), c[1].min(c[4]), c[2].min(c[5])];
    let hi = [c[0].max(c[3]) + 1, c[1].max(c[4]) + 1, c[2].max(c[5]) + 1];
    (lo, hi)
}

fn coord(r: i64) -> impl Strategy<Value = [i64; 3]> {
    prop::array::uniform3(-r..=r)
}

/// Power-of-two scales keep every input and every difference exact in f64.
fn scale() -> impl Strategy<Value = f64> {
    prop::sample::select(vec![1.0, 0.5, 0.25, 0.125, 2.0, 16.0])
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4000))]

    #[test]
    fn slab_test_agrees_with_the_exact_reference(c in prop::array::uniform6(-6i64..=6), a in coord(9), b in coord(9), s in scale()) {
        let (lo, hi) = boxed(c);
        prop_assume!(a != b);
        let bd = Building::new(p(lo, s), p(hi, s)).unwrap();
        prop_assert_eq!(bd.blocks(&p(a, s), &p(b, s)), exact_blocks(lo, hi, a, b), "box {:?}-{:?} seg {:?}-{:?} scale {}", lo, hi, a, b, s);
    }

    /// Segments through a point of the box's boundary (a corner, or a point on an
    /// edge or face, along a random direction), from the public strategy: exact in
    /// f64, they meet the closed box, so the float query must say blocked both ways.
    #[test]
    fn constructed_touches_are_blocked_as_the_exact_reference_says((bd, a, b) in segment_through_boundary()) {
        prop_assert!(bd.blocks(&a, &b), "box {:?} seg {:?}-{:?}", bd, a, b);
        prop_assert!(bd.blocks(&b, &a));
        prop_assert!(LineOfSight::new(vec![bd]).is_blocked(&a, &b));
    }

    /// The grid-accelerated query over many boxes agrees with the exact reference.
    #[test]
    fn grid_query_agrees_with_the_exact_reference(
        boxes in prop::collection::vec(prop::array::uniform6(-12i64..=12), 1..12),
        segs in prop::collection::vec((coord(16), coord(16)), 16),
        s in scale(),
    ) {
        let boxes: Vec<([i64; 3], [i64; 3])> =
            boxes.into_iter().map(|c| { let (mut lo, hi) = boxed(c); lo[2] = lo[2].clamp(-12, 0); (lo, hi) }).collect();
        let los = LineOfSight::new(boxes.iter().map(|(lo, hi)| Building::new(p(*lo, s), p(*hi, s)).unwrap()).collect());
        for (a, b) in &segs {
            if a == b { continue; }
            let want = boxes.iter().any(|(lo, hi)| exact_blocks(*lo, *hi, *a, *b));
            prop_assert_eq!(los.is_blocked(&p(*a, s), &p(*b, s)), want, "seg {:?}-{:?} scale {}", a, b, s);
        }
    }
}

#[test]
fn a_segment_through_a_roof_corner_is_blocked() {
    // From (-1, -1, 11) to (2, 2, 8) passes exactly through the roof corner (0, 0, 10)
    // of the box [0, 10]^3 ... and continues inside, so blocked; the touch-only case
    // below leaves the box right at the corner.
    let bd = Building::new(Point3::new(0.0, 0.0, 0.0), Point3::new(10.0, 10.0, 10.0)).unwrap();
    assert!(bd.blocks(&Point3::new(-3.0, 3.0, 13.0), &Point3::new(3.0, -3.0, 7.0)));
    // Touches the vertical edge x = 0, y = 0 at one point only.
    let (a, b) = (Point3::new(-3.0, 3.0, 5.0), Point3::new(3.0, -3.0, 5.0));
    assert!(bd.blocks(&a, &b));
    assert!(exact_blocks([0, 0, 0], [10, 10, 10], [-3, 3, 5], [3, -3, 5]));
}
