//! PPO's warm start from demonstrations: behaviour cloning of the actor's mean, and
//! optionally a fit of the critic, before the first rollout.
//!
//! Implementation details:
//! 1. The observation normaliser first takes in every demonstrated observation, as
//!    a rollout's would be, so that the cloned policy sees the inputs PPO will. A
//!    later warm start on grown demonstrations (DAgger appends to them) takes in only
//!    the steps added since, and so does the reward scaler.
//! 2. The actor's mean is fitted to the demonstrated actions by mean squared error,
//!    in the Gaussian's (pre-squash) space: the action itself under `squash =
//!    "clip"`, its `atanh` after rescaling to `[-1, 1]` under `"tanh"`. The log-std
//!    keeps its initial value, so PPO starts from the teacher's moves with its own
//!    exploration.
//! 3. With `value`, the demonstrated rewards pass through the reward scaler (warming
//!    its statistics as a rollout would), and the critic is fitted to their discounted
//!    returns to each episode's end (Monte Carlo, `gamma` of the config).
//! 4. A fresh Adam of its own (`learning_rate`, the config's `adam_eps`) trains
//!    both fits in shuffled minibatches, seeded from the run's seed; PPO's own
//!    optimiser state is untouched. The gradients are written out on the native
//!    network: `d/d mean = 2 (mean - u) / (rows A)`, `d/dV = 2 (V - G) / rows`;
//!    the parameters a fit does not reach get zero gradients, which Adam leaves
//!    unchanged.
//! 5. Only before the first update, and only for feed-forward (`mlp`) actors.

use crate::demo::{Demonstrations, WarmStartConfig, WarmStartStats};
use crate::error::{RlError, cfg_err};
use crate::nn::categorical;
use crate::optim::SliceAdam;
use crate::ppo::policy::{ActorKind, Squash};
use crate::ppo::trainer::Trainer;
use airis_env::Env;
use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;

/// The demonstrated actions in the Gaussian's space: `[steps x act_dim]`.
fn gaussian_targets(actions: &[f64], squash: Squash, space: &airis_env::BoxSpace) -> Vec<f32> {
    let d = space.dim().max(1);
    actions
        .iter()
        .enumerate()
        .map(|(i, a)| match squash {
            Squash::Clip => *a as f32,
            Squash::Tanh => {
                let (lo, hi) = (space.low[i % d], space.high[i % d]);
                let y = (2.0 * (a - lo) / (hi - lo) - 1.0).clamp(-1.0 + 1e-6, 1.0 - 1e-6);
                y.atanh() as f32
            }
        })
        .collect()
}

/// The demonstrated actions' nearest bins of a categorical head, `[steps x act_dim]`.
fn bin_targets(actions: &[f64], bins: usize, space: &airis_env::BoxSpace) -> Vec<f32> {
    let d = space.dim().max(1);
    let bin = |(i, a): (usize, &f64)| categorical::nearest_bin(*a, bins, space.low[i % d], space.high[i % d]) as f32;
    actions.iter().enumerate().map(bin).collect()
}

/// The cross-entropy gradient `(p - onehot) / (rows A)` of a minibatch of a
/// categorical head's logits `out` into `dout`; adds the squared errors of each
/// entry's most probable bin to `mse` and returns the summed negative
/// log-likelihood.
fn fit_bins(
    out: &[f32],
    mb: &[usize],
    targets: &[f32],
    (ad, bins): (usize, usize),
    space: &airis_env::BoxSpace,
    dout: &mut [f32],
    mse: &mut f64,
) -> f64 {
    let w = ad * bins;
    let scale = -1.0 / (mb.len() * ad) as f32;
    let mut nll = 0.0;
    for (r, &i) in mb.iter().enumerate() {
        let (row, idx) = (&out[r * w..(r + 1) * w], &targets[i * ad..(i + 1) * ad]);
        nll -= categorical::log_prob(row, idx, bins);
        categorical::grad(row, idx, bins, scale, 0.0, &mut dout[r * w..(r + 1) * w]);
        for j in 0..ad {
            let (lo, hi) = (space.low[j], space.high[j]);
            let m = categorical::bin_value(categorical::mode(&row[j * bins..(j + 1) * bins]), bins, lo, hi);
            let t = categorical::bin_value(idx[j] as usize, bins, lo, hi);
            *mse += (m - t) * (m - t);
        }
    }
    nll
}

