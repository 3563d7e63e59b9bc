//! Prism line of sight against an exact reference. On inputs that are integers times
//! a power of two, a rational reference (in i128) finds every parameter where the
//! segment's membership in the prism can change (the roof and base planes, the
//! crossings of the ground track's line with every edge, the vertices on it), and
//! tests a point exactly at each of them and between each pair: the float query must
//! give the same answer and the same first-contact `t`. Also: a box's fast path and
//! its four-vertex prism agree bit for bit, and the grid over prisms agrees with the
//! brute force.

use airis_geom::strategies::{exact_prism, prism_in, segment_in, segment_through_prism};
use airis_geom::{Building, LineOfSight, Point2, Point3, Prism};
use proptest::prelude::*;
use std::cmp::Ordering;

/// A rational `n / d`, `d > 0`.
#[derive(Debug, Clone, Copy)]
struct Q(i128, i128);

impl Q {
    fn new(n: i128, d: i128) -> Self {
        if d < 0 { Q(-n, -d) } else { Q(n, d) }
    }
    fn cmp(&self, o: &Q) -> Ordering {
        (self.0 * o.1).cmp(&(o.0 * self.1))
    }
    fn mid(&self, o: &Q) -> Q {
        Q::new(self.0 * o.1 + o.0 * self.1, 2 * self.1 * o.1)
    }
}

type I2 = [i128; 2];

fn orient(p: I2, q: I2, r: I2) -> i128 {
    (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])
}

/// Whether the point `r` lies in the closed even-odd region of `rings`, exactly.
fn inside(rings: &[Vec<I2>], r: I2) -> bool {
    let mut odd = false;
    for ring in rings {
        for i in 0..ring.len() {
            let (p, q) = (ring[i], ring[(i + 1) % ring.len()]);
            let cr = orient(p, q, r);
            if cr == 0
                && r[0] >= p[0].min(q[0])
                && r[0] <= p[0].max(q[0])
                && r[1] >= p[1].min(q[1])
                && r[1] <= p[1].max(q[1])
            {
                return true;
            }
            if (p[1] > r[1]) != (q[1] > r[1]) && (cr > 0) == (q[1] > p[1]) {
                odd = !odd;
            }
        }
    }
    odd
}

/// The prism's rings, base and roof as integers (coordinates divided by `s`).
fn ints(p: &Prism, s: f64) -> (Vec<Vec<I2>>, i128, i128) {
    let ring = |r: &[Point2]| r.iter().map(|v| [(v.x / s) as i128, (v.y / s) as i128]).collect::<Vec<_>>();
    let rings = std::iter::once(ring(p.outer())).chain(p.holes().iter().map(|h| ring(h))).collect();
    (rings, (p.base_m() / s) as i128, (p.roof_m() / s) as i128)
}

/// The exact first contact `t` of the open segment `a -> b` with the closed prism,
/// or `None` when it is clear.
fn exact_hit(rings: &[Vec<I2>], base: i128, roof: i128, a: [i128; 3], b: [i128; 3]) -> Option<Q> {
    let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let mut crit = vec![Q(0, 1), Q(1, 1)];
    if d[2] != 0 {
        crit.push(Q::new(base - a[2], d[2]));
        crit.push(Q::new(roof - a[2], d[2]));
    }
    if d[0] != 0 || d[1] != 0 {
        let (a2, d2) = ([a[0], a[1]], [d[0], d[1]]);
        let b2 = [a[0] + d[0], a[1] + d[1]];
        for ring in rings {
            for i in 0..ring.len() {
                let (p, q) = (ring[i], ring[(i + 1) % ring.len()]);
                let e = [q[0] - p[0], q[1] - p[1]];
                let den = d2[0] * e[1] - d2[1] * e[0];
                if den != 0 {
                    crit.push(Q::new((p[0] - a2[0]) * e[1] - (p[1] - a2[1]) * e[0], den));
                }
                if orient(a2, b2, p) == 0 {
                    let dd = d2[0] * d2[0] + d2[1] * d2[1];
                    crit.push(Q::new((p[0] - a2[0]) * d2[0] + (p[1] - a2[1]) * d2[1], dd));
                }
            }
        }
    }
    crit.retain(|t| t.cmp(&Q(0, 1)) != Ordering::Less && t.cmp(&Q(1, 1)) != Ordering::Greater);
    crit.sort_by(|x, y| x.cmp(y));
    let member = |t: &Q| {
        // The point a + t d, scaled by t's denominator.
        let at = |k: usize| a[k] * t.1 + t.0 * d[k];
        let z = at(2);
        if z < base * t.1 || z > roof * t.1 {
            return false;
        }
        let scaled: Vec<Vec<I2>> = rings.iter().map(|r| r.iter().map(|v| [v[0] * t.1, v[1] * t.1]).collect()).collect();
        inside(&scaled, [at(0), at(1)])
    };
    let (zero, one) = (Q(0, 1), Q(1, 1));
    for w in crit.windows(2) {
        let (t0, t1) = (w[0], w[1]);
        // The critical point itself (inside the open segment), then the open gap after it.
        if t0.cmp(&zero) == Ordering::Greater && t0.cmp(&one) == Ordering::Less && member(&t0) {
            return Some(t0);
        }
        if t0.cmp(&t1) == Ordering::Less && member(&t0.mid(&t1)) {
            return Some(t0);
        }
    }
    None
}

