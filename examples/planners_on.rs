//! The reference planners (causal and clairvoyant) on a scenario's held-out episodes:
//! writes `<out>/planners/<name>.csv` and `.json` as a study does
//! (`airis_study::planners::run_planners`), for runs made outside a study, e.g. the
//! 5-user yardstick of issue 28.
//!
//! ```text
//! cargo run --release --example planners_on -- --scenario configs/scenarios/five_users.toml --name 5_users --out results/diag_issue28
//! ```

use airis::env::UavIrsConfig;
use airis::study::eval::EvalProtocol;
use airis::study::planners::run_planners;
use clap::Parser;
use std::path::PathBuf;

/// The reference planners on a scenario's held-out episodes.
#[derive(Debug, Parser)]
struct Args {
    /// Scenario TOML or JSON file.
    #[arg(long)]
    scenario: PathBuf,
    /// The scenario's name (the file stem under `<out>/planners/`).
    #[arg(long)]
    name: String,
    /// The folder that gets `planners/`.
    #[arg(long)]
    out: PathBuf,
    /// Held-out episodes.
    #[arg(long, default_value_t = 20)]
    episodes: usize,
    /// Threads.
    #[arg(long, default_value_t = 1)]
    jobs: usize,
}

fn main() -> std::process::ExitCode {
    airis::cli::main(run_main)
}

fn run_main() -> Result<(), Box<dyn std::error::Error>> {
    let a = Args::parse();
    let scenario = UavIrsConfig::from_file(&a.scenario)?;
    let protocol = EvalProtocol { episodes: a.episodes, ..Default::default() };
    let s = run_planners(&a.out, &a.name, &scenario, protocol, a.jobs)?;
    println!("planners on {} ({} held-out episodes): {s:.1} s", a.name, a.episodes);
    Ok(())
}
