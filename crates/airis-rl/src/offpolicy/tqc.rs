//! TQC, Truncated Quantile Critics (Kuznetsov et al. 2020), as sb3-contrib's `TQC`.
//!
//! Implementation details:
//! 1. SAC's squashed-Gaussian actor and temperature ([`super::squashed`]).
//! 2. `n_critics` distributional critics `Z_k(s, a)`, each a ReLU MLP with
//!    `n_quantiles` outputs, the quantiles at `tau_n = (n + 1/2) / N`.
//! 3. Target: next actions `a' ~ pi(s')`; the `n_critics x N` target atoms
//!    `Z'_k(s', a')_n` of each row pooled and sorted, the largest
//!    `n_critics x top_quantiles_to_drop_per_net` dropped (the truncation that
//!    controls overestimation), and each kept atom `z` turned into
//!    `y = r + gamma (1 - term) (z - alpha log pi(a'|s'))`: `M` targets per row.
//! 4. Critic loss, the quantile Huber loss (kappa 1) averaged over the batch, the
//!    critics, the quantiles and the targets:
//!    `mean |tau_n - 1{delta < 0}| h(delta)`, `delta = y_m - Z_k(s, a)_n`,
//!    `h(d) = d^2 / 2` for `|d| <= 1`, else `|d| - 1/2`. Its gradient with respect to
//!    `Z_k(s, a)_n` is `-sum_m |tau_n - 1{delta < 0}| clamp(delta, -1, 1) / (B K N M)`.
//!    Each row's targets are sorted (the pooled atoms are, and `y` is non-decreasing
//!    in `z`), so both come from prefix sums of `y` and `y^2` split at `Z - 1`, `Z`
//!    and `Z + 1` by binary search ([`SortedTargets`]): `O(N log M)` per row and
//!    critic, where the pairwise form (sb3-contrib's) is `O(N M)`.
//! 5. Actor loss `mean(alpha log pi(a|s) - mean_{k,n} Z_k(s, a)_n)` through frozen
//!    critics (every atom, no truncation), then alpha's step as SAC's.
//! 6. Order within a step as airis's SAC (CleanRL's): target, critic step, actor and
//!    alpha steps, then the Polyak update of the critic targets. sb3-contrib steps
//!    alpha first and builds the target with the alpha from before that step; the
//!    two orders differ by one alpha step in the target.
//! 7. Randomness: the target's `eps`, then the actor step's, as SAC.

use super::config::OffPolicyParams;
use super::nets::DenseCritics;
use super::squashed::SquashedActor;
use super::{AlgoState, OFFPOLICY_CAUSES, OffPolicyAlgorithm, OffPolicyConfig, SacConfig, StepLosses};
use crate::buffer::replay::Batch;
use crate::error::{RlError, cfg_err};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// TQC's own settings: SAC's and the critics' quantiles; the defaults are
/// sb3-contrib's and rl-zoo's Pendulum-v1 settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct TqcConfig {
    /// The actor, the critics' widths and the temperature, as SAC's (written flat in
    /// the table).
    #[serde(flatten)]
    pub sac: SacConfig,
    /// Quantiles per critic, `N` (default 25).
    pub n_quantiles: usize,
    /// Critics, `K` (default 2).
    pub n_critics: usize,
    /// Atoms dropped per critic from the top of the pooled target (default 2).
    pub top_quantiles_to_drop_per_net: usize,
}

impl Default for TqcConfig {
    fn default() -> Self {
        Self { sac: SacConfig::default(), n_quantiles: 25, n_critics: 2, top_quantiles_to_drop_per_net: 2 }
    }
}

impl TqcConfig {
    /// Target atoms kept per row, `M = K (N - dropped per net)`.
    pub fn kept(&self) -> usize {
        self.n_critics * self.n_quantiles.saturating_sub(self.top_quantiles_to_drop_per_net)
    }
}

impl OffPolicyParams for TqcConfig {
    type Algo = Tqc;
    fn validate(&self) -> Result<(), RlError> {
        self.sac.check()?;
        for (f, v, max) in [("n_quantiles", self.n_quantiles, 1000), ("n_critics", self.n_critics, 100)] {
            airis_validate::at_least_one(f, v)?;
            if v > max {
                return Err(cfg_err(f, v, format!("at most {max}")));
            }
        }
        if self.top_quantiles_to_drop_per_net >= self.n_quantiles {
            let allowed = format!("less than n_quantiles = {}, so that some atoms are kept", self.n_quantiles);
            return Err(cfg_err("top_quantiles_to_drop_per_net", self.top_quantiles_to_drop_per_net, allowed));
        }
        Ok(())
    }

    fn hidden(&self) -> &[usize] {
        &self.sac.hidden
    }

    fn actor_outputs(&self, act_dim: usize) -> usize {
        2 * act_dim
    }

    fn critics(&self) -> (usize, usize) {
        (self.n_critics, self.n_quantiles)
    }
}