fn check(prism: &Prism, s: f64, a: &Point3, b: &Point3) -> Result<(), TestCaseError> {
    let (rings, base, roof) = ints(prism, s);
    let i3 = |p: &Point3| [(p.x / s) as i128, (p.y / s) as i128, (p.z / s) as i128];
    let want = exact_hit(&rings, base, roof, i3(a), i3(b)).map(|q| q.0 as f64 / q.1 as f64);
    let got = prism.segment_hit(a, b);
    prop_assert_eq!(got, want, "prism {:?} seg {:?} -> {:?} scale {}", prism, a, b, s);
    prop_assert_eq!(prism.blocks(b, a), want.is_some(), "reversed");
    Ok(())
}

fn coord(r: i64) -> impl Strategy<Value = [i64; 3]> {
    prop::array::uniform3(-r..=r)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(3000))]

    /// Random integer segments against random integer prisms (with holes half the time).
    #[test]
    fn prism_test_agrees_with_the_exact_reference((prism, s) in exact_prism(), a in coord(16), b in coord(16)) {
        prop_assume!(a != b);
        let p = |v: [i64; 3]| Point3::new(v[0] as f64 * s, v[1] as f64 * s, v[2] as f64 * s);
        check(&prism, s, &p(a), &p(b))?;
    }

    /// Segments constructed through a vertex, along an edge (on a wall), or through
    /// the hole: the touches the float query must decide exactly.
    #[test]
    fn constructed_segments_through_vertices_edges_and_holes_agree((prism, s, a, b) in segment_through_prism()) {
        prop_assume!(a != b);
        check(&prism, s, &a, &b)?;
    }

    /// A box's slab test and its four-vertex prism agree bit for bit: the same answer
    /// and the same first-contact `t`, on exact inputs (where touches abound) and on
    /// random floats.
    #[test]
    fn a_box_and_its_prism_agree_bit_for_bit(
        c in prop::array::uniform6(-6i64..=6), a in coord(9), b in coord(9),
        (fa, fb) in segment_in(Point3::new(-20.0, -20.0, -5.0), Point3::new(30.0, 30.0, 40.0)),
        (lo, hi) in (prop::array::uniform3(-10.0..10.0f64), prop::array::uniform3(0.5..15.0f64)),
    ) {
        let lo_i = [c[0].min(c[3]), c[1].min(c[4]), c[2].min(c[5])];
        let hi_i = [c[0].max(c[3]) + 1, c[1].max(c[4]) + 1, c[2].max(c[5]) + 1];
        let f = |v: [i64; 3]| Point3::new(v[0] as f64, v[1] as f64, v[2] as f64);
        let exact = Building::new(f(lo_i), f(hi_i)).unwrap();
        prop_assert_eq!(exact.segment_hit(&f(a), &f(b)), Prism::from_box(&exact).segment_hit(&f(a), &f(b)));
        let float = Building::new(Point3::from(lo), Point3::new(lo[0] + hi[0], lo[1] + hi[1], lo[2] + hi[2])).unwrap();
        prop_assert_eq!(float.segment_hit(&fa, &fb), Prism::from_box(&float).segment_hit(&fa, &fb));
    }

    /// The grid over prisms (and boxes) agrees with the brute force, hit and all.
    #[test]
    fn the_grid_over_prisms_agrees_with_the_brute_force(
        prisms in prop::collection::vec(
            (0.0..200.0f64, 0.0..200.0f64, any::<bool>()).prop_flat_map(|(x, y, h)| prism_in(Point2::new(x, y), 25.0, 60.0, h)),
            1..12,
        ),
        boxes in airis_geom::strategies::buildings_in(0..4, 0.0..200.0, 0.0..200.0, 60.0),
        segs in prop::collection::vec(segment_in(Point3::new(-30.0, -30.0, 0.0), Point3::new(230.0, 230.0, 90.0)), 24),
    ) {
        let los = LineOfSight::with_prisms(boxes, prisms);
        for (a, b) in &segs {
            prop_assert_eq!(los.is_blocked(a, b), los.is_blocked_brute_force(a, b));
            prop_assert_eq!(los.is_blocked(a, b), los.is_blocked(b, a));
            let (h, hb) = (los.first_hit(a, b), los.first_hit_brute_force(a, b));
            prop_assert_eq!(h.map(|h| (h.building, h.t)), hb.map(|h| (h.building, h.t)));
        }
    }
}

