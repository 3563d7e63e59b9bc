//! The statistics rule of `docs/reproduction.md` applied to two variants of a study,
//! on the protocol's held-out evaluations of their final policies (`eval.csv`).
//!
//! Each seed contributes its mean over the held-out episodes. For each figure it
//! prints `A - B` with Welch's 95% interval, the stratified bootstrap 95% interval of
//! the IQM difference (rliable's, 10,000 resamples, seed 0), the probability that A
//! improves on B with its bootstrap interval, and the TOST 90% interval against the
//! margin (a fraction of B's mean); then the rule's verdict: **A above B** or **A
//! below B** (Welch and the bootstrap both exclude 0), **equivalent** (TOST), or
//! **undecided** (with the smallest difference the data exclude).
//!
//! `cargo run --release --example verdict -- results/planner_gap eppo ppo_pc --margin 0.1`
//!
//! With `--b-scenario`, B's runs come from another scenario of the study than A's
//! (`--scenario`): the cost of a scenario for one variant, e.g.
//! `verdict results/irs_hardware eppo eppo --scenario 1_bit --b-scenario single_user`.

use airis::study::eval::final_mean;
use airis::study::stats::{iqm, probability_of_improvement, stratified_bootstrap_ci, tost, welch};
use airis::study::summary::EVAL_METRICS;
use airis::study::{load_runs, slug};
use clap::Parser;
use std::path::PathBuf;

#[derive(Debug, Parser)]
struct Args {
    /// A study folder of finished runs with `eval.csv`, e.g. `results/planner_gap`.
    study: PathBuf,
    /// Variant A (its slug, e.g. `eppo`).
    a: String,
    /// Variant B.
    b: String,
    /// Only the runs of this scenario (its slug).
    #[arg(long)]
    scenario: Option<String>,
    /// B's runs from this scenario instead (its slug; default: `--scenario`).
    #[arg(long)]
    b_scenario: Option<String>,
    /// The equivalence margin, as a fraction of |mean B|.
    #[arg(long, default_value_t = 0.1)]
    margin: f64,
}

fn main() -> std::process::ExitCode {
    airis::cli::main(run_main)
}

fn run_main() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    if !(args.margin.is_finite() && args.margin > 0.0) {
        return Err(format!("--margin {}: must be positive and finite", args.margin).into());
    }
    let runs = load_runs(&args.study)?;
    let b_scenario = args.b_scenario.as_ref().or(args.scenario.as_ref());
    let chosen = |variant: &str, scenario: Option<&String>| -> Vec<&airis::study::LoadedRun> {
        runs.iter()
            .filter(|r| r.spec.variant.slug() == variant)
            .filter(|r| scenario.is_none_or(|s| slug(&r.spec.scenario_name) == *s))
            .collect()
    };
    let (runs_a, runs_b) = (chosen(&args.a, args.scenario.as_ref()), chosen(&args.b, b_scenario));
    let per_seed = |rs: &[&airis::study::LoadedRun], f: fn(&airis::env::uav_irs::metrics::EvalEpisode) -> f64| {
        rs.iter().map(|r| final_mean(&r.eval, f)).collect::<Vec<f64>>()
    };
    for (variant, rs) in [(&args.a, &runs_a), (&args.b, &runs_b)] {
        let with_eval = rs.iter().filter(|r| !r.eval.is_empty()).count();
        if rs.len() < 2 || with_eval < rs.len() {
            return Err(format!(
                "variant `{variant}`: {} run(s), {with_eval} with eval.csv in {}; the rule needs 2 or more evaluated seeds",
                rs.len(),
                args.study.display()
            )
            .into());
        }
    }
    let on = |s: Option<&String>| s.map_or(String::new(), |s| format!(" ({s})"));
    println!(
        "{}{} - {}{} on the held-out evaluations (margin {} of |mean B|):",
        args.a,
        on(args.scenario.as_ref()),
        args.b,
        on(b_scenario),
        args.margin
    );
    for (label, f) in EVAL_METRICS {
        let (a, b) = (per_seed(&runs_a, f), per_seed(&runs_b, f));
        let col = |v: &[f64]| v.iter().map(|x| vec![*x]).collect::<Vec<_>>();
        let (ca, cb) = (col(&a), col(&b));
        let w = welch(&a, &b, 0.95);
        let boot = stratified_bootstrap_ci(&[&ca, &cb], |s| iqm(s[0]) - iqm(s[1]), 10_000, 0.95, 0);
        let poi = stratified_bootstrap_ci(&[&ca, &cb], |s| probability_of_improvement(s[0], s[1]), 10_000, 0.95, 0);
        let mb = b.iter().sum::<f64>() / b.len() as f64;
        let margin = args.margin * mb.abs();
        let (t, equivalent) = tost(&a, &b, margin);
        let verdict = if w.lo > 0.0 && boot.lo > 0.0 {
            "A above B".to_string()
        } else if w.hi < 0.0 && boot.hi < 0.0 {
            "A below B".to_string()
        } else if equivalent {
            format!("equivalent within ±{margin:.3}")
        } else {
            format!("undecided: |A - B| > {:.3} excluded", w.lo.abs().max(w.hi.abs()))
        };
        println!(
            "  {label:<16} Welch {:+.3} [{:+.3}, {:+.3}]  IQM diff {:+.3} [{:+.3}, {:+.3}]  P(A>B) {:.2} [{:.2}, {:.2}]  TOST90 [{:+.3}, {:+.3}]  {verdict}",
            w.estimate, w.lo, w.hi, boot.estimate, boot.lo, boot.hi, poi.estimate, poi.lo, poi.hi, t.lo, t.hi
        );
    }
    Ok(())
}
