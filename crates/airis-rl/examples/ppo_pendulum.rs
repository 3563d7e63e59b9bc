//! Benchmark: PPO on Pendulum-v1 with rl-zoo's settings (4 envs, 1024 steps per env
//! per rollout, 10 epochs, minibatch 64, 64x64 MLP), printing env steps per second
//! and the final deterministic evaluation return over 10 episodes.
//!
//! Run: `cargo run --release -p airis-rl --example ppo_pendulum -- [--steps N] [--seed S]
//! [--actor mlp|lstm|gru|mogrifier] [--minibatch B] [--seq-len L] [--lr LR]`

use airis_env::Pendulum;
use airis_rl::{ActorKind, NoCallback, PpoConfig, Trainer};
use clap::Parser;
use std::time::Instant;

// mimalloc keeps freed buffers for reuse (glibc unmaps and re-faults them).
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// PPO on Pendulum-v1 with rl-zoo's settings.
#[derive(Debug, Parser)]
struct Args {
    /// Env steps.
    #[arg(long, default_value_t = 100_000)]
    steps: usize,
    /// Seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Minibatch size.
    #[arg(long, default_value_t = 64)]
    minibatch: usize,
    /// Training chunk length for recurrent actors.
    #[arg(long, default_value_t = 16)]
    seq_len: usize,
    /// Learning rate.
    #[arg(long, default_value_t = 1e-3)]
    lr: f64,
    /// Actor body.
    #[arg(long, default_value = "mlp", value_parser = ["mlp", "lstm", "gru", "mogrifier"])]
    actor: String,
    /// Print every update's statistics.
    #[arg(long)]
    verbose: bool,
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    let actor = match args.actor.as_str() {
        "lstm" => ActorKind::Lstm,
        "gru" => ActorKind::Gru,
        "mogrifier" => ActorKind::Mogrifier,
        _ => ActorKind::Mlp,
    };
    let cfg = PpoConfig {
        total_steps: args.steps,
        seed: args.seed,
        minibatch_size: args.minibatch,
        seq_len: args.seq_len,
        learning_rate: args.lr,
        actor,
        ..PpoConfig::pendulum()
    };
    let envs = (0..cfg.n_envs).map(|_| Pendulum::new()).collect();
    let t0 = Instant::now();
    let mut trainer = Trainer::new(envs, cfg.clone())?;
    trainer.run(&mut NoCallback)?;
    let wall = t0.elapsed().as_secs_f64();
    if args.verbose {
        let names = &trainer.log.update_names;
        for u in &trainer.log.updates {
            let cols: Vec<String> = names.iter().zip(&u.values).map(|(n, v)| format!("{n} {v:.4}")).collect();
            println!("update {:3} steps {:6} {}", u.update, u.steps, cols.join(" "));
        }
    }
    let total = |name: &str| trainer.log.column(name).unwrap_or_default().iter().sum::<f64>();
    let (ro, up) = (total("rollout_s"), total("update_s"));
    println!("time in rollouts {ro:.2} s, in updates {up:.2} s");
    let mut agent = trainer.agent();
    let eval = agent.evaluate(&mut Pendulum::new(), 10, 10_000)?;
    let mean = eval.iter().sum::<f64>() / eval.len() as f64;
    let last: Vec<f64> = trainer.log.episodes.iter().rev().take(20).map(|e| e.ret).collect();
    println!(
        "ppo pendulum: actor {:?} seed {} steps {} wall {:.2} s => {:.0} env steps/s; train return (last 20 eps) {:.1}; eval mean (10 eps, deterministic) {:.1}",
        cfg.actor,
        cfg.seed,
        trainer.steps(),
        wall,
        trainer.steps() as f64 / wall,
        last.iter().sum::<f64>() / last.len().max(1) as f64,
        mean
    );
    Ok(())
}
