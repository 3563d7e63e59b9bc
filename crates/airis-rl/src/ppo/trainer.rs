//! The training loop, callbacks, evaluation and the per-episode log.
//!
//! [`Trainer`] owns the vectorised env, the learner, the normalisers, NECSA and
//! the RNG; [`train`] runs it to the step budget. Randomness: one `ChaCha8Rng`
//! seeded from the config's seed draws every action sample and minibatch order;
//! another, seeded from the same seed, draws the network's init; copy `i` of the env is reset with
//! [`airis_env::child_seed`]`(seed, TrainEnv, i)`. The same seed therefore gives
//! the same training curve on the same machine (a test says so).
//!
//! Checkpoints: for envs that implement [`airis_env::Snapshot`],
//! [`Trainer::save_checkpoint`] writes the whole trainer between updates and
//! [`Trainer::resume`] continues it bit for bit, so a killed run that resumes ends
//! with the same episodes and the same final model as an uninterrupted one.

use crate::demo::{Demonstrations, WarmStartConfig, WarmStartStats};
use crate::error::RlError;
use crate::learner::{Learner, Policy};
use crate::log::{Callback, Control, EpisodeLog, Metrics, TrainLog};
use crate::ppo::agent::Agent;
use crate::ppo::necsa::{Necsa, NecsaState};
use crate::ppo::normalize::{ObsNormalizer, RewardScaler};
use crate::ppo::policy::Squash;
use crate::ppo::rollout::Rollout;
use crate::ppo::{PpoConfig, PpoLearner, UpdateStats};
use airis_env::{Env, Snapshot, VecEnv, VecEnvState};
use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Per-env buffers of the running episode, for NECSA.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
struct EpisodeTrace {
    obs: Vec<f32>,
    actions: Vec<f32>,
    rewards: Vec<f32>,
    /// The factor each step's reward was scaled by (1 without reward scaling), so
    /// that its NECSA revision is scaled the same way.
    #[serde(default)]
    scale: Vec<f32>,
    /// Rollout indices of this episode's steps in the current rollout (the earlier
    /// steps belong to rollouts already trained on). Cleared at each rollout's
    /// start, so checkpoints (taken between rollouts) leave it out.
    #[serde(skip)]
    idx: Vec<usize>,
}

/// Everything a [`Trainer`] needs beyond the learner to continue exactly: the
/// `extra` part of its checkpoint.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(bound = "S: Serialize + serde::de::DeserializeOwned")]
struct TrainerState<S> {
    steps: usize,
    update: usize,
    rng: ChaCha8Rng,
    obs_norm: ObsNormalizer,
    rew: RewardScaler,
    necsa: Option<NecsaState>,
    traces: Vec<EpisodeTrace>,
    log: TrainLog,
    h: Vec<f32>,
    c: Vec<f32>,
    starts: Vec<bool>,
    #[serde(default)]
    clip_counts: Vec<usize>,
    venv: VecEnvState<S>,
    /// The caller's data (e.g. how much of its CSV log this state covers).
    user: serde_json::Value,
}

/// The PPO training loop over a vectorised env.
pub struct Trainer<E: Env> {
    /// The learner (network, Adam, config).
    pub(crate) learner: PpoLearner,
    venv: VecEnv<E>,
    obs_norm: ObsNormalizer,
    rew: RewardScaler,
    necsa: Option<Necsa>,
    traces: Vec<EpisodeTrace>,
    rng: ChaCha8Rng,
    ro: Rollout,
    /// The log so far.
    pub log: TrainLog,
    steps: usize,
    update: usize,
    h: Vec<f32>,
    c: Vec<f32>,
    starts: Vec<bool>,
    /// Per env copy: steps of the running episode whose sample was clipped.
    clip_counts: Vec<usize>,
    /// Demonstration steps the normalisers have taken in ([`Trainer::warm_start`]).
    pub(crate) warm_absorbed: usize,
}

