//! Runs an env from a config and writes one JSON line per step (obs, reward,
//! terminated, truncated and info) and one per reset (t = 0, the start state); the
//! format is [`airis::trace`]'s. Actions come from a CSV or JSON file, or from a named
//! policy. `--dump-city FILE` writes the generated buildings as JSON, which loads back
//! as a scenario's `buildings_file`. With it, results can be checked against other
//! implementations.
//!
//! ```text
//! cargo run --release --example trace -- --env uav-irs --config scenario.toml --policy random --steps 300 --seed 1
//! cargo run --release --example trace -- --env pendulum --actions actions.csv --out trace.jsonl
//! ```
//! Policies: `zero` (all zeros), `random` (uniform over the action space, seeded),
//! `hover` (zero displacement; phases, if learned, zero; for Pendulum zero torque).
//! A CSV action file has one action per line, comma-separated (a non-numeric first
//! line is taken as a header); a JSON file holds an array of arrays.

use airis::env::{Env, Pendulum, UavIrsConfig, UavIrsEnv};
use airis::trace::{Actions, read_actions, trace};
use clap::{Parser, ValueEnum};
use serde::Serialize;
use std::io::Write;
use std::path::PathBuf;

#[derive(Debug, Clone, Copy, ValueEnum)]
enum EnvKind {
    UavIrs,
    Pendulum,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum Policy {
    Zero,
    Random,
    Hover,
}

/// Trace an env step by step as JSON lines.
#[derive(Debug, Parser)]
struct Args {
    /// Which env.
    #[arg(long, value_enum, default_value = "uav-irs")]
    env: EnvKind,
    /// Scenario config (TOML or JSON) for uav-irs; the paper's single-user default if absent.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Action file (CSV or JSON); overrides --policy.
    #[arg(long)]
    actions: Option<PathBuf>,
    /// Named policy when no action file is given.
    #[arg(long, value_enum, default_value = "random")]
    policy: Policy,
    /// Steps to run (an action file may end earlier).
    #[arg(long, default_value_t = 300)]
    steps: usize,
    /// Reset seed (also seeds the random policy).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Output file; stdout if absent.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Write the generated city's buildings as JSON to this file (uav-irs only); the
    /// file loads back as a scenario's `buildings_file`.
    #[arg(long)]
    dump_city: Option<PathBuf>,
}

fn run<E: Env>(mut env: E, args: &Args) -> Result<(), Box<dyn std::error::Error>>
where
    E::Info: Serialize,
{
    let actions = match (&args.actions, args.policy) {
        (Some(p), _) => Actions::Rows(read_actions(p, env.action_space().dim())?),
        (None, Policy::Zero | Policy::Hover) => Actions::Zero,
        (None, Policy::Random) => Actions::Random,
    };
    let mut out: Box<dyn Write> = match &args.out {
        Some(p) => Box::new(std::io::BufWriter::new(
            std::fs::File::create(p).map_err(|e| format!("--out {}: {e}", p.display()))?,
        )),
        None => Box::new(std::io::BufWriter::new(std::io::stdout().lock())),
    };
    trace(&mut env, &actions, args.steps, args.seed, &mut out)?;
    Ok(())
}

fn main() -> std::process::ExitCode {
    airis::cli::main(run_main)
}

fn run_main() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    match args.env {
        EnvKind::UavIrs => {
            let cfg = match &args.config {
                Some(p) => UavIrsConfig::from_file(p)?,
                None => UavIrsConfig::single_user(),
            };
            let env = UavIrsEnv::new(cfg)?;
            if let Some(p) = &args.dump_city {
                std::fs::write(p, env.city().to_json()).map_err(|e| format!("--dump-city {}: {e}", p.display()))?;
            }
            run(env, &args)
        }
        EnvKind::Pendulum => {
            for (flag, given) in [("--config", args.config.is_some()), ("--dump-city", args.dump_city.is_some())] {
                if given {
                    return Err(format!("{flag}: only for --env uav-irs (Pendulum-v1 has no config or city)").into());
                }
            }
            run(Pendulum::new(), &args)
        }
    }
}
