//! Benchmark: DDPG, TD3 or SAC on Pendulum-v1 with rl-zoo's settings (20k steps,
//! batch 256, one gradient step per env step, 256x256 for SAC and 400x300 for TD3
//! and DDPG), printing env steps per second and the final deterministic evaluation
//! return over 10 episodes.
//!
//! Run: `cargo run --release -p airis-rl --example offpolicy_pendulum -- --algo sac [--steps N] [--seed S] [--device flex|ndarray] [--learning-starts N]`

use airis_env::Pendulum;
use airis_rl::{AlgoConfig, BackendKind, NoCallback, OffPolicyConfig, evaluate};
use clap::Parser;
use std::time::Instant;

// mimalloc keeps freed tensor buffers for reuse; glibc's malloc unmaps the large
// ones and page-faults them back in on every step.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// DDPG, TD3 or SAC on Pendulum-v1 with rl-zoo's settings.
#[derive(Debug, Parser)]
struct Args {
    /// The algorithm.
    #[arg(long, default_value = "sac", value_parser = ["sac", "td3", "ddpg"])]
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
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    let base = if args.algo == "sac" { OffPolicyConfig::pendulum() } else { OffPolicyConfig::pendulum_td3() };
    let cfg = OffPolicyConfig {
        total_steps: args.steps,
        seed: args.seed,
        backend: BackendKind::parse(&args.device)?,
        learning_starts: args.learning_starts.unwrap_or(base.learning_starts),
        ..base
    };
    let algo = match args.algo.as_str() {
        "td3" => AlgoConfig::Td3(cfg.clone()),
        "ddpg" => AlgoConfig::Ddpg(cfg.clone()),
        _ => AlgoConfig::Sac(cfg.clone()),
    };
    let t0 = Instant::now();
    let mut learner = algo.build(vec![Pendulum::new()])?;
    airis_rl::learner::run(learner.as_mut(), &mut NoCallback)?;
    let wall = t0.elapsed().as_secs_f64();
    let steps = learner.steps();
    let updates = steps.saturating_sub(cfg.learning_starts.saturating_sub(1));
    let eval = evaluate(learner.policy()?.as_mut(), &mut Pendulum::new(), 10, 10_000)?;
    let mean = eval.iter().sum::<f64>() / eval.len() as f64;
    println!(
        "{} pendulum: backend {:?} seed {} steps {} (gradient steps {}) wall {:.1} s => {:.0} env steps/s, {:.0} gradient steps/s; eval mean (10 eps, deterministic) {:.1}",
        algo.name(),
        cfg.backend,
        cfg.seed,
        steps,
        updates,
        wall,
        steps as f64 / wall,
        updates as f64 / wall,
        mean
    );
    Ok(())
}
