//! PPO (Schulman et al. 2017), as CleanRL's `ppo_continuous_action` and, for
//! recurrent actors, sb3-contrib's `RecurrentPPO`.
//!
//! Implementation details (numbered as CleanRL's list):
//! 1. Vectorised envs (`n_envs`), rollouts of `n_steps` per env.
//! 2. Gaussian policy; actions are sampled unbounded and **clipped** (default) or
//!    tanh-squashed (`squash = "tanh"`) into the action space when sent to the env;
//!    the unbounded sample is stored for the log-prob (see [`crate::policy::Squash`]).
//! 3. GAE (`gamma`, `gae_lambda`), see [`crate::gae`]. A truncated step adds
//!    `gamma V(s_final)` to its reward (SB3), so truncation bootstraps and
//!    termination does not.
//! 4. `epochs` passes over the rollout in shuffled minibatches of `minibatch_size`.
//! 5. Advantage normalisation per minibatch (`norm_adv`).
//! 6. Clipped surrogate `pg_loss = mean(max(-A r, -A clip(r, 1 - eps, 1 + eps)))`.
//! 7. Value loss `0.5 mean((V - R)^2)`, optionally clipped around the old values.
//! 8. Entropy bonus `ent_coef`; total `pg_loss - ent_coef H + vf_coef v_loss`.
//! 9. Adam (epsilon set explicitly: burn's default is 1e-5, PyTorch's 1e-8) with a
//!    **global** gradient-norm clip `max_grad_norm` over all parameters (burn's own
//!    clip is per tensor).
//! 10. Linear learning-rate annealing to 0 (`anneal_lr`).
//! 11. Optional observation and reward normalisation (running statistics).
//! 12. Rollouts run on the inner (no-autodiff) device through `model.valid()`, one
//!     batched forward per vector step; the graph is built only for updates.
//! 13. Recurrent actors: rollouts carry `(h, c)` through the episode, store it per
//!     step, and reset it at episode boundaries; training runs on chunks of
//!     `seq_len` steps per env, starting from the stored state, with the state
//!     zeroed inside a chunk where an episode starts. Minibatches hold
//!     `minibatch_size / seq_len` chunks.

use crate::device::BackendKind;
use crate::error::{RlError, cfg_err};
use crate::necsa::NecsaConfig;
use crate::nn::RnnState;
use crate::policy::{ActorCritic, ActorKind, PolicySpec, Squash, gaussian_entropy, gaussian_log_prob};
use crate::rollout::Rollout;
use crate::tensor::{tensor2, to_vec};
use airis_validate::{at_least_one, finite, non_negative, positive, unit_interval};
use burn::module::{Module, ModuleVisitor, Param};
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::tensor::{Device, Tensor};
use serde::{Deserialize, Serialize};

/// The config values that can make a PPO loss or action non-finite (named in
/// [`RlError::NonFinite`]).
pub const PPO_CAUSES: &str = "`learning_rate` too large, `max_grad_norm`, `adam_eps` too small, `log_std_init`, \
    `vf_coef`/`ent_coef`, `norm_reward` off with a large reward, or the env's reward scale \
    (`reward` and `energy` sections of the scenario)";

/// The widest hidden layer (and recurrent state) a config may ask for.
pub const MAX_WIDTH: usize = 65_536;
/// The most hidden layers.
pub const MAX_LAYERS: usize = 16;
/// The most env copies.
pub const MAX_ENVS: usize = 4096;
/// The most samples in one rollout (`n_envs x n_steps`).
pub const MAX_ROLLOUT: usize = 100_000_000;

/// Checks a list of hidden widths: 1 to [`MAX_LAYERS`] layers of 1 to [`MAX_WIDTH`].
pub(crate) fn check_hidden(hidden: &[usize]) -> Result<(), RlError> {
    if hidden.is_empty() || hidden.len() > MAX_LAYERS || hidden.iter().any(|w| *w == 0 || *w > MAX_WIDTH) {
        return Err(cfg_err(
            "hidden",
            format!("{hidden:?}"),
            format!("1 to {MAX_LAYERS} layers, each of width 1 to {MAX_WIDTH}"),
        ));
    }
    Ok(())
}

