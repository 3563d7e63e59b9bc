//! Benches: link update (with and without a fresh NLoS draw), geometric phase
//! control, cascaded gain and rate, against M from 16 to 1024.

use airis_channel::{ChannelConfig, ChannelModel, Fading};
use airis_geom::Point3;
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let su = Point3::new(-200.0, 0.0, 25.0);
    let irs = Point3::new(305.0, 205.0, 100.0);
    let user = Point3::new(305.0, 205.0, 0.0);
    let mut grp = c.benchmark_group("channel");
    for side in [4usize, 8, 10, 16, 32] {
        let m = side * side;
        for fading in [Fading::LosOnly, Fading::default()] {
            let model =
                ChannelModel::new(ChannelConfig { rows: side, cols: side, fading, ..Default::default() }).unwrap();
            let mut rng = ChaCha8Rng::seed_from_u64(0);
            let (mut g, mut h) = (model.link(), model.link());
            let mut th = model.phases();
            let tag = if fading != Fading::LosOnly { "rician" } else { "los_only" };
            // Full slot: both links (NLoS drawn when Rician), geometric control, rate.
            grp.bench_with_input(BenchmarkId::new(format!("slot_{tag}"), m), &m, |b, _| {
                b.iter(|| {
                    model.update_link(&mut g, black_box(&irs), &su, true, &mut rng);
                    model.update_link(&mut h, black_box(&irs), &user, true, &mut rng);
                    th.set_geometric(&g, &h, side);
                    black_box(model.rate_bps(&g, &th, &h))
                })
            });
        }
        let model = ChannelModel::new(ChannelConfig {
            rows: side,
            cols: side,
            fading: Fading::default(),
            ..Default::default()
        })
        .unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let (mut g, mut h) = (model.link(), model.link());
        model.update_link(&mut g, &irs, &su, true, &mut rng);
        model.update_link(&mut h, &irs, &user, true, &mut rng);
        let mut th = model.phases();
        th.set_geometric(&g, &h, side);
        grp.bench_with_input(BenchmarkId::new("cascaded_gain_and_rate", m), &m, |b, _| {
            b.iter(|| black_box(model.rate_bps(black_box(&g), &th, &h)))
        });
    }
    grp.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