impl<E: Env> std::fmt::Debug for Trainer<E> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Trainer").field("steps", &self.steps).field("update", &self.update).finish_non_exhaustive()
    }
}

impl<E: Env> Trainer<E> {
    /// Builds the trainer over `envs` (`cfg.n_envs` copies) and resets them.
    pub fn new(envs: Vec<E>, cfg: PpoConfig) -> Result<Self, RlError> {
        cfg.validate()?;
        if envs.len() != cfg.n_envs {
            return Err(crate::error::cfg_err(
                "n_envs",
                format!("{} envs given", envs.len()),
                format!("the config's n_envs = {}", cfg.n_envs),
            ));
        }
        let mut venv = VecEnv::new(envs)?;
        let (od, ad) = (venv.observation_space().dim(), venv.action_space().dim());
        cfg.memory_estimate(od, ad)?;
        let learner = PpoLearner::new(cfg.clone(), od, ad)?;
        venv.reset(cfg.seed);
        let n = cfg.n_envs;
        let hd = learner.engine.net.rnn_hidden();
        let necsa = cfg.necsa.clone().map(|c| Necsa::new(c, od, ad)).transpose()?;
        let log = TrainLog {
            metric_names: venv.metric_names().to_vec(),
            update_names: UpdateStats::NAMES.iter().map(|s| s.to_string()).collect(),
            ..Default::default()
        };
        Ok(Self {
            obs_norm: ObsNormalizer::new(od, cfg.norm_obs),
            rew: RewardScaler::new(n, cfg.gamma, cfg.norm_reward),
            necsa,
            traces: vec![EpisodeTrace::default(); n],
            rng: ChaCha8Rng::seed_from_u64(cfg.seed ^ 0xA1_15),
            ro: Rollout { obs_dim: od, act_dim: ad, hidden: hd, n_envs: n, ..Default::default() },
            log,
            steps: 0,
            update: 0,
            h: vec![0.0; n * hd],
            c: vec![0.0; n * hd],
            starts: vec![true; n],
            clip_counts: vec![0; n],
            venv,
            learner,
            warm_absorbed: 0,
        })
    }

    /// Observation width.
    pub(crate) fn obs_dim(&self) -> usize {
        self.ro.obs_dim
    }

    /// Action width.
    pub(crate) fn act_dim(&self) -> usize {
        self.ro.act_dim
    }

    /// The env's action space.
    pub(crate) fn action_space(&self) -> &airis_env::BoxSpace {
        self.venv.action_space()
    }

    /// The observation normaliser.
    pub(crate) fn obs_norm_mut(&mut self) -> &mut ObsNormalizer {
        &mut self.obs_norm
    }

    /// The reward scaler's current factor.
    pub(crate) fn reward_factor(&self) -> f64 {
        self.rew.factor()
    }

    /// The reward scaler.
    pub(crate) fn reward_scaler_mut(&mut self) -> &mut RewardScaler {
        &mut self.rew
    }

    /// The learner: its network, Adam and config.
    pub fn learner(&self) -> &PpoLearner {
        &self.learner
    }

    /// Env steps done.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// Updates done.
    pub fn updates(&self) -> usize {
        self.update
    }

    /// Total updates in the budget.
    pub fn total_updates(&self) -> usize {
        let c = &self.learner.cfg;
        c.total_steps.div_ceil(c.n_envs * c.n_steps)
    }

    /// The current policy as an inference agent.
    pub fn agent(&self) -> Agent {
        let space = self.venv.action_space().clone();
        Agent::new(self.learner.engine.net.clone(), self.obs_norm.clone(), space, self.learner.cfg.squash)
    }

    /// The env copies.
    pub fn envs(&self) -> &[E] {
        self.venv.envs()
    }

    /// Runs updates until the budget is spent or a callback stops; returns whether
    /// the budget was reached.
    pub fn run(&mut self, cb: &mut dyn Callback) -> Result<bool, RlError> {
        while self.update < self.total_updates() {
            if self.rollout_and_update(cb)? == Control::Stop {
                return Ok(false);
            }
        }
        Ok(true)
    }