/// PPO hyperparameters. Defaults follow CleanRL's `ppo_continuous_action`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PpoConfig {
    /// Compute backend (default flex).
    pub backend: BackendKind,
    /// Seed of everything: network init, sampling, env resets (default 1).
    pub seed: u64,
    /// Total env steps (default 1e6).
    pub total_steps: usize,
    /// Parallel envs (default 1).
    pub n_envs: usize,
    /// Steps per env per rollout (default 2048).
    pub n_steps: usize,
    /// Discount (default 0.99).
    pub gamma: f64,
    /// GAE lambda (default 0.95).
    pub gae_lambda: f64,
    /// Adam learning rate (default 3e-4).
    pub learning_rate: f64,
    /// Anneal the learning rate linearly to 0 (default true).
    pub anneal_lr: bool,
    /// Adam epsilon (default 1e-8, PyTorch's; burn's own default is 1e-5).
    pub adam_eps: f64,
    /// Epochs per rollout (default 10).
    pub epochs: usize,
    /// Minibatch size in samples (default 64).
    pub minibatch_size: usize,
    /// Surrogate clip epsilon (default 0.2; the paper's table lists 0.02, see docs/model.md).
    pub clip_coef: f64,
    /// Clip the value loss around the old values (default false).
    pub clip_vloss: bool,
    /// Entropy coefficient (default 0).
    pub ent_coef: f64,
    /// Value-loss coefficient (default 0.5).
    pub vf_coef: f64,
    /// Global gradient-norm clip (default 0.5).
    pub max_grad_norm: f64,
    /// Normalise advantages per minibatch (default true).
    pub norm_adv: bool,
    /// Normalise observations by running statistics (default false).
    pub norm_obs: bool,
    /// Scale rewards by the running std of the discounted return (default false).
    pub norm_reward: bool,
    /// Hidden widths of actor and critic (default [64, 64]).
    pub hidden: Vec<usize>,
    /// Actor body (default MLP).
    pub actor: ActorKind,
    /// Recurrent hidden size (default 64).
    pub rnn_hidden: usize,
    /// Training chunk length for recurrent actors (default 16).
    pub seq_len: usize,
    /// Mogrifier rounds (default 5).
    pub mogrifier_rounds: usize,
    /// Mogrifier rank; None = full rank (default).
    pub mogrifier_rank: Option<usize>,
    /// Initial log-std (default 0).
    pub log_std_init: f64,
    /// How a Gaussian sample becomes an env action (default clip).
    pub squash: Squash,
    /// State-dependent log-std head (default false).
    pub state_dependent_std: bool,
    /// NECSA episodic reward revision (default off).
    pub necsa: Option<NecsaConfig>,
}

impl Default for PpoConfig {
    fn default() -> Self {
        Self {
            backend: BackendKind::Flex,
            seed: 1,
            total_steps: 1_000_000,
            n_envs: 1,
            n_steps: 2048,
            gamma: 0.99,
            gae_lambda: 0.95,
            learning_rate: 3e-4,
            anneal_lr: true,
            adam_eps: 1e-8,
            epochs: 10,
            minibatch_size: 64,
            clip_coef: 0.2,
            clip_vloss: false,
            ent_coef: 0.0,
            vf_coef: 0.5,
            max_grad_norm: 0.5,
            norm_adv: true,
            norm_obs: false,
            norm_reward: false,
            hidden: vec![64, 64],
            actor: ActorKind::Mlp,
            rnn_hidden: 64,
            seq_len: 16,
            mogrifier_rounds: 5,
            mogrifier_rank: None,
            log_std_init: 0.0,
            squash: Squash::Clip,
            state_dependent_std: false,
            necsa: None,
        }
    }
}

