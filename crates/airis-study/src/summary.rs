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
pub type Metric = (&'static str, fn(&EpisodeRow) -> f64);

/// The four measures of the verdicts ([`ci_table`], and the pairwise differences of
/// the `compare` example): return, rate in Mbit/s, energy in J per slot, violations
/// per episode.
pub const VERDICT_METRICS: [Metric; 4] = [
    ("return", |r| r.ret),
    ("rate (Mbit/s)", |r| r.rate_mbps),
    ("energy (J/slot)", |r| r.energy_per_slot_j()),
    ("violations/episode", |r| r.violations),
];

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

/// Each seed's mean of `f` over its last `last` episodes (all of them when a seed
/// has fewer).
///
/// ```
/// use airis_study::log::EpisodeRow;
/// let row = |ret| EpisodeRow { ret, ..EpisodeRow::default() };
/// let seeds = vec![vec![row(1.0), row(3.0), row(5.0)], vec![row(2.0)]];
/// assert_eq!(airis_study::summary::tail_means(&seeds, 2, |r| r.ret), vec![4.0, 2.0]);
/// ```
pub fn tail_means(seeds: &[Vec<EpisodeRow>], last: usize, f: fn(&EpisodeRow) -> f64) -> Vec<f64> {
    seeds
        .iter()
        .map(|rows| {
            let tail = &rows[rows.len().saturating_sub(last)..];
            tail.iter().map(f).sum::<f64>() / tail.len().max(1) as f64
        })
        .collect()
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
            let per_seed = tail_means(&inp.seeds, last, *f);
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

/// The difference of the means of `a` and `b` (`mean a - mean b`) and the
/// half-width of its 95% Welch interval: unequal variances, Welch-Satterthwaite
/// degrees of freedom. The statistic of `docs/reproduction.md`'s pairwise verdicts;
/// NaN for fewer than 2 values on a side, 0 when both sides have no spread.
///
/// ```
/// use airis_study::summary::welch_ci95;
/// // Equal variances 1 and sizes 3: se^2 = 2/3 and df = 4, t = 2.776.
/// let (d, h) = welch_ci95(&[1.0, 2.0, 3.0], &[4.0, 5.0, 6.0]);
/// assert_eq!(d, -3.0);
/// assert!((h - 2.7764 * (2.0f64 / 3.0).sqrt()).abs() < 1e-4);
/// ```
pub fn welch_ci95(a: &[f64], b: &[f64]) -> (f64, f64) {
    let w = crate::stats::welch(a, b, 0.95);
    (w.estimate, 0.5 * (w.hi - w.lo))
}

/// The mean of `v` and the half-width of its 95% interval over seeds (Student's t
/// with `n - 1` degrees of freedom and the sample standard deviation; NaN for one
/// seed).
///
/// ```
/// let (m, h) = airis_study::summary::mean_ci95(&[1.0, 2.0, 3.0]);
/// assert_eq!(m, 2.0);
/// assert!((h - 4.3027 / 3f64.sqrt()).abs() < 1e-4); // sd 1, n 3: t_{0.975, 2} = 4.3027
/// ```
pub fn mean_ci95(v: &[f64]) -> (f64, f64) {
    let n = v.len();
    let m = v.iter().sum::<f64>() / n.max(1) as f64;
    if n < 2 {
        return (m, f64::NAN);
    }
    let sd = (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt();
    (m, crate::stats::t_quantile(0.95, (n - 1) as f64) * sd / (n as f64).sqrt())
}

/// The first episode at which the trailing `window`-episode mean return reaches
/// `frac` of its final level (the mean of the last `window` episodes); `None` when
/// the final level is not positive or the run is shorter than a window.
///
/// ```
/// use airis_study::summary::level_episode;
/// let r: Vec<f64> = (0..300).map(|e| (e as f64 / 10.0).min(10.0)).collect();
/// // Window 10: the trailing mean first reaches 9 at episode 95 (mean of 8.6..=9.5).
/// assert_eq!(level_episode(&r, 10, 0.9), Some(95));
/// ```
pub fn level_episode(returns: &[f64], window: usize, frac: f64) -> Option<usize> {
    let w = window.max(1);
    if returns.len() < w {
        return None;
    }
    let mean = |s: &[f64]| s.iter().sum::<f64>() / s.len() as f64;
    let level = frac * mean(&returns[returns.len() - w..]);
    if level <= 0.0 {
        return None;
    }
    (w - 1..returns.len()).find(|&e| mean(&returns[e + 1 - w..=e]) >= level)
}

/// The verdict statistics per variant: each seed's mean over its last `last`
/// episodes, as the mean and 95% interval over seeds, for the return, the rate, the
/// energy per slot and the violations; then the first episode at which the
/// 50-episode smoothed return reaches 90% of its final level (mean and interval over
/// the seeds that have one, and how many do).
pub fn ci_table(inputs: &[SummaryInput], last: usize) -> String {
    let metrics = VERDICT_METRICS;
    let mut s = String::from("| variant | seeds |");
    for (m, _) in &metrics {
        s.push_str(&format!(" {m} [95% CI] |"));
    }
    s.push_str(" episode at 90% of the final return [95% CI] (seeds) |\n|---|---|");
    for _ in 0..=metrics.len() {
        s.push_str("---|");
    }
    s.push('\n');
    let ci = |v: &[f64], p: usize| {
        let (m, h) = mean_ci95(v);
        // One seed has no interval: say so rather than print NaN.
        if h.is_finite() { format!("{m:.p$} [{:.p$}, {:.p$}]", m - h, m + h) } else { format!("{m:.p$} [one seed]") }
    };
    for inp in inputs {
        s.push_str(&format!("| {} | {} |", inp.name, inp.seeds.len()));
        for (_, f) in &metrics {
            let per_seed = tail_means(&inp.seeds, last, *f);
            s.push_str(&format!(" {} |", ci(&per_seed, 3)));
        }
        let conv: Vec<f64> = inp
            .seeds
            .iter()
            .filter_map(|rows| level_episode(&rows.iter().map(|r| r.ret).collect::<Vec<_>>(), 50, 0.9))
            .map(|e| e as f64)
            .collect();
        if conv.is_empty() {
            s.push_str(" - (0) |\n");
        } else {
            s.push_str(&format!(" {} ({}) |\n", ci(&conv, 0), conv.len()));
        }
    }
    s
}

/// One variant's held-out evaluations: each seed's final-policy rows.
#[derive(Debug, Clone)]
pub struct EvalInput {
    /// Variant name.
    pub name: String,
    /// Each seed's rows of its last evaluation point ([`crate::eval::final_rows`]).
    pub seeds: Vec<Vec<crate::eval::EvalRow>>,
}

/// An evaluation column: its header and how to read it from an episode's figures.
pub type EvalMetric = (&'static str, fn(&airis_env::uav_irs::metrics::EvalEpisode) -> f64);

/// The columns of [`eval_table`].
pub const EVAL_METRICS: [EvalMetric; 6] = [
    ("return", |m| m.ret),
    ("rate (Mbit/s)", |m| m.rate_mbps),
    ("energy (J/slot)", |m| m.energy_j),
    ("speed (m/s)", |m| m.speed_m_s),
    ("blocked", |m| m.blocked),
    ("violations", |m| m.violations),
];

/// The fraction `sum_k ret_k / sum_k planner_k` of a planner's return that `rows`
/// reach, over the episodes both have (NaN when the planner's sum is not positive).
///
/// ```
/// use airis_study::eval::EvalRow;
/// use airis_study::summary::fraction_of;
/// let row = |k, ret| EvalRow { episode: k, m: airis_env::uav_irs::metrics::EvalEpisode { ret, ..Default::default() }, ..Default::default() };
/// let learner = [row(0, 5.0), row(1, 10.0)];
/// let planner = [row(0, 20.0), row(1, 10.0), row(2, 99.0)];
/// assert_eq!(fraction_of(&learner, &planner), 0.5); // 15 / 30; episode 2 is not shared
/// ```
pub fn fraction_of(rows: &[crate::eval::EvalRow], planner: &[crate::eval::EvalRow]) -> f64 {
    let (mut a, mut b) = (0.0, 0.0);
    for r in rows {
        if let Some(p) = planner.iter().find(|p| p.episode == r.episode) {
            a += r.m.ret;
            b += p.m.ret;
        }
    }
    if b > 0.0 { a / b } else { f64::NAN }
}

/// The held-out evaluation table: for each variant, the mean and 95% interval over
/// seeds of each seed's mean over the held-out episodes, and its fraction of each
/// planner's return on the same episodes ([`fraction_of`]); then one row per planner
/// (mean and 95% interval over the episodes).
pub fn eval_table(inputs: &[EvalInput], planners: &[crate::planners::PlannerRows]) -> String {
    let mut s = String::from("| policy | seeds | episodes |");
    for (m, _) in &EVAL_METRICS {
        s.push_str(&format!(" {m} [95% CI] |"));
    }
    for p in planners {
        s.push_str(&format!(" fraction of {} [95% CI] |", p.name));
    }
    s.push_str("\n|---|---|---|");
    for _ in 0..EVAL_METRICS.len() + planners.len() {
        s.push_str("---|");
    }
    s.push('\n');
    let ci = |v: &[f64], p: usize| {
        let (m, h) = mean_ci95(v);
        if h.is_finite() { format!("{m:.p$} [{:.p$}, {:.p$}]", m - h, m + h) } else { format!("{m:.p$} [one value]") }
    };
    let mean = |rows: &[crate::eval::EvalRow], f: fn(&airis_env::uav_irs::metrics::EvalEpisode) -> f64| {
        rows.iter().map(|r| f(&r.m)).sum::<f64>() / rows.len().max(1) as f64
    };
    for inp in inputs {
        let eps = inp.seeds.iter().map(Vec::len).min().unwrap_or(0);
        s.push_str(&format!("| {} | {} | {eps} |", inp.name, inp.seeds.len()));
        for (_, f) in &EVAL_METRICS {
            let per_seed: Vec<f64> = inp.seeds.iter().map(|rows| mean(rows, *f)).collect();
            s.push_str(&format!(" {} |", ci(&per_seed, 3)));
        }
        for p in planners {
            let per_seed: Vec<f64> = inp.seeds.iter().map(|rows| fraction_of(rows, &p.rows)).collect();
            s.push_str(&format!(" {} |", ci(&per_seed, 3)));
        }
        s.push('\n');
    }
    for p in planners {
        s.push_str(&format!("| planner: {} | - | {} |", p.name, p.rows.len()));
        for (_, f) in &EVAL_METRICS {
            let v: Vec<f64> = p.rows.iter().map(|r| f(&r.m)).collect();
            s.push_str(&format!(" {} |", ci(&v, 3)));
        }
        for q in planners {
            s.push_str(&format!(" {:.3} |", fraction_of(&p.rows, &q.rows)));
        }
        s.push('\n');
    }
    s
}