/// TQC's networks, optimisers, temperature and target buffers.
#[derive(Debug)]
pub struct Tqc {
    actor: SquashedActor,
    critics: DenseCritics,
    critics_target: DenseCritics,
    /// One row's pooled target atoms, sorted.
    pool: Vec<f32>,
    /// The targets `y`, `[B, M]`.
    y: SortedTargets,
}

/// The targets `y` of a batch, each row sorted ascending, with their prefix sums: the
/// quantile Huber loss against them and its gradient take `O(N log M)` per row and
/// critic instead of `O(N M)`.
#[derive(Debug, Clone, Default)]
pub struct SortedTargets {
    /// The targets, `[B, M]`, each row ascending.
    pub y: Vec<f32>,
    /// Per row, `sum_{m < j} y_m` for `j = 0..=M`, in f64.
    s1: Vec<f64>,
    /// Per row, `sum_{m < j} y_m^2`.
    s2: Vec<f64>,
    /// Targets per row.
    m: usize,
}

impl SortedTargets {
    /// Empties the batch for rows of `m` targets.
    pub fn clear(&mut self, m: usize) {
        self.m = m;
        self.y.clear();
        self.s1.clear();
        self.s2.clear();
    }

    /// Appends one row; its values must be ascending (the caller's pooled atoms are
    /// sorted and `y` is a non-decreasing map of them).
    pub fn push_row(&mut self, row: impl Iterator<Item = f32>) {
        let start = self.y.len();
        self.y.extend(row);
        debug_assert_eq!(self.y.len() - start, self.m);
        let (mut a, mut b) = (0.0f64, 0.0f64);
        self.s1.push(0.0);
        self.s2.push(0.0);
        for v in &self.y[start..] {
            let v = *v as f64;
            (a, b) = (a + v, b + v * v);
            self.s1.push(a);
            self.s2.push(b);
        }
    }

    /// The quantile Huber loss (kappa 1) of `quantiles` (`[B, N]`, one critic, the
    /// quantile fractions `tau_n = (n + 1/2) / N`) against the targets, summed over the
    /// batch, quantiles and targets; the gradient of `scale` times that sum with
    /// respect to `quantiles` is written into the emptied `dq`.
    ///
    /// ```
    /// use airis_rl::offpolicy::tqc::SortedTargets;
    /// // One quantile (tau 1/2) at 0, targets 0.5 and 3: 0.5 (0.125 + 2.5).
    /// let mut t = SortedTargets::default();
    /// t.clear(2);
    /// t.push_row([0.5, 3.0].into_iter());
    /// let mut dq = Vec::new();
    /// let sum = t.quantile_huber(&[0.0], 1, 1.0, &mut dq);
    /// assert!((sum - 1.3125).abs() < 1e-12);
    /// assert!((dq[0] + 0.75).abs() < 1e-7); // -0.5 (0.5 + 1)
    /// ```
    pub fn quantile_huber(&self, quantiles: &[f32], n: usize, scale: f32, dq: &mut Vec<f32>) -> f64 {
        dq.clear();
        let m = self.m;
        let mut sum = 0.0f64;
        for (i, q_row) in quantiles.chunks_exact(n).enumerate() {
            let y = &self.y[i * m..(i + 1) * m];
            let (s1, s2) = (&self.s1[i * (m + 1)..(i + 1) * (m + 1)], &self.s2[i * (m + 1)..(i + 1) * (m + 1)]);
            for (j, q) in q_row.iter().enumerate() {
                let tau = (j as f64 + 0.5) / n as f64;
                let q = *q as f64;
                // Below q - 1 (linear, delta < 0), [q - 1, q) (quadratic, delta < 0),
                // [q, q + 1] (quadratic, delta >= 0), above q + 1 (linear).
                let lo = y.partition_point(|v| (*v as f64) < q - 1.0);
                let mid = y.partition_point(|v| (*v as f64) < q);
                let hi = y.partition_point(|v| (*v as f64) <= q + 1.0);
                let (na, nb, nc, nd) = (lo as f64, (mid - lo) as f64, (hi - mid) as f64, (m - hi) as f64);
                let lin = |a: usize, b: usize| s1[b] - s1[a];
                let sq = |a: usize, b: usize, n: f64| (s2[b] - s2[a]) - 2.0 * q * lin(a, b) + n * q * q;
                let below = (na * q - lin(0, lo) - 0.5 * na) + 0.5 * sq(lo, mid, nb);
                let above = 0.5 * sq(mid, hi, nc) + (lin(hi, m) - nd * q - 0.5 * nd);
                sum += (1.0 - tau) * below + tau * above;
                let grad = (1.0 - tau) * (-na + lin(lo, mid) - nb * q) + tau * (lin(mid, hi) - nc * q + nd);
                dq.push((-(scale as f64) * grad) as f32);
            }
        }
        sum
    }
}

