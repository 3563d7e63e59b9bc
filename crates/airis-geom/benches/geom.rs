//! Benches: the line-of-sight query against the number of buildings, on the
//! Helsinki district's prisms against their bounding boxes, and one user-mobility
//! step on the grid and on the district's streets.

use airis_geom::{City, CityConfig, Point2, Point3};
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;

/// 1024 user-to-UAV links over a `w x h` area (metres): a ground point and a UAV
/// within 300 m of it, 80-120 m up.
fn links(w: f64, h: f64, seed: u64) -> Vec<(Point3, Point3)> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..1024)
        .map(|_| {
            let (x, y) = (rng.random_range(0.0..w), rng.random_range(0.0..h));
            let b = Point3::new(
                (x + rng.random_range(-300.0..300.0)).clamp(0.0, w),
                (y + rng.random_range(-300.0..300.0)).clamp(0.0, h),
                rng.random_range(80.0..120.0),
            );
            (Point3::new(x, y, 0.0), b)
        })
        .collect()
}

fn los(c: &mut Criterion) {
    let mut g = c.benchmark_group("los_query");
    // 72 buildings (the paper's city), 720 (20 per block in the same area) and
    // 7200 (a 10 x 10 tiling of the paper's city).
    let cities =
        [CityConfig::default(), CityConfig { buildings_per_block: 20, ..CityConfig::default() }, CityConfig::tiled(10)];
    for cfg in cities {
        let city = City::generate(&cfg).unwrap();
        let n = city.buildings().len();
        let segs = links(cfg.size_x_m, cfg.size_y_m, 0);
        let mut i = 0;
        g.bench_with_input(BenchmarkId::new("grid", n), &n, |bch, _| {
            bch.iter(|| {
                i = (i + 1) & 1023;
                let (a, b) = &segs[i];
                black_box(city.los().is_blocked(black_box(a), black_box(b)))
            })
        });
        g.bench_with_input(BenchmarkId::new("brute_force", n), &n, |bch, _| {
            bch.iter(|| {
                i = (i + 1) & 1023;
                let (a, b) = &segs[i];
                black_box(city.los().is_blocked_brute_force(black_box(a), black_box(b)))
            })
        });
    }
    g.finish();
}

fn mobility(c: &mut Criterion) {
    let city = City::generate(&CityConfig::default()).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let mut w = city.roads().spawn(Point2::new(305.0, 205.0), &mut rng).unwrap();
    c.bench_function("user_mobility_step_2m", |b| {
        b.iter(|| {
            city.roads().advance(&mut w, black_box(2.0), &mut rng);
            black_box(w.position)
        })
    });
}

/// The Helsinki scenario's district (data/osm/, configs/scenarios/helsinki.toml's box).
fn helsinki() -> airis_geom::osm::District {
    let file = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/osm/helsinki.osm.pbf");
    let mut c = airis_geom::osm::OsmConfig::new(file, [24.937, 60.1675, 24.951, 60.1745]);
    c.default_height_m = 12.0;
    airis_geom::osm::District::load(&c).unwrap()
}

fn district(c: &mut Criterion) {
    let d = helsinki();
    let (w, h) = (d.size_m[0], d.size_m[1]);
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let segs = links(w, h, 0);
    let n = d.prisms.len();
    let bounds = airis_geom::LineOfSight::new(d.prisms.iter().map(|p| *p.bounds()).collect());
    let prisms = airis_geom::LineOfSight::with_prisms(vec![], d.prisms.clone());
    let mut g = c.benchmark_group("los_query_helsinki");
    for (name, los) in [("prisms", &prisms), ("bounding_boxes", &bounds)] {
        let mut i = 0;
        g.bench_with_input(BenchmarkId::new(name, n), &n, |bch, _| {
            bch.iter(|| {
                i = (i + 1) & 1023;
                let (a, b) = &segs[i];
                black_box(los.is_blocked(black_box(a), black_box(b)))
            })
        });
    }
    g.finish();
    let config = CityConfig {
        source: airis_geom::CitySource::Osm,
        osm: Some(airis_geom::osm::OsmConfig::new(
            concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/osm/helsinki.osm.pbf"),
            [24.937, 60.1675, 24.951, 60.1745],
        )),
        size_x_m: w,
        size_y_m: h,
        ..CityConfig::default()
    };
    let city = City::generate(&config).unwrap();
    let g = city.roads().graph().unwrap();
    let start = g.junction_near(&Point2::new(0.5 * w, 0.5 * h)).unwrap();
    let mut walker = city.roads().spawn(start, &mut rng).unwrap();
    c.bench_function("user_mobility_step_2m_helsinki", |b| {
        b.iter(|| {
            city.roads().advance(&mut walker, black_box(2.0), &mut rng);
            black_box(walker.position)
        })
    });
}

criterion_group!(benches, los, mobility, district);
criterion_main!(benches);
