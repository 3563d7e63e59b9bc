//! Benches: the line-of-sight query against the number of buildings, and one
//! user-mobility step.

use airis_geom::{City, CityConfig, Point2, Point3};
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;

fn los(c: &mut Criterion) {
    let mut g = c.benchmark_group("los_query");
    // 72 buildings (the paper's city), 720 (20 per block in the same area) and
    // 7200 (a 10 x 10 tiling of the paper's city).
    let cities =
        [CityConfig::default(), CityConfig { buildings_per_block: 20, ..CityConfig::default() }, CityConfig::tiled(10)];
    for cfg in cities {
        let city = City::generate(&cfg).unwrap();
        let n = city.buildings().len();
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        // User-to-UAV links: a ground point on a road and a UAV within 300 m, 80-120 m up.
        let (w, h) = (cfg.size_x_m, cfg.size_y_m);
        let segs: Vec<(Point3, Point3)> = (0..1024)
            .map(|_| {
                let x = rng.random_range(0.0..w);
                let y = rng.random_range(0.0..h);
                let a = Point3::new(x, y, 0.0);
                let b = Point3::new(
                    (x + rng.random_range(-300.0..300.0)).clamp(0.0, w),
                    (y + rng.random_range(-300.0..300.0)).clamp(0.0, h),
                    rng.random_range(80.0..120.0),
                );
                (a, b)
            })
            .collect();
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

criterion_group!(benches, los, mobility);
criterion_main!(benches);
