//! Benchmark: the training cost of the study learners, in seconds per 100 episodes
//! of the paper's single-user task (`docs/performance.md`, "Recurrent actors").
//!
//! Each variant trains `--episodes` episodes (seed `--seed`, no evaluation, no
//! checkpoints, nothing written), `--repeats` times; the median wall time of the
//! repeats, per 100 episodes, is printed beside the share spent in rollouts and in
//! updates. One thread; run nothing else beside it.
//!
//! `cargo run --release --example learner_cost -- [--episodes 300] [--repeats 3] [--variants ppo,eppo]`

use airis::study::{RunSpec, Variant};
use airis_env::{UavIrsConfig, UavIrsEnv};
use airis_rl::NoCallback;
use clap::Parser;
use std::time::Instant;

// mimalloc keeps freed tensor buffers for reuse (glibc unmaps and re-faults them).
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// The training cost of the study learners per 100 single-user episodes.
#[derive(Debug, Parser)]
struct Args {
    /// Training episodes per measurement.
    #[arg(long, default_value_t = 300)]
    episodes: usize,
    /// Measurements per variant (the median is printed).
    #[arg(long, default_value_t = 3)]
    repeats: usize,
    /// Seed of every run.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Variant files under `configs/` (stems, comma-separated).
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "ppo,ppo_pc,ppo_necsa,ppo_gru,ppo_lstm,ppo_mogrifier,ppo_pc_mogrifier,eppo"
    )]
    variants: Vec<String>,
}

fn main() -> std::process::ExitCode {
    airis::cli::main(run_main)
}

fn run_main() -> Result<(), Box<dyn std::error::Error>> {
    let a = Args::parse();
    println!("| variant | s per 100 episodes (median of {}) | rollouts | updates |\n|---|---|---|---|", a.repeats);
    for name in &a.variants {
        let variant = Variant::from_file(format!("configs/{name}.toml"))?;
        let mut times = Vec::with_capacity(a.repeats);
        let mut split = (0.0, 0.0);
        for _ in 0..a.repeats.max(1) {
            let (wall, ro, up) = train_once(&variant, a.seed, a.episodes)?;
            times.push(wall);
            split = (ro / wall, up / wall);
        }
        times.sort_by(f64::total_cmp);
        let per100 = times[times.len() / 2] * 100.0 / a.episodes as f64;
        println!("| {} | {per100:.2} | {:.0}% | {:.0}% |", variant.name, 100.0 * split.0, 100.0 * split.1);
    }
    Ok(())
}

/// Trains `variant` on the single-user task for `episodes` episodes; returns the
/// wall time and the logged rollout and update times, in seconds.
fn train_once(variant: &Variant, seed: u64, episodes: usize) -> Result<(f64, f64, f64), Box<dyn std::error::Error>> {
    let spec = RunSpec {
        variant: variant.clone(),
        scenario_name: "single_user".into(),
        scenario: UavIrsConfig::single_user(),
        seed,
        episodes,
        eval: Default::default(),
    };
    let (env_cfg, algo) = (spec.env_config(), spec.learner_config()?);
    let envs = (0..algo.n_envs()).map(|_| UavIrsEnv::new(env_cfg.clone())).collect::<Result<Vec<_>, _>>()?;
    let t0 = Instant::now();
    let mut learner = algo.build(envs)?;
    while learner.iterations() < learner.total_iterations() {
        learner.iterate(&mut NoCallback)?;
    }
    let wall = t0.elapsed().as_secs_f64();
    let total = |n: &str| learner.log().column(n).unwrap_or_default().iter().sum::<f64>();
    Ok((wall, total("rollout_s"), total("update_s")))
}
