//! Proptest strategies for valid geometry (the `proptest` feature), so that other
//! research code can property-test its own geometry against airis's, and airis's own
//! property tests use the same generators.
//!
//! Every strategy yields only valid values: boxes with positive extents, cities whose
//! config passes validation, segments with distinct end points.
//!
//! | strategy | yields |
//! |---|---|
//! | [`point_in`] | a point uniform in an axis-aligned box |
//! | [`building_in`] | a valid building inside a ground rectangle, below a height |
//! | [`buildings_in`] | several of them (they may overlap) |
//! | [`city_config`] | a valid generated-city config (seed, buildings per block, fill, heights) |
//! | [`city`] | the city of a [`city_config`] |
//! | [`segment_in`] | a segment with both ends in a box |
//! | [`segment_through_boundary`] | a building and a segment through its corner, edge or face, exact in f64 |
//! | [`star_ring`] | a simple polygon ring, star-shaped about a centre |
//! | [`prism_in`] | a valid prism about a centre, with or without a hole |
//! | [`exact_prism`] | a prism with integer vertices (with a hole or not), and the power-of-two scale of its coordinates |
//! | [`segment_through_prism`] | an [`exact_prism`] and a segment through one of its vertices, along one of its edges, or through its hole, exact in f64 |
//!
//! ```
//! use airis_geom::LineOfSight;
//! use airis_geom::strategies::{buildings_in, segment_in};
//! use airis_geom::Point3;
//! use proptest::prelude::*;
//! use proptest::test_runner::TestRunner;
//! // Property-test an accelerated query (here airis's own grid) against the brute
//! // force over every building, on random overlapping buildings and segments.
//! let (lo, hi) = (Point3::new(-10.0, -10.0, 0.0), Point3::new(110.0, 110.0, 90.0));
//! let strategy = (buildings_in(1..20, 0.0..100.0, 0.0..100.0, 80.0), segment_in(lo, hi));
//! TestRunner::default()
//!     .run(&strategy, |(buildings, (a, b))| {
//!         let los = LineOfSight::new(buildings);
//!         prop_assert_eq!(los.is_blocked(&a, &b), los.is_blocked_brute_force(&a, &b));
//!         Ok(())
//!     })
//!     .unwrap();
//! ```

use crate::{Building, City, CityConfig, Point2, Point3, Prism};
use proptest::prelude::*;
use std::ops::Range;

/// A point uniform in the box `[lo, hi]` (metres).
pub fn point_in(lo: Point3, hi: Point3) -> impl Strategy<Value = Point3> {
    (lo.x..=hi.x, lo.y..=hi.y, lo.z..=hi.z).prop_map(|(x, y, z)| Point3::new(x, y, z))
}

/// A valid building on the ground: its footprint inside `x` x `y` (metres, each side
/// at least 1% of the range), its roof between 1 m and `max_height_m`.
pub fn building_in(x: Range<f64>, y: Range<f64>, max_height_m: f64) -> impl Strategy<Value = Building> {
    let span = |r: Range<f64>| {
        let w = r.end - r.start;
        (0.0..0.99f64, 0.01..1.0f64).prop_map(move |(a, f)| {
            let lo = r.start + a * w;
            (lo, lo + (f * (r.end - lo)).max(0.01 * w))
        })
    };
    (span(x), span(y), 1.0..max_height_m.max(1.0 + 1e-9))
        .prop_map(|((x0, x1), (y0, y1), h)| Building { min: Point3::new(x0, y0, 0.0), max: Point3::new(x1, y1, h) })
}

/// `n` buildings of [`building_in`] (they may overlap, as a buildings file may).
pub fn buildings_in(
    n: Range<usize>,
    x: Range<f64>,
    y: Range<f64>,
    max_height_m: f64,
) -> impl Strategy<Value = Vec<Building>> {
    prop::collection::vec(building_in(x, y, max_height_m), n)
}

/// A valid generated-city config: the default street grid with any seed, 1 to 3
/// buildings per block, a fill of 0.2 to 1, and heights below the flight ceiling.
pub fn city_config() -> impl Strategy<Value = CityConfig> {
    let d = CityConfig::default();
    (any::<u64>(), 1usize..4, 0.2f64..=1.0, 1.0f64..d.z_max_m).prop_map(move |(seed, per_block, fill, top)| {
        CityConfig {
            seed,
            buildings_per_block: per_block,
            min_fill: fill,
            height_min_m: d.height_min_m.min(top),
            height_max_m: top,
            ..d.clone()
        }
    })
}

