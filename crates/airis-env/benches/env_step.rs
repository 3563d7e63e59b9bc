//! Bench: one UavIrsEnv step for 1, 3 and 5 users and M in {16, 100, 400}, with
//! Rician fading and geometric phase control; and one Pendulum step.

use airis_env::{Env, Pendulum, UavIrsConfig, UavIrsEnv};
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("uav_irs_step");
    for users in [1usize, 3, 5] {
        for side in [4usize, 10, 20] {
            let mut cfg = UavIrsConfig::multi_user(users).unwrap();
            cfg.channel.rows = side;
            cfg.channel.cols = side;
            let mut env = UavIrsEnv::new(cfg).unwrap();
            env.reset(Some(0));
            let mut rng = ChaCha8Rng::seed_from_u64(1);
            // A fixed bank of random actions, cycled, so the bench does not time the sampler.
            let actions: Vec<Vec<f64>> = (0..1024).map(|_| env.action_space().sample(&mut rng)).collect();
            let mut i = 0;
            g.bench_with_input(BenchmarkId::new(format!("users{users}"), side * side), &side, |b, _| {
                b.iter(|| {
                    i = (i + 1) & 1023;
                    let s = env.step(black_box(&actions[i])).unwrap();
                    let (r, done) = (s.reward, s.truncated);
                    if done {
                        env.reset(None);
                    }
                    black_box(r)
                })
            });
        }
    }
    g.finish();
    let mut p = Pendulum::new();
    p.reset(Some(0));
    c.bench_function("pendulum_step", |b| {
        b.iter(|| {
            let s = p.step(black_box(&[0.5])).unwrap();
            let done = s.truncated;
            if done {
                p.reset(None);
            }
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