impl Tqc {
    /// The temperature `alpha = exp(log_alpha)`.
    pub fn alpha(&self) -> f64 {
        self.actor.alpha()
    }

    /// The targets `y` (`[B, M]`) from the target critics' atoms on the sampled next
    /// actions, or an error if one is not finite.
    fn targets(&mut self, cfg: &OffPolicyConfig<TqcConfig>, batch: &Batch, update: usize) -> Result<(), RlError> {
        let (n, kept) = (cfg.algo.n_quantiles, cfg.algo.kept());
        let (gamma, alpha) = (cfg.run.gamma as f32, self.alpha() as f32);
        self.y.clear(kept);
        for (i, lp) in self.actor.head.logp.iter().enumerate() {
            self.pool.clear();
            for k in 0..self.critics_target.q.len() {
                self.pool.extend_from_slice(&self.critics_target.output(k)[i * n..(i + 1) * n]);
            }
            self.pool.sort_unstable_by(f32::total_cmp);
            let (r, live) = (batch.rew[i], gamma * (1.0 - batch.term[i]));
            self.y.push_row(self.pool[..kept].iter().map(|z| r + live * (z - alpha * lp)));
        }
        if self.y.y.iter().any(|v| !v.is_finite()) {
            return Err(RlError::NonFinite { what: "critic target", update, causes: OFFPOLICY_CAUSES });
        }
        Ok(())
    }

    /// One actor step (and alpha's, when tuned); returns the actor loss
    /// `mean(alpha log pi - mean_{k,n} Z_k)` before the step.
    fn actor_step(&mut self, cfg: &TqcConfig, batch: &Batch, rng: &mut ChaCha8Rng, od: usize, ad: usize) -> f64 {
        let b = batch.rew.len();
        self.actor.sample(&batch.obs, ad, rng);
        let head = &mut self.actor.head;
        self.critics.set_input(&batch.obs, &head.a, od, ad);
        self.critics.forward();
        let atoms = (cfg.n_critics * cfg.n_quantiles) as f64;
        let q_sum: f64 = (0..cfg.n_critics).flat_map(|k| self.critics.output(k)).map(|v| *v as f64).sum();
        let alpha = self.actor.log_alpha.exp();
        let logp: f64 = head.logp.iter().map(|l| *l as f64).sum();
        let loss = (alpha * logp - q_sum / atoms) / b.max(1) as f64;
        head.da.resize(b * ad, 0.0);
        self.critics.action_grad_all(-1.0 / (b as f64 * atoms) as f32, od, ad, &mut head.da);
        self.actor.step(&cfg.sac, ad);
        loss
    }
}

impl OffPolicyAlgorithm for Tqc {
    type Params = TqcConfig;
    const NAME: &'static str = "tqc";

    fn new(cfg: &OffPolicyConfig<TqcConfig>, obs_dim: usize, act_dim: usize, init: &mut ChaCha8Rng) -> Self {
        let a = &cfg.algo;
        let actor = SquashedActor::new(&a.sac, obs_dim, act_dim, init);
        let critics = DenseCritics::new(a.n_critics, obs_dim, act_dim, &a.sac.hidden, a.n_quantiles, init);
        Self { critics_target: critics.clone(), actor, critics, pool: Vec::new(), y: SortedTargets::default() }
    }

    fn update(
        &mut self,
        cfg: &OffPolicyConfig<TqcConfig>,
        batch: &Batch,
        rng: &mut ChaCha8Rng,
        update: usize,
    ) -> Result<StepLosses, RlError> {
        let b = batch.rew.len();
        let (od, ad) = (batch.obs.len() / b.max(1), batch.act.len() / b.max(1));
        self.actor.sample(&batch.next_obs, ad, rng);
        self.critics_target.set_input(&batch.next_obs, &self.actor.head.a, od, ad);
        self.critics_target.forward();
        self.targets(cfg, batch, update)?;
        let (n, m, k) = (cfg.algo.n_quantiles, cfg.algo.kept(), cfg.algo.n_critics);
        let scale = 1.0 / (b * k * n * m).max(1) as f32;
        self.critics.set_input(&batch.obs, &batch.act, od, ad);
        self.critics.forward();
        let q_mean = self.critics.output(0).iter().map(|v| *v as f64).sum::<f64>() / (b * n).max(1) as f64;
        let (y, mut loss) = (&self.y, 0.0);
        self.critics.step_by(cfg.algo.sac.critic_lr, |_, q, dq| loss += y.quantile_huber(q, n, scale, dq));
        let critic_loss = loss * scale as f64;
        let actor_loss = self.actor_step(&cfg.algo, batch, rng, od, ad);
        self.critics_target.polyak_from(&self.critics, cfg.run.tau);
        Ok(StepLosses { critic_loss, q_mean, actor_loss: Some(actor_loss), alpha: Some(self.alpha()) })
    }

    forward_to_squashed!(TqcConfig);
}