    /// Collects one rollout and runs one PPO update.
    pub fn rollout_and_update(&mut self, cb: &mut dyn Callback) -> Result<Control, RlError> {
        let t0 = std::time::Instant::now();
        let mut control = self.collect(cb)?;
        let rollout_s = t0.elapsed().as_secs_f64();
        let cfg = self.learner.cfg.clone();
        let frac = if cfg.anneal_lr { 1.0 - self.update as f64 / self.total_updates() as f64 } else { 1.0 };
        let lr = cfg.learning_rate * frac;
        let seq = if self.ro.hidden > 0 { cfg.seq_len } else { 1 };
        let units = self.ro.len() / seq;
        let orders: Vec<Vec<usize>> = (0..cfg.epochs)
            .map(|_| {
                let mut o: Vec<usize> = (0..units).collect();
                o.shuffle(&mut self.rng);
                o
            })
            .collect();
        let t1 = std::time::Instant::now();
        let mut stats = self.learner.update(&self.ro, lr, &orders, self.update)?;
        stats.rollout_s = rollout_s;
        stats.update_s = t1.elapsed().as_secs_f64();
        self.update += 1;
        stats.steps = self.steps;
        let row = stats.row();
        if cb.on_update(&row, UpdateStats::NAMES) == Control::Stop {
            control = Control::Stop;
        }
        self.log.updates.push(row);
        Ok(control)
    }

    /// Collects one rollout of `n_steps` vector steps, then its GAE advantages.
    fn collect(&mut self, cb: &mut dyn Callback) -> Result<Control, RlError> {
        self.ro.clear();
        for t in &mut self.traces {
            t.idx.clear();
        }
        let (n, od, ad) = (self.ro.n_envs, self.ro.obs_dim, self.ro.act_dim);
        // Per-step scratch, allocated once per rollout.
        let mut sc = Scratch {
            x: vec![0.0; n * od],
            xf: vec![0.0; od],
            actions: vec![0.0; n * ad],
            boot: vec![0.0; n],
            trunc: Vec::with_capacity(n),
            xs: Vec::with_capacity(n * od),
            mean: vec![0.0; n * ad],
            log_std: vec![0.0; n * ad],
            values: vec![0.0; n],
        };
        let mut control = Control::Continue;
        for _ in 0..self.learner.cfg.n_steps {
            let base = self.ro.len();
            self.act(&mut sc)?;
            self.venv.step(&sc.actions)?;
            self.steps += n;
            self.bootstrap_truncated(&mut sc);
            self.store_rewards(base, &sc);
            if self.log_episodes(cb) == Control::Stop {
                control = Control::Stop;
            }
        }
        self.advantages(&mut sc.x);
        Ok(control)
    }

