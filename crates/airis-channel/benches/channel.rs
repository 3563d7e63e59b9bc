//! Benches: link update (with and without a fresh NLoS draw), geometric phase
//! control, cascaded gain and rate, against M from 16 to 1024; and the phase control
//! on the IRS as built (2 bits, practical amplitude, CSI error; with and without the
//! amplitude-aware optimiser) at M = 100.

use airis_channel::{ChannelConfig, ChannelModel, Fading, IrsHardware, PhaseControl, Reflection};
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
    built(c);
}

/// The geometric control on built hardware, M = 100: each stage of `set_phases`.
fn built(c: &mut Criterion) {
    let (su, irs, user) =
        (Point3::new(-200.0, 0.0, 25.0), Point3::new(305.0, 205.0, 100.0), Point3::new(300.0, 190.0, 0.0));
    let mut grp = c.benchmark_group("irs_hardware");
    let practical = Reflection::practical();
    let cases = [
        ("ideal", IrsHardware::default()),
        ("2_bits", IrsHardware { bits: 2, ..Default::default() }),
        ("practical", IrsHardware { reflection: practical, ..Default::default() }),
        ("csi_0.5", IrsHardware { csi_error_variance: 0.5, ..Default::default() }),
        (
            "practical_aware_2_bits",
            IrsHardware { bits: 2, reflection: practical, amplitude_aware: true, ..Default::default() },
        ),
        ("practical_aware", IrsHardware { reflection: practical, amplitude_aware: true, ..Default::default() }),
    ];
    for (name, hw) in cases {
        let model = ChannelModel::new(ChannelConfig { irs: hw, ..Default::default() }).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let mut csi = ChaCha8Rng::seed_from_u64(1);
        let (mut g, mut h) = (model.link(), model.link());
        model.update_link(&mut g, &irs, &su, true, &mut rng);
        model.update_link(&mut h, &irs, &user, true, &mut rng);
        let mut th = model.phases();
        grp.bench_function(name, |b| {
            b.iter(|| {
                model.set_phases(&mut th, PhaseControl::Geometric, black_box(&g), &h, &mut rng, &mut csi);
                black_box(model.rate_bps(&g, &th, &h))
            })
        });
    }
    grp.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
