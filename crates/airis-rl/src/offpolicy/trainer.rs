//! The off-policy loop shared by DDPG, TD3, SAC and TQC: env steps, warm-up, the
//! replay buffer, `gradient_steps` gradient steps after every `train_freq` env steps,
//! the log and exact checkpoints.

use super::{
    AlgoState, LoopConfig, LossSums, OffPolicyAgent, OffPolicyAlgorithm, OffPolicyConfig, OffPolicyMetrics, rescale,
};
use crate::buffer::replay::{Batch, ReplayBuffer};
use crate::checkpoint::{Checkpoint, err};
use crate::error::{RlError, cfg_err};
use crate::learner::{Learner, Policy};
use crate::log::{Callback, Control, EpisodeLog, Metrics, TrainLog};
use airis_env::{Env, Snapshot, VecEnv, VecEnvState};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The largest replay buffer a learner allocates, in bytes (32 GiB).
pub const MAX_BUFFER_BYTES: usize = 32 << 30;

/// The off-policy learner `A` and its training loop over one env (a [`VecEnv`] of one
/// copy, so that auto-reset, episode statistics and snapshots are the PPO trainer's).
pub struct OffPolicy<E: Env, A: OffPolicyAlgorithm> {
    cfg: OffPolicyConfig<A::Params>,
    venv: VecEnv<E>,
    algo: A,
    buffer: ReplayBuffer,
    batch: Batch,
    rng: ChaCha8Rng,
    steps: usize,
    updates: usize,
    /// Steps of the running episode whose action reached a bound of `[-1, 1]`.
    clipped: usize,
    obs: Vec<f64>,
    a_norm: Vec<f64>,
    a_env: Vec<f64>,
    /// The running iteration's gradient-step figures (empty between iterations, so
    /// never checkpointed).
    losses: LossSums,
    /// The log.
    pub log: TrainLog,
}

impl<E: Env, A: OffPolicyAlgorithm> std::fmt::Debug for OffPolicy<E, A> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("OffPolicy").field("algo", &A::NAME).field("steps", &self.steps).finish_non_exhaustive()
    }
}

/// Everything beyond the networks, optimisers and buffer that a checkpoint holds.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(bound = "S: Serialize + serde::de::DeserializeOwned")]
struct LoopState<S> {
    steps: usize,
    updates: usize,
    clipped: usize,
    rng: ChaCha8Rng,
    venv: VecEnvState<S>,
    log: TrainLog,
    algo: serde_json::Value,
    user: serde_json::Value,
}

impl<E: Env, A: OffPolicyAlgorithm> OffPolicy<E, A> {
    /// Builds the learner for `env` and resets it with `child_seed(seed, TrainEnv, 0)`.
    pub fn new(env: E, cfg: OffPolicyConfig<A::Params>) -> Result<Self, RlError> {
        cfg.validate()?;
        let mut venv = VecEnv::new(vec![env])?;
        let (od, ad) = (venv.observation_space().dim(), venv.action_space().dim());
        let run = &cfg.run;
        let cap = run.buffer_size.min(run.total_steps.max(1));
        let bytes = cap.saturating_mul(2 * od + ad + 2).saturating_mul(4);
        if bytes > MAX_BUFFER_BYTES {
            return Err(cfg_err(
                "buffer_size",
                run.buffer_size,
                format!("a buffer of at most {} GiB for these widths ({bytes} bytes asked)", MAX_BUFFER_BYTES >> 30),
            ));
        }
        cfg.memory_estimate(od, ad)?;
        let algo = A::new(&cfg, od, ad, &mut ChaCha8Rng::seed_from_u64(run.seed));
        let obs = venv.reset(run.seed).to_vec();
        let log = TrainLog {
            metric_names: venv.metric_names().to_vec(),
            update_names: OffPolicyMetrics::NAMES.iter().map(|s| s.to_string()).collect(),
            ..Default::default()
        };
        Ok(Self {
            buffer: ReplayBuffer::new(cap, od, ad),
            batch: Batch::default(),
            rng: ChaCha8Rng::seed_from_u64(cfg.run.seed ^ 0x0ff),
            steps: 0,
            updates: 0,
            clipped: 0,
            obs,
            a_norm: vec![0.0; ad],
            a_env: vec![0.0; ad],
            losses: LossSums::default(),
            log,
            algo,
            venv,
            cfg,
        })
    }

