//! Benchmark: how fast a DDPG update at the paper's sizes can be without a tensor
//! framework. It is a measurement, not a learner: one critic step and one actor step
//! of DDPG on the single-user learned-phase task (observation 5, action 103, 64 x 64
//! ReLU networks, batch 64) on [`airis_rl::nn::DenseMlp`] (hand-written forward and
//! backward, the products on gemm, the kernels burn-flex calls), with `tanh` once per
//! action entry, [`airis_rl::optim::SliceAdam`] and Polyak in one pass per parameter,
//! and buffers reused between updates. It prints the median time per update, to set
//! beside the matmul floor of `offpolicy_floor` and burn's step of
//! `offpolicy_step_cost`.
//!
//! Run: `cargo run --release -p airis-rl --example fused_ddpg_update -- [--reps 3000]`

use airis_rl::nn::{DenseCache, DenseMlp, ReluMlp};
use airis_rl::optim::{SliceAdam, polyak_slices};
use burn::tensor::Device;
use clap::Parser;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::time::Instant;

#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// The hand-written DDPG update's time.
#[derive(Debug, Parser)]
struct Args {
    /// Timed updates; the median of blocks of 100 is printed.
    #[arg(long, default_value_t = 3000)]
    reps: usize,
}

/// `tanh(x) = 1 - 2 / (exp(2x) + 1)` on `[-15, 15]`, as `airis_rl::nn::activation`
/// (glibc's `tanhf` tripled the update's time).
fn tanh(x: f32) -> f32 {
    1.0 - 2.0 / ((2.0 * x.clamp(-15.0, 15.0)).exp() + 1.0)
}

/// A network with its cache, gradients and optimiser.
struct Net {
    mlp: DenseMlp,
    cache: DenseCache,
    grads: Vec<Vec<f32>>,
    adam: SliceAdam,
}

impl Net {
    fn new(sizes: &[usize], rng: &mut ChaCha8Rng) -> Self {
        let mlp = DenseMlp::from_relu_mlp(&ReluMlp::new(sizes, 1.0, rng, &Device::flex()));
        let grads = mlp.zero_grads();
        Self { mlp, cache: DenseCache::default(), grads, adam: SliceAdam::new(1e-8) }
    }
}

/// Writes the critic input rows `[o, tanh(mu)]` into `x` and `tanh(mu)` into `act`.
fn critic_input(x: &mut [f32], o: &[f32], mu: &[f32], act: &mut [f32], od: usize, ad: usize) {
    let rows = x.chunks_exact_mut(od + ad).zip(o.chunks_exact(od));
    for ((row, oi), (mi, ai)) in rows.zip(mu.chunks_exact(ad).zip(act.chunks_exact_mut(ad))) {
        row[..od].copy_from_slice(oi);
        for ((xv, m), a) in row[od..].iter_mut().zip(mi).zip(ai.iter_mut()) {
            *a = tanh(*m);
            *xv = *a;
        }
    }
}

/// The inputs of one update, `B` rows each.
struct Batch<'a> {
    o: &'a [f32],
    a: &'a [f32],
    r: &'a [f32],
    o2: &'a [f32],
    d: &'a [f32],
}

struct Ddpg {
    actor: Net,
    actor_t: Net,
    critic: Net,
    critic_t: Net,
    x: Vec<f32>,
    act: Vec<f32>,
    dq: Vec<f32>,
    dmu: Vec<f32>,
}

