//! Benchmark: the width at which burn's MLP update overtakes the native one on this
//! machine (the `burn` feature).
//!
//! One update of a ReLU MLP `in -> w -> w -> out` on a batch of `b` rows: forward,
//! the mean-squared-error gradient, backward (weight gradients) and Adam. The native
//! side is the engine every learner trains on ([`airis_rl::nn::DenseMlp`] and
//! [`airis_rl::optim::SliceAdam`]); burn's is the same network as a burn module on
//! the flex backend with autodiff and burn's Adam. Both run on one thread. The
//! median of `--reps` updates is printed for each width, and the first width at
//! which burn is faster.
//!
//! Run: `cargo run --release -p airis-rl --features burn --example burn_crossover --
//! [--widths 64,128,256,512,1024,2048] [--batch 256] [--reps 30]`

use airis_rl::nn::dense::{Activation, DenseCache, DenseMlp};
use airis_rl::nn::{ReluMlp, params};
use airis_rl::optim::SliceAdam;
use airis_rl::tensor::tensor2;
use burn::optim::{AdamConfig, GradientsParams};
use burn::tensor::Device;
use clap::Parser;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::time::Instant;

/// The crossover width of burn's MLP update against the native one.
#[derive(Debug, Parser)]
struct Args {
    /// Hidden widths to time (comma-separated).
    #[arg(long, value_delimiter = ',', default_value = "64,128,256,512,1024,2048")]
    widths: Vec<usize>,
    /// Rows per update.
    #[arg(long, default_value_t = 256)]
    batch: usize,
    /// Input width.
    #[arg(long, default_value_t = 32)]
    input: usize,
    /// Output width.
    #[arg(long, default_value_t = 8)]
    output: usize,
    /// Timed updates per width and side (after 3 untimed); the median is printed.
    #[arg(long, default_value_t = 30)]
    reps: usize,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Seconds per native update (median).
fn native(sizes: &[usize], x: &[f32], y: &[f32], reps: usize) -> f64 {
    let p = airis_rl::nn::init::mlp(&mut ChaCha8Rng::seed_from_u64(1), sizes, 1.0);
    let mut mlp = DenseMlp::new(sizes.to_vec(), p, Activation::Relu, false).expect("the draws fit");
    let (mut cache, mut grads, mut adam) = (DenseCache::default(), mlp.zero_grads(), SliceAdam::new(1e-8));
    let mut dout = vec![0.0f32; y.len()];
    let scale = 2.0 / y.len() as f32;
    let mut times = Vec::with_capacity(reps);
    for k in 0..reps + 3 {
        let t = Instant::now();
        mlp.forward(x, &mut cache);
        for ((d, o), t) in dout.iter_mut().zip(cache.output()).zip(y) {
            *d = scale * (o - t);
        }
        mlp.backward(&mut cache, &dout, Some(&mut grads), false);
        adam.step(1e-4, mlp.params_mut(), &grads);
        if k >= 3 {
            times.push(t.elapsed().as_secs_f64());
        }
    }
    median(times)
}

/// Seconds per burn update (median).
fn burn_side(sizes: &[usize], x: &[f32], y: &[f32], reps: usize) -> f64 {
    let d = Device::flex().autodiff();
    let (b, i, o) = (x.len() / sizes[0], sizes[0], sizes[sizes.len() - 1]);
    let mut m = ReluMlp::new(sizes, 1.0, &mut ChaCha8Rng::seed_from_u64(1), &d);
    let mut adam = AdamConfig::new().with_epsilon(1e-8).init();
    let mut times = Vec::with_capacity(reps);
    for k in 0..reps + 3 {
        let t = Instant::now();
        let loss = (m.forward(tensor2(x.to_vec(), b, i, &d)) - tensor2(y.to_vec(), b, o, &d)).square().mean();
        let g = GradientsParams::from_grads(loss.backward(), &m);
        m = adam.step(1e-4, m, g);
        // Wait for the result, as a training loop that reads it would.
        let _ = params::flatten(&m.layers[0]).map(|p| p.len());
        if k >= 3 {
            times.push(t.elapsed().as_secs_f64());
        }
    }
    median(times)
}

fn main() {
    let a = Args::parse();
    let x: Vec<f32> = (0..a.batch * a.input).map(|i| (i as f32 * 0.37).sin()).collect();
    let y: Vec<f32> = (0..a.batch * a.output).map(|i| (i as f32 * 0.21).cos()).collect();
    println!(
        "One update of a ReLU MLP {} -> w -> w -> {}, batch {}, one thread (median of {}):\n",
        a.input, a.output, a.batch, a.reps
    );
    println!("| width | native (ms) | burn flex (ms) | burn / native |\n|---|---|---|---|");
    let mut crossover = None;
    for &w in &a.widths {
        let sizes = [a.input, w, w, a.output];
        let (n, b) = (native(&sizes, &x, &y, a.reps), burn_side(&sizes, &x, &y, a.reps));
        println!("| {w} | {:.3} | {:.3} | {:.2} |", 1e3 * n, 1e3 * b, b / n);
        if b < n && crossover.is_none() {
            crossover = Some(w);
        }
    }
    match crossover {
        Some(w) => println!("\nburn's update is faster from width {w} on (of those timed)."),
        None => println!("\nburn's update is slower at every width timed."),
    }
}