    /// The algorithm (its networks; e.g. SAC's alpha).
    pub fn algorithm(&self) -> &A {
        &self.algo
    }

    /// The current deterministic policy, or an error if the actor's parameters no
    /// longer fit its network.
    pub fn agent(&self) -> Result<OffPolicyAgent, RlError> {
        Ok(OffPolicyAgent::new(self.algo.actor(), self.venv.action_space().clone()))
    }

    /// Env steps done.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// Gradient steps (critic updates) done.
    pub fn updates(&self) -> usize {
        self.updates
    }

    /// The replay buffer.
    pub fn buffer(&self) -> &ReplayBuffer {
        &self.buffer
    }

    /// Trains to `total_steps` or until a callback stops.
    pub fn run(&mut self, cb: &mut dyn Callback) -> Result<(), RlError> {
        while self.steps < self.cfg.run.total_steps {
            if self.iterate(cb)? == Control::Stop {
                break;
            }
        }
        Ok(())
    }

    /// Runs env steps up to the next multiple of `steps_per_iteration` (or the budget),
    /// then logs the iteration's metrics row ([`OffPolicyMetrics`]).
    pub fn iterate(&mut self, cb: &mut dyn Callback) -> Result<Control, RlError> {
        let spi = self.cfg.run.steps_per_iteration;
        let end = ((self.steps / spi + 1) * spi).min(self.cfg.run.total_steps);
        let (t0, s0) = (std::time::Instant::now(), self.steps);
        let mut control = Control::Continue;
        while self.steps < end && control == Control::Continue {
            control = self.env_step(cb)?;
        }
        let sps = (self.steps - s0) as f64 / t0.elapsed().as_secs_f64().max(1e-9);
        let row = self.losses.take(self.log.updates.len(), self.steps, sps).row();
        if cb.on_update(&row, OffPolicyMetrics::NAMES) == Control::Stop {
            control = Control::Stop;
        }
        self.log.updates.push(row);
        Ok(control)
    }

    /// One env step (uniform-random during the warm-up), its transition stored, then,
    /// once `learning_starts` steps are done, `gradient_steps` gradient steps after
    /// every `train_freq`-th.
    fn env_step(&mut self, cb: &mut dyn Callback) -> Result<Control, RlError> {
        let run = &self.cfg.run;
        if self.steps < run.learning_starts {
            self.a_norm.iter_mut().for_each(|a| *a = self.rng.random_range(-1.0..=1.0));
        } else {
            self.algo.explore(&self.cfg, &self.obs, &mut self.rng, &mut self.a_norm);
            if self.a_norm.iter().any(|a| !a.is_finite()) {
                let (what, update, causes) = ("action", self.updates, super::OFFPOLICY_CAUSES);
                return Err(RlError::NonFinite { what, update, causes });
            }
        }
        // An entry at a bound of [-1, 1] was clipped (DDPG, TD3) or saturated.
        self.clipped += self.a_norm.iter().any(|v| v.abs() >= 1.0) as usize;
        let space = self.venv.action_space();
        for (i, a) in self.a_env.iter_mut().enumerate() {
            *a = rescale(space, i, self.a_norm[i]);
        }
        self.venv.step(&self.a_env)?;
        let (r, term) = (self.venv.rewards()[0], self.venv.terminated()[0]);
        let done = term || self.venv.truncated()[0];
        self.buffer.push(&self.obs, &self.a_norm, r, self.venv.final_obs(), term);
        self.obs.copy_from_slice(self.venv.obs());
        self.steps += 1;
        if done && self.log_episodes(cb) == Control::Stop {
            return Ok(Control::Stop);
        }
        if self.steps >= self.cfg.run.learning_starts && self.steps.is_multiple_of(self.cfg.run.train_freq) {
            for _ in 0..self.cfg.run.gradient_steps {
                self.buffer.sample(self.cfg.run.batch_size, &mut self.rng, &mut self.batch);
                let update = self.updates;
                self.updates += 1;
                let losses = self.algo.update(&self.cfg, &self.batch, &mut self.rng, update)?;
                self.losses.add(losses);
            }
        }
        Ok(Control::Continue)
    }

