//! The statistics of the verdicts: the rule of `docs/reproduction.md` in code.
//!
//! Implementation details:
//! 1. Student's t quantile for real degrees of freedom ([`t_quantile`]): with
//!    `x = sqrt(df) tan(theta)` the density becomes `cos(theta)^(df - 1)` on
//!    `[0, pi/2)`; `P(|T| < t)` is a ratio of two Simpson integrals (4096 intervals),
//!    inverted by bisection.
//! 2. Welch's interval of `mean a - mean b` ([`welch`]): unequal variances,
//!    Welch-Satterthwaite degrees of freedom.
//! 3. Equivalence by two one-sided tests at 5% ([`tost`]): equivalent when the 90%
//!    Welch interval lies inside `(-margin, margin)`.
//! 4. A trend ([`slope_test`]): the least-squares slope of `y` on `x` over all runs,
//!    with its 95% interval from `t_{n-2}`.
//! 5. rliable's aggregates (Agarwal et al. 2021): the interquartile mean
//!    ([`iqm`], `scipy.stats.trim_mean(x, 0.25)` over all runs and tasks), the
//!    probability of improvement ([`probability_of_improvement`], the Mann-Whitney
//!    `U / (n m)` per task, averaged over tasks), and percentile intervals from the
//!    stratified bootstrap ([`stratified_bootstrap_ci`]: runs resampled with
//!    replacement within each task and each algorithm, from a seeded ChaCha8 stream).
//!
//! Scores are laid out as rliable's: `scores[run][task]`.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The two-sided Student's t quantile: `t` with `P(|T| < t) = level` for `df`
/// degrees of freedom (real, at least 1; NaN otherwise). `level` in `(0, 1)`.
///
/// ```
/// use airis_study::stats::t_quantile;
/// assert!((t_quantile(0.95, 4.0) - 2.7764).abs() < 1e-4);
/// assert!((t_quantile(0.90, 10.0) - 1.8125).abs() < 1e-4);
/// assert!(t_quantile(0.95, 0.5).is_nan());
/// ```
pub fn t_quantile(level: f64, df: f64) -> f64 {
    if df.is_nan() || df < 1.0 || !(level > 0.0 && level < 1.0) {
        return f64::NAN;
    }
    let integral = |b: f64| {
        const N: usize = 4096;
        let h = b / N as f64;
        let weight = |i: usize| {
            if i == 0 || i == N {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            }
        };
        let f = |i: usize| weight(i) * (i as f64 * h).cos().powf(df - 1.0);
        (0..=N).map(f).sum::<f64>() * h / 3.0
    };
    let total = integral(std::f64::consts::FRAC_PI_2);
    let (mut lo, mut hi) = (0.0, std::f64::consts::FRAC_PI_2);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if integral(mid) / total < level { lo = mid } else { hi = mid }
    }
    df.sqrt() * (0.5 * (lo + hi)).tan()
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

/// A difference of means with its interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    /// `mean a - mean b` (or the estimate).
    pub estimate: f64,
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
}

impl Interval {
    /// Whether the interval excludes 0.
    pub fn excludes_zero(&self) -> bool {
        self.lo > 0.0 || self.hi < 0.0
    }
}

/// Welch's `level` interval of `mean a - mean b` (NaN ends with fewer than 2 values a
/// side; a zero-width interval when neither side has spread).
///
/// ```
/// use airis_study::stats::welch;
/// let w = welch(&[1.0, 2.0, 3.0], &[4.0, 5.0, 6.0], 0.95);
/// assert_eq!(w.estimate, -3.0);
/// assert!((w.hi - (-3.0 + 2.7764 * (2.0f64 / 3.0).sqrt())).abs() < 1e-4);
/// assert!(w.excludes_zero());
/// ```
pub fn welch(a: &[f64], b: &[f64], level: f64) -> Interval {
    let d = mean(a) - mean(b);
    if a.len() < 2 || b.len() < 2 {
        return Interval { estimate: d, lo: f64::NAN, hi: f64::NAN };
    }
    let q = |v: &[f64]| {
        let (n, m) = (v.len() as f64, mean(v));
        v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0) / n
    };
    let (qa, qb) = (q(a), q(b));
    let se2 = qa + qb;
    if se2 == 0.0 {
        return Interval { estimate: d, lo: d, hi: d };
    }
    let df = se2 * se2 / (qa * qa / (a.len() as f64 - 1.0) + qb * qb / (b.len() as f64 - 1.0));
    let h = t_quantile(level, df) * se2.sqrt();
    Interval { estimate: d, lo: d - h, hi: d + h }
}

