//! The factorised categorical over a discretised Box action: each of the `A` action
//! entries takes one of `bins` evenly spaced values from its low bound to its high
//! bound, drawn from its own softmax over `bins` logits (Tang and Agrawal 2020,
//! "Discretizing continuous action space for on-policy optimization"). Unlike a
//! Gaussian, each entry's distribution can keep several modes: two good moves are
//! not averaged into a bad one in between.
//!
//! Implementation details:
//! 1. A head row is `[A * bins]` logits, entry `j`'s at `j * bins..(j + 1) * bins`.
//!    An action is `A` bin indices `k_j`; the env gets `low_j + k_j (high_j - low_j)
//!    / (bins - 1)` ([`bin_value`]).
//! 2. `log pi(k) = sum_j (l_jk - logsumexp_k' l_jk')`, computed with the row maximum
//!    subtracted, in f64.
//! 3. Entropy `H = sum_j -sum_k p_jk log p_jk`.
//! 4. Gradients with respect to the logits: `d log pi / d l_jk = [k = k_j] - p_jk` and
//!    `dH / d l_jk = -p_jk (log p_jk + H_j)`, with `H_j` entry `j`'s entropy.
//! 5. Sampling inverts each entry's CDF at a uniform draw; the deterministic action is
//!    each entry's most probable bin (the lowest index on a tie).
//!
//! Everything works on one row, in place, and allocates nothing.

/// The value of bin `k` of `bins` on `[lo, hi]` (the midpoint for one bin).
///
/// ```
/// use airis_rl::nn::categorical::bin_value;
/// assert_eq!(bin_value(0, 5, -1.0, 1.0), -1.0);
/// assert_eq!(bin_value(2, 5, -1.0, 1.0), 0.0);
/// assert_eq!(bin_value(4, 5, -1.0, 1.0), 1.0);
/// ```
pub fn bin_value(k: usize, bins: usize, lo: f64, hi: f64) -> f64 {
    if bins < 2 {
        return 0.5 * (lo + hi);
    }
    lo + k as f64 * (hi - lo) / (bins - 1) as f64
}

/// The bin of `bins` on `[lo, hi]` nearest to `a` (clamped into the range).
///
/// ```
/// use airis_rl::nn::categorical::nearest_bin;
/// assert_eq!(nearest_bin(0.1, 5, -1.0, 1.0), 2);
/// assert_eq!(nearest_bin(0.3, 5, -1.0, 1.0), 3);
/// assert_eq!(nearest_bin(-7.0, 5, -1.0, 1.0), 0);
/// ```
pub fn nearest_bin(a: f64, bins: usize, lo: f64, hi: f64) -> usize {
    if bins < 2 || hi <= lo || a.is_nan() {
        return 0;
    }
    let x = ((a - lo) / (hi - lo) * (bins - 1) as f64).round();
    x.clamp(0.0, (bins - 1) as f64) as usize
}

/// `(max, logsumexp)` of one entry's logits.
fn lse(l: &[f32]) -> (f64, f64) {
    let m = l.iter().fold(f32::NEG_INFINITY, |a, &b| a.max(b)) as f64;
    let s: f64 = l.iter().map(|&x| (x as f64 - m).exp()).sum();
    (m, m + s.ln())
}

/// `log pi(idx)` of a head row (`[A * bins]`) at the bin indices `idx` (`[A]`, stored
/// as f32 in a rollout).
///
/// ```
/// use airis_rl::nn::categorical::log_prob;
/// // Two entries of two bins: uniform, then certain of bin 1.
/// let row = [0.0, 0.0, -50.0, 50.0];
/// assert!((log_prob(&row, &[0.0, 1.0], 2) - 0.5f64.ln()).abs() < 1e-12);
/// ```
pub fn log_prob(row: &[f32], idx: &[f32], bins: usize) -> f64 {
    idx.iter()
        .enumerate()
        .map(|(j, &k)| {
            let l = &row[j * bins..(j + 1) * bins];
            l[k as usize] as f64 - lse(l).1
        })
        .sum()
}

/// The entropy of entry `j`'s distribution in a head row.
fn entropy_of(l: &[f32]) -> f64 {
    let (_, z) = lse(l);
    l.iter()
        .map(|&x| {
            let lp = x as f64 - z;
            -lp.exp() * lp
        })
        .sum()
}

/// The entropy of a head row (summed over the `A` entries), nats.
///
/// ```
/// use airis_rl::nn::categorical::entropy;
/// // One entry of 4 equal logits: ln 4.
/// assert!((entropy(&[0.3; 4], 4) - 4f64.ln()).abs() < 1e-12);
/// ```
pub fn entropy(row: &[f32], bins: usize) -> f64 {
    row.chunks(bins.max(1)).map(entropy_of).sum()
}

/// The standard deviation of each entry's bin position `k / (bins - 1)` (in `[0,
/// 1]`), averaged over the entries: how spread the policy still is.
pub fn position_std(row: &[f32], bins: usize) -> f64 {
    let d = (bins.max(2) - 1) as f64;
    let entries = row.len() / bins.max(1);
    let s: f64 = row
        .chunks(bins.max(1))
        .map(|l| {
            let (_, z) = lse(l);
            let (mut m1, mut m2) = (0.0, 0.0);
            for (k, &x) in l.iter().enumerate() {
                let (p, y) = ((x as f64 - z).exp(), k as f64 / d);
                m1 += p * y;
                m2 += p * y * y;
            }
            (m2 - m1 * m1).max(0.0).sqrt()
        })
        .sum();
    s / entries.max(1) as f64
}