    fn log_episodes(&mut self, cb: &mut dyn Callback) -> Control {
        let mut control = Control::Continue;
        for rec in self.venv.drain_episodes() {
            let ep = EpisodeLog {
                episode: self.log.episodes.len(),
                steps: self.steps,
                env_index: 0,
                ret: rec.ret,
                length: rec.length,
                metrics: rec.metric_means,
                clipped_frac: std::mem::take(&mut self.clipped) as f64 / rec.length.max(1) as f64,
            };
            if cb.on_episode(&ep, &self.log.metric_names) == Control::Stop {
                control = Control::Stop;
            }
            self.log.episodes.push(ep);
        }
        self.algo.episode_start();
        control
    }
}

impl<E: Snapshot, A: OffPolicyAlgorithm> OffPolicy<E, A> {
    /// Saves the whole learner to the checkpoint directory `dir`, atomically:
    /// - `nets.bin`: every network (online and target), as flat `f32` arrays;
    /// - `buffer.bin`: the replay buffer ([`ReplayBuffer::to_bytes`]);
    /// - `extra.json`: the optimisers' moments, alpha and the noise state, the
    ///   counters, the RNG, the env snapshot, the log and the caller's `user` data;
    /// - the envelope and the config ([`crate::checkpoint`]).
    pub fn save_checkpoint(&self, dir: impl AsRef<Path>, user: serde_json::Value) -> Result<(), RlError> {
        let dir = dir.as_ref();
        let AlgoState { tensors, state } = self.algo.save().map_err(|e| err(dir, format!("state: {e}")))?;
        let nets = crate::checkpoint::tensors_to_bytes(&tensors);
        let buffer = self.buffer.to_bytes();
        let extra = LoopState {
            steps: self.steps,
            updates: self.updates,
            clipped: self.clipped,
            rng: self.rng.clone(),
            venv: self.venv.snapshot(),
            log: self.log.clone(),
            algo: state,
            user,
        };
        let widths = (self.venv.observation_space().dim(), self.venv.action_space().dim());
        let payloads: [(&str, &[u8]); 2] = [("nets.bin", &nets), ("buffer.bin", &buffer)];
        crate::checkpoint::write(dir, A::NAME, widths, &self.cfg, &extra, &payloads)
    }

    /// Rebuilds the learner from `env` and `cfg` (the run's own) and loads the
    /// checkpoint in `dir` (or its `.old` copy); returns it with the caller data.
    /// Training then continues exactly as the saved run would have.
    pub fn resume(
        env: E,
        cfg: OffPolicyConfig<A::Params>,
        dir: impl AsRef<Path>,
    ) -> Result<(Self, serde_json::Value), RlError> {
        let mut t = Self::new(env, cfg)?;
        // The off-policy files are those of format 3.
        let ck = Checkpoint::open_since(dir.as_ref(), A::NAME, 3)?;
        let bad = |reason: String| err(ck.dir(), reason);
        ck.config(Some(&t.cfg))?;
        ck.check_widths(t.venv.observation_space().dim(), t.venv.action_space().dim())?;
        // The files can be no larger than this run's own networks and buffer make them.
        let own = t.algo.save().map_err(|e| bad(format!("state: {e}")))?;
        let nets_max = crate::checkpoint::tensors_max_bytes(own.tensors.iter().map(Vec::len));
        let nets = ck.read("nets.bin", nets_max)?;
        let buffer = ck.read("buffer.bin", t.buffer.max_bytes())?;
        let s: LoopState<E::State> = ck.extra()?;
        check_counters(&t.cfg.run, &s).map_err(bad)?;
        let tensors = crate::checkpoint::tensors_from_bytes(&nets, "nets.bin").map_err(bad)?;
        t.algo.load(AlgoState { tensors, state: s.algo }).map_err(|e| bad(format!("networks: {e}")))?;
        t.buffer.restore_bytes(&buffer).map_err(bad)?;
        if t.buffer.len() != s.steps.min(t.buffer.capacity()) {
            return Err(bad(format!(
                "replay buffer of {} transitions after {} steps (capacity {})",
                t.buffer.len(),
                s.steps,
                t.buffer.capacity()
            )));
        }
        t.venv.restore(&s.venv)?;
        t.obs.copy_from_slice(t.venv.obs());
        (t.steps, t.updates, t.clipped, t.rng, t.log) = (s.steps, s.updates, s.clipped, s.rng, s.log);
        Ok((t, s.user))
    }
}