impl PpoConfig {
    /// rl-zoo's Pendulum-v1 settings (without gSDE): 4 envs, 1024 steps, gamma 0.9,
    /// lr 1e-3, 10 epochs, minibatch 64, 64x64, 100k steps.
    pub fn pendulum() -> Self {
        Self { total_steps: 100_000, n_envs: 4, n_steps: 1024, gamma: 0.9, learning_rate: 1e-3, ..Self::default() }
    }

    /// Checks every field; returns the first problem.
    pub fn validate(&self) -> Result<(), RlError> {
        for (f, v) in [
            ("total_steps", self.total_steps),
            ("n_envs", self.n_envs),
            ("n_steps", self.n_steps),
            ("epochs", self.epochs),
            ("minibatch_size", self.minibatch_size),
            ("rnn_hidden", self.rnn_hidden),
        ] {
            at_least_one(f, v)?;
        }
        unit_interval("gamma", self.gamma)?;
        unit_interval("gae_lambda", self.gae_lambda)?;
        for (f, v) in [
            ("learning_rate", self.learning_rate),
            ("adam_eps", self.adam_eps),
            ("clip_coef", self.clip_coef),
            ("max_grad_norm", self.max_grad_norm),
        ] {
            positive(f, v)?;
        }
        non_negative("ent_coef", self.ent_coef)?;
        non_negative("vf_coef", self.vf_coef)?;
        finite("log_std_init", self.log_std_init)?;
        check_hidden(&self.hidden)?;
        for (f, v, max) in [
            ("n_envs", self.n_envs, MAX_ENVS),
            ("n_steps", self.n_steps, MAX_ROLLOUT),
            ("epochs", self.epochs, 10_000),
            ("rnn_hidden", self.rnn_hidden, MAX_WIDTH),
            ("mogrifier_rounds", self.mogrifier_rounds, 64),
        ] {
            if v > max {
                return Err(cfg_err(f, v, format!("at most {max}")));
            }
        }
        if self.n_envs.checked_mul(self.n_steps).is_none_or(|b| b > MAX_ROLLOUT) {
            return Err(cfg_err(
                "n_steps",
                self.n_steps,
                format!("with n_envs, a rollout of at most {MAX_ROLLOUT} samples"),
            ));
        }
        let batch = self.n_envs * self.n_steps;
        if self.minibatch_size > batch {
            return Err(cfg_err(
                "minibatch_size",
                self.minibatch_size,
                format!("at most the rollout size n_envs * n_steps = {batch}"),
            ));
        }
        if self.actor != ActorKind::Mlp {
            if self.seq_len == 0 || !self.n_steps.is_multiple_of(self.seq_len) {
                return Err(cfg_err("seq_len", self.seq_len, format!("a divisor of n_steps = {}", self.n_steps)));
            }
            if self.minibatch_size < self.seq_len {
                return Err(cfg_err(
                    "minibatch_size",
                    self.minibatch_size,
                    format!("at least seq_len = {} for a recurrent actor", self.seq_len),
                ));
            }
        }
        if self.mogrifier_rank == Some(0) {
            return Err(cfg_err("mogrifier_rank", 0, "at least 1, or absent for full rank"));
        }
        if let Some(n) = &self.necsa {
            n.validate()?;
        }
        Ok(())
    }

    /// The network sizes for an env of these dimensions.
    pub fn policy_spec(&self, obs_dim: usize, act_dim: usize) -> PolicySpec {
        PolicySpec {
            obs_dim,
            act_dim,
            hidden: self.hidden.clone(),
            actor: self.actor,
            rnn_hidden: self.rnn_hidden,
            mogrifier_rounds: self.mogrifier_rounds,
            mogrifier_rank: self.mogrifier_rank,
            log_std_init: self.log_std_init,
            state_dependent_std: self.state_dependent_std,
        }
    }
}