/// Two one-sided tests at 5%: the 90% Welch interval of `mean a - mean b`, and
/// whether it lies inside `(-margin, margin)` (equivalence).
///
/// ```
/// use airis_study::stats::tost;
/// let (w, eq) = tost(&[10.0, 10.2, 9.9, 10.1], &[10.1, 9.8, 10.0, 10.2], 1.0);
/// assert!(eq && w.lo > -1.0 && w.hi < 1.0);
/// assert!(!tost(&[10.0, 12.0, 8.0], &[10.0, 9.0, 11.0], 0.5).1); // too noisy to claim it
/// ```
pub fn tost(a: &[f64], b: &[f64], margin: f64) -> (Interval, bool) {
    let w = welch(a, b, 0.90);
    (w, w.lo > -margin && w.hi < margin)
}

/// The least-squares slope of `y` on `x` and its 95% interval (`t_{n-2}`); NaN ends
/// for fewer than 3 points or no spread in `x`.
///
/// ```
/// use airis_study::stats::slope_test;
/// let x = [16.0, 16.0, 64.0, 64.0, 144.0, 144.0];
/// let y = [4.1, 4.6, 9.5, 10.0, 13.2, 13.9];
/// let s = slope_test(&x, &y);
/// assert!(s.estimate > 0.0 && s.excludes_zero());
/// ```
pub fn slope_test(x: &[f64], y: &[f64]) -> Interval {
    slope_interval(x, y, 0.95)
}

/// The least-squares slope of `y` on `x` and its two-sided interval at `level`
/// (`t_{n-2}`); NaN ends for fewer than 3 points or no spread in `x`.
pub fn slope_interval(x: &[f64], y: &[f64], level: f64) -> Interval {
    let n = x.len().min(y.len());
    let (x, y) = (&x[..n], &y[..n]);
    let (mx, my) = (mean(x), mean(y));
    let sxx: f64 = x.iter().map(|v| (v - mx).powi(2)).sum();
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    if n < 3 || sxx == 0.0 {
        return Interval { estimate: if sxx > 0.0 { sxy / sxx } else { f64::NAN }, lo: f64::NAN, hi: f64::NAN };
    }
    let b = sxy / sxx;
    let sse: f64 = x.iter().zip(y).map(|(a, c)| (c - my - b * (a - mx)).powi(2)).sum();
    let se = (sse / (n as f64 - 2.0) / sxx).sqrt();
    let h = t_quantile(level, n as f64 - 2.0) * se;
    Interval { estimate: b, lo: b - h, hi: b + h }
}

/// The margin of the equivalence clauses (rules 2, 3b and 3c of
/// docs/reproduction.md): 10% of the reference value.
pub const EQUIVALENCE_MARGIN: f64 = 0.10;

/// What a claim's clause decides.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Decision {
    /// The data confirm the claim.
    Confirmed,
    /// The data contradict it.
    Contradicted,
    /// Neither.
    NotConfirmed,
}

