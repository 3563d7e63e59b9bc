//! Benchmark: the matmul floor of one off-policy update at the paper's sizes. It
//! times, on the default flex backend without autodiff, only the matrix products an
//! update of SAC, TD3 or DDPG must compute (forward and backward, weight and input
//! gradients where they are needed), for the single-user learned-phase task
//! (observation 5, action 103, so the critics take 108 inputs and SAC's actor gives
//! 206 outputs), 64 x 64 networks and batch 64. No implementation on this backend can
//! update in less time; `offpolicy_step_cost` gives the time an update takes.
//!
//! Run: `cargo run --release -p airis-rl --example offpolicy_floor -- [--reps 2000]`

use burn::tensor::{Device, Distribution, Tensor};
use clap::Parser;
use std::time::Instant;

/// The matmul floor of one update.
#[derive(Debug, Parser)]
struct Args {
    /// Timed repetitions of each algorithm's products; the median is printed.
    #[arg(long, default_value_t = 2000)]
    reps: usize,
}

/// `(m, k, n)` of `[m, k] x [k, n]`.
type Shape = (usize, usize, usize);

/// A network's forward products: `b` rows through `sizes`.
fn forward(b: usize, sizes: &[usize]) -> Vec<Shape> {
    sizes.windows(2).map(|w| (b, w[0], w[1])).collect()
}

/// Backward products: weight gradients `[in, b] x [b, out]` (if `weights`) and input
/// gradients `[b, out] x [out, in]` (all layers but the first unless `input`).
fn backward(b: usize, sizes: &[usize], weights: bool, input: bool) -> Vec<Shape> {
    let mut v = Vec::new();
    for (i, w) in sizes.windows(2).enumerate() {
        if weights {
            v.push((w[0], b, w[1]));
        }
        if i > 0 || input {
            v.push((b, w[1], w[0]));
        }
    }
    v
}

fn products(algo: &str) -> Vec<Shape> {
    let (b, o, a, h) = (64, 5, 103, 64);
    let critic = [o + a, h, h, 1];
    let actor_out = if algo == "sac" { 2 * a } else { a };
    let actor = [o, h, h, actor_out];
    let critics = if algo == "ddpg" { 1 } else { 2 };
    let mut v = Vec::new();
    // Target: the next action (actor or target actor) and the target critics.
    v.extend(forward(b, &actor));
    for _ in 0..critics {
        v.extend(forward(b, &critic));
        // Critic step: forward and weight gradients.
        v.extend(forward(b, &critic));
        v.extend(backward(b, &critic, true, false));
    }
    // Actor step (TD3: every second update, so half of it per update): the actor
    // forward, the critics (SAC both, else Q1) forward and input gradients, and the
    // actor's backward.
    let mut actor_step = forward(b, &actor);
    for _ in 0..(if algo == "sac" { 2 } else { 1 }) {
        actor_step.extend(forward(b, &critic));
        actor_step.extend(backward(b, &critic, false, true));
    }
    actor_step.extend(backward(b, &actor, true, false));
    let n = actor_step.len();
    v.extend(if algo == "td3" { actor_step.into_iter().take(n / 2).collect() } else { actor_step });
    v
}

fn time_products(shapes: &[Shape], reps: usize, dev: &Device) -> (f64, f64) {
    let pairs: Vec<(Tensor<2>, Tensor<2>)> = shapes
        .iter()
        .map(|&(m, k, n)| {
            (
                Tensor::random([m, k], Distribution::Normal(0.0, 1.0), dev),
                Tensor::random([k, n], Distribution::Normal(0.0, 1.0), dev),
            )
        })
        .collect();
    let macs: usize = shapes.iter().map(|(m, k, n)| m * k * n).sum();
    let mut times = Vec::with_capacity(reps);
    for _ in 0..reps {
        let t0 = Instant::now();
        for (x, y) in &pairs {
            let z = x.clone().matmul(y.clone());
            std::hint::black_box(z.into_data());
        }
        times.push(t0.elapsed().as_secs_f64() * 1e3);
    }
    times.sort_by(f64::total_cmp);
    (times[times.len() / 2], macs as f64)
}

fn main() {
    let args = Args::parse();
    let dev = Device::flex();
    println!(
        "| algorithm | products per update | multiply-adds | matmul floor, ms per update (median of {}) | GFLOP/s |",
        args.reps
    );
    println!("|---|---|---|---|---|");
    for algo in ["sac", "td3", "ddpg"] {
        let shapes = products(algo);
        let (ms, macs) = time_products(&shapes, args.reps, &dev);
        println!("| {algo} | {} | {:.2}M | {ms:.3} | {:.1} |", shapes.len(), macs / 1e6, 2.0 * macs / (ms * 1e6));
    }
}