/// Per-update training statistics (CleanRL's names).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct UpdateStats {
    /// Update index.
    pub update: usize,
    /// Env steps so far.
    pub steps: usize,
    /// Learning rate used.
    pub learning_rate: f64,
    /// Policy-gradient loss (last epoch mean).
    pub pg_loss: f64,
    /// Value loss.
    pub v_loss: f64,
    /// Entropy.
    pub entropy: f64,
    /// Approximate KL (`mean((r - 1) - ln r)`).
    pub approx_kl: f64,
    /// Fraction of clipped ratios.
    pub clip_frac: f64,
    /// Wall time of the rollout, in seconds.
    pub rollout_s: f64,
    /// Wall time of the update, in seconds.
    pub update_s: f64,
}

/// Collects every gradient of a module, flattened, for one global norm.
struct GradNormVisitor<'a> {
    grads: &'a GradientsParams,
    flat: Vec<Tensor<1>>,
}

impl ModuleVisitor for GradNormVisitor<'_> {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        if let Some(g) = self.grads.get::<D>(param.id) {
            let n = g.shape().num_elements();
            self.flat.push(g.reshape([n]));
        }
    }
}

/// Scales every gradient of a module by a factor.
struct GradScaleVisitor<'a> {
    grads: &'a mut GradientsParams,
    factor: f64,
}

impl ModuleVisitor for GradScaleVisitor<'_> {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        if let Some(g) = self.grads.remove::<D>(param.id) {
            self.grads.register(param.id, g.mul_scalar(self.factor));
        }
    }
}

/// Clips the global norm of `grads` to `max_norm`; returns the norm before clipping.
pub fn clip_global_grad_norm<M: Module>(module: &M, grads: &mut GradientsParams, max_norm: f64) -> f64 {
    let mut v = GradNormVisitor { grads, flat: Vec::new() };
    module.visit(&mut v);
    // One concatenation and one reduction: burn's fixed cost per op dominates here.
    let norm = if v.flat.is_empty() {
        0.0
    } else {
        (Tensor::cat(v.flat, 0).square().sum().into_scalar::<f32>() as f64).sqrt()
    };
    if norm > max_norm {
        let mut s = GradScaleVisitor { grads, factor: max_norm / (norm + 1e-6) };
        module.visit(&mut s);
    }
    norm
}

/// PPO's clipped surrogate loss (to minimise):
/// `mean(max(-A r, -A clip(r, 1 - eps, 1 + eps)))`, over `[B, 1]` ratios and advantages.
pub fn clipped_surrogate(ratio: Tensor<2>, adv: Tensor<2>, clip: f64) -> Tensor<1> {
    let pg1 = adv.clone().neg() * ratio.clone();
    let pg2 = adv.neg() * ratio.clamp(1.0 - clip, 1.0 + clip);
    pg1.max_pair(pg2).mean()
}

/// The learner: model, optimiser and hyperparameters.
pub struct PpoLearner {
    /// Hyperparameters.
    pub cfg: PpoConfig,
    /// The model, on the training (autodiff) device.
    pub model: ActorCritic,
    /// Adam state.
    pub optim: ModuleOptimizer,
    /// Training device.
    pub device: Device,
}

impl std::fmt::Debug for PpoLearner {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PpoLearner").field("cfg", &self.cfg).finish_non_exhaustive()
    }
}

impl PpoLearner {
    /// A fresh learner for the given env dimensions, initialised from `cfg.seed`.
    pub fn new(cfg: PpoConfig, obs_dim: usize, act_dim: usize) -> Result<Self, RlError> {
        cfg.validate()?;
        let device = cfg.backend.train_device()?;
        let model = ActorCritic::new(&cfg.policy_spec(obs_dim, act_dim), cfg.seed, &device);
        let optim = Self::make_optim(&cfg);
        Ok(Self { cfg, model, optim, device })
    }

    pub(crate) fn make_optim(cfg: &PpoConfig) -> ModuleOptimizer {
        AdamConfig::new().with_epsilon(cfg.adam_eps as f32).init()
    }

