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

use crate::{Building, City, CityConfig, Point3};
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
