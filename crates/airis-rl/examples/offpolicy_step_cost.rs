//! Benchmark: the per-env-step cost of DDPG, TD3 and SAC at the paper's sizes: the
//! single-user UAV-IRS task with learned phases (observation 5, action 103), 64 x 64
//! networks, batch 64, one gradient step per env step. Each algorithm first fills
//! its buffer for `--warmup` random steps, then `--steps` timed steps follow; the
//! median of `--repeats` timings is printed in ms per env step, with the time per
//! 100 episodes of 300 slots.
//!
//! Run: `cargo run --release -p airis-rl --example offpolicy_step_cost -- [--steps 3000] [--repeats 3]`

use airis_env::{PhaseMode, UavIrsConfig, UavIrsEnv};
use airis_rl::{Ddpg, NoCallback, OffPolicy, OffPolicyAlgorithm, OffPolicyConfig, Sac, Td3};
use clap::Parser;
use std::time::Instant;

#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// Per-step cost of the off-policy learners at 64 x 64, batch 64.
#[derive(Debug, Parser)]
struct Args {
    /// Timed env steps (each with one gradient step).
    #[arg(long, default_value_t = 3000)]
    steps: usize,
    /// Random warm-up steps before the timed ones.
    #[arg(long, default_value_t = 1000)]
    warmup: usize,
    /// Timings per algorithm; the median is printed.
    #[arg(long, default_value_t = 3)]
    repeats: usize,
    /// Only these algorithms (sac, td3, ddpg; default all three), e.g. for a profiler.
    #[arg(long, value_delimiter = ',')]
    only: Vec<String>,
}

fn cost<A: OffPolicyAlgorithm>(args: &Args) -> Result<f64, Box<dyn std::error::Error>> {
    let mut times = Vec::new();
    for r in 0..args.repeats.max(1) {
        // The flat table of the study variants' `[learner]`.
        let cfg: OffPolicyConfig<A::Params> = serde_json::from_value(serde_json::json!({
            "seed": 1 + r as u64,
            "total_steps": args.warmup + args.steps,
            "learning_starts": args.warmup,
            "buffer_size": 200_000,
            "batch_size": 64,
            "hidden": [64, 64],
            "actor_lr": 3e-4,
            "critic_lr": 3e-4,
            "gamma": 0.99,
            "steps_per_iteration": args.warmup,
        }))?;
        let env = UavIrsEnv::new(UavIrsConfig { phase_mode: PhaseMode::Learned, ..UavIrsConfig::single_user() })?;
        let mut l = OffPolicy::<_, A>::new(env, cfg)?;
        l.iterate(&mut NoCallback)?; // the warm-up
        let t0 = Instant::now();
        l.run(&mut NoCallback)?;
        times.push(t0.elapsed().as_secs_f64() * 1e3 / args.steps as f64);
    }
    times.sort_by(f64::total_cmp);
    Ok(times[times.len() / 2])
}

/// One algorithm's timing.
type CostFn = fn(&Args) -> Result<f64, Box<dyn std::error::Error>>;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    println!("| algorithm | ms per env step (median of {}) | s per 100 episodes of 300 slots |", args.repeats);
    println!("|---|---|---|");
    let run: [(&str, CostFn); 3] = [("SAC", cost::<Sac>), ("TD3", cost::<Td3>), ("DDPG", cost::<Ddpg>)];
    for (name, f) in run {
        if !args.only.is_empty() && !args.only.iter().any(|o| o.eq_ignore_ascii_case(name)) {
            continue;
        }
        let ms = f(&args)?;
        println!("| {name} | {ms:.3} | {:.1} |", ms * 300.0 * 100.0 / 1e3);
    }
    Ok(())
}