    /// One PPO update over `ro` (advantages and returns filled); `order` is the
    /// shuffled sample (or chunk) order per epoch, drawn by the caller. The
    /// statistics are the means over the last epoch's minibatches.
    pub fn update(
        &mut self,
        ro: &Rollout,
        lr: f64,
        orders: &[Vec<usize>],
        update: usize,
    ) -> Result<UpdateStats, RlError> {
        let seq = if ro.hidden > 0 { self.cfg.seq_len } else { 1 };
        let per_mb = (self.cfg.minibatch_size / seq).max(1);
        let mut sums = [0.0f64; 5];
        let mut count = 0.0;
        for (epoch, order) in orders.iter().enumerate() {
            for mb in order.chunks(per_mb) {
                let batch = Minibatch::gather(ro, mb, seq, self.cfg.norm_adv);
                let last_epoch = epoch + 1 == orders.len();
                if let Some(st) = self.step(&batch, lr, last_epoch, update)? {
                    sums.iter_mut().zip(st).for_each(|(s, v)| *s += v);
                    count += 1.0;
                }
            }
        }
        let mut stats = UpdateStats { update, learning_rate: lr, ..Default::default() };
        if count > 0.0 {
            let [pg, v, ent, kl, cf] = sums.map(|x| x / count);
            (stats.pg_loss, stats.v_loss, stats.entropy, stats.approx_kl, stats.clip_frac) = (pg, v, ent, kl, cf);
        }
        Ok(stats)
    }

    /// One gradient step on a minibatch: the clipped surrogate, the (optionally
    /// clipped) value loss and the entropy bonus, a global gradient-norm clip, Adam.
    /// With `stats`, returns `[pg_loss, v_loss, entropy, approx_kl, clip_frac]`.
    fn step(&mut self, b: &Minibatch, lr: f64, stats: bool, update: usize) -> Result<Option<[f64; 5]>, RlError> {
        let cfg = &self.cfg;
        let d = &self.device;
        let (rows, od, ad) = (b.rows, b.obs_dim, b.act_dim);
        let obs_t = tensor2(b.obs.clone(), rows, od, d);
        let (mean, log_std) = match &b.state {
            Some((h0, c0, hd)) => {
                let chunks = h0.len() / hd;
                let state = RnnState { h: tensor2(h0.clone(), chunks, *hd, d), c: tensor2(c0.clone(), chunks, *hd, d) };
                self.model.actor_seq(obs_t.clone(), tensor2(b.keep.clone(), rows, 1, d), state, rows / chunks)
            }
            None => self.model.actor(obs_t.clone()),
        };
        let new_logp = gaussian_log_prob(tensor2(b.act.clone(), rows, ad, d), mean, log_std.clone());
        let log_ratio = new_logp - tensor2(b.logp.clone(), rows, 1, d);
        let pg_loss = clipped_surrogate(log_ratio.clone().exp(), tensor2(b.adv.clone(), rows, 1, d), cfg.clip_coef);
        let v = self.model.value(obs_t);
        let ret_t = tensor2(b.ret.clone(), rows, 1, d);
        let v_loss = if cfg.clip_vloss {
            let old_v = tensor2(b.val.clone(), rows, 1, d);
            let v_clip = old_v.clone() + (v.clone() - old_v).clamp(-cfg.clip_coef, cfg.clip_coef);
            let a = (v - ret_t.clone()).square();
            let c = (v_clip - ret_t).square();
            a.max_pair(c).mean().mul_scalar(0.5)
        } else {
            (v - ret_t).square().mean().mul_scalar(0.5)
        };
        let entropy = gaussian_entropy(log_std).mean();
        let loss = pg_loss.clone() - entropy.clone().mul_scalar(cfg.ent_coef) + v_loss.clone().mul_scalar(cfg.vf_coef);
        let mut grads = GradientsParams::from_grads(loss.backward(), &self.model);
        clip_global_grad_norm(&self.model, &mut grads, cfg.max_grad_norm);
        // Module clones share their tensors (reference-counted handles).
        self.model = self.optim.step(lr, self.model.clone(), grads);
        if !stats {
            return Ok(None);
        }
        let lr_v: Vec<f32> = to_vec(log_ratio.detach());
        let (pg, vl, en): (f32, f32, f32) = (pg_loss.into_scalar(), v_loss.into_scalar(), entropy.into_scalar());
        if !(pg.is_finite() && vl.is_finite()) {
            return Err(RlError::NonFinite { what: "loss", update, causes: PPO_CAUSES });
        }
        let n = lr_v.len() as f64;
        let kl = lr_v.iter().map(|l| ((*l as f64).exp() - 1.0) - *l as f64).sum::<f64>() / n;
        let cf = lr_v.iter().filter(|l| ((**l as f64).exp() - 1.0).abs() > cfg.clip_coef).count() as f64 / n;
        Ok(Some([pg as f64, vl as f64, en as f64, kl, cf]))
    }
}