/// Rule 3b, a "flat" claim (no trend in `y` as `x` grows): two one-sided tests on
/// the slope. Its 90% interval times the range of `x` must lie inside `±margin`
/// of `base` (rule 2's margin, [`EQUIVALENCE_MARGIN`], of the mean at the smallest
/// `x`, which the caller passes). Contradicted when rule 3 decides a rise or a fall
/// (the 95% interval excludes 0). Returns the 90% slope interval and the decision.
///
/// ```
/// use airis_study::stats::{Decision, flat};
/// let x = [2.0, 2.0, 3.0, 3.0, 4.0, 4.0];
/// assert_eq!(flat(&x, &[287.0, 288.0, 288.0, 287.0, 287.5, 288.5], 287.5).1, Decision::Confirmed);
/// assert_eq!(flat(&x, &[200.0, 201.0, 250.0, 251.0, 300.0, 301.0], 200.5).1, Decision::Contradicted);
/// ```
pub fn flat(x: &[f64], y: &[f64], base: f64) -> (Interval, Decision) {
    let s90 = slope_interval(x, y, 0.90);
    let s95 = slope_interval(x, y, 0.95);
    let (lo, hi) = x.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(*v), b.max(*v)));
    let margin = EQUIVALENCE_MARGIN * base.abs();
    let d = if s95.lo > 0.0 || s95.hi < 0.0 {
        Decision::Contradicted
    } else if s90.lo * (hi - lo) > -margin && s90.hi * (hi - lo) < margin {
        Decision::Confirmed
    } else {
        Decision::NotConfirmed
    };
    (s90, d)
}

