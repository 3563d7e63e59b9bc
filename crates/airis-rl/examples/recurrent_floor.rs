//! Benchmark: the matmul floor of one recurrent PPO update and rollout at the
//! paper's sizes, beside the measured cost of the kernels that compute them.
//!
//! The sizes are EPPO's (`configs/eppo.toml`) on the single-user task with phase
//! control: observation and action widths read off the env, 64 x 64 tanh bodies,
//! a recurrent cell of 64, 2 envs x 600 steps per rollout, 4 epochs of 4 minibatches
//! of 15 chunks x 20 steps. The floor times, on the same gemm kernels, only the
//! matrix products one update (16 gradient steps: forward, BPTT, weight and input
//! gradients where needed) and one rollout (1200 single-step forwards of batch 2)
//! must compute. The measured cost runs the kernels' forward, backward and Adam on
//! the same shapes ([`airis_rl::ppo::kernels::DenseActorCritic`]); no env, GAE or
//! minibatch gathering is in either.
//!
//! Run: `cargo run --release -p airis-rl --example recurrent_floor -- [--reps 20]`

use airis_env::{Env, PhaseMode, UavIrsConfig, UavIrsEnv};
use airis_rl::PpoConfig;
use airis_rl::nn::dense::matmul;
use airis_rl::optim::SliceAdam;
use airis_rl::ppo::kernels::DenseActorCritic;
use airis_rl::{ActorCritic, ActorKind};
use burn::tensor::Device;
use clap::Parser;
use std::time::Instant;

// mimalloc, as the other benchmark examples.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// The matmul floor of one recurrent PPO update and rollout.
#[derive(Debug, Parser)]
struct Args {
    /// Timed repetitions of each measurement; the median is printed.
    #[arg(long, default_value_t = 20)]
    reps: usize,
}

/// `(m, k, n)` of `[m, k] x [k, n]`.
type Shape = (usize, usize, usize);

/// EPPO's sizes.
struct Sizes {
    obs: usize,
    act: usize,
    hidden: usize,
    rnn: usize,
    rounds: usize,
    chunks: usize,
    len: usize,
    steps_per_update: usize,
    envs: usize,
    rollout: usize,
}

/// The products of one step of `rows` rows through a cell of `kind`, fed `batch`
/// rows at a time over `len` steps (`len = 1` for a rollout step); with `train`,
/// the backward's too.
fn cell_products(kind: ActorKind, s: &Sizes, batch: usize, len: usize, train: bool) -> Vec<Shape> {
    let (d, h, rows) = (s.hidden, s.rnn, batch * len);
    let gates = if kind == ActorKind::Gru { 3 * h } else { 4 * h };
    let mut v = vec![(rows, d, gates)];
    for _ in 0..len {
        v.push((batch, h, gates));
        if kind == ActorKind::Mogrifier {
            // Rounds alternate Q (h -> x) and R (x -> h); both are 64 x 64 here.
            v.extend((0..s.rounds).map(|_| (batch, h, d)));
        }
        if train {
            v.push((batch, gates, h));
            if kind == ActorKind::Mogrifier {
                v.push((batch, gates, d));
                v.extend((0..s.rounds).map(|_| (batch, d, h)));
            }
        }
    }
    if train {
        v.extend([(d, rows, gates), (h, rows, gates)]);
        if kind == ActorKind::Mogrifier {
            v.extend((0..s.rounds).map(|_| (h, rows, d)));
        } else {
            v.push((rows, gates, d));
        }
    }
    v
}