/// One minibatch gathered from a rollout, time-major for recurrent chunks.
struct Minibatch {
    rows: usize,
    obs_dim: usize,
    act_dim: usize,
    obs: Vec<f32>,
    act: Vec<f32>,
    logp: Vec<f32>,
    adv: Vec<f32>,
    ret: Vec<f32>,
    val: Vec<f32>,
    /// 0 where an episode starts (the recurrent state is zeroed there), else 1.
    keep: Vec<f32>,
    /// Recurrent actors: each chunk's stored `(h, c)` and the hidden width.
    state: Option<(Vec<f32>, Vec<f32>, usize)>,
}

impl Minibatch {
    /// Gathers the samples (MLP) or `seq`-step chunks (recurrent) `mb` of `ro`, with
    /// the advantages normalised over the minibatch when `norm_adv`.
    fn gather(ro: &Rollout, mb: &[usize], seq: usize, norm_adv: bool) -> Self {
        let (od, ad, hd, n) = (ro.obs_dim, ro.act_dim, ro.hidden, ro.n_envs);
        let recurrent = hd > 0;
        let rows = mb.len() * seq;
        let t_len = ro.len() / n;
        let mut b = Self {
            rows,
            obs_dim: od,
            act_dim: ad,
            obs: Vec::with_capacity(rows * od),
            act: Vec::with_capacity(rows * ad),
            logp: Vec::with_capacity(rows),
            adv: Vec::with_capacity(rows),
            ret: Vec::with_capacity(rows),
            val: Vec::with_capacity(rows),
            keep: Vec::with_capacity(rows),
            state: recurrent.then(|| (Vec::new(), Vec::new(), hd)),
        };
        // Chunk id k -> env e, chunk start s (recurrent); sample id (MLP).
        let index = |t: usize, k: usize| -> usize {
            if recurrent {
                let chunks_per_env = t_len / seq;
                let e = mb[k] / chunks_per_env;
                let s = (mb[k] % chunks_per_env) * seq;
                (s + t) * n + e
            } else {
                mb[k]
            }
        };
        for t in 0..seq {
            for k in 0..mb.len() {
                let i = index(t, k);
                b.obs.extend_from_slice(&ro.obs[i * od..(i + 1) * od]);
                b.act.extend_from_slice(&ro.actions[i * ad..(i + 1) * ad]);
                b.logp.push(ro.logp[i]);
                b.adv.push(ro.advantages[i]);
                b.ret.push(ro.returns[i]);
                b.val.push(ro.values[i]);
                b.keep.push(if ro.starts[i] { 0.0 } else { 1.0 });
                if let (Some((h0, c0, _)), 0) = (&mut b.state, t) {
                    h0.extend_from_slice(&ro.h[i * hd..(i + 1) * hd]);
                    c0.extend_from_slice(&ro.c[i * hd..(i + 1) * hd]);
                }
            }
        }
        if norm_adv && rows > 1 {
            let m = b.adv.iter().sum::<f32>() / rows as f32;
            let sd = (b.adv.iter().map(|a| (a - m).powi(2)).sum::<f32>() / (rows as f32 - 1.0)).sqrt();
            b.adv.iter_mut().for_each(|a| *a = (*a - m) / (sd + 1e-8));
        }
        b
    }
}