impl<E: Env> Trainer<E> {
    /// Warm-starts the policy (and the critic) on `demos` before the first update;
    /// returns the fits' final errors. Refused after an update, for recurrent actors,
    /// and for demonstrations of other widths or with non-finite values.
    pub fn warm_start(&mut self, demos: &Demonstrations, cfg: &WarmStartConfig) -> Result<WarmStartStats, RlError> {
        cfg.validate()?;
        let (od, ad) = (self.obs_dim(), self.act_dim());
        demos.check(od, ad)?;
        if self.updates() > 0 {
            return Err(cfg_err("warm_start", format!("after update {}", self.updates()), "before the first update"));
        }
        if self.learner.cfg.actor != ActorKind::Mlp {
            return Err(cfg_err("warm_start", format!("{:?} actor", self.learner.cfg.actor), "an mlp actor"));
        }
        let n = demos.len();
        let new = self.warm_absorbed.min(n);
        let x = self.normalise_demonstrations(&demos.obs, new * od);
        let categorical = (self.learner.engine.net.bins() > 0).then(|| self.action_space().clone());
        let u = match &categorical {
            Some(space) => bin_targets(&demos.actions, self.learner.engine.net.bins(), space),
            None => gaussian_targets(&demos.actions, self.learner.cfg.squash, self.action_space()),
        };
        let g = if cfg.value { self.scaled_returns(demos, new) } else { vec![0.0; n] };
        self.warm_absorbed = n;
        let mut adam = SliceAdam::new(self.learner.cfg.adam_eps as f32);
        let mut rng = ChaCha8Rng::seed_from_u64(self.learner.cfg.seed ^ 0xB0C0);
        let mut order: Vec<usize> = (0..n).collect();
        let mut stats = WarmStartStats { steps: n, actor_mse: 0.0, value_mse: 0.0, actor_nll: 0.0 };
        let net = &mut self.learner.engine.net;
        let (mut xb, mut dout, mut dv) = (Vec::new(), Vec::new(), Vec::new());
        let dls = vec![0.0f32; net.log_std.len()];
        for epoch in 0..cfg.epochs {
            order.shuffle(&mut rng);
            let (mut a_sum, mut v_sum, mut nll) = (0.0, 0.0, 0.0);
            for mb in order.chunks(cfg.minibatch_size) {
                let rows = mb.len();
                xb.clear();
                xb.extend(mb.iter().flat_map(|&i| x[i * od..(i + 1) * od].iter().copied()));
                net.forward(&xb, &[], &[], &[], 1, rows);
                // d/d mean of mean((mean - u)^2) over rows x A; the log-std (a head
                // output when state-dependent) is not fitted.
                let out = net.head_out();
                let w = out.len() / rows.max(1);
                dout.clear();
                dout.resize(rows * w, 0.0);
                let (mut actor, mut value) = (0.0f64, 0.0f64);
                let scale = 2.0 / (rows * ad) as f32;
                if let Some(space) = &categorical {
                    nll += fit_bins(out, mb, &u, (ad, net.bins()), space, &mut dout, &mut actor);
                } else {
                    for (r, &i) in mb.iter().enumerate() {
                        for j in 0..ad {
                            let diff = out[r * w + j] - u[i * ad + j];
                            actor += (diff * diff) as f64;
                            dout[r * w + j] = scale * diff;
                        }
                    }
                }
                dv.clear();
                dv.resize(rows, 0.0);
                if cfg.value {
                    for (r, (&i, v)) in mb.iter().zip(net.values()).enumerate() {
                        let diff = v - g[i];
                        value += (diff * diff) as f64;
                        dv[r] = 2.0 * diff / rows as f32;
                    }
                }
                net.backward(&dout, &dls, &dv, &[], 1, rows, false);
                adam.step_groups(cfg.learning_rate, &mut net.groups());
                if epoch + 1 == cfg.epochs {
                    a_sum += actor / ad as f64;
                    v_sum += value;
                }
            }
            (stats.actor_mse, stats.value_mse) = (a_sum / n as f64, v_sum / n as f64);
            stats.actor_nll = nll / (n * ad) as f64;
        }
        if !(stats.actor_mse.is_finite() && stats.value_mse.is_finite()) {
            return Err(RlError::NonFinite {
                what: "warm-start loss",
                update: 0,
                causes: "`warm_start.learning_rate` too large",
            });
        }
        Ok(stats)
    }

    /// The demonstrated observations, normalised as a rollout's (the normaliser
    /// first takes in those from index `from` on).
    fn normalise_demonstrations(&mut self, obs: &[f64], from: usize) -> Vec<f32> {
        let mut x = vec![0.0f32; obs.len()];
        if from < obs.len() {
            self.obs_norm_mut().apply(&obs[from..], true, &mut x[from..]);
        }
        self.obs_norm_mut().apply(obs, false, &mut x);
        x
    }

    /// Each step's discounted return to its episode's end, of the rewards as the
    /// reward scaler scales them (the scaler's statistics take in the steps from
    /// `from` on).
    fn scaled_returns(&mut self, demos: &Demonstrations, from: usize) -> Vec<f32> {
        let gamma = self.learner.cfg.gamma;
        let mut g = vec![0.0f32; demos.len()];
        let mut start = 0;
        for &end in &demos.episode_ends {
            let scaled: Vec<f64> = (start..end)
                .map(|t| {
                    let r = demos.rewards[t];
                    if t >= from {
                        self.reward_scaler_mut().scale(0, r, t + 1 == end)
                    } else {
                        r * self.reward_factor()
                    }
                })
                .collect();
            let mut acc = 0.0;
            for t in (start..end).rev() {
                acc = scaled[t - start] + gamma * acc;
                g[t] = acc as f32;
            }
            start = end;
        }
        g
    }
}