/// The products of one forward (and with `train`, backward) of the whole
/// actor-critic on `batch x len` rows.
fn products(kind: ActorKind, s: &Sizes, batch: usize, len: usize, train: bool) -> Vec<Shape> {
    let rows = batch * len;
    let (o, d, h, a) = (s.obs, s.hidden, s.rnn, s.act);
    let mut v = vec![(rows, o, d)];
    v.extend(cell_products(kind, s, batch, len, train));
    v.extend([(rows, h, a), (rows, o, d), (rows, d, d), (rows, d, 1)]);
    if train {
        // Weight gradients of the pre-body, head and critic; input gradients of the
        // head (into the cell) and of the critic's upper layers.
        v.extend([(o, rows, d), (h, rows, a), (rows, a, h), (o, rows, d), (d, rows, d), (d, rows, 1)]);
        v.extend([(rows, 1, d), (rows, d, d)]);
    }
    v
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The median time of computing `shapes` `times` times over (the same buffers, as
/// the kernels reuse theirs), in ms.
fn floor_ms(shapes: &[Shape], times: usize, reps: usize) -> f64 {
    let bufs: Vec<(Vec<f32>, Vec<f32>, Vec<f32>)> =
        shapes.iter().map(|&(m, k, n)| (vec![0.5; m * k], vec![0.25; k * n], vec![0.0; m * n])).collect();
    let mut bufs = bufs;
    let times = (0..reps)
        .map(|_| {
            let t0 = Instant::now();
            for _ in 0..times {
                for (&(m, k, n), (a, b, c)) in shapes.iter().zip(bufs.iter_mut()) {
                    matmul(m, k, n, a, false, b, false, c, false);
                }
            }
            std::hint::black_box(&bufs);
            t0.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    median(times)
}

/// The measured time of one update's gradient steps and one rollout's steps on the
/// kernels, in ms each.
fn measured_ms(kind: ActorKind, s: &Sizes, reps: usize) -> (f64, f64) {
    let cfg = PpoConfig {
        hidden: vec![s.hidden; 2],
        actor: kind,
        rnn_hidden: s.rnn,
        mogrifier_rounds: s.rounds,
        log_std_init: -2.0,
        ..PpoConfig::default()
    };
    let spec = cfg.policy_spec(s.obs, s.act);
    let model = ActorCritic::new(&spec, 1, &Device::flex());
    let mut net = DenseActorCritic::from_module(&model).expect("a recurrent actor");
    let mut adam = SliceAdam::new(1e-8);
    let (rows, b) = (s.chunks * s.len, s.chunks);
    let obs: Vec<f32> = (0..rows * s.obs).map(|i| (i as f32 * 0.37).sin()).collect();
    let keep = vec![1.0; rows];
    let (h0, c0) = (vec![0.1; b * s.rnn], vec![0.1; b * s.rnn]);
    let (dout, dls, dv) = (vec![0.01; rows * s.act], vec![0.01; s.act], vec![0.01; rows]);
    let update = (0..reps)
        .map(|_| {
            let t0 = Instant::now();
            for _ in 0..s.steps_per_update {
                net.forward(&obs, &keep, &h0, &c0, s.len, b);
                net.backward(&dout, &dls, &dv, &keep, s.len, b, false);
                adam.step_groups(1e-6, &mut net.groups());
            }
            t0.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    let (x, h, c) = (&obs[..s.envs * s.obs], vec![0.0; s.envs * s.rnn], vec![0.0; s.envs * s.rnn]);
    let rollout = (0..reps)
        .map(|_| {
            let t0 = Instant::now();
            for _ in 0..s.rollout {
                net.step(x, &h, &c, s.envs);
                std::hint::black_box(net.head_out());
            }
            t0.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    (median(update), median(rollout))
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    let env = UavIrsEnv::new(UavIrsConfig { phase_mode: PhaseMode::Control, ..UavIrsConfig::single_user() })?;
    let s = Sizes {
        obs: env.observation_space().dim(),
        act: env.action_space().dim(),
        hidden: 64,
        rnn: 64,
        rounds: 5,
        chunks: 15,
        len: 20,
        steps_per_update: 16,
        envs: 2,
        rollout: 600,
    };
    println!(
        "EPPO's sizes: observation {}, action {}, bodies {}x{}, cell {}, {} envs x {} steps, {} gradient steps of {} chunks x {} steps",
        s.obs, s.act, s.hidden, s.hidden, s.rnn, s.envs, s.rollout, s.steps_per_update, s.chunks, s.len
    );
    println!(
        "| cell | update: floor ms | update: kernels ms | ratio | rollout: floor ms | rollout: kernels ms | ratio |"
    );
    println!("|---|---|---|---|---|---|---|");
    for kind in [ActorKind::Lstm, ActorKind::Gru, ActorKind::Mogrifier] {
        let step = products(kind, &s, s.chunks, s.len, true);
        let one = products(kind, &s, s.envs, 1, false);
        let (fu, fr) = (floor_ms(&step, s.steps_per_update, args.reps), floor_ms(&one, s.rollout, args.reps));
        let (mu, mr) = measured_ms(kind, &s, args.reps);
        println!("| {kind:?} | {fu:.2} | {mu:.2} | {:.2} | {fr:.2} | {mr:.2} | {:.2} |", mu / fu, mr / fr);
    }
    Ok(())
}
