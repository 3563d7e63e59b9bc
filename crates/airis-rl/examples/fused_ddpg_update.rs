//! Benchmark: how fast a DDPG update at the paper's sizes can be when written by hand,
//! without a tensor framework. It is a measurement, not a learner: one critic step
//! and one actor step of DDPG on the single-user learned-phase task (observation 5,
//! action 103, 64 x 64 ReLU networks, batch 64) with the matrix products on gemm
//! (the kernels burn-flex calls, the default features), every elementwise pass fused
//! into the loops around them, Adam and Polyak in one pass per parameter, and buffers
//! reused between updates. It prints the median time per update next to the matmul
//! floor of `offpolicy_floor` and the burn update of `offpolicy_step_cost`.
//!
//! Run: `cargo run --release -p airis-rl --example fused_ddpg_update -- [--reps 3000]`

#![allow(unsafe_code)]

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

/// `c (+)= a' b'` for row-major `a` `[m, k]` (or its transpose stored `[k, m]`) and
/// `b` `[k, n]` (or `[n, k]`), `c` `[m, n]`.
#[allow(clippy::too_many_arguments)]
fn matmul(m: usize, k: usize, n: usize, a: &[f32], at: bool, b: &[f32], bt: bool, c: &mut [f32], acc: bool) {
    assert!(a.len() >= m * k && b.len() >= k * n && c.len() >= m * n);
    let (a_rs, a_cs) = if at { (1, m as isize) } else { (k as isize, 1) };
    let (b_rs, b_cs) = if bt { (1, k as isize) } else { (n as isize, 1) };
    // SAFETY: the lengths are checked above and the strides address only elements
    // inside them; `c` does not alias `a` or `b` (distinct borrows).
    unsafe {
        gemm::gemm(
            m,
            n,
            k,
            c.as_mut_ptr(),
            1,
            n as isize,
            acc,
            a.as_ptr(),
            a_cs,
            a_rs,
            b.as_ptr(),
            b_cs,
            b_rs,
            if acc { 1.0 } else { 0.0 },
            1.0,
            false,
            false,
            false,
            gemm::Parallelism::None,
        );
    }
}

/// A ReLU MLP with its Adam moments, gradients and activation buffers.
struct Mlp {
    sizes: Vec<usize>,
    w: Vec<Vec<f32>>,
    b: Vec<Vec<f32>>,
    gw: Vec<Vec<f32>>,
    gb: Vec<Vec<f32>>,
    m: Vec<Vec<f32>>,
    v: Vec<Vec<f32>>,
    acts: Vec<Vec<f32>>,
    delta: Vec<Vec<f32>>,
    t: i32,
}

impl Mlp {
    fn new(sizes: &[usize], batch: usize, rng: &mut ChaCha8Rng) -> Self {
        let layers = sizes.len() - 1;
        let mut w = Vec::new();
        let mut b = Vec::new();
        for l in 0..layers {
            let bound = 1.0 / (sizes[l] as f32).sqrt();
            w.push((0..sizes[l] * sizes[l + 1]).map(|_| rng.random_range(-bound..bound)).collect());
            b.push((0..sizes[l + 1]).map(|_| rng.random_range(-bound..bound)).collect());
        }
        let zeros = |v: &Vec<Vec<f32>>| v.iter().map(|x| vec![0.0; x.len()]).collect::<Vec<_>>();
        let (gw, gb) = (zeros(&w), zeros(&b));
        let mut m = zeros(&w);
        m.extend(zeros(&b));
        let v = m.clone();
        let acts = sizes.iter().map(|s| vec![0.0; s * batch]).collect();
        let delta = sizes.iter().map(|s| vec![0.0; s * batch]).collect();
        Self { sizes: sizes.to_vec(), w, b, gw, gb, m, v, acts, delta, t: 0 }
    }

    /// Forward of `bsz` rows of `acts[0]`; ReLU after every layer but the last.
    fn forward(&mut self, bsz: usize) {
        let n = self.sizes.len() - 1;
        for l in 0..n {
            let (i, o) = (self.sizes[l], self.sizes[l + 1]);
            let (lo, hi) = self.acts.split_at_mut(l + 1);
            let y = &mut hi[0];
            for r in 0..bsz {
                y[r * o..(r + 1) * o].copy_from_slice(&self.b[l]);
            }
            matmul(bsz, i, o, &lo[l], false, &self.w[l], false, y, true);
            if l + 1 < n {
                y.iter_mut().for_each(|v| *v = v.max(0.0));
            }
        }
    }

