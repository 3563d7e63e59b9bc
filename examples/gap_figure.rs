//! The learning curves of issue 28's best variant (`configs/airis_ppo.toml`, the runs
//! `teacher_vel_s*` of `results/diag_issue28`), of EPPO with the same observation
//! flags (`eppo_relative_los_s*`) and of the paper's EPPO (`results/planner_gap`),
//! with the causal and clairvoyant planners' mean held-out returns as flat lines, in
//! one figure: `results/diag_issue28/figures/gap_curves.svg`.
//!
//! Training episodes and held-out episodes are drawn from the same distribution; the
//! curves are training returns smoothed over 50 episodes, the mean over seeds with a
//! band of one standard deviation.
//!
//! ```text
//! cargo run --release --example gap_figure
//! ```

use airis::study::planners::load_planners;
use airis::study::plot::{Series, curves};
use airis::study::{LoadedRun, load_runs};
use std::path::Path;

fn main() -> std::process::ExitCode {
    airis::cli::main(run_main)
}

/// The training returns of the runs whose folder name starts with `prefix`.
fn series(runs: &[LoadedRun], prefix: &str, name: &str) -> Result<Series, String> {
    let seeds: Vec<Vec<f64>> = runs
        .iter()
        .filter(|r| r.dir.file_name().is_some_and(|f| f.to_string_lossy().starts_with(prefix)))
        .map(|r| r.rows.iter().map(|e| e.ret).collect())
        .collect();
    if seeds.is_empty() {
        return Err(format!("no runs named {prefix}*"));
    }
    Ok(Series { name: name.into(), seeds })
}

fn run_main() -> Result<(), Box<dyn std::error::Error>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("results");
    let diag = load_runs(&root.join("diag_issue28"))?;
    let gap = load_runs(&root.join("planner_gap"))?;
    let mut all = vec![
        series(&diag, "teacher_vel_s", "AIRIS-PPO (teacher, relative, LoS, moves)")?,
        series(&diag, "eppo_relative_los_s", "EPPO (relative, LoS)")?,
        series(&gap, "eppo__", "EPPO (paper's state)")?,
    ];
    let n = all.iter().flat_map(|s| s.seeds.iter().map(Vec::len)).max().unwrap_or(0);
    for p in load_planners(&root.join("planner_gap"), "single_user")? {
        let mean = p.rows.iter().map(|r| r.m.ret).sum::<f64>() / p.rows.len().max(1) as f64;
        println!("{} planner: mean held-out return {mean:.2} over {} episodes", p.name, p.rows.len());
        all.push(Series { name: format!("{} planner (held-out mean)", p.name), seeds: vec![vec![mean; n]] });
    }
    let out = root.join("diag_issue28/figures");
    std::fs::create_dir_all(&out)?;
    let path = out.join("gap_curves.svg");
    curves(&path, "Single user: learners against the planners", "episode return", &all, 50)?;
    println!("wrote {}", path.display());
    Ok(())
}