/// The city of a [`city_config`].
pub fn city() -> impl Strategy<Value = City> {
    city_config().prop_map(|c| City::generate(&c).expect("city_config yields valid configs"))
}

/// A segment with both ends in the box `[lo, hi]`, the ends distinct.
pub fn segment_in(lo: Point3, hi: Point3) -> impl Strategy<Value = (Point3, Point3)> {
    (point_in(lo, hi), point_in(lo, hi)).prop_filter("distinct end points", |(a, b)| a != b)
}

/// A building and a segment through a point of its boundary, built so that every
/// coordinate is exact in f64: the box's corners are integers in -5..=6 times a power
/// of two (1/8 to 16), the boundary point has each coordinate at the low face, the high
/// face or the middle (at least one at a face: a corner, an edge or a face), and the
/// ends lie 1 to 3 integer steps of a nonzero integer direction on either side. Such a
/// segment meets the closed box, so it is blocked (a touch counts, docs/model.md 1.2);
/// an answer of "clear" is a rounding error of the query.
pub fn segment_through_boundary() -> impl Strategy<Value = (Building, Point3, Point3)> {
    let scale = prop::sample::select(vec![1.0, 0.5, 0.25, 0.125, 2.0, 16.0]);
    let corners = prop::array::uniform6(-5i64..=5);
    let pick =
        prop::array::uniform3(0usize..3).prop_filter("a point on the boundary", |p| p.contains(&0) || p.contains(&1));
    let dir = prop::array::uniform3(-7i64..=7).prop_filter("a direction", |v| *v != [0, 0, 0]);
    (corners, pick, dir, 1i64..4, 1i64..4, scale).prop_map(|(c, pick, v, back, ahead, s)| {
        // Even extents (2 to 12) keep the middle an integer.
        let lo = [c[0].min(c[3]), c[1].min(c[4]), c[2].min(c[5])];
        let hi: [i64; 3] = std::array::from_fn(|ax| lo[ax] + 2 * ((c[ax] - c[ax + 3]).abs() / 2 + 1));
        let q: Vec<i64> = (0..3).map(|ax| [lo[ax], hi[ax], (lo[ax] + hi[ax]) / 2][pick[ax]]).collect();
        let p = |k: i64| {
            Point3::new((q[0] + k * v[0]) as f64 * s, (q[1] + k * v[1]) as f64 * s, (q[2] + k * v[2]) as f64 * s)
        };
        let f = |a: [i64; 3]| Point3::new(a[0] as f64 * s, a[1] as f64 * s, a[2] as f64 * s);
        (Building { min: f(lo), max: f(hi) }, p(-back), p(ahead))
    })
}

/// A simple ring of 3 to `n.end - 1` vertices (at least 3), star-shaped about
/// `centre`: vertex `k` of `m` lies at angle `2 pi (k + u_k) / m`, `u_k` in
/// [0.1, 0.9], at a radius in `r` (metres, `r.start > 0`). Every such ring is simple.
pub fn star_ring(centre: Point2, n: Range<usize>, r: Range<f64>) -> impl Strategy<Value = Vec<Point2>> {
    let n = n.start.max(3)..n.end.max(4);
    n.prop_flat_map(move |m| prop::collection::vec((0.1..0.9f64, r.clone()), m)).prop_map(move |v| {
        let m = v.len() as f64;
        v.iter()
            .enumerate()
            .map(|(k, &(u, rad))| {
                let a = std::f64::consts::TAU * (k as f64 + u) / m;
                Point2::new(centre.x + rad * a.cos(), centre.y + rad * a.sin())
            })
            .collect()
    })
}

/// A valid prism about `centre` (metres): an outer [`star_ring`] of 5 to 11 vertices
/// at radii in `[0.6, 1] r_m`, with a hole (a star ring at radii in `[0.05, 0.2] r_m`)
/// when `hole` is true; its base between 0 and a third of `max_height_m`, its roof
/// above that, up to `max_height_m`.
pub fn prism_in(centre: Point2, r_m: f64, max_height_m: f64, hole: bool) -> impl Strategy<Value = Prism> {
    let outer = star_ring(centre, 5..12, 0.6 * r_m..r_m);
    let holes = prop::collection::vec(star_ring(centre, 3..7, 0.05 * r_m..0.2 * r_m), usize::from(hole));
    (outer, holes, 0.0..1.0f64, 0.05..1.0f64).prop_filter_map("a valid prism", move |(o, h, b, t)| {
        let base = b * max_height_m / 3.0;
        Prism::new(o, h, base, base + t * (max_height_m - base)).ok()
    })
}