#[test]
fn an_l_shaped_prism_and_a_courtyard() {
    // A square courtyard building: 30 x 30 outside, a 10 x 10 hole in the middle.
    let sq = |x0: f64, y0: f64, w: f64| {
        vec![Point2::new(x0, y0), Point2::new(x0 + w, y0), Point2::new(x0 + w, y0 + w), Point2::new(x0, y0 + w)]
    };
    let p = Prism::new(sq(0.0, 0.0, 30.0), vec![sq(10.0, 10.0, 10.0)], 0.0, 20.0).unwrap();
    assert_eq!(p.area_m2(), 800.0);
    // Straight down into the courtyard: clear; into the roof: blocked.
    assert!(!p.blocks(&Point3::new(15.0, 15.0, 50.0), &Point3::new(15.0, 15.0, 0.0)));
    assert!(p.blocks(&Point3::new(5.0, 15.0, 50.0), &Point3::new(5.0, 15.0, 0.0)));
    // From the courtyard floor up and out over the roof edge at (10, 15, 20): a touch.
    assert!(p.blocks(&Point3::new(15.0, 15.0, 10.0), &Point3::new(5.0, 15.0, 30.0)));
    assert!(!p.blocks(&Point3::new(15.0, 15.0, 10.0), &Point3::new(5.0, 15.0, 31.0)));
    // The hole's wall is part of the building.
    assert!(p.contains(&Point3::new(10.0, 15.0, 5.0)));
    assert!(!p.contains(&Point3::new(10.5, 15.0, 5.0)));
}

#[test]
fn bad_rings_are_refused_with_their_reason() {
    let v = |c: &[(f64, f64)]| c.iter().map(|&(x, y)| Point2::new(x, y)).collect::<Vec<_>>();
    let err = |o: Vec<Point2>, h: Vec<Vec<Point2>>| Prism::new(o, h, 0.0, 10.0).unwrap_err().to_string();
    let square = v(&[(0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0)]);
    assert!(err(v(&[(0.0, 0.0), (10.0, 10.0), (10.0, 0.0), (0.0, 12.0)]), vec![]).contains("intersects itself"));
    assert!(err(v(&[(0.0, 0.0), (1.0, 1.0)]), vec![]).contains("at least 3"));
    assert!(err(v(&[(0.0, 0.0), (f64::NAN, 1.0), (1.0, 0.0)]), vec![]).contains("not finite"));
    assert!(err(v(&[(0.0, 0.0), (1.0, 1.0), (2.0, 2.0)]), vec![]).contains("zero area"));
    assert!(err(square.clone(), vec![v(&[(20.0, 20.0), (21.0, 20.0), (21.0, 21.0)])]).contains("outside"));
    assert!(err(square.clone(), vec![v(&[(5.0, 5.0), (15.0, 5.0), (5.0, 6.0)])]).contains("meets"));
    assert!(Prism::new(square.clone(), vec![], 10.0, 10.0).unwrap_err().to_string().contains("below roof_m"));
    // A repeated closing vertex (as OpenStreetMap and GeoJSON write rings) is dropped.
    let mut closed = square.clone();
    closed.push(square[0]);
    assert_eq!(Prism::new(closed, vec![], 0.0, 10.0).unwrap().outer().len(), 4);
    // A JSON round trip keeps the prism.
    let p = Prism::new(square, vec![v(&[(2.0, 2.0), (4.0, 2.0), (3.0, 4.0)])], 1.0, 10.0).unwrap();
    let json = serde_json::to_string(&p).unwrap();
    assert_eq!(serde_json::from_str::<Prism>(&json).unwrap(), p);
    assert!(serde_json::from_str::<Prism>(r#"{"outer": [[0,0],[1,1],[0,1],[1,0]], "roof_m": 3}"#).is_err());
}
