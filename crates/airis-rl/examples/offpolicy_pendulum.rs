//! Benchmark: DDPG, TD3, SAC or TQC on Pendulum-v1 with rl-zoo's settings (20k steps,
//! batch 256, one gradient step per env step, 256x256 for SAC and TQC (25 quantiles, 2 critics, 2 dropped per critic) and 400x300 for TD3
//! and DDPG), printing env steps per second and the final deterministic evaluation
//! return over 10 episodes.
//!
//! Run: `cargo run --release -p airis-rl --example offpolicy_pendulum -- --algo sac [--steps N] [--seed S] [--device flex|ndarray] [--learning-starts N] [--gamma G]`

use airis_env::Pendulum;
use airis_rl::{AlgoConfig, NoCallback, evaluate};
use clap::Parser;
use std::time::Instant;

// mimalloc keeps freed tensor buffers for reuse; glibc's malloc unmaps the large
// ones and page-faults them back in on every step.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// DDPG, TD3, SAC or TQC on Pendulum-v1 with rl-zoo's settings.
#[derive(Debug, Parser)]
struct Args {
    /// The algorithm.
    #[arg(long, default_value = "sac", value_parser = ["sac", "td3", "ddpg", "tqc"])]
    algo: String,
    /// Env steps.
    #[arg(long, default_value_t = 20_000)]
    steps: usize,
    /// Seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Backend: flex or ndarray.
    #[arg(long, default_value = "flex")]
    device: String,
    /// Uniform-random warm-up steps (rl-zoo's TD3 and DDPG Pendulum settings use 10000).
    #[arg(long)]
    learning_starts: Option<usize>,
    /// Discount (default the config's, 0.98; rl-zoo's SAC and TQC settings use
    /// SB3's 0.99).
    #[arg(long)]
    gamma: Option<f64>,
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    // The flat table of a variant's `[learner]`: each algorithm's defaults are
    // rl-zoo's Pendulum-v1 settings.
    let mut table = serde_json::json!({
        "algo": args.algo,
        "total_steps": args.steps,
        "seed": args.seed,
        "backend": args.device,
    });
    if let Some(n) = args.learning_starts {
        table["learning_starts"] = n.into();
    }
    if let Some(g) = args.gamma {
        table["gamma"] = g.into();
    }
    let mut algo: AlgoConfig = serde_json::from_value(table)?;
    algo.validate()?;
    let run = algo.loop_mut().ok_or("an off-policy algorithm")?.clone();
    let t0 = Instant::now();
    let mut learner = algo.build(vec![Pendulum::new()])?;
    airis_rl::learner::run(learner.as_mut(), &mut NoCallback)?;
    let wall = t0.elapsed().as_secs_f64();
    let steps = learner.steps();
    let updates = run.updates_after(steps);
    let eval = evaluate(learner.policy()?.as_mut(), &mut Pendulum::new(), 10, 10_000)?;
    let mean = eval.iter().sum::<f64>() / eval.len() as f64;
    println!(
        "{} pendulum: backend {:?} seed {} steps {} (gradient steps {}) wall {:.1} s => {:.0} env steps/s, {:.0} gradient steps/s; eval mean (10 eps, deterministic) {:.1}",
        algo.name(),
        run.backend,
        run.seed,
        steps,
        updates,
        wall,
        steps as f64 / wall,
        updates as f64 / wall,
        mean
    );
    Ok(())
}