    /// Backward from `delta[last]` (dL/d output); weight gradients if `weights`, and
    /// `delta[0]` (dL/d input) if `input`.
    fn backward(&mut self, bsz: usize, weights: bool, input: bool) {
        let n = self.sizes.len() - 1;
        for l in (0..n).rev() {
            let (i, o) = (self.sizes[l], self.sizes[l + 1]);
            if weights {
                matmul(i, bsz, o, &self.acts[l], true, &self.delta[l + 1], false, &mut self.gw[l], false);
                let gb = &mut self.gb[l];
                gb.fill(0.0);
                for r in 0..bsz {
                    gb.iter_mut().zip(&self.delta[l + 1][r * o..(r + 1) * o]).for_each(|(g, d)| *g += d);
                }
            }
            if l > 0 || input {
                let (lo, hi) = self.delta.split_at_mut(l + 1);
                matmul(bsz, o, i, &hi[0], false, &self.w[l], true, &mut lo[l], false);
                if l > 0 {
                    // Through the ReLU of layer l's input.
                    lo[l].iter_mut().zip(&self.acts[l]).for_each(|(d, a)| {
                        if *a <= 0.0 {
                            *d = 0.0
                        }
                    });
                }
            }
        }
    }

    fn adam(&mut self, lr: f32) {
        self.t += 1;
        let (b1, b2, eps) = (0.9f32, 0.999f32, 1e-8f32);
        let s = (1.0 - b2.powi(self.t)).sqrt();
        let step = lr * s / (1.0 - b1.powi(self.t));
        let params = self.w.iter_mut().chain(self.b.iter_mut());
        let grads = self.gw.iter().chain(self.gb.iter());
        for (((p, g), m), v) in params.zip(grads).zip(self.m.iter_mut()).zip(self.v.iter_mut()) {
            for (((p, g), m), v) in p.iter_mut().zip(g).zip(m.iter_mut()).zip(v.iter_mut()) {
                // Moments below 1e-30 flushed to 0, as airis_rl::optim::FusedAdam
                // (subnormal arithmetic).
                let (mm, vv) = (b1 * *m + (1.0 - b1) * g, b2 * *v + (1.0 - b2) * g * g);
                *m = if mm.abs() < 1e-30 { 0.0 } else { mm };
                *v = if vv < 1e-30 { 0.0 } else { vv };
                *p -= step * *m / (v.sqrt() + eps * s);
            }
        }
    }

    fn polyak_from(&mut self, online: &Mlp, tau: f32) {
        for (t, o) in self.w.iter_mut().chain(self.b.iter_mut()).zip(online.w.iter().chain(online.b.iter())) {
            t.iter_mut().zip(o).for_each(|(t, o)| *t = tau * o + (1.0 - tau) * *t);
        }
    }
}

/// `tanh(x) = 1 - 2 / (exp(2x) + 1)` on `[-15, 15]`, as `airis_rl::nn::activation`
/// (glibc's `tanhf` is several times slower).
fn tanh(x: f32) -> f32 {
    1.0 - 2.0 / ((2.0 * x.clamp(-15.0, 15.0)).exp() + 1.0)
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
    actor: Mlp,
    actor_t: Mlp,
    critic: Mlp,
    critic_t: Mlp,
    y: Vec<f32>,
    act: Vec<f32>,
}

/// Writes the critic input rows `[o, tanh(mu)]` into `x` and `tanh(mu)` into `act`.
fn critic_input(x: &mut [f32], o: &[f32], mu: &[f32], act: &mut [f32], od: usize, ad: usize) {
    let w = od + ad;
    for ((row, oi), (mi, ai)) in
        x.chunks_exact_mut(w).zip(o.chunks_exact(od)).zip(mu.chunks_exact(ad).zip(act.chunks_exact_mut(ad)))
    {
        row[..od].copy_from_slice(oi);
        for ((xv, m), a) in row[od..].iter_mut().zip(mi).zip(ai.iter_mut()) {
            *a = tanh(*m);
            *xv = *a;
        }
    }
}

