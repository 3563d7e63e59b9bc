//! NECSA: episodic reward revision by state abstraction (Li et al., ICLR 2023),
//! following the official Tianshou code (`tianshou/data/abstracter.py` of
//! lizhuo-1994/NECSA) except where a line below is marked *.
//!
//! Implementation details, in the order of a finished episode:
//! 1. Abstraction (paper Sec. 4.1): each `[obs, action]` vector is optionally
//!    projected to `proj_dim` dimensions by a fixed seeded matrix, clipped to
//!    `[low, high]` and cut into `grid_num` equal cells per dimension; the cell
//!    indices form one integer abstract state (mixed radix; hashed when the radix
//!    product overflows 64 bits).
//!    *The projection's entries are N(0, 1/n) for an input of n dimensions, so that
//!    for inputs spread over [-1, 1] each projected coordinate has a standard
//!    deviation near 0.58 and lands in every cell of the default grid (the official
//!    U(0, 0.1) entries with projected bounds put nearly everything in the middle
//!    cell; N(0, 1/k) entries put most of it in the two edge cells).
//! 2. Patterns (paper Eq. 4, official `reward_shaping`): the pattern at step t is the
//!    `step = k` abstract states `s_t .. s_{t+k-1}`, looking forward, and it revises
//!    `r_t`. Patterns exist for `t < T - k`, as in the official loop, so the last k
//!    steps of an episode keep their reward. Keys are 64-bit hashes of the states
//!    (*integers, not the official strings).
//! 3. Scoring against the past (paper Eq. 5-6): a pattern's score is the mean
//!    undiscounted return of the earlier episodes that visited it, min-max
//!    normalised by return bounds `[lo, hi]` and clipped to [0, 1]. The revision is
//!    `r_hat_t = r_t + w (score(pattern_t) - mean score)`, where the mean score is
//!    over the table's entries. Everything is read from the table **as it stood
//!    before this episode**, so an episode's own return never changes its own
//!    revision. A pattern not in the table is left unrevised, as in the official
//!    `handle_pattern`. With `hi == lo` every score is 0.5.
//!    *The official code stores each entry's score when the entry is written and
//!    averages those stored scores; here scores are computed from the current
//!    bounds when read, so old entries are rescored as the bounds widen.
//!    *The official bounds start at [0, 1000] and widen; here they start at the
//!    first episode's return and widen, since this env's returns are tens per
//!    episode, which the fixed start would score near 0.
//! 4. Only then does the episode enter the table: each distinct pattern of it gets
//!    the episode's return once (*the official code adds it once per occurrence for
//!    patterns already in the table, and overwrites new patterns that occur twice),
//!    and the bounds widen to include the return.
//! 5. The weight: the official scripts revise by `10 epsilon` with epsilon 0.1 to
//!    0.4 on MuJoCo rewards of about 1 to 10 per step, so w is about 0.3 times a
//!    typical per-step reward. The default `w = 0.01` applies that ratio to this
//!    env's per-step rewards of about 0.03 Mbit/J (`docs/model.md` has the sweep).
//! 6. Units: the revision is in the units of the raw reward. A learner that scales
//!    its rewards must scale the revision the same way: [`crate::Trainer`]
//!    multiplies each step's revision by the factor its reward was scaled by.
//! 7. The table holds at most `max_patterns` entries. When full, the least recently
//!    visited tenth is evicted (ties broken by key), so memory stays bounded at
//!    about `max_patterns * 40` bytes (*the official table is unbounded).
//! 8. For PPO, rewards are revised per finished episode before GAE (*the official
//!    code is off-policy and revises replayed episodes). An episode still running at
//!    the end of a rollout keeps its raw rewards for the steps already trained on.

use crate::error::{RlError, cfg_err};
use airis_validate::{at_least_one, finite};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;

/// NECSA parameters. Defaults follow the official code where it applies.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NecsaConfig {
    /// Cells per dimension (default 5).
    pub grid_num: usize,
    /// States per pattern (default 3).
    pub step: usize,
    /// Revision weight w, in reward units (default 0.01: about 0.3 times a typical
    /// per-step reward of this env, the official ratio; see the module docs).
    pub weight: f64,
    /// Project `[obs, action]` to this many dimensions first (default none).
    pub proj_dim: Option<usize>,
    /// Lower clip bound of each (projected) dimension (default -1).
    pub low: f64,
    /// Upper clip bound (default 1).
    pub high: f64,
    /// Table capacity in patterns (default 1000000).
    pub max_patterns: usize,
    /// Seed of the projection matrix (default 0).
    pub seed: u64,
}

