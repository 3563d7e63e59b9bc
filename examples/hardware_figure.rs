//! The figures and the table of the `irs_hardware` study (issue 44): the held-out
//! return and rate of the final policies, and of the causal planner, against the
//! phase resolution b (1, 2, 3 bits and continuous) and against the CSI error variance
//! (0, then `airis::studies::IRS_HARDWARE_CSI_VARIANCES`), with the practical
//! amplitude beside the ideal surface in the table. Means over seeds with Student's t
//! 95% intervals (the planner: over the held-out episodes).
//!
//! Writes `hardware_bits.svg` and `hardware_csi.svg` (return and rate, two files
//! each) into the study's `figures/`, and prints the table as markdown.
//!
//! `cargo run --release --example hardware_figure -- results/irs_hardware`

use airis::study::eval::final_mean;
use airis::study::planners::load_planners;
use airis::study::plot::{IntervalSeries, intervals};
use airis::study::summary::mean_ci95;
use airis::study::{LoadedRun, load_runs};
use clap::Parser;
use std::path::{Path, PathBuf};

#[derive(Debug, Parser)]
struct Args {
    /// The study folder (finished runs with `eval.csv`, and `planners/`).
    study: PathBuf,
}

/// A mean with its 95% interval `(mean, lo, hi)`, where there are values.
type Point = Option<(f64, f64, f64)>;

/// An x axis: its file tag, its label, and its ticks as (scenario, tick label).
type Axis = (&'static str, &'static str, Vec<(String, String)>);

/// A figure of merit of a held-out episode: its name, unit and accessor.
type Metric = (&'static str, &'static str, fn(&airis::env::uav_irs::metrics::EvalEpisode) -> f64);

const METRICS: [Metric; 2] =
    [("return", "held-out return", |m| m.ret), ("rate", "held-out rate (Mbit/s)", |m| m.rate_mbps)];

fn main() -> std::process::ExitCode {
    airis::cli::main(|| run(&Args::parse()))
}

/// `(mean, lo, hi)` of the per-seed final held-out means of `variant` on `scenario`.
fn learner(
    runs: &[LoadedRun],
    variant: &str,
    scenario: &str,
    f: fn(&airis::env::uav_irs::metrics::EvalEpisode) -> f64,
) -> Point {
    let per_seed: Vec<f64> = runs
        .iter()
        .filter(|r| r.spec.variant.name == variant && r.spec.scenario_name == scenario && !r.eval.is_empty())
        .map(|r| final_mean(&r.eval, f))
        .collect();
    interval(&per_seed)
}

fn interval(v: &[f64]) -> Point {
    if v.is_empty() {
        return None;
    }
    let (m, h) = mean_ci95(v);
    let h = if h.is_finite() { h } else { 0.0 };
    Some((m, m - h, m + h))
}

/// The causal planner's `(mean, lo, hi)` over its held-out episodes on `scenario`.
fn planner(
    dir: &Path,
    scenario: &str,
    f: fn(&airis::env::uav_irs::metrics::EvalEpisode) -> f64,
) -> Result<Point, Box<dyn std::error::Error>> {
    let ps = load_planners(dir, scenario)?;
    Ok(ps
        .iter()
        .find(|p| p.name == "causal")
        .and_then(|p| interval(&p.rows.iter().map(|r| f(&r.m)).collect::<Vec<_>>())))
}

fn run(args: &Args) -> Result<(), Box<dyn std::error::Error>> {
    let def = airis::studies::irs_hardware()?;
    let runs = load_runs(&args.study)?;
    let variants: Vec<String> = def.variants.iter().map(|v| v.name.clone()).collect();
    let csi: Vec<String> = airis::studies::IRS_HARDWARE_CSI_VARIANCES.iter().map(|s| format!("csi_{s}")).collect();
    let axes: [Axis; 2] = [
        (
            "bits",
            "phase resolution b",
            vec![
                ("1_bit".into(), "1 bit".into()),
                ("2_bits".into(), "2 bits".into()),
                ("3_bits".into(), "3 bits".into()),
                ("single_user".into(), "continuous".into()),
            ],
        ),
        (
            "csi",
            "CSI error variance (normalised)",
            std::iter::once(("single_user".to_string(), "0".to_string()))
                .chain(
                    csi.iter()
                        .zip(airis::studies::IRS_HARDWARE_CSI_VARIANCES)
                        .map(|(n, s)| (n.clone(), format!("{s}"))),
                )
                .collect(),
        ),
    ];
    let fig = args.study.join("figures");
    std::fs::create_dir_all(&fig)?;
    for (file, x_label, ticks) in &axes {
        for (mname, unit, f) in METRICS {
            let mut series: Vec<IntervalSeries> = variants
                .iter()
                .map(|v| IntervalSeries {
                    name: v.clone(),
                    points: ticks.iter().map(|(s, _)| learner(&runs, v, s, f)).collect(),
                })
                .collect();
            let mut pts = Vec::new();
            for (s, _) in ticks {
                pts.push(planner(&args.study, s, f)?);
            }
            series.push(IntervalSeries { name: "causal planner".into(), points: pts });
            let path = fig.join(format!("hardware_{file}_{mname}.svg"));
            let names: Vec<String> = ticks.iter().map(|(_, t)| t.clone()).collect();
            intervals(&path, &format!("irs_hardware: {unit} against the {x_label}"), (x_label, unit), &names, &series)?;
            println!("wrote {}", path.display());
        }
    }
    // The table: every scenario, every variant, return and rate with 95% intervals.
    let mut header = String::from("| surface |");
    for v in variants.iter().map(String::as_str).chain(["causal planner"]) {
        header.push_str(&format!(" {v} return | {v} rate |"));
    }
    println!("\n{header}");
    println!("|---|{}", "---|".repeat(2 * (variants.len() + 1)));
    let cell = |p: Point| p.map_or("-".to_string(), |(m, a, b)| format!("{m:.2} [{a:.2}, {b:.2}]"));
    for (s, _) in &def.scenarios {
        let mut row = format!("| {s} |");
        for v in &variants {
            for (_, _, f) in METRICS {
                row.push_str(&format!(" {} |", cell(learner(&runs, v, s, f))));
            }
        }
        for (_, _, f) in METRICS {
            row.push_str(&format!(" {} |", cell(planner(&args.study, s, f)?)));
        }
        println!("{row}");
    }
    Ok(())
}
