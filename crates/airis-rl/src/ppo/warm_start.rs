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
//!    optimiser state is untouched.
//! 5. Only before the first update, and only for feed-forward (`mlp`) actors.

use crate::demo::{Demonstrations, WarmStartConfig, WarmStartStats};
use crate::error::{RlError, cfg_err};
use crate::ppo::policy::{ActorKind, Squash};
use crate::ppo::trainer::Trainer;
use crate::tensor::tensor2;
use airis_env::Env;
use burn::optim::{AdamConfig, GradientsParams};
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

/// The rows `mb` of the row-major `[_, w]` matrix `src`.
fn gather(src: &[f32], w: usize, mb: &[usize]) -> Vec<f32> {
    mb.iter().flat_map(|&i| src[i * w..(i + 1) * w].iter().copied()).collect()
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
        let u = gaussian_targets(&demos.actions, self.learner.cfg.squash, self.action_space());
        let g = if cfg.value { self.scaled_returns(demos, new) } else { vec![0.0; n] };
        self.warm_absorbed = n;
        let mut optim = AdamConfig::new().with_epsilon(self.learner.cfg.adam_eps as f32).init();
        let mut rng = ChaCha8Rng::seed_from_u64(self.learner.cfg.seed ^ 0xB0C0);
        let mut order: Vec<usize> = (0..n).collect();
        let d = self.learner.device.clone();
        let mut stats = WarmStartStats { steps: n, actor_mse: 0.0, value_mse: 0.0 };
        for epoch in 0..cfg.epochs {
            order.shuffle(&mut rng);
            let (mut a_sum, mut v_sum) = (0.0, 0.0);
            for mb in order.chunks(cfg.minibatch_size) {
                let rows = mb.len();
                let obs = tensor2(gather(&x, od, mb), rows, od, &d);
                let (mean, _) = self.learner.model.actor(obs.clone());
                let actor = (mean - tensor2(gather(&u, ad, mb), rows, ad, &d)).square().mean();
                let mut loss = actor.clone();
                let mut value = None;
                if cfg.value {
                    let v = (self.learner.model.value(obs) - tensor2(gather(&g, 1, mb), rows, 1, &d)).square().mean();
                    loss = loss + v.clone();
                    value = Some(v);
                }
                let grads = GradientsParams::from_grads(loss.backward(), &self.learner.model);
                self.learner.model = optim.step(cfg.learning_rate, self.learner.model.clone(), grads);
                if epoch + 1 == cfg.epochs {
                    a_sum += actor.into_scalar::<f32>() as f64 * rows as f64;
                    v_sum += value.map_or(0.0, |v| v.into_scalar::<f32>() as f64) * rows as f64;
                }
            }
            (stats.actor_mse, stats.value_mse) = (a_sum / n as f64, v_sum / n as f64);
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