/// Rule 3c, a "near `target`" claim: the 90% interval of the mean of `v` (Student's
/// t over runs) must lie inside `target ± margin` ([`EQUIVALENCE_MARGIN`] of
/// `target`); contradicted when it lies wholly outside. Returns the interval and the
/// decision.
///
/// ```
/// use airis_study::stats::{Decision, near};
/// assert_eq!(near(&[250.0, 251.0, 249.0], 248.05).1, Decision::Confirmed);
/// assert_eq!(near(&[287.0, 288.0, 289.0], 248.05).1, Decision::Contradicted);
/// ```
pub fn near(v: &[f64], target: f64) -> (Interval, Decision) {
    let n = v.len() as f64;
    let m = mean(v);
    let sd = (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    let h = t_quantile(0.90, n - 1.0) * sd / n.sqrt();
    let iv = Interval { estimate: m, lo: m - h, hi: m + h };
    let margin = EQUIVALENCE_MARGIN * target.abs();
    let (a, b) = (target - margin, target + margin);
    let d = if iv.lo > a && iv.hi < b {
        Decision::Confirmed
    } else if iv.lo > b || iv.hi < a {
        Decision::Contradicted
    } else {
        Decision::NotConfirmed
    };
    (iv, d)
}

/// The interquartile mean of every score (`scores[run][task]`, flattened): the mean
/// after cutting `floor(n / 4)` from each end of the sorted scores, as
/// `scipy.stats.trim_mean(x, 0.25)`.
///
/// ```
/// use airis_study::stats::iqm;
/// let s: Vec<Vec<f64>> = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 100.0].iter().map(|v| vec![*v]).collect();
/// assert_eq!(iqm(&s), 4.5); // 3, 4, 5, 6
/// ```
pub fn iqm(scores: &[Vec<f64>]) -> f64 {
    let mut v: Vec<f64> = scores.iter().flatten().copied().collect();
    v.sort_by(f64::total_cmp);
    let cut = v.len() / 4;
    mean(&v[cut..v.len() - cut])
}

/// rliable's probability of improvement of `x` over `y` (`scores[run][task]`): per
/// task the share of run pairs where `x` beats `y` (ties count half), averaged over
/// tasks.
///
/// ```
/// use airis_study::stats::probability_of_improvement;
/// let x = vec![vec![3.0], vec![5.0]];
/// let y = vec![vec![1.0], vec![4.0], vec![6.0]];
/// assert!((probability_of_improvement(&x, &y) - 3.0 / 6.0).abs() < 1e-12);
/// ```
pub fn probability_of_improvement(x: &[Vec<f64>], y: &[Vec<f64>]) -> f64 {
    let tasks = x.first().map_or(0, Vec::len);
    if tasks == 0 || y.is_empty() {
        return f64::NAN;
    }
    let per_task = (0..tasks).map(|t| {
        let mut u = 0.0;
        for a in x {
            for b in y {
                u += if a[t] > b[t] {
                    1.0
                } else if a[t] == b[t] {
                    0.5
                } else {
                    0.0
                };
            }
        }
        u / (x.len() * y.len()) as f64
    });
    per_task.sum::<f64>() / tasks as f64
}

/// The percentile `level` interval of `stat` over `reps` stratified bootstrap
/// resamples of `algos` (each `scores[run][task]`): each algorithm's runs resampled
/// with replacement within each task, from `ChaCha8Rng::seed_from_u64(seed)`. The
/// estimate is `stat` of the data themselves.
///
/// ```
/// use airis_study::stats::{iqm, stratified_bootstrap_ci};
/// let a: Vec<Vec<f64>> = (0..10).map(|i| vec![10.0 + i as f64 * 0.1]).collect();
/// let b: Vec<Vec<f64>> = (0..10).map(|i| vec![5.0 + i as f64 * 0.1]).collect();
/// let ci = stratified_bootstrap_ci(&[&a, &b], |s| iqm(s[0]) - iqm(s[1]), 2000, 0.95, 7);
/// assert!((ci.estimate - 5.0).abs() < 1e-12 && ci.excludes_zero() && ci.lo < 5.0 && ci.hi > 5.0);
/// ```
pub fn stratified_bootstrap_ci(
    algos: &[&[Vec<f64>]],
    stat: impl Fn(&[&[Vec<f64>]]) -> f64,
    reps: usize,
    level: f64,
    seed: u64,
) -> Interval {
    let estimate = stat(algos);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut bufs: Vec<Vec<Vec<f64>>> = algos.iter().map(|a| a.to_vec()).collect();
    let mut values = Vec::with_capacity(reps);
    for _ in 0..reps {
        for (buf, a) in bufs.iter_mut().zip(algos) {
            let tasks = a.first().map_or(0, Vec::len);
            for t in 0..tasks {
                for row in buf.iter_mut() {
                    row[t] = a[rng.random_range(0..a.len())][t];
                }
            }
        }
        let views: Vec<&[Vec<f64>]> = bufs.iter().map(|b| b.as_slice()).collect();
        values.push(stat(&views));
    }
    values.sort_by(f64::total_cmp);
    let pick = |q: f64| {
        if values.is_empty() {
            return f64::NAN;
        }
        // numpy's default (linear) percentile.
        let pos = q * (values.len() - 1) as f64;
        let (i, f) = (pos.floor() as usize, pos - pos.floor());
        values[i] + f * (values[(i + 1).min(values.len() - 1)] - values[i])
    };
    let tail = (1.0 - level) / 2.0;
    Interval { estimate, lo: pick(tail), hi: pick(1.0 - tail) }
}

#[cfg(test)]
mod tests {
    use super::t_quantile;

    /// The one Student's t of airis (issue 41: it replaced a 30-row table that fell
    /// back to the normal 1.96 above 30 degrees of freedom, and a table in
    /// `python/examples/sb3_ppo.py`), against `scipy.stats.t.ppf((1 + level) / 2, df)`.
    #[test]
    fn the_t_quantile_matches_scipy() {
        let scipy_975 = [
            (1.0, 12.706205),
            (1.5, 6.016663),
            (2.0, 4.302653),
            (2.5, 3.574655),
            (3.3, 3.024874),
            (5.7, 2.478471),
            (9.0, 2.262157),
            (29.0, 2.045230),
            (31.0, 2.039513),
            (45.0, 2.014103),
            (120.0, 1.979930),
            (1000.0, 1.962339),
        ];
        for (df, t) in scipy_975 {
            // Simpson's rule meets the cos(theta)^(df - 1) kink at pi/2 below df = 2.
            let tol = if df < 2.0 { 1e-4 } else { 1e-5 };
            assert!((t_quantile(0.95, df) - t).abs() < tol, "df {df}: {}", t_quantile(0.95, df));
        }
        // scipy.stats.t.ppf(0.95, df): the 90% intervals of the equivalence test.
        for (df, t) in [(4.0, 2.131847), (10.0, 1.812461), (17.3, 1.737873)] {
            assert!((t_quantile(0.90, df) - t).abs() < 1e-5, "df {df}: {}", t_quantile(0.90, df));
        }
        assert!(t_quantile(0.95, 0.5).is_nan() && t_quantile(1.0, 5.0).is_nan());
    }
}
