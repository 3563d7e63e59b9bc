//! Benchmark: the size of an off-policy checkpoint and the time each save takes, for
//! a shipped variant (default: SAC on the single-user scenario, learned phases, its
//! 200k-transition buffer) after `--steps` env steps. Only the warm-up runs (uniform
//! random actions, no gradient steps), so filling the buffer is quick; the networks,
//! the optimisers' moments and the log are saved at their full size regardless.
//!
//! ```text
//! cargo run --release --example offpolicy_checkpoint -- [--variant sac] [--steps 200000] [--saves 5]
//! ```

use airis::env::{UavIrsConfig, UavIrsEnv};
use airis::rl::offpolicy::OffPolicyParams;
use airis::rl::{AlgoConfig, LoopConfig, NoCallback, OffPolicy, OffPolicyConfig, Sac, SacConfig};
use clap::Parser;
use std::time::Instant;

#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// Off-policy checkpoint size and save time.
#[derive(Debug, Parser)]
struct Args {
    /// A shipped SAC, TD3, DDPG or TQC variant (file stem under configs/).
    #[arg(long, default_value = "sac")]
    variant: String,
    /// Env steps before the saves (the buffer holds min(steps, buffer_size)).
    #[arg(long, default_value_t = 200_000)]
    steps: usize,
    /// Saves to time.
    #[arg(long, default_value_t = 5)]
    saves: usize,
}

fn dir_bytes(dir: &std::path::Path) -> std::io::Result<u64> {
    let mut total = 0;
    for e in std::fs::read_dir(dir)? {
        total += e?.metadata()?.len();
    }
    Ok(total)
}

fn main() -> std::process::ExitCode {
    airis::cli::main(run_main)
}

fn run_main() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    let variant = airis::variants::get(&args.variant)?;
    fn parts<P: OffPolicyParams>(c: &OffPolicyConfig<P>) -> (LoopConfig, Vec<usize>) {
        (c.run.clone(), c.algo.hidden().to_vec())
    }
    let (run, hidden) = match &variant.learner {
        AlgoConfig::Sac(c) => parts(c),
        AlgoConfig::Td3(c) => parts(c),
        AlgoConfig::Ddpg(c) => parts(c),
        AlgoConfig::Tqc(c) => parts(c),
        AlgoConfig::Ppo(_) => return Err("--variant: needs an off-policy variant (sac, td3, ddpg, tqc)".into()),
    };
    // Warm-up only: learning starts after the budget. The variant's loop and widths.
    let run = LoopConfig { total_steps: args.steps, learning_starts: args.steps + 1, ..run };
    let base = OffPolicyConfig { run, algo: SacConfig { hidden, ..SacConfig::default() } };
    let cfg = base.clone();
    let scenario = UavIrsConfig { phase_mode: variant.phase_mode, ..UavIrsConfig::single_user() };
    // The networks' sizes do not depend on the algorithm's update, so SAC's loop
    // fills the buffer for any of the three; the buffer is the variant's.
    let mut learner = OffPolicy::<_, Sac>::new(UavIrsEnv::new(scenario)?, cfg)?;
    let t0 = Instant::now();
    learner.run(&mut NoCallback)?;
    let fill_s = t0.elapsed().as_secs_f64();
    let dir = std::env::temp_dir().join(format!("airis-ckpt-bench-{}", std::process::id()));
    let mut times = Vec::new();
    for _ in 0..args.saves.max(1) {
        let t = Instant::now();
        learner.save_checkpoint(&dir, serde_json::Value::Null)?;
        times.push(t.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    let bytes = dir_bytes(&dir)?;
    let buffer = std::fs::metadata(dir.join("buffer.bin"))?.len();
    let t = Instant::now();
    let (resumed, _) = OffPolicy::<_, Sac>::resume(
        UavIrsEnv::new(UavIrsConfig { phase_mode: variant.phase_mode, ..UavIrsConfig::single_user() })?,
        base,
        &dir,
    )?;
    let load_s = t.elapsed().as_secs_f64();
    let _ = std::fs::remove_dir_all(&dir);
    println!(
        "{} ({}): {} transitions in the buffer (filled in {fill_s:.1} s); checkpoint {:.1} MB (buffer {:.1} MB); save median {:.3} s (min {:.3}, max {:.3}, {} saves); resume {load_s:.3} s",
        variant.name,
        args.variant,
        resumed.buffer().len(),
        bytes as f64 / 1e6,
        buffer as f64 / 1e6,
        times[times.len() / 2],
        times[0],
        times[times.len() - 1],
        times.len()
    );
    Ok(())
}