impl Ddpg {
    /// One DDPG update on a batch `(o, a, r, o2, d)`.
    fn update(&mut self, batch: &Batch, od: usize, ad: usize) {
        let Batch { o, a, r, o2, d } = *batch;
        let bsz = r.len();
        let gamma = 0.99f32;
        // Target: y = r + gamma (1 - d) Q'(o2, tanh(mu'(o2))).
        self.actor_t.acts[0][..bsz * od].copy_from_slice(o2);
        self.actor_t.forward(bsz);
        let mu = self.actor_t.acts.last().map_or(&[][..], |v| &v[..]);
        critic_input(&mut self.critic_t.acts[0], o2, mu, &mut self.act, od, ad);
        self.critic_t.forward(bsz);
        let q2 = self.critic_t.acts.last().map_or(&[][..], |v| &v[..]);
        for i in 0..bsz {
            self.y[i] = r[i] + gamma * (1.0 - d[i]) * q2[i];
        }
        // Critic: mean (Q(o, a) - y)^2.
        let x = &mut self.critic.acts[0];
        for i in 0..bsz {
            x[i * (od + ad)..i * (od + ad) + od].copy_from_slice(&o[i * od..(i + 1) * od]);
            x[i * (od + ad) + od..(i + 1) * (od + ad)].copy_from_slice(&a[i * ad..(i + 1) * ad]);
        }
        self.critic.forward(bsz);
        let last = self.critic.delta.len() - 1;
        let q = &self.critic.acts[last];
        for ((dl, q), y) in self.critic.delta[last][..bsz].iter_mut().zip(q).zip(&self.y) {
            *dl = 2.0 * (q - y) / bsz as f32;
        }
        self.critic.backward(bsz, true, false);
        self.critic.adam(3e-4);
        // Actor: -mean Q(o, tanh(mu(o))) through the updated critic.
        self.actor.acts[0][..bsz * od].copy_from_slice(o);
        self.actor.forward(bsz);
        let mu = self.actor.acts.last().map_or(&[][..], |v| &v[..]);
        critic_input(&mut self.critic.acts[0], o, mu, &mut self.act, od, ad);
        self.critic.forward(bsz);
        self.critic.delta[last][..bsz].fill(-1.0 / bsz as f32);
        self.critic.backward(bsz, false, true);
        let la = self.actor.delta.len() - 1;
        for i in 0..bsz {
            for j in 0..ad {
                let t = self.act[i * ad + j];
                self.actor.delta[la][i * ad + j] = self.critic.delta[0][i * (od + ad) + od + j] * (1.0 - t * t);
            }
        }
        self.actor.backward(bsz, true, false);
        self.actor.adam(3e-4);
        self.actor_t.polyak_from(&self.actor, 0.005);
        self.critic_t.polyak_from(&self.critic, 0.005);
    }
}

fn main() {
    let args = Args::parse();
    let (bsz, od, ad, h) = (64, 5, 103, 64);
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut ddpg = Ddpg {
        actor: Mlp::new(&[od, h, h, ad], bsz, &mut rng),
        actor_t: Mlp::new(&[od, h, h, ad], bsz, &mut rng),
        critic: Mlp::new(&[od + ad, h, h, 1], bsz, &mut rng),
        critic_t: Mlp::new(&[od + ad, h, h, 1], bsz, &mut rng),
        y: vec![0.0; bsz],
        act: vec![0.0; bsz * ad],
    };
    let mut draw = |n: usize| (0..n).map(|_| rng.random_range(-1.0f32..1.0)).collect::<Vec<f32>>();
    let (o, a, r, o2) = (draw(bsz * od), draw(bsz * ad), draw(bsz), draw(bsz * od));
    let d = vec![0.0; bsz];
    let mut blocks = Vec::new();
    for _ in 0..(args.reps / 100).max(1) {
        let t0 = Instant::now();
        for _ in 0..100 {
            ddpg.update(&Batch { o: &o, a: &a, r: &r, o2: &o2, d: &d }, od, ad);
        }
        blocks.push(t0.elapsed().as_secs_f64() * 1e3 / 100.0);
    }
    blocks.sort_by(f64::total_cmp);
    let q = ddpg.critic.acts.last().map_or(0.0, |v| v[0]);
    println!(
        "hand-written DDPG update, 64 x 64, batch 64, action 103: {:.3} ms (median of {} blocks of 100; Q[0] = {q:.4})",
        blocks[blocks.len() / 2],
        blocks.len()
    );
}