    /// Normalises the observations, runs the policy (carrying recurrent states),
    /// samples the actions and stores observation, action, log-prob and value.
    fn act(&mut self, sc: &mut Scratch) -> Result<(), RlError> {
        let (ad, hd, n) = (self.ro.act_dim, self.ro.hidden, self.ro.n_envs);
        self.obs_norm.apply(self.venv.obs(), true, &mut sc.x);
        let base = self.ro.len();
        self.ro.obs.extend_from_slice(&sc.x);
        self.ro.starts.extend_from_slice(&self.starts);
        if hd > 0 {
            for e in 0..n {
                if self.starts[e] {
                    self.h[e * hd..(e + 1) * hd].fill(0.0);
                    self.c[e * hd..(e + 1) * hd].fill(0.0);
                }
            }
            self.ro.h.extend_from_slice(&self.h);
            self.ro.c.extend_from_slice(&self.c);
        }
        let net = &mut self.learner.engine.net;
        net.step(&sc.x, &self.h, &self.c, n);
        if let Some(cell) = &net.cell {
            self.h.copy_from_slice(&cell.hs()[..n * hd]);
            self.c.copy_from_slice(&cell.cs()[..n * hd]);
        }
        sc.values.copy_from_slice(net.values());
        if net.bins() > 0 {
            self.act_categorical(sc);
            self.ro.values.extend_from_slice(&sc.values);
            return Ok(());
        }
        let net = &self.learner.engine.net;
        let out = net.head_out();
        let w = out.len() / n;
        for e in 0..n {
            for j in 0..ad {
                (sc.mean[e * ad + j], sc.log_std[e * ad + j]) = net.mean_log_std(&out[e * w..(e + 1) * w], j);
            }
        }
        let (mean, log_std) = (&sc.mean, &sc.log_std);
        for i in 0..n * ad {
            let eps: f64 = StandardNormal.sample(&mut self.rng);
            let a = mean[i] as f64 + (log_std[i] as f64).exp() * eps;
            if !a.is_finite() {
                return Err(RlError::NonFinite { what: "action", update: self.update, causes: crate::ppo::PPO_CAUSES });
            }
            self.ro.actions.push(a as f32);
            sc.actions[i] = a;
        }
        let (squash, space) = (self.learner.cfg.squash, self.venv.action_space());
        for e in 0..n {
            let r = e * ad..(e + 1) * ad;
            self.ro.logp.push(crate::nn::gaussian_log_prob_scalar(
                &self.ro.actions[base * ad + r.start..base * ad + r.end],
                &mean[r.clone()],
                &log_std[r.clone()],
            ) as f32);
            if squash == Squash::Clip && !space.contains(&sc.actions[r.clone()]) {
                self.clip_counts[e] += 1;
            }
            squash.apply(&mut sc.actions[r], space);
        }
        self.ro.values.extend_from_slice(&sc.values);
        Ok(())
    }

    /// Samples a categorical head's bins (one uniform draw per action entry), stores
    /// the bin indices and their log-probability, and writes the bins' values in the
    /// action space into `sc.actions` for the env.
    fn act_categorical(&mut self, sc: &mut Scratch) {
        use crate::nn::categorical as cat;
        use rand::RngExt;
        let (ad, n) = (self.ro.act_dim, self.ro.n_envs);
        let net = &self.learner.engine.net;
        let (bins, out, space) = (net.bins(), net.head_out(), self.venv.action_space());
        let w = ad * bins;
        for e in 0..n {
            let row = &out[e * w..(e + 1) * w];
            let start = self.ro.actions.len();
            for j in 0..ad {
                let k = cat::sample(&row[j * bins..(j + 1) * bins], self.rng.random::<f64>());
                self.ro.actions.push(k as f32);
                sc.actions[e * ad + j] = cat::bin_value(k, bins, space.low[j], space.high[j]);
            }
            self.ro.logp.push(cat::log_prob(row, &self.ro.actions[start..], bins) as f32);
        }
    }

    /// `sc.boot[e] = gamma V(s_final)` for the copies the last step truncated (and 0
    /// elsewhere), one batched forward.
    fn bootstrap_truncated(&mut self, sc: &mut Scratch) {
        let od = self.ro.obs_dim;
        sc.boot.fill(0.0);
        sc.trunc.clear();
        sc.trunc.extend((0..self.ro.n_envs).filter(|&e| self.venv.truncated()[e] && !self.venv.terminated()[e]));
        if sc.trunc.is_empty() {
            return;
        }
        sc.xs.clear();
        for &e in &sc.trunc {
            self.obs_norm.apply(&self.venv.final_obs()[e * od..(e + 1) * od], false, &mut sc.xf);
            sc.xs.extend_from_slice(&sc.xf);
        }
        let gamma = self.learner.cfg.gamma as f32;
        let v = self.learner.engine.net.value_of(&sc.xs);
        for (k, &e) in sc.trunc.iter().enumerate() {
            sc.boot[e] = gamma * v[k];
        }
    }

