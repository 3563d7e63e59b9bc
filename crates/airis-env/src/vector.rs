//! A vectorised env: N copies stepped together, with auto-reset, for on-policy
//! rollouts.
//!
//! Implementation details:
//! 1. `reset(seed)` seeds copy `i` with [`crate::child_seed`]`(seed, TrainEnv, i)`.
//! 2. `step(actions)` takes the N actions back to back (`N * act_dim`) and writes the
//!    observations, rewards and flags into preallocated buffers.
//! 3. A copy whose episode ends is reset at once with `reset(None)` (its own RNG
//!    stream continues); the observation before the reset is kept in
//!    [`VecEnv::final_obs`], so truncated episodes can bootstrap from it.
//! 4. Each copy's episode statistics (return, length and the mean of every info
//!    scalar) are accumulated; finished episodes queue up for
//!    [`VecEnv::drain_episodes`]. Only a finished episode allocates.
//! 5. For copies that implement [`Snapshot`], [`VecEnv::snapshot`] and
//!    [`VecEnv::restore`] save and restore the whole batch: every copy's state, the
//!    current observations and the running episode statistics.

use crate::env::{Env, StepInfo};
use crate::error::EnvError;
use crate::snapshot::{Snapshot, state_err};
use crate::space::BoxSpace;
use serde::{Deserialize, Serialize};

/// Statistics of one finished episode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpisodeRecord {
    /// Which copy ran it.
    pub env_index: usize,
    /// Undiscounted return.
    pub ret: f64,
    /// Length in steps.
    pub length: usize,
    /// Mean of each info scalar over the episode's steps, in the order of
    /// [`VecEnv::metric_names`].
    pub metric_means: Vec<f64>,
    /// Whether it ended by termination (else truncation).
    pub terminated: bool,
}

/// Accumulates one running episode's statistics.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct EpisodeAccumulator {
    ret: f64,
    length: usize,
    sums: Vec<f64>,
    #[serde(skip)]
    scratch: Vec<f64>,
}

impl EpisodeAccumulator {
    /// An accumulator for `n_metrics` scalars.
    pub fn new(n_metrics: usize) -> Self {
        Self { ret: 0.0, length: 0, sums: vec![0.0; n_metrics], scratch: vec![0.0; n_metrics] }
    }

    /// Adds one step.
    pub fn push<I: StepInfo>(&mut self, reward: f64, info: &I) {
        self.ret += reward;
        self.length += 1;
        info.scalars(&mut self.scratch);
        for (s, v) in self.sums.iter_mut().zip(&self.scratch) {
            *s += v;
        }
    }

    /// Closes the episode: returns its record and clears the accumulator.
    pub fn finish(&mut self, env_index: usize, terminated: bool) -> EpisodeRecord {
        let n = self.length.max(1) as f64;
        let rec = EpisodeRecord {
            env_index,
            ret: self.ret,
            length: self.length,
            metric_means: self.sums.iter().map(|s| s / n).collect(),
            terminated,
        };
        self.ret = 0.0;
        self.length = 0;
        self.sums.fill(0.0);
        rec
    }
}

/// N copies of an env, stepped as a batch.
///
/// ```
/// use airis_env::{Pendulum, VecEnv};
/// let mut venv = VecEnv::new((0..4).map(|_| Pendulum::new()).collect()).unwrap();
/// venv.reset(0);
/// for _ in 0..200 {
///     venv.step(&[0.0; 4]).unwrap();
/// }
/// assert_eq!(venv.drain_episodes().len(), 4); // every copy truncated at 200
/// ```
#[derive(Debug)]
pub struct VecEnv<E: Env> {
    envs: Vec<E>,
    obs_dim: usize,
    act_dim: usize,
    obs: Vec<f64>,
    final_obs: Vec<f64>,
    rewards: Vec<f64>,
    terminated: Vec<bool>,
    truncated: Vec<bool>,
    acc: Vec<EpisodeAccumulator>,
    finished: Vec<EpisodeRecord>,
    metric_names: Vec<String>,
}

impl<E: Env> VecEnv<E> {
    /// Wraps the copies; they must share their spaces.
    pub fn new(envs: Vec<E>) -> Result<Self, EnvError> {
        let Some(first) = envs.first() else {
            return Err(EnvError::Config { field: "envs".into(), reason: "at least one env is needed".into() });
        };
        let (os, asp) = (first.observation_space().clone(), first.action_space().clone());
        if envs.iter().any(|e| e.observation_space() != &os || e.action_space() != &asp) {
            return Err(EnvError::Config {
                field: "envs".into(),
                reason: "every copy must have the same spaces".into(),
            });
        }
        let n = envs.len();
        let (obs_dim, act_dim) = (os.dim(), asp.dim());
        Ok(Self {
            envs,
            obs_dim,
            act_dim,
            obs: vec![0.0; n * obs_dim],
            final_obs: vec![0.0; n * obs_dim],
            rewards: vec![0.0; n],
            terminated: vec![false; n],
            truncated: vec![false; n],
            acc: Vec::new(),
            finished: Vec::new(),
            metric_names: Vec::new(),
        })
    }

    /// Number of copies N.
    pub fn len(&self) -> usize {
        self.envs.len()
    }

    /// Whether there are no copies (never, once built).
    pub fn is_empty(&self) -> bool {
        self.envs.is_empty()
    }

    /// The shared observation space.
    pub fn observation_space(&self) -> &BoxSpace {
        self.envs[0].observation_space()
    }

    /// The shared action space.
    pub fn action_space(&self) -> &BoxSpace {
        self.envs[0].action_space()
    }

