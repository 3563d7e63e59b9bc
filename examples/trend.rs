//! Rule 3 of `docs/reproduction.md` (a trend claim) applied to one variant of a
//! study over its scenarios: the least-squares slope of each held-out figure of the
//! final policy against x, the number of IRS elements M (`--x m`, Fig. 9) or of users
//! (`--x users`, Fig. 10), over all runs (one point per seed), with its 95% interval
//! (Student's t, n - 2 degrees of freedom); **rises** or **falls** when the interval
//! excludes 0, otherwise **no trend decided**. The per-x means are printed beside it.
//!
//! Beside it, rule 3b ("flat"): the 90% slope interval times the range of x against
//! ±10% of the mean at the smallest x. With `--near V`, rule 3c for the energy per
//! slot: at each x, the 90% interval of the mean over seeds against `V ± 10%` (e.g.
//! `--near 248.05`, the least power times the 1 s slot). With `--training`, each
//! run's y is its mean over its last 100 training episodes instead of the held-out
//! evaluation (the reading of a claim about training).
//!
//! `cargo run --release --example trend -- results/irs_elements eppo --x m`

use airis::study::eval::final_mean;
use airis::study::load_runs;
use airis::study::stats::{Decision, flat, near, slope_test};
use airis::study::summary::{EVAL_METRICS, VERDICT_METRICS, tail_means};
use clap::{Parser, ValueEnum};
use std::path::PathBuf;

/// What a run's x is.
#[derive(Debug, Clone, Copy, ValueEnum)]
enum Axis {
    /// The IRS's elements, rows x cols.
    M,
    /// The number of users.
    Users,
}

#[derive(Debug, Parser)]
struct Args {
    /// A study folder of finished runs with `eval.csv`, e.g. `results/irs_elements`.
    study: PathBuf,
    /// The variant (its slug, e.g. `eppo`).
    variant: String,
    /// The x of the slope.
    #[arg(long, value_enum)]
    x: Axis,
    /// Judge "the energy per slot is near V" (rule 3c) at each x.
    #[arg(long)]
    near: Option<f64>,
    /// Each run's y from its last 100 training episodes, not the held-out evaluation.
    #[arg(long)]
    training: bool,
}

fn main() -> std::process::ExitCode {
    airis::cli::main(run_main)
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

fn run_main() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    let runs: Vec<_> = load_runs(&args.study)?.into_iter().filter(|r| r.spec.variant.slug() == args.variant).collect();
    if runs.len() < 3 || runs.iter().any(|r| r.eval.is_empty()) {
        return Err(format!(
            "variant `{}`: {} run(s) in {}, each needs eval.csv; a slope needs 3 or more",
            args.variant,
            runs.len(),
            args.study.display()
        )
        .into());
    }
    let x: Vec<f64> = runs
        .iter()
        .map(|r| match args.x {
            Axis::M => (r.spec.scenario.channel.rows * r.spec.scenario.channel.cols) as f64,
            Axis::Users => r.spec.scenario.users_m.len() as f64,
        })
        .collect();
    let mut xs = x.clone();
    xs.sort_by(f64::total_cmp);
    xs.dedup();
    if xs.len() < 2 {
        return Err(format!(
            "variant `{}`: every run has x = {}; a slope needs 2 or more values of x",
            args.variant, xs[0]
        )
        .into());
    }
    println!(
        "{} in {}: slope per unit of x over {} runs, {}",
        args.variant,
        args.study.display(),
        runs.len(),
        if args.training { "training (last 100 episodes)" } else { "held-out final policy" }
    );
    let rows: Vec<Vec<_>> = runs.iter().map(|r| r.rows.clone()).collect();
    let columns: Vec<(&str, Vec<f64>)> = if args.training {
        VERDICT_METRICS.iter().map(|(label, f)| (*label, tail_means(&rows, 100, *f))).collect()
    } else {
        EVAL_METRICS.iter().map(|(label, f)| (*label, runs.iter().map(|r| final_mean(&r.eval, *f)).collect())).collect()
    };
    let word = |d: Decision| match d {
        Decision::Confirmed => "confirmed",
        Decision::Contradicted => "contradicted",
        Decision::NotConfirmed => "not confirmed",
    };
    for (label, y) in &columns {
        let s = slope_test(&x, y);
        let verdict = if s.lo > 0.0 {
            "rises"
        } else if s.hi < 0.0 {
            "falls"
        } else {
            "no trend decided"
        };
        let at = |v: f64| -> Vec<f64> { x.iter().zip(y).filter(|(a, _)| **a == v).map(|(_, b)| *b).collect() };
        let means: Vec<String> = xs.iter().map(|v| format!("{v}: {:.3}", mean(&at(*v)))).collect();
        println!(
            "  {label:<19} slope {:+.5} [{:+.5}, {:+.5}]  {verdict}  (means {})",
            s.estimate,
            s.lo,
            s.hi,
            means.join(", ")
        );
        let (s90, d) = flat(&x, y, mean(&at(xs[0])));
        println!(
            "  {:<19} flat (3b): 90% slope [{:+.5}, {:+.5}] x range {} within ±10% of {:.3}: {}",
            "",
            s90.lo,
            s90.hi,
            xs[xs.len() - 1] - xs[0],
            mean(&at(xs[0])),
            word(d)
        );
        if let (Some(v), true) = (args.near, label.starts_with("energy")) {
            for xv in &xs {
                let (iv, d) = near(&at(*xv), v);
                println!("  {:<19} near {v} (3c) at {xv}: 90% [{:.3}, {:.3}]: {}", "", iv.lo, iv.hi, word(d));
            }
        }
    }
    Ok(())
}