    /// Stores each copy's scaled (and bootstrapped) reward and done flag; with NECSA,
    /// extends the copy's episode trace and revises a finished episode.
    fn store_rewards(&mut self, base: usize, sc: &Scratch) {
        let (od, ad) = (self.ro.obs_dim, self.ro.act_dim);
        for e in 0..self.ro.n_envs {
            let raw = self.venv.rewards()[e];
            let done = self.venv.terminated()[e] || self.venv.truncated()[e];
            let scaled = self.rew.scale(e, raw, done) as f32 + sc.boot[e];
            self.ro.rewards.push(scaled);
            self.ro.dones.push(done);
            self.starts[e] = done;
            if self.necsa.is_some() {
                let tr = &mut self.traces[e];
                tr.obs.extend_from_slice(&sc.x[e * od..(e + 1) * od]);
                tr.actions.extend(sc.actions[e * ad..(e + 1) * ad].iter().map(|v| *v as f32));
                tr.rewards.push(raw as f32);
                tr.scale.push(self.rew.factor() as f32);
                tr.idx.push(base + e);
            }
            if done {
                self.revise_episode(e);
            }
        }
    }

    /// NECSA: revises the finished episode of copy `e` and adds the revision, in raw
    /// units scaled as each step's reward was, to its steps in this rollout.
    fn revise_episode(&mut self, e: usize) {
        let Some(necsa) = &mut self.necsa else { return };
        let tr = &mut self.traces[e];
        let mut revised = tr.rewards.clone();
        necsa.revise_episode(&tr.obs, &tr.actions, &mut revised);
        let offset = tr.rewards.len() - tr.idx.len();
        for (k, &i) in tr.idx.iter().enumerate() {
            let j = offset + k;
            self.ro.rewards[i] += (revised[j] - tr.rewards[j]) * tr.scale[j];
        }
        tr.obs.clear();
        tr.actions.clear();
        tr.rewards.clear();
        tr.scale.clear();
        tr.idx.clear();
    }

    /// Logs the episodes finished in the last step; whether a callback stopped.
    fn log_episodes(&mut self, cb: &mut dyn Callback) -> Control {
        let mut control = Control::Continue;
        for rec in self.venv.drain_episodes() {
            let clipped = std::mem::take(&mut self.clip_counts[rec.env_index]);
            let ep = EpisodeLog {
                clipped_frac: clipped as f64 / rec.length.max(1) as f64,
                episode: self.log.episodes.len(),
                steps: self.steps,
                env_index: rec.env_index,
                ret: rec.ret,
                length: rec.length,
                metrics: rec.metric_means,
            };
            if cb.on_episode(&ep, &self.log.metric_names) == Control::Stop {
                control = Control::Stop;
            }
            self.log.episodes.push(ep);
        }
        control
    }

    /// The bootstrap value of the last observation, then GAE over the rollout.
    fn advantages(&mut self, x: &mut [f32]) {
        let n = self.ro.n_envs;
        self.obs_norm.apply(self.venv.obs(), false, x);
        let last = self.learner.engine.net.value_of(x);
        let len = self.ro.len();
        self.ro.advantages.resize(len, 0.0);
        self.ro.returns.resize(len, 0.0);
        let cfg = &self.learner.cfg;
        crate::ppo::gae::gae(
            &self.ro.rewards,
            &self.ro.values,
            &self.ro.dones,
            last,
            n,
            cfg.gamma as f32,
            cfg.gae_lambda as f32,
            &mut self.ro.advantages,
            &mut self.ro.returns,
        );
    }
}

/// A rollout's per-step buffers.
struct Scratch {
    /// Normalised observations `[N * O]`.
    x: Vec<f32>,
    /// One normalised final observation `[O]`.
    xf: Vec<f32>,
    /// The env actions `[N * A]`.
    actions: Vec<f64>,
    /// Per copy: `gamma V(s_final)` if truncated, else 0.
    boot: Vec<f32>,
    /// The truncated copies.
    trunc: Vec<usize>,
    /// Their normalised final observations.
    xs: Vec<f32>,
    /// The policy's means and log-stds `[N * A]`, and the values `[N]`.
    mean: Vec<f32>,
    log_std: Vec<f32>,
    values: Vec<f32>,
}

