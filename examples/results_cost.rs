//! The CPU time of the committed full-budget runs (`docs/reproduction.md`, "Cost of
//! the reproduction"): the sum of each run's `wall_s` from its `done.json`, per study
//! and in all. Every run is single-threaded, so its wall time is its CPU time. A run
//! that two studies hold (the same variant, scenario and seed, e.g. EPPO on one user
//! in `ablation` and `single_user`) was trained once and counts once, for the first
//! study of [`airis::studies::all`] that holds it.
//!
//! `cargo run --release --example results_cost` (`-- --results DIR` for another folder).

use airis::study::load_runs;
use clap::Parser;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::PathBuf;

/// Prints the CPU time of the committed runs, per study.
#[derive(Debug, Parser)]
struct Args {
    /// The folder of committed studies.
    #[arg(long, default_value = "results")]
    results: PathBuf,
}

fn main() -> std::process::ExitCode {
    airis::cli::main(run_main)
}

fn run_main() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    let mut seen: Vec<String> = Vec::new();
    let mut total = 0.0;
    let mut out = String::from("| study | run folders | held by an earlier study | CPU-hours |\n|---|---|---|---|\n");
    for def in airis::studies::all()? {
        let runs = load_runs(&args.results.join(&def.name))?;
        let (mut shared, mut cpu_s) = (0, 0.0);
        for r in &runs {
            // A run's identity: what it trained (variant, scenario, seed, budget), not
            // its label (M = 100 in `irs_elements` is `single_user` in `ablation`).
            let s = &r.spec;
            let key = serde_json::to_string(&(&s.variant, &s.scenario, s.seed, s.episodes))?;
            if seen.contains(&key) {
                shared += 1;
            } else {
                seen.push(key);
                cpu_s += r.done.wall_s;
            }
        }
        writeln!(out, "| {} | {} | {shared} | {:.2} |", def.name, runs.len(), cpu_s / 3600.0)?;
        total += cpu_s;
    }
    writeln!(
        out,
        "| **total** | {} distinct runs | | **{:.2}** |\n\nAt two runs at a time on 2 cores: about {:.2} h of wall time.",
        seen.len(),
        total / 3600.0,
        total / 7200.0
    )?;
    // One write, so that a reader that stops early (`| head`) ends it quietly.
    match std::io::stdout().lock().write_all(out.as_bytes()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(e.into()),
        _ => Ok(()),
    }
}