impl Default for NecsaConfig {
    fn default() -> Self {
        Self {
            grid_num: 5,
            step: 3,
            weight: 0.01,
            proj_dim: None,
            low: -1.0,
            high: 1.0,
            max_patterns: 1_000_000,
            seed: 0,
        }
    }
}

impl NecsaConfig {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), RlError> {
        at_least_one("necsa.grid_num", self.grid_num)?;
        at_least_one("necsa.step", self.step)?;
        for (f, v, max) in [
            ("necsa.grid_num", self.grid_num, 10_000),
            ("necsa.step", self.step, 10_000),
            ("necsa.max_patterns", self.max_patterns, 100_000_000),
            ("necsa.proj_dim", self.proj_dim.unwrap_or(1), 4096),
        ] {
            if v > max {
                return Err(cfg_err(f, v, format!("at most {max}")));
            }
        }
        finite("necsa.weight", self.weight)?;
        finite("necsa.low", self.low)?;
        finite("necsa.high", self.high)?;
        if self.low >= self.high {
            return Err(cfg_err("necsa.low/high", format!("[{}, {}]", self.low, self.high), "low < high"));
        }
        if self.max_patterns < 10 {
            return Err(cfg_err("necsa.max_patterns", self.max_patterns, "at least 10"));
        }
        if self.proj_dim == Some(0) {
            return Err(cfg_err("necsa.proj_dim", 0, "at least 1, or absent"));
        }
        Ok(())
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
struct Entry {
    sum: f64,
    count: u32,
    last: u64,
}

/// The learned state of a [`Necsa`] module: the table sorted by key, the running
/// sum of pattern means, the return bounds (absent before the first episode) and
/// the episode counter. Serialisable, for checkpoints.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NecsaState {
    table: Vec<(u64, Entry)>,
    means_sum: f64,
    bounds: Option<(f64, f64)>,
    episodes: u64,
}

/// The NECSA module: abstraction, episodic table and reward revision.
///
/// ```
/// use airis_rl::ppo::necsa::{Necsa, NecsaConfig};
/// let cfg = NecsaConfig { step: 1, weight: 1.0, ..Default::default() };
/// let mut n = Necsa::new(cfg, 1, 1).unwrap();
/// // Two-step episodes; a one-state pattern revises the first step only.
/// // Episode A (return 2) starts in state "low"; episode B (return 0) in "high".
/// let mut ra = vec![1.0, 1.0];
/// n.revise_episode(&[-0.9, 0.0], &[-0.9, 0.0], &mut ra);
/// assert_eq!(ra, vec![1.0, 1.0]); // an empty table revises nothing
/// let mut rb = vec![0.0, 0.0];
/// n.revise_episode(&[0.9, 0.0], &[0.9, 0.0], &mut rb);
/// assert_eq!(rb, vec![0.0, 0.0]); // "high" was unseen: left unrevised
/// assert_eq!(n.score_of_state(&[-0.9], &[-0.9]), Some(1.0));
/// assert_eq!(n.score_of_state(&[0.9], &[0.9]), Some(0.0));
/// // Episode C starts in "low": score 1 against a mean score of 0.5.
/// let mut rc = vec![0.0, 0.0];
/// n.revise_episode(&[-0.9, 0.0], &[-0.9, 0.0], &mut rc);
/// assert_eq!(rc, vec![0.5, 0.0]);
/// ```
#[derive(Debug, Clone)]
pub struct Necsa {
    cfg: NecsaConfig,
    obs_dim: usize,
    in_dim: usize,
    proj: Option<Vec<f64>>,
    table: HashMap<u64, Entry>,
    means_sum: f64,
    lo: f64,
    hi: f64,
    episodes: u64,
    scratch: Vec<f64>,
    states: Vec<u64>,
}

