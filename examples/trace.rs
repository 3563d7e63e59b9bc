//! Runs an env from a config and writes one JSON line per step: obs, reward,
//! terminated, truncated and info. Actions come from a CSV or JSON file, or from a
//! named policy. With it, results can be checked against other implementations.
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
use clap::{Parser, ValueEnum};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use std::io::Write;
use std::path::{Path, PathBuf};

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
}

#[derive(Serialize)]
struct Line<'a, I: Serialize> {
    t: usize,
    action: &'a [f64],
    obs: &'a [f64],
    reward: f64,
    terminated: bool,
    truncated: bool,
    info: &'a I,
}

fn read_actions(path: &Path, dim: usize) -> Result<Vec<Vec<f64>>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("--actions {}: {e}", path.display()))?;
    let rows: Vec<Vec<f64>> = if path.extension().is_some_and(|e| e == "json") {
        serde_json::from_str(&text)
            .map_err(|e| format!("--actions {}: not a JSON array of arrays: {e}", path.display()))?
    } else {
        let mut rows = Vec::new();
        for (i, line) in text.lines().enumerate() {
            if line.trim().is_empty() {
                continue;
            }
            let parsed: Result<Vec<f64>, _> = line.split(',').map(|v| v.trim().parse::<f64>()).collect();
            match parsed {
                Ok(r) => rows.push(r),
                Err(_) if i == 0 => continue, // header
                Err(e) => return Err(format!("--actions {} line {}: {e}", path.display(), i + 1)),
            }
        }
        rows
    };
    if let Some((i, r)) = rows.iter().enumerate().find(|(_, r)| r.len() != dim) {
        return Err(format!("--actions row {} has {} values; the action space has {dim}", i + 1, r.len()));
    }
    Ok(rows)
}

fn run<E: Env>(mut env: E, args: &Args) -> Result<(), Box<dyn std::error::Error>>
where
    E::Info: Serialize,
{
    let dim = env.action_space().dim();
    let file_actions = args.actions.as_ref().map(|p| read_actions(p, dim)).transpose()?;
    let mut out: Box<dyn Write> = match &args.out {
        Some(p) => Box::new(std::io::BufWriter::new(
            std::fs::File::create(p).map_err(|e| format!("--out {}: {e}", p.display()))?,
        )),
        None => Box::new(std::io::BufWriter::new(std::io::stdout().lock())),
    };
    let mut rng = ChaCha8Rng::seed_from_u64(args.seed);
    let space = env.action_space().clone();
    let mut action = vec![0.0; dim];
    env.reset(Some(args.seed));
    for t in 0..args.steps {
        match &file_actions {
            Some(rows) if t >= rows.len() => break,
            Some(rows) => action.copy_from_slice(&rows[t]),
            None => match args.policy {
                Policy::Zero | Policy::Hover => action.fill(0.0),
                Policy::Random => space.sample_into(&mut rng, &mut action),
            },
        }
        let s = env.step(&action)?;
        let line = Line {
            t: t + 1,
            action: &action,
            obs: s.obs,
            reward: s.reward,
            terminated: s.terminated,
            truncated: s.truncated,
            info: s.info,
        };
        serde_json::to_writer(&mut out, &line)?;
        out.write_all(b"\n")?;
        if s.terminated || s.truncated {
            env.reset(None);
        }
    }
    out.flush()?;
    Ok(())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    match args.env {
        EnvKind::UavIrs => {
            let cfg = match &args.config {
                Some(p) => UavIrsConfig::from_file(p)?,
                None => UavIrsConfig::single_user(),
            };
            run(UavIrsEnv::new(cfg)?, &args)
        }
        EnvKind::Pendulum => run(Pendulum::new(), &args),
    }
}