impl<E: Snapshot, A: OffPolicyAlgorithm> Learner for OffPolicy<E, A> {
    fn algo(&self) -> &'static str {
        A::NAME
    }

    fn iterate(&mut self, cb: &mut dyn Callback) -> Result<Control, RlError> {
        OffPolicy::iterate(self, cb)
    }

    fn iterations(&self) -> usize {
        self.steps.div_ceil(self.cfg.run.steps_per_iteration)
    }

    fn total_iterations(&self) -> usize {
        self.cfg.run.total_steps.div_ceil(self.cfg.run.steps_per_iteration)
    }

    fn steps(&self) -> usize {
        self.steps
    }

    fn log(&self) -> &TrainLog {
        &self.log
    }

    fn policy(&self) -> Result<Box<dyn Policy>, RlError> {
        Ok(Box::new(self.agent()?))
    }

    fn save_checkpoint(&self, dir: &Path, user: serde_json::Value) -> Result<(), RlError> {
        OffPolicy::save_checkpoint(self, dir, user)
    }
}

/// Checks a checkpoint's counters against its own log and the config: the steps
/// within the budget; the updates those steps make ([`LoopConfig::updates_after`],
/// or up to `gradient_steps` fewer after a callback's stop); the
/// episodes numbered 0, 1, ... in order, each of at least one step, ending at
/// increasing steps that add up to their lengths, with finite returns.
fn check_counters<S>(cfg: &LoopConfig, s: &LoopState<S>) -> Result<(), String> {
    let fail = |what: String| Err(format!("counters disagree with the log: {what}"));
    if s.steps > cfg.total_steps {
        return Err(format!("counters ({} steps) past the budget of {}", s.steps, cfg.total_steps));
    }
    let mut ended = 0usize;
    for (i, ep) in s.log.episodes.iter().enumerate() {
        if ep.episode != i {
            return fail(format!("log entry {i} is numbered episode {}", ep.episode));
        }
        if ep.length == 0 || ep.steps != ended + ep.length || ep.steps > s.steps {
            return fail(format!(
                "episode {i} of {} steps ends at step {} (the one before at {ended}, the run at {})",
                ep.length, ep.steps, s.steps
            ));
        }
        if !ep.ret.is_finite() || !ep.clipped_frac.is_finite() || ep.metrics.iter().any(|m| !m.is_finite()) {
            return fail(format!("episode {i} holds a non-finite value"));
        }
        ended = ep.steps;
    }
    // A callback that stops the run at an episode's end skips that step's update.
    let full = cfg.updates_after(s.steps);
    if s.updates > full || s.updates + cfg.gradient_steps < full {
        return fail(format!(
            "{} updates after {} steps (learning starts at {}, train_freq {}, gradient_steps {}: need {full})",
            s.updates, s.steps, cfg.learning_starts, cfg.train_freq, cfg.gradient_steps
        ));
    }
    if s.clipped > s.steps - ended {
        return fail(format!("{} clipped steps in a running episode of {}", s.clipped, s.steps - ended));
    }
    Ok(())
}

/// Takes the one env an off-policy learner trains on.
pub(crate) fn single<E>(envs: Vec<E>) -> Result<E, RlError> {
    let n = envs.len();
    let mut it = envs.into_iter();
    match (it.next(), n) {
        (Some(e), 1) => Ok(e),
        _ => Err(cfg_err("n_envs", n, "1: off-policy learners train on one env")),
    }
}