fn mix(mut h: u64, v: u64) -> u64 {
    h ^= v.wrapping_add(0x9e37_79b9_7f4a_7c15).wrapping_add(h << 6).wrapping_add(h >> 2);
    h = (h ^ (h >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    h = (h ^ (h >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    h ^ (h >> 31)
}

impl Necsa {
    /// A module for observations of `obs_dim` and actions of `act_dim`.
    pub fn new(cfg: NecsaConfig, obs_dim: usize, act_dim: usize) -> Result<Self, RlError> {
        cfg.validate()?;
        let in_dim = obs_dim + act_dim;
        let proj = cfg.proj_dim.map(|k| {
            let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
            // N(0, 1/n): a projected coordinate keeps the spread of one input coordinate.
            let s = 1.0 / (in_dim as f64).sqrt();
            (0..k * in_dim)
                .map(|_| s * <StandardNormal as Distribution<f64>>::sample(&StandardNormal, &mut rng))
                .collect()
        });
        let d = cfg.proj_dim.unwrap_or(in_dim);
        Ok(Self {
            cfg,
            obs_dim,
            in_dim,
            proj,
            table: HashMap::new(),
            means_sum: 0.0,
            lo: f64::INFINITY,
            hi: f64::NEG_INFINITY,
            episodes: 0,
            scratch: vec![0.0; d],
            states: Vec::new(),
        })
    }

    /// The config.
    pub fn config(&self) -> &NecsaConfig {
        &self.cfg
    }

    /// Patterns in the table.
    pub fn len(&self) -> usize {
        self.table.len()
    }

    /// Whether the table is empty.
    pub fn is_empty(&self) -> bool {
        self.table.is_empty()
    }

    /// The abstract state of one `(obs, action)` pair.
    pub fn abstract_state(&mut self, obs: &[f32], action: &[f32]) -> u64 {
        let x = obs.iter().chain(action).map(|v| *v as f64);
        match &self.proj {
            Some(p) => {
                let xs: Vec<f64> = x.collect();
                for (k, s) in self.scratch.iter_mut().enumerate() {
                    *s = p[k * self.in_dim..(k + 1) * self.in_dim].iter().zip(&xs).map(|(a, b)| a * b).sum();
                }
            }
            None => {
                for (s, v) in self.scratch.iter_mut().zip(x) {
                    *s = v;
                }
            }
        }
        let g = self.cfg.grid_num as u64;
        let (lo, hi) = (self.cfg.low, self.cfg.high);
        let mut id: u64 = 0;
        let mut overflow = false;
        let mut hash: u64 = 0x5151;
        for &s in &self.scratch {
            let f = ((s.clamp(lo, hi) - lo) / (hi - lo) * g as f64).floor() as u64;
            let cell = f.min(g - 1);
            match id.checked_mul(g).and_then(|v| v.checked_add(cell)) {
                Some(v) if !overflow => id = v,
                _ => overflow = true,
            }
            hash = mix(hash, cell);
        }
        if overflow { hash | (1 << 63) } else { id }
    }

    /// The 64-bit key of a pattern of abstract states.
    pub fn pattern_key(states: &[u64]) -> u64 {
        states.iter().fold(0x1234_5678, |h, s| mix(h, *s))
    }

    fn score(&self, e: &Entry) -> f64 {
        let mean = e.sum / e.count as f64;
        if self.hi > self.lo { ((mean - self.lo) / (self.hi - self.lo)).clamp(0.0, 1.0) } else { 0.5 }
    }

    /// The mean score over the table (0.5 when empty).
    pub fn mean_score(&self) -> f64 {
        if self.table.is_empty() {
            return 0.5;
        }
        let m = self.means_sum / self.table.len() as f64;
        if self.hi > self.lo { ((m - self.lo) / (self.hi - self.lo)).clamp(0.0, 1.0) } else { 0.5 }
    }

    /// The score of the one-state pattern `(obs, action)` (for `step = 1` tables).
    pub fn score_of_state(&mut self, obs: &[f32], action: &[f32]) -> Option<f64> {
        let s = self.abstract_state(obs, action);
        let key = Self::pattern_key(&[s]);
        self.table.get(&key).map(|e| self.score(e))
    }

    /// The table entry of a pattern key: `(mean return, visits)`.
    pub fn entry(&self, key: u64) -> Option<(f64, u32)> {
        self.table.get(&key).map(|e| (e.sum / e.count as f64, e.count))
    }

    /// The pattern keys of an episode (`obs` `[T * O]`, `actions` `[T * A]`): key `t`
    /// is the pattern `s_t .. s_{t+k-1}`, for `t < T - k` (the last `k` steps have none).
    pub fn episode_patterns(&mut self, obs: &[f32], actions: &[f32]) -> Vec<u64> {
        let (od, ad) = (self.obs_dim, self.in_dim - self.obs_dim);
        let n = obs.len().checked_div(od).unwrap_or_else(|| actions.len() / ad.max(1));
        self.states.clear();
        for t in 0..n {
            let s = self.abstract_state(&obs[t * od..(t + 1) * od], &actions[t * ad..(t + 1) * ad]);
            self.states.push(s);
        }
        let k = self.cfg.step;
        (0..n.saturating_sub(k)).map(|t| Self::pattern_key(&self.states[t..t + k])).collect()
    }

    /// Revises one finished episode's raw `rewards` `[T]` in place (`obs` `[T * O]`,
    /// `actions` `[T * A]`) against the table as it stood before the episode, then
    /// enters the episode (its raw return) into the table.
    pub fn revise_episode(&mut self, obs: &[f32], actions: &[f32], rewards: &mut [f32]) {
        let ret: f64 = rewards.iter().map(|r| *r as f64).sum();
        let keys = self.episode_patterns(obs, actions);
        // 1. Score against the past: unseen patterns keep their reward.
        if self.cfg.weight != 0.0 && !self.table.is_empty() {
            let mean = self.mean_score();
            for (t, key) in keys.iter().enumerate() {
                if let Some(e) = self.table.get(key) {
                    rewards[t] += (self.cfg.weight * (self.score(e) - mean)) as f32;
                }
            }
        }
        // 2. Then enter the episode, once per distinct pattern.
        self.episodes += 1;
        self.lo = self.lo.min(ret);
        self.hi = self.hi.max(ret);
        let ep = self.episodes;
        let mut seen = std::collections::HashSet::with_capacity(keys.len());
        for &key in &keys {
            if !seen.insert(key) {
                continue;
            }
            match self.table.get_mut(&key) {
                Some(e) => {
                    let old = e.sum / e.count as f64;
                    e.sum += ret;
                    e.count += 1;
                    e.last = ep;
                    self.means_sum += e.sum / e.count as f64 - old;
                }
                None => {
                    self.table.insert(key, Entry { sum: ret, count: 1, last: ep });
                    self.means_sum += ret;
                }
            }
        }
        if self.table.len() > self.cfg.max_patterns {
            self.evict();
        }
    }

    fn evict(&mut self) {
        let target = self.cfg.max_patterns - self.cfg.max_patterns / 10;
        let mut v: Vec<(u64, u64)> = self.table.iter().map(|(k, e)| (e.last, *k)).collect();
        v.sort_unstable();
        let n_remove = self.table.len() - target;
        for &(_, k) in &v[..n_remove] {
            if let Some(e) = self.table.remove(&k) {
                self.means_sum -= e.sum / e.count as f64;
            }
        }
    }

    /// The learned part of the module (table, bounds, counters), for checkpoints.
    pub fn state(&self) -> NecsaState {
        let mut table: Vec<(u64, Entry)> = self.table.iter().map(|(k, e)| (*k, *e)).collect();
        table.sort_unstable_by_key(|(k, _)| *k);
        let bounds = (self.lo.is_finite() && self.hi.is_finite()).then_some((self.lo, self.hi));
        NecsaState { table, means_sum: self.means_sum, bounds, episodes: self.episodes }
    }

    /// Restores a state taken from a module of the same config.
    pub fn restore(&mut self, s: &NecsaState) -> Result<(), RlError> {
        if s.table.len() > self.cfg.max_patterns {
            return Err(cfg_err(
                "necsa.table",
                format!("{} patterns", s.table.len()),
                format!("at most max_patterns = {}", self.cfg.max_patterns),
            ));
        }
        if !s.means_sum.is_finite() || s.table.iter().any(|(_, e)| e.count == 0 || !e.sum.is_finite()) {
            return Err(cfg_err("necsa.table", "an entry", "a finite sum and a count of at least 1"));
        }
        self.table = s.table.iter().copied().collect();
        self.means_sum = s.means_sum;
        (self.lo, self.hi) = s.bounds.unwrap_or((f64::INFINITY, f64::NEG_INFINITY));
        self.episodes = s.episodes;
        Ok(())
    }

    /// The adaptive return bounds `(lo, hi)` seen so far.
    pub fn bounds(&self) -> (f64, f64) {
        (self.lo, self.hi)
    }
}