impl Ddpg {
    /// One DDPG update on a batch.
    fn update(&mut self, b: &Batch, od: usize, ad: usize) {
        let bsz = b.r.len();
        let gamma = 0.99f32;
        // Target: y = r + gamma (1 - d) Q'(o2, tanh(mu'(o2))).
        self.actor_t.mlp.forward(b.o2, &mut self.actor_t.cache);
        critic_input(&mut self.x, b.o2, self.actor_t.cache.output(), &mut self.act, od, ad);
        self.critic_t.mlp.forward(&self.x, &mut self.critic_t.cache);
        // Critic: mean (Q(o, a) - y)^2.
        for ((row, oi), ai) in self.x.chunks_exact_mut(od + ad).zip(b.o.chunks_exact(od)).zip(b.a.chunks_exact(ad)) {
            row[..od].copy_from_slice(oi);
            row[od..].copy_from_slice(ai);
        }
        let c = &mut self.critic;
        c.mlp.forward(&self.x, &mut c.cache);
        let (q2, q) = (self.critic_t.cache.output(), c.cache.output());
        for ((((dq, q), q2), r), d) in self.dq.iter_mut().zip(q).zip(q2).zip(b.r).zip(b.d) {
            *dq = 2.0 * (q - (r + gamma * (1.0 - d) * q2)) / bsz as f32;
        }
        c.mlp.backward(&mut c.cache, &self.dq, Some(&mut c.grads), false);
        c.adam.step(3e-4, c.mlp.params_mut(), &c.grads);
        // Actor: -mean Q(o, tanh(mu(o))) through the updated critic.
        let a = &mut self.actor;
        a.mlp.forward(b.o, &mut a.cache);
        critic_input(&mut self.x, b.o, a.cache.output(), &mut self.act, od, ad);
        c.mlp.forward(&self.x, &mut c.cache);
        self.dq.fill(-1.0 / bsz as f32);
        c.mlp.backward(&mut c.cache, &self.dq, None, true);
        let dx = c.cache.input_grad().chunks_exact(od + ad);
        for ((dm, t), row) in self.dmu.chunks_exact_mut(ad).zip(self.act.chunks_exact(ad)).zip(dx) {
            for ((dm, t), g) in dm.iter_mut().zip(t).zip(&row[od..]) {
                *dm = g * (1.0 - t * t);
            }
        }
        a.mlp.backward(&mut a.cache, &self.dmu, Some(&mut a.grads), false);
        a.adam.step(3e-4, a.mlp.params_mut(), &a.grads);
        polyak_slices(self.actor_t.mlp.params_mut(), self.actor.mlp.params(), 0.005);
        polyak_slices(self.critic_t.mlp.params_mut(), self.critic.mlp.params(), 0.005);
    }
}

fn main() {
    let args = Args::parse();
    let (bsz, od, ad, h) = (64, 5, 103, 64);
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut ddpg = Ddpg {
        actor: Net::new(&[od, h, h, ad], &mut rng),
        actor_t: Net::new(&[od, h, h, ad], &mut rng),
        critic: Net::new(&[od + ad, h, h, 1], &mut rng),
        critic_t: Net::new(&[od + ad, h, h, 1], &mut rng),
        x: vec![0.0; bsz * (od + ad)],
        act: vec![0.0; bsz * ad],
        dq: vec![0.0; bsz],
        dmu: vec![0.0; bsz * ad],
    };
    let mut draw = |n: usize| (0..n).map(|_| rng.random_range(-1.0f32..1.0)).collect::<Vec<f32>>();
    let (o, a, r, o2) = (draw(bsz * od), draw(bsz * ad), draw(bsz), draw(bsz * od));
    let d = vec![0.0; bsz];
    let batch = Batch { o: &o, a: &a, r: &r, o2: &o2, d: &d };
    let mut blocks = Vec::new();
    for _ in 0..(args.reps / 100).max(1) {
        let t0 = Instant::now();
        for _ in 0..100 {
            ddpg.update(&batch, od, ad);
        }
        blocks.push(t0.elapsed().as_secs_f64() * 1e3 / 100.0);
    }
    blocks.sort_by(f64::total_cmp);
    let n = blocks.len();
    println!(
        "hand-written DDPG update, 64 x 64, batch 64, action 103: {:.3} ms (median of {n} blocks of 100; {:.3} to {:.3})",
        blocks[n / 2],
        blocks[0],
        blocks[n - 1]
    );
}
