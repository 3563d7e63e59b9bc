//! `airis-run`: trains one run (variant x scenario x seed) into a folder, with
//! checkpoints; run it again on the same folder to resume an interrupted run.
//!
//! ```text
//! airis-run --variant configs/eppo.toml --episodes 300 --seed 1 --out runs/one
//! airis-run --variant my_variant.toml --scenario my_city.toml --out runs/mine
//! ```
//!
//! The folder gets what [`airis_study::run_one`] writes: `run.json`, the configs,
//! `episodes.csv`, `trajectory.csv`, `done.json` and, while unfinished,
//! `checkpoint/`. Exit status 0 when the run finished, 2 on bad input or a failed run.
//!
//! Progress shows on standard error: a bar with the elapsed time, the ETA and the
//! latest return on a terminal, else one line every `--progress-every` seconds (30);
//! `--quiet` prints none.

use airis_env::UavIrsConfig;
use airis_study::{RunMode, RunSpec, StudyError, Variant, run_one};
use clap::Parser;
use std::path::PathBuf;

// mimalloc keeps freed tensor buffers for reuse (glibc unmaps and re-faults them).
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// Trains one run into a folder, resuming it if it holds a checkpoint.
#[derive(Debug, Parser)]
#[command(name = "airis-run")]
struct Args {
    /// Variant TOML file (see `configs/`).
    #[arg(long)]
    variant: PathBuf,
    /// Scenario TOML or JSON file (default: the paper's single-user scenario).
    #[arg(long)]
    scenario: Option<PathBuf>,
    /// Seed of the run.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Training episodes.
    #[arg(long, default_value_t = 100)]
    episodes: usize,
    /// The run's folder.
    #[arg(long)]
    out: PathBuf,
    /// Checkpoint every N updates (0: never).
    #[arg(long, default_value_t = 25)]
    checkpoint_every: usize,
    /// Print no progress (without it: a bar on a terminal, else a line every
    /// `--progress-every` seconds, on standard error).
    #[arg(long)]
    quiet: bool,
    /// Seconds between progress lines when standard error is not a terminal.
    #[arg(long, value_name = "S", default_value_t = airis_study::progress::DEFAULT_EVERY_S)]
    progress_every: u64,
    /// Retrain from scratch, replacing what the folder holds (even a finished run).
    #[arg(long)]
    fresh: bool,
    /// Evaluate on the held-out episodes every N training episodes (0: at the end only).
    #[arg(long, default_value_t = 300)]
    eval_every: usize,
    /// Held-out episodes per evaluation.
    #[arg(long, default_value_t = 20)]
    eval_episodes: usize,
}

fn main() {
    let args = Args::parse();
    match run(&args) {
        Ok(()) => {}
        Err(e) => {
            eprintln!("airis-run: {e}");
            let code = if matches!(e, StudyError::Stopped { .. }) { airis_study::STOPPED_EXIT_CODE } else { 2 };
            std::process::exit(code.into());
        }
    }
}

fn run(args: &Args) -> Result<(), StudyError> {
    if args.episodes == 0 {
        return Err(StudyError::Invalid {
            field: "--episodes".into(),
            value: "0".into(),
            allowed: "at least 1".into(),
        });
    }
    let variant = Variant::from_file(&args.variant)?;
    let (scenario_name, scenario) = match &args.scenario {
        Some(p) => {
            (p.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default(), UavIrsConfig::from_file(p)?)
        }
        None => ("single_user".to_string(), UavIrsConfig::single_user()),
    };
    let eval = airis_study::eval::EvalProtocol { every: args.eval_every, episodes: args.eval_episodes };
    let spec = RunSpec { variant, scenario_name, scenario, seed: args.seed, episodes: args.episodes, eval };
    airis_study::cli::set_progress(args.quiet, args.progress_every)?;
    let phase = airis_study::progress::Phase::new(None, "run", args.episodes as u64, "episodes");
    let mode = RunMode { checkpoint_every: args.checkpoint_every, fresh: args.fresh };
    let done = run_one(&spec, &args.out, phase.bar(), None, mode)?;
    phase.finish();
    println!(
        "{}: {} episodes, {} steps, eval return {:.4}, {:.1} s",
        args.out.display(),
        done.episodes,
        done.steps,
        done.eval_return,
        done.wall_s
    );
    Ok(())
}
