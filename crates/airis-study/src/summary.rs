//! Markdown summary tables: the final-N-episode mean ± std per variant and metric.

use crate::log::EpisodeRow;

/// One line of the summary: a variant and its runs (one row list per seed).
#[derive(Debug, Clone)]
pub struct SummaryInput {
    /// Variant name.
    pub name: String,
    /// Each seed's episode rows.
    pub seeds: Vec<Vec<EpisodeRow>>,
    /// Each seed's training wall time, in seconds.
    pub wall_s: Vec<f64>,
}

/// A metric column: its header and how to read it from a row.
type Metric = (&'static str, fn(&EpisodeRow) -> f64);

fn mean_std(v: &[f64]) -> (f64, f64) {
    let n = v.len().max(1) as f64;
    let m = v.iter().sum::<f64>() / n;
    let s = (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / n).sqrt();
    (m, s)
}

/// The convergence episode of one run: the first episode at which the trailing
/// `window`-episode mean return has covered 90% of its rise from the first window to
/// the mean of the last `window` episodes. `None` when the run is shorter than two
/// windows or never rose.
///
/// ```
/// use airis_study::summary::convergence_episode;
/// // A return that ramps from 0 to 10 over episodes 0..100, then stays at 10.
/// let r: Vec<f64> = (0..300).map(|e| (e as f64 / 10.0).min(10.0)).collect();
/// // Window 10: the trailing mean first reaches 0.45 + 0.9 (10 - 0.45) = 9.05 at 95.
/// assert_eq!(convergence_episode(&r, 10), Some(95));
/// ```
pub fn convergence_episode(returns: &[f64], window: usize) -> Option<usize> {
    let w = window.max(1);
    if returns.len() < 2 * w {
        return None;
    }
    let mean = |s: &[f64]| s.iter().sum::<f64>() / s.len() as f64;
    let start = mean(&returns[..w]);
    let end = mean(&returns[returns.len() - w..]);
    if end <= start {
        return None;
    }
    let level = start + 0.9 * (end - start);
    (w - 1..returns.len()).find(|&e| mean(&returns[e + 1 - w..=e]) >= level)
}

/// The table: for each variant, over seeds, the mean of each metric over each
/// seed's last `last` episodes, as `mean ± std` (std across seeds), then the
/// [`convergence_episode`] of the return (window 50; `-` when a seed has none).
pub fn table(inputs: &[SummaryInput], last: usize) -> String {
    let metrics: [Metric; 8] = [
        ("return", |r| r.ret),
        ("rate (Mbit/s)", |r| r.rate_mbps),
        ("energy (J/slot)", |r| r.energy_per_slot_j()),
        ("violations/episode", |r| r.violations),
        ("speed (m/s)", |r| r.speed_m_s),
        ("clipped fraction", |r| r.clipped_frac),
        ("fairness", |r| r.fairness),
        ("SU LoS fraction", |r| r.source_los),
    ];
    let mut s = String::from("| variant | seeds | episodes |");
    for (m, _) in &metrics {
        s.push_str(&format!(" {m} |"));
    }
    s.push_str(" episodes to 90% of the rise | wall time per 100 episodes (s) |\n|---|---|---|");
    for _ in &metrics {
        s.push_str("---|");
    }
    s.push_str("---|---|\n");
    for inp in inputs {
        let eps = inp.seeds.iter().map(Vec::len).min().unwrap_or(0);
        s.push_str(&format!("| {} | {} | {} |", inp.name, inp.seeds.len(), eps));
        for (_, f) in &metrics {
            let per_seed: Vec<f64> = inp
                .seeds
                .iter()
                .map(|rows| {
                    let tail = &rows[rows.len().saturating_sub(last)..];
                    tail.iter().map(f).sum::<f64>() / tail.len().max(1) as f64
                })
                .collect();
            let (m, sd) = mean_std(&per_seed);
            s.push_str(&format!(" {m:.4} ± {sd:.4} |"));
        }
        let conv: Vec<f64> = inp
            .seeds
            .iter()
            .filter_map(|rows| convergence_episode(&rows.iter().map(|r| r.ret).collect::<Vec<_>>(), 50))
            .map(|e| e as f64)
            .collect();
        if conv.len() == inp.seeds.len() {
            let (m, sd) = mean_std(&conv);
            s.push_str(&format!(" {m:.0} ± {sd:.0} |"));
        } else {
            s.push_str(" - |");
        }
        let per100: Vec<f64> =
            inp.seeds.iter().zip(&inp.wall_s).map(|(r, w)| 100.0 * w / r.len().max(1) as f64).collect();
        let (m, sd) = mean_std(&per100);
        s.push_str(&format!(" {m:.1} ± {sd:.1} |\n"));
    }
    s
}
