//! Differences between variants of a committed study, for `docs/reproduction.md`'s
//! pairwise verdicts: for each variant after the first, `first - other` in return,
//! rate, energy per slot and violations per episode. Each seed contributes its mean
//! over its last 100 episodes; the difference of the seed means comes with its
//! Welch 95% interval ([`airis::study::summary::welch_ci95`]). An interval that
//! excludes 0 is beyond the seed spread. The last row is the episodes to 90% of the rise
//! ([`airis::study::summary::convergence_episode`], window 50), over the seeds that
//! have one. `--upto E` cuts every log after episode E first, for a claim about a
//! point in training (the mean over episodes E - last + 1 to E).
//!
//! `cargo run --release --example compare -- results/single_user eppo ppo ddpg`;
//! `--scenario 5_users` picks one scenario of a study that has several.

use airis::study::log::EpisodeRow;
use airis::study::summary::{VERDICT_METRICS, convergence_episode, tail_means, welch_ci95};
use airis::study::{load_runs, slug};
use clap::Parser;
use std::path::PathBuf;

/// Prints the Welch differences between the first variant and each of the others.
#[derive(Debug, Parser)]
struct Args {
    /// A study folder of finished runs, e.g. `results/single_user`.
    study: PathBuf,
    /// The variant to compare (its slug, e.g. `eppo`).
    first: String,
    /// The variants to compare it with.
    #[arg(required = true)]
    others: Vec<String>,
    /// Only the runs of this scenario (its slug, e.g. `5_users`).
    #[arg(long)]
    scenario: Option<String>,
    /// Episodes at the end of each seed's log that make its mean.
    #[arg(long, default_value_t = 100)]
    last: usize,
    /// Cut every log after this episode first (default: the whole log).
    #[arg(long)]
    upto: Option<usize>,
}

fn main() -> std::process::ExitCode {
    airis::cli::main(run_main)
}

fn run_main() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    let runs = load_runs(&args.study)?;
    // Each seed's episode rows of one variant, and the run folders they came from.
    let seeds = |variant: &str| -> Result<(Vec<Vec<EpisodeRow>>, Vec<String>), String> {
        let mine: Vec<_> = runs
            .iter()
            .filter(|r| r.spec.variant.slug() == variant)
            .filter(|r| args.scenario.as_ref().is_none_or(|s| slug(&r.spec.scenario_name) == *s))
            .collect();
        if mine.len() < 2 {
            return Err(format!(
                "variant `{variant}`: {} finished run(s) in {}{}; an interval needs 2 or more seeds",
                mine.len(),
                args.study.display(),
                args.scenario.as_ref().map_or(String::new(), |s| format!(" for scenario `{s}`")),
            ));
        }
        let mut scenarios: Vec<String> = mine.iter().map(|r| slug(&r.spec.scenario_name)).collect();
        scenarios.dedup();
        if scenarios.len() > 1 {
            return Err(format!(
                "variant `{variant}` has runs of several scenarios ({}): pick one with --scenario",
                scenarios.join(", ")
            ));
        }
        let names = mine.iter().map(|r| r.dir.file_name().unwrap_or_default().to_string_lossy().into_owned());
        let upto = |rows: &[EpisodeRow]| rows[..args.upto.unwrap_or(rows.len()).min(rows.len())].to_vec();
        Ok((mine.iter().map(|r| upto(&r.rows)).collect(), names.collect()))
    };
    let (a, names) = seeds(&args.first)?;
    println!("{}: {}", args.first, names.join(", "));
    for other in &args.others {
        let (b, names) = seeds(other)?;
        println!("\n{} - {other} ({}):", args.first, names.join(", "));
        for (label, f) in VERDICT_METRICS {
            let (d, h) = welch_ci95(&tail_means(&a, args.last, f), &tail_means(&b, args.last, f));
            let verdict = if d - h > 0.0 || d + h < 0.0 { "beyond the spread" } else { "inside the spread" };
            println!("  {label:<19} {d:+10.3} [{:+.3}, {:+.3}]  {verdict}", d - h, d + h);
        }
        let conv = |v: &[Vec<EpisodeRow>]| -> Vec<f64> {
            v.iter()
                .filter_map(|rows| convergence_episode(&rows.iter().map(|r| r.ret).collect::<Vec<_>>(), 50))
                .map(|e| e as f64)
                .collect()
        };
        let (ca, cb) = (conv(&a), conv(&b));
        if ca.len() >= 2 && cb.len() >= 2 {
            let (d, h) = welch_ci95(&ca, &cb);
            let verdict = if d - h > 0.0 || d + h < 0.0 { "beyond the spread" } else { "inside the spread" };
            println!(
                "  {:<27} {d:+10.1} [{:+.1}, {:+.1}]  {verdict} ({} and {} seeds)",
                "episodes to 90% of the rise",
                d - h,
                d + h,
                ca.len(),
                cb.len()
            );
        }
    }
    Ok(())
}