    /// The copies.
    pub fn envs(&self) -> &[E] {
        &self.envs
    }

    /// Resets copy `i` with seed `child_seed(seed, TrainEnv, i)`; returns the stacked observations.
    pub fn reset(&mut self, seed: u64) -> &[f64] {
        let od = self.obs_dim;
        let mut names = Vec::new();
        for (i, e) in self.envs.iter_mut().enumerate() {
            let (o, info) =
                e.reset(Some(crate::seeding::child_seed(seed, crate::seeding::SeedPurpose::TrainEnv, i as u64)));
            self.obs[i * od..(i + 1) * od].copy_from_slice(o);
            if i == 0 {
                names = info.scalar_names();
            }
        }
        self.acc = (0..self.envs.len()).map(|_| EpisodeAccumulator::new(names.len())).collect();
        self.metric_names = names;
        self.finished.clear();
        &self.obs
    }

    /// Steps every copy with its slice of `actions` (`N * act_dim`), auto-resetting
    /// finished ones.
    pub fn step(&mut self, actions: &[f64]) -> Result<(), EnvError> {
        let (od, ad) = (self.obs_dim, self.act_dim);
        if actions.len() != ad * self.envs.len() {
            return Err(EnvError::ActionLength { got: actions.len(), expected: ad * self.envs.len() });
        }
        for (i, e) in self.envs.iter_mut().enumerate() {
            let s = e.step(&actions[i * ad..(i + 1) * ad])?;
            self.rewards[i] = s.reward;
            self.terminated[i] = s.terminated;
            self.truncated[i] = s.truncated;
            self.acc[i].push(s.reward, s.info);
            let done = s.done();
            let term = s.terminated;
            self.final_obs[i * od..(i + 1) * od].copy_from_slice(s.obs);
            if done {
                self.finished.push(self.acc[i].finish(i, term));
                let (o, _) = e.reset(None);
                self.obs[i * od..(i + 1) * od].copy_from_slice(o);
            } else {
                self.obs[i * od..(i + 1) * od].copy_from_slice(&self.final_obs[i * od..(i + 1) * od]);
            }
        }
        Ok(())
    }

    /// The current observations (after any auto-reset), `N * obs_dim`.
    pub fn obs(&self) -> &[f64] {
        &self.obs
    }

    /// The observations the last step produced, before any auto-reset (`N * obs_dim`):
    /// for copy `i` with `truncated()[i]`, the state to bootstrap from.
    pub fn final_obs(&self) -> &[f64] {
        &self.final_obs
    }

    /// The last rewards.
    pub fn rewards(&self) -> &[f64] {
        &self.rewards
    }

    /// The last termination flags.
    pub fn terminated(&self) -> &[bool] {
        &self.terminated
    }

    /// The last truncation flags.
    pub fn truncated(&self) -> &[bool] {
        &self.truncated
    }

    /// Names of the info scalars in [`EpisodeRecord::metric_means`].
    pub fn metric_names(&self) -> &[String] {
        &self.metric_names
    }

    /// Takes the episodes finished since the last call.
    pub fn drain_episodes(&mut self) -> Vec<EpisodeRecord> {
        std::mem::take(&mut self.finished)
    }
}

/// The state of a [`VecEnv`] of [`Snapshot`] copies.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(bound = "S: Serialize + serde::de::DeserializeOwned")]
pub struct VecEnvState<S> {
    /// Each copy's state.
    pub envs: Vec<S>,
    /// The current observations, `N * obs_dim`.
    pub obs: Vec<f64>,
    /// Each copy's running episode statistics.
    pub acc: Vec<EpisodeAccumulator>,
    /// Finished episodes not yet drained.
    pub finished: Vec<EpisodeRecord>,
    /// Names of the info scalars.
    pub metric_names: Vec<String>,
}

impl<E: Snapshot> VecEnv<E> {
    /// The state of every copy and of the batch.
    pub fn snapshot(&self) -> VecEnvState<E::State> {
        VecEnvState {
            envs: self.envs.iter().map(|e| e.snapshot()).collect(),
            obs: self.obs.clone(),
            acc: self.acc.clone(),
            finished: self.finished.clone(),
            metric_names: self.metric_names.clone(),
        }
    }

    /// Restores a state taken from a batch of the same size and config.
    pub fn restore(&mut self, s: &VecEnvState<E::State>) -> Result<(), EnvError> {
        let n = self.envs.len();
        if s.envs.len() != n || s.acc.len() != n {
            return Err(state_err("envs", format!("{} copies in the state, this batch has {n}", s.envs.len())));
        }
        if s.obs.len() != n * self.obs_dim || s.obs.iter().any(|v| !v.is_finite()) {
            return Err(state_err("obs", format!("need {} finite values, got {}", n * self.obs_dim, s.obs.len())));
        }
        if !self.metric_names.is_empty() && s.metric_names != self.metric_names {
            return Err(state_err("metric_names", "written by an env with other info scalars"));
        }
        let m = s.metric_names.len();
        if s.acc.iter().any(|a| a.sums.len() != m) {
            return Err(state_err("acc", format!("every accumulator needs {m} sums")));
        }
        for (e, st) in self.envs.iter_mut().zip(&s.envs) {
            e.restore(st)?;
        }
        self.obs.copy_from_slice(&s.obs);
        self.acc = s.acc.clone();
        for a in &mut self.acc {
            a.scratch = vec![0.0; m];
        }
        self.finished = s.finished.clone();
        self.metric_names = s.metric_names.clone();
        Ok(())
    }
}