impl<E: Snapshot> Trainer<E> {
    /// Saves the whole trainer to the checkpoint directory `dir`, atomically (see
    /// [`crate::checkpoint`]): model, Adam state, counters, RNG, normalisers, NECSA,
    /// the running episodes' traces, recurrent states, every env copy and the log,
    /// plus the caller's `user` data. Call it between updates.
    pub fn save_checkpoint(&self, dir: impl AsRef<Path>, user: serde_json::Value) -> Result<(), RlError> {
        let state = TrainerState {
            steps: self.steps,
            update: self.update,
            rng: self.rng.clone(),
            obs_norm: self.obs_norm.clone(),
            rew: self.rew.clone(),
            necsa: self.necsa.as_ref().map(Necsa::state),
            traces: self.traces.clone(),
            log: self.log.clone(),
            h: self.h.clone(),
            c: self.c.clone(),
            starts: self.starts.clone(),
            clip_counts: self.clip_counts.clone(),
            venv: self.venv.snapshot(),
            user,
        };
        crate::ppo::checkpoint::save(dir, &self.learner, self.ro.obs_dim, self.ro.act_dim, &state)
    }

    /// Rebuilds a trainer from `envs` and `cfg` (the run's own) and loads the
    /// checkpoint in `dir` (or its `.old` copy, if a save was cut between its two
    /// renames) into it; returns it with the caller data given to
    /// [`Trainer::save_checkpoint`]. Training then continues exactly as the saved
    /// run would have: the same episodes, updates and final model.
    pub fn resume(envs: Vec<E>, cfg: PpoConfig, dir: impl AsRef<Path>) -> Result<(Self, serde_json::Value), RlError> {
        let mut t = Self::new(envs, cfg)?;
        let (learner, ck) = crate::ppo::checkpoint::load(dir.as_ref(), Some(&t.learner.cfg))?;
        ck.check_widths(t.ro.obs_dim, t.ro.act_dim)?;
        let bad = |reason: String| RlError::Checkpoint { path: ck.dir().display().to_string(), reason };
        let s: TrainerState<E::State> = ck.extra()?;
        t.check_state(&s).map_err(bad)?;
        // Adam's steps are what the updates taken imply: at least one per update, at
        // most `epochs` passes of single-sample minibatches.
        let per_update = (t.learner.cfg.epochs * t.ro.n_envs * t.learner.cfg.n_steps) as u64;
        let (lo, hi) = (s.update as u64, (s.update as u64).saturating_mul(per_update));
        let steps = learner.engine.adam.steps();
        if !(lo..=hi).contains(&steps) {
            return Err(bad(format!(
                "adam.json: {steps} optimiser steps after {} updates (the run takes {lo} to {hi})",
                s.update
            )));
        }
        t.venv.restore(&s.venv)?;
        if let (Some(necsa), Some(ns)) = (&mut t.necsa, &s.necsa) {
            necsa.restore(ns)?;
        }
        t.learner = learner;
        t.steps = s.steps;
        t.update = s.update;
        t.rng = s.rng;
        t.obs_norm = s.obs_norm;
        t.rew = s.rew;
        t.traces = s.traces;
        t.log = s.log;
        t.h = s.h;
        t.c = s.c;
        t.starts = s.starts;
        if s.clip_counts.len() == t.ro.n_envs {
            t.clip_counts = s.clip_counts;
        }
        Ok((t, s.user))
    }

