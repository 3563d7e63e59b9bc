//! Rule 3 of `docs/reproduction.md` (a trend claim) applied to one variant of a
//! study over its scenarios: the least-squares slope of each held-out figure of the
//! final policy against x, the number of IRS elements M (`--x m`, Fig. 9) or of users
//! (`--x users`, Fig. 10), over all runs (one point per seed), with its 95% interval
//! (Student's t, n - 2 degrees of freedom); **rises** or **falls** when the interval
//! excludes 0, otherwise **no trend decided**. The per-x means are printed beside it.
//!
//! `cargo run --release --example trend -- results/irs_elements eppo --x m`

use airis::study::eval::final_mean;
use airis::study::load_runs;
use airis::study::stats::slope_test;
use airis::study::summary::EVAL_METRICS;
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
}

fn main() -> std::process::ExitCode {
    airis::cli::main(run_main)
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
        "{} in {}: slope per unit of x over {} runs, held-out final policy",
        args.variant,
        args.study.display(),
        runs.len()
    );
    for (label, f) in EVAL_METRICS {
        let y: Vec<f64> = runs.iter().map(|r| final_mean(&r.eval, f)).collect();
        let s = slope_test(&x, &y);
        let verdict = if s.lo > 0.0 {
            "rises"
        } else if s.hi < 0.0 {
            "falls"
        } else {
            "no trend decided"
        };
        let means: Vec<String> = xs
            .iter()
            .map(|v| {
                let at: Vec<f64> = x.iter().zip(&y).filter(|(a, _)| *a == v).map(|(_, b)| *b).collect();
                format!("{v}: {:.3}", at.iter().sum::<f64>() / at.len() as f64)
            })
            .collect();
        println!(
            "  {label:<16} slope {:+.5} [{:+.5}, {:+.5}]  {verdict}  (means {})",
            s.estimate,
            s.lo,
            s.hi,
            means.join(", ")
        );
    }
    Ok(())
}
