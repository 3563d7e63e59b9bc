//! The numbers that docs/reproduction.md's bullets quote, recomputed from the
//! committed results: each phrase below must appear in the document exactly as the
//! logs give it (issue 45: four bullets had drifted from the tables, and the planners'
//! energies from the lattice planners that replaced the beam search). The tables
//! themselves are checked by `tests/results.rs`.

use airis::study::eval::final_rows;
use airis::study::planners::load_planners;
use airis::study::summary::{convergence_episode, welch_ci95};
use airis::study::{LoadedRun, load_runs};
use std::path::{Path, PathBuf};

/// The least power of level flight, in W (docs/model.md 3): the least slot energy
/// at t_d = 1 s, in J.
const LEAST_J: f64 = 248.05;

fn results() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("results")
}

fn doc() -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/reproduction.md")).unwrap()
}

/// The runs of `variant` (its slug) on `scenario` (its slug) in a committed study.
fn runs(study: &str, variant: &str, scenario: &str) -> Vec<LoadedRun> {
    let all = load_runs(&results().join(study)).unwrap();
    let want = format!("{variant}__{scenario}__s");
    let mine: Vec<LoadedRun> =
        all.into_iter().filter(|r| r.dir.file_name().unwrap().to_string_lossy().starts_with(&want)).collect();
    assert!(!mine.is_empty(), "{study}: no runs of {want}*");
    mine
}

/// Each run's held-out score of `metric`: the mean over the final evaluation.
fn held_out(rs: &[LoadedRun], metric: fn(&airis::env::uav_irs::metrics::EvalEpisode) -> f64) -> Vec<f64> {
    rs.iter()
        .map(|r| {
            let f = final_rows(&r.eval);
            f.iter().map(|e| metric(&e.m)).sum::<f64>() / f.len() as f64
        })
        .collect()
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

/// The causal planner's mean `metric` over the held-out episodes of `scenario`.
fn causal(study: &str, scenario: &str, metric: fn(&airis::env::uav_irs::metrics::EvalEpisode) -> f64) -> f64 {
    let ps = load_planners(&results().join(study), scenario).unwrap();
    let p = ps.iter().find(|p| p.name == "causal").unwrap();
    p.rows.iter().map(|r| metric(&r.m)).sum::<f64>() / p.rows.len() as f64
}

fn range(v: &[f64]) -> (f64, f64) {
    (v.iter().copied().fold(f64::INFINITY, f64::min), v.iter().copied().fold(f64::NEG_INFINITY, f64::max))
}

#[test]
fn the_bullets_quote_what_the_committed_logs_give() {
    let text = doc();
    let mut phrases = Vec::new();
    // NECSA's convergence against PPO (ablation, episodes to 90% of the rise).
    let conv = |rs: &[LoadedRun]| -> Vec<f64> {
        rs.iter()
            .filter_map(|r| convergence_episode(&r.rows.iter().map(|e| e.ret).collect::<Vec<_>>(), 50))
            .map(|e| e as f64)
            .collect()
    };
    let (d, h) = welch_ci95(
        &conv(&runs("ablation", "ppo_necsa", "single_user")),
        &conv(&runs("ablation", "ppo", "single_user")),
    );
    phrases.push(format!("{d:+.1} episodes [{:+.0}, {:+.0}] to 90% of the rise", d - h, d + h));
    // The largest gain of EPPO over PPO+PC the data allow, in PPO+PC's return.
    let ret = |e: &airis::env::uav_irs::metrics::EvalEpisode| e.ret;
    let pc = held_out(&runs("single_user", "ppo_pc", "single_user"), ret);
    let (d, h) = welch_ci95(&held_out(&runs("single_user", "eppo", "single_user"), ret), &pc);
    phrases.push(format!("a gain above {:.1} ({:.1}% of PPO+PC's return)", d + h, 100.0 * (d + h) / mean(&pc)));
    // The planners' energy across M.
    let energy = |e: &airis::env::uav_irs::metrics::EvalEpisode| e.energy_j;
    let speed = |e: &airis::env::uav_irs::metrics::EvalEpisode| e.speed_m_s;
    let ms: Vec<f64> =
        ["m_16", "m_36", "m_64", "m_100", "m_144"].iter().map(|m| causal("irs_elements", m, energy)).collect();
    let (lo, hi) = range(&ms);
    phrases.push(format!("the causal planner flies at {lo:.1} to {hi:.1} J at every M"));
    // One user: the causal planner against the least power.
    let one = causal("single_user", "single_user", energy);
    phrases.push(format!(
        "the causal planner flies at {one:.1} J, {:.1} J ({:.1}%) above",
        one - LEAST_J,
        100.0 * (one / LEAST_J - 1.0)
    ));
    // 2 to 5 users: the planners' energy and speed, and EPPO's energy above them.
    let users = ["2_users", "3_users", "4_users", "5_users"];
    let pe: Vec<f64> = users.iter().map(|u| causal("user_count", u, energy)).collect();
    let ps: Vec<f64> = users.iter().map(|u| causal("user_count", u, speed)).collect();
    let ee: Vec<f64> = users.iter().map(|u| mean(&held_out(&runs("user_count", "eppo", u), energy))).collect();
    let ((elo, ehi), (slo, shi)) = (range(&pe), range(&ps));
    phrases.push(format!("the causal planner {elo:.1} to {ehi:.1} J at {slo:.1} to {shi:.1} m/s"));
    let above: Vec<f64> = pe.iter().map(|e| 100.0 * (e / LEAST_J - 1.0)).collect();
    let (alo, ahi) = range(&above);
    phrases.push(format!("at {elo:.1} to {ehi:.1} J ({alo:.1}% to {ahi:.1}% above the least power"));
    let over: Vec<f64> = ee.iter().zip(&pe).map(|(l, p)| 100.0 * (l / p - 1.0)).collect();
    let (olo, ohi) = range(&over);
    phrases.push(format!("{olo:.1}% to {ohi:.1}% above the causal planner's"));
    let missing: Vec<&String> = phrases.iter().filter(|p| !text.contains(p.as_str())).collect();
    assert!(missing.is_empty(), "docs/reproduction.md does not quote what the logs give: {missing:#?}");
}