/// Writes `dlogp * d log pi(idx) / d row + dent * dH / d row` into `out` (`[A *
/// bins]`, overwritten): item 4 of the module docs.
///
/// ```
/// use airis_rl::nn::categorical::grad;
/// let mut g = [0.0f32; 2];
/// grad(&[0.0, 0.0], &[1.0], 2, 1.0, 0.0, &mut g);
/// assert_eq!(g, [-0.5, 0.5]);
/// ```
pub fn grad(row: &[f32], idx: &[f32], bins: usize, dlogp: f32, dent: f32, out: &mut [f32]) {
    for (j, &kj) in idx.iter().enumerate() {
        let l = &row[j * bins..(j + 1) * bins];
        let (_, z) = lse(l);
        let h = if dent != 0.0 { entropy_of(l) } else { 0.0 };
        for (k, (&x, o)) in l.iter().zip(&mut out[j * bins..(j + 1) * bins]).enumerate() {
            let lp = x as f64 - z;
            let p = lp.exp();
            let hit = if k == kj as usize { 1.0 } else { 0.0 };
            *o = (dlogp as f64 * (hit - p) - dent as f64 * p * (lp + h)) as f32;
        }
    }
}

/// Entry `j`'s bin drawn by inverting its CDF at the uniform `u` in `[0, 1)`.
///
/// ```
/// use airis_rl::nn::categorical::sample;
/// let l = [0.0, 0.0, 0.0, 0.0];
/// assert_eq!(sample(&l, 0.1), 0);
/// assert_eq!(sample(&l, 0.6), 2);
/// assert_eq!(sample(&l, 0.999), 3);
/// ```
pub fn sample(l: &[f32], u: f64) -> usize {
    let (_, z) = lse(l);
    let mut acc = 0.0;
    for (k, &x) in l.iter().enumerate() {
        acc += (x as f64 - z).exp();
        if u < acc {
            return k;
        }
    }
    l.len().saturating_sub(1)
}

/// Entry `j`'s most probable bin (the lowest index on a tie).
///
/// ```
/// assert_eq!(airis_rl::nn::categorical::mode(&[0.1, 2.0, 2.0, -1.0]), 1);
/// ```
pub fn mode(l: &[f32]) -> usize {
    let mut best = 0;
    for (k, &x) in l.iter().enumerate() {
        if x > l[best] {
            best = k;
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(n: usize, k: usize) -> Vec<f32> {
        (0..n).map(|i| 1.7 * (((i * 5 + k * 11) as f32) * 0.61).sin()).collect()
    }

    /// The probabilities of every joint action sum to 1, and the entropy is the
    /// expectation of `-log pi` over them (3 entries of 4 bins: 64 actions).
    #[test]
    fn the_density_is_normalised_and_the_entropy_is_its_expectation() {
        let (a, bins) = (3, 4);
        let r = row(a * bins, 1);
        let (mut total, mut h) = (0.0, 0.0);
        for code in 0..bins.pow(a as u32) {
            let idx: Vec<f32> = (0..a).map(|j| ((code / bins.pow(j as u32)) % bins) as f32).collect();
            let lp = log_prob(&r, &idx, bins);
            total += lp.exp();
            h -= lp.exp() * lp;
        }
        assert!((total - 1.0).abs() < 1e-9, "{total}");
        assert!((h - entropy(&r, bins)).abs() < 1e-9, "{h} vs {}", entropy(&r, bins));
    }

    /// Both gradients equal central finite differences of the f64 formulas.
    #[test]
    fn the_gradients_equal_finite_differences() {
        let (a, bins) = (2, 5);
        let r = row(a * bins, 2);
        let idx = [3.0, 0.0];
        let (dlogp, dent) = (0.7f32, -0.3f32);
        let mut g = vec![0.0f32; a * bins];
        grad(&r, &idx, bins, dlogp, dent, &mut g);
        let f = |x: &[f32]| dlogp as f64 * log_prob(x, &idx, bins) + dent as f64 * entropy(x, bins);
        for i in 0..r.len() {
            let h = 1e-3f32;
            let (mut p, mut m) = (r.clone(), r.clone());
            p[i] += h;
            m[i] -= h;
            let fd = (f(&p) - f(&m)) / (p[i] as f64 - m[i] as f64);
            assert!((fd - g[i] as f64).abs() < 1e-4, "logit {i}: {fd} vs {}", g[i]);
        }
    }

    /// Inverse-CDF sampling reproduces the probabilities (10,000 stratified draws).
    #[test]
    fn sampling_follows_the_probabilities() {
        let l = row(6, 3);
        let (_, z) = lse(&l);
        let n = 10_000;
        let mut counts = [0usize; 6];
        for i in 0..n {
            counts[sample(&l, (i as f64 + 0.5) / n as f64)] += 1;
        }
        for (k, c) in counts.iter().enumerate() {
            let p = (l[k] as f64 - z).exp();
            assert!((*c as f64 / n as f64 - p).abs() < 2e-4, "bin {k}: {c} vs {p}");
        }
    }

    /// A certain entry has no spread and zero entropy; a uniform one over 2 bins
    /// has position std 0.5.
    #[test]
    fn spread_of_certain_and_uniform_entries() {
        assert!(position_std(&[100.0, -100.0, -100.0], 3) < 1e-12);
        assert!(entropy(&[100.0, -100.0, -100.0], 3) < 1e-12);
        assert!((position_std(&[0.0, 0.0], 2) - 0.5).abs() < 1e-12);
    }
}