/// A prism whose vertices and heights are integers times a power-of-two `scale`
/// (1/8 to 16), so that every coordinate and difference is exact in f64: an outer
/// star ring about the origin at radii 6 to 12 (rounded to the integer grid),
/// with, half the time, a hole at radii 1 to 3. Yields the prism and its scale.
pub fn exact_prism() -> impl Strategy<Value = (Prism, f64)> {
    let scale = prop::sample::select(vec![1.0, 0.5, 0.25, 0.125, 2.0, 16.0]);
    let round = |v: Vec<Point2>| v.into_iter().map(|p| Point2::new(p.x.round(), p.y.round())).collect::<Vec<_>>();
    let o = Point2::origin();
    let outer = star_ring(o, 4..10, 6.0..12.0).prop_map(round);
    let hole = prop::option::of(star_ring(o, 3..6, 1.0..3.0).prop_map(round));
    (outer, hole, -2i64..3, 1i64..8, scale).prop_filter_map("a valid prism", |(o, h, base, up, s)| {
        let f = |v: Vec<Point2>| v.into_iter().map(|p| p * s).collect::<Vec<_>>();
        let prism = Prism::new(f(o), h.into_iter().map(f).collect(), base as f64 * s, (base + up) as f64 * s).ok()?;
        Some((prism, s))
    })
}

/// An [`exact_prism`] (and its scale) and a segment built on one of its features,
/// every coordinate exact in f64:
/// - through a vertex `v` of any ring, at a height on the base, on the roof or
///   between, along a random integer direction;
/// - along an edge's line (on its wall), the ends 1 to 3 edge lengths beyond the
///   edge's ends, at a constant height or climbing;
/// - through the origin, which lies in the hole when there is one.
///
/// Whether it is blocked is for an exact reference to decide: touches at a vertex
/// or along a wall are blocked (docs/model.md 1.2), a segment through a hole may be
/// clear.
pub fn segment_through_prism() -> impl Strategy<Value = (Prism, f64, Point3, Point3)> {
    let dir = prop::array::uniform3(-5i64..=5).prop_filter("a direction", |v| *v != [0, 0, 0]);
    (exact_prism(), 0usize..3, any::<prop::sample::Index>(), 0usize..3, dir, 1i64..4, 1i64..4).prop_map(
        |((prism, s), kind, pick, level, w, k1, k2)| {
            let rings: Vec<&[Point2]> =
                std::iter::once(prism.outer()).chain(prism.holes().iter().map(|h| &h[..])).collect();
            let verts: Vec<(usize, usize)> =
                rings.iter().enumerate().flat_map(|(r, ring)| (0..ring.len()).map(move |i| (r, i))).collect();
            let (r, i) = verts[pick.index(verts.len())];
            let ring = rings[r];
            let (v, u) = (ring[i], ring[(i + 1) % ring.len()]);
            let (b0, b1) = (prism.base_m() / s, prism.roof_m() / s);
            let z = [b0, b1, ((b0 + b1) / 2.0).floor()][level];
            let w = [w[0] as f64, w[1] as f64, w[2] as f64];
            let (k1, k2) = (k1 as f64, k2 as f64);
            let (a, b) = match kind {
                0 => {
                    let c = [v.x / s, v.y / s, z];
                    let at = |k: f64| Point3::new((c[0] + k * w[0]) * s, (c[1] + k * w[1]) * s, (c[2] + k * w[2]) * s);
                    (at(-k1), at(k2))
                }
                1 => {
                    let e = (u - v) / s;
                    let (p, q) = (v / s, u / s);
                    let climb = if w[2] > 0.0 { 1.0 } else { 0.0 };
                    (
                        Point3::new((p.x - k1 * e.x) * s, (p.y - k1 * e.y) * s, (z - k1 * climb) * s),
                        Point3::new((q.x + k2 * e.x) * s, (q.y + k2 * e.y) * s, (z + k2 * climb) * s),
                    )
                }
                _ => {
                    let at = |k: f64| Point3::new(k * w[0] * s, k * w[1] * s, (z + k * w[2]) * s);
                    (at(-k1), at(k2))
                }
            };
            (prism, s, a, b)
        },
    )
}