    /// Checks a checkpoint's trainer state against this trainer's config: every
    /// length, every counter against the budget, the normalisers' widths and values,
    /// and each running episode's NECSA trace. A checksum only guards against
    /// accidents; this guards the resume against a state of another shape.
    fn check_state(&self, s: &TrainerState<E::State>) -> Result<(), String> {
        let (n, hd, od, ad) = (self.ro.n_envs, self.ro.hidden, self.ro.obs_dim, self.ro.act_dim);
        let cfg = &self.learner.cfg;
        if s.h.len() != n * hd || s.c.len() != n * hd || s.starts.len() != n || s.traces.len() != n {
            return Err(format!("trainer state sized for another batch than {n} envs x {hd} hidden"));
        }
        if !s.clip_counts.is_empty() && s.clip_counts.len() != n {
            return Err(format!("clip_counts: {} entries, need {n}", s.clip_counts.len()));
        }
        if s.update > self.total_updates() || s.steps != s.update * n * cfg.n_steps {
            return Err(format!(
                "counters past the budget or inconsistent: update {} of {}, steps {} (need update x {})",
                s.update,
                self.total_updates(),
                s.steps,
                n * cfg.n_steps
            ));
        }
        if s.log.updates.len() != s.update || s.log.episodes.len() > s.steps {
            return Err(format!(
                "log of {} updates and {} episodes for {} updates and {} steps",
                s.log.updates.len(),
                s.log.episodes.len(),
                s.update,
                s.steps
            ));
        }
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        s.obs_norm.stats.check(od).map_err(|e| format!("observation normaliser: {e}"))?;
        s.rew.stats.check(1).map_err(|e| format!("reward scaler: {e}"))?;
        if s.rew.ret.len() != n || !finite(&s.rew.ret) {
            return Err(format!("reward scaler: need {n} finite running returns"));
        }
        if s.obs_norm.enabled != cfg.norm_obs || s.rew.enabled != cfg.norm_reward || s.rew.gamma != cfg.gamma {
            return Err("normalisers: switched on or off, or another gamma, than the config's".into());
        }
        if s.h.iter().chain(&s.c).any(|v| !v.is_finite()) {
            return Err("recurrent states: non-finite values".into());
        }
        for (e, tr) in s.traces.iter().enumerate() {
            let k = tr.rewards.len();
            if tr.obs.len() != k * od || tr.actions.len() != k * ad || tr.scale.len() != k || k > cfg.total_steps {
                return Err(format!("NECSA trace of env {e}: {k} rewards, with obs/actions/scales of other lengths"));
            }
        }
        Ok(())
    }
}

impl<E: Snapshot> Learner for Trainer<E> {
    fn algo(&self) -> &'static str {
        "ppo"
    }

    fn iterate(&mut self, cb: &mut dyn Callback) -> Result<Control, RlError> {
        self.rollout_and_update(cb)
    }

    fn iterations(&self) -> usize {
        self.update
    }

    fn total_iterations(&self) -> usize {
        Trainer::total_updates(self)
    }

    fn steps(&self) -> usize {
        self.steps
    }

    fn log(&self) -> &TrainLog {
        &self.log
    }

    fn policy(&self) -> Result<Box<dyn Policy>, RlError> {
        Ok(Box::new(self.agent()))
    }

    fn warm_start(&mut self, demos: &Demonstrations, cfg: &WarmStartConfig) -> Result<WarmStartStats, RlError> {
        Trainer::warm_start(self, demos, cfg)
    }

    fn save_checkpoint(&self, dir: &Path, user: serde_json::Value) -> Result<(), RlError> {
        Trainer::save_checkpoint(self, dir, user)
    }
}

/// Trains PPO (or any config of it: recurrent, NECSA, EPPO) on `envs` to the
/// config's step budget; returns the agent and the log.
pub fn train<E: Env>(envs: Vec<E>, cfg: PpoConfig, cb: &mut dyn Callback) -> Result<(Agent, TrainLog), RlError> {
    let mut t = Trainer::new(envs, cfg)?;
    t.run(cb)?;
    Ok((t.agent(), t.log))
}
