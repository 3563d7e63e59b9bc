//! The statistics of [`airis_study::stats`] on scores read from standard input, as
//! JSON, for the cross-check against rliable and scipy
//! (`crates/airis-py/tests/test_stats_against_rliable.py`).
//!
//! Input: `{"x": [[run][task]], "y": [[run][task]], "reps": N, "seed": S,
//! "margin": M, "trend_x": [...], "trend_y": [...]}`. Output: one JSON object with the
//! IQMs, the probability of improvement, their stratified bootstrap intervals, the
//! Welch and TOST intervals of the first task, and the slope test.

use airis_study::stats::{iqm, probability_of_improvement, slope_test, stratified_bootstrap_ci, tost, welch};
use serde::Deserialize;

#[derive(Deserialize)]
struct Input {
    x: Vec<Vec<f64>>,
    y: Vec<Vec<f64>>,
    reps: usize,
    seed: u64,
    margin: f64,
    trend_x: Vec<f64>,
    trend_y: Vec<f64>,
}

fn main() {
    let mut text = String::new();
    if let Err(e) = std::io::Read::read_to_string(&mut std::io::stdin(), &mut text) {
        eprintln!("stdin: {e}");
        std::process::exit(2);
    }
    let input: Input = match serde_json::from_str(&text) {
        Ok(i) => i,
        Err(e) => {
            eprintln!("input: {e}");
            std::process::exit(2);
        }
    };
    let (x, y) = (&input.x, &input.y);
    let iv = |i: airis_study::stats::Interval| [i.estimate, i.lo, i.hi];
    let ix = stratified_bootstrap_ci(&[x], |s| iqm(s[0]), input.reps, 0.95, input.seed);
    let poi =
        stratified_bootstrap_ci(&[x, y], |s| probability_of_improvement(s[0], s[1]), input.reps, 0.95, input.seed);
    let first = |s: &[Vec<f64>]| s.iter().map(|r| r[0]).collect::<Vec<f64>>();
    let (t, eq) = tost(&first(x), &first(y), input.margin);
    let out = serde_json::json!({
        "iqm_x": iqm(x),
        "iqm_y": iqm(y),
        "poi": probability_of_improvement(x, y),
        "iqm_x_ci": iv(ix),
        "poi_ci": iv(poi),
        "welch95": iv(welch(&first(x), &first(y), 0.95)),
        "tost90": iv(t),
        "equivalent": eq,
        "slope": iv(slope_test(&input.trend_x, &input.trend_y)),
    });
    println!("{out}");
}
