//! The evaluation protocol, in the style of SB3's `EvalCallback`.
//!
//! Implementation details (docs/reproduction.md, "Evaluation protocol"):
//! 1. Held-out episodes: episode `k` is reset with
//!    `child_seed(HELD_OUT_ROOT, HeldOut, k)`, `k < episodes` (20 by default), the same
//!    for every run, variant and planner, and disjoint from every training stream.
//!    The users' paths are exogenous, so every policy meets the same users.
//! 2. A run's deterministic policy ([`airis_rl::Learner::policy`], detached from
//!    training, so evaluating changes nothing of the training run) is evaluated on
//!    all of them every `every` training episodes (at the first iteration boundary
//!    at or past each multiple) and once at the end, into `eval.csv`: one row per
//!    (evaluation point, episode), with the training episodes done before it.
//! 3. Each row holds the return, mean sum rate, energy per slot, speed, blocked
//!    fraction and violations of [`EvalEpisode`].

use crate::error::{StudyError, file_err};
use airis_env::seeding::{HELD_OUT_ROOT, SeedPurpose, child_seed};
use airis_env::uav_irs::metrics::{EpisodeMetrics, EvalEpisode};
use airis_env::{UavIrsConfig, UavIrsEnv};
use airis_rl::Policy;
use airis_rl::learner::policy_episode;
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::Path;

/// When and on how many held-out episodes a run is evaluated (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EvalProtocol {
    /// Evaluate every this many training episodes (0: at the end only).
    pub every: usize,
    /// Held-out episodes per evaluation (at least 1).
    pub episodes: usize,
}

impl Default for EvalProtocol {
    fn default() -> Self {
        Self { every: 300, episodes: 20 }
    }
}

impl EvalProtocol {
    /// Checks `episodes` (1 to 10,000).
    pub fn validate(&self) -> Result<(), StudyError> {
        if !(1..=10_000).contains(&self.episodes) {
            return Err(crate::error::invalid("eval.episodes", self.episodes, "in 1..=10000"));
        }
        Ok(())
    }
}

/// The reset seed of held-out episode `k` (module docs, item 1).
///
/// ```
/// use airis_study::eval::held_out_seed;
/// assert_eq!(held_out_seed(3), held_out_seed(3));
/// assert_ne!(held_out_seed(0), held_out_seed(1));
/// ```
pub fn held_out_seed(k: usize) -> u64 {
    child_seed(HELD_OUT_ROOT, SeedPurpose::HeldOut, k as u64)
}

/// One row of `eval.csv`: one held-out episode at one evaluation point.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EvalRow {
    /// Training episodes done before this evaluation.
    pub train_episode: usize,
    /// The held-out episode's index `k`.
    pub episode: usize,
    /// What it gave.
    pub m: EvalEpisode,
}

/// The header of `eval.csv`.
pub const EVAL_HEADER: &str = "train_episode,episode,return,rate_mbps,energy_j,speed_m_s,blocked,violations";

impl EvalRow {
    /// Writes the row as one CSV line.
    pub fn write(&self, w: &mut impl Write) -> std::io::Result<()> {
        let m = &self.m;
        writeln!(
            w,
            "{},{},{},{},{},{},{},{}",
            self.train_episode, self.episode, m.ret, m.rate_mbps, m.energy_j, m.speed_m_s, m.blocked, m.violations
        )
    }

    /// Parses the rows of an `eval.csv` (or `.csv.gz`) text, checking its header.
    pub fn parse_all(text: &str) -> Result<Vec<Self>, String> {
        let mut lines = text.lines();
        if lines.next() != Some(EVAL_HEADER) {
            return Err(format!("the header is not `{EVAL_HEADER}`"));
        }
        lines
            .enumerate()
            .map(|(i, l)| {
                let f: Vec<&str> = l.split(',').collect();
                if f.len() != 8 {
                    return Err(format!("line {}: {} fields, want 8", i + 2, f.len()));
                }
                let int = |k: usize| f[k].parse::<usize>().map_err(|e| format!("line {}: field {k}: {e}", i + 2));
                let num = |k: usize| {
                    f[k].parse::<f64>()
                        .ok()
                        .filter(|v| v.is_finite())
                        .ok_or_else(|| format!("line {}: field {k}: `{}` is not a finite number", i + 2, f[k]))
                };
                let m = EvalEpisode {
                    ret: num(2)?,
                    rate_mbps: num(3)?,
                    energy_j: num(4)?,
                    speed_m_s: num(5)?,
                    blocked: num(6)?,
                    violations: num(7)?,
                };
                Ok(Self { train_episode: int(0)?, episode: int(1)?, m })
            })
            .collect()
    }

    /// Reads `eval.csv` or `eval.csv.gz` in `dir`; empty when neither exists (runs
    /// made before the protocol).
    pub fn read_dir(dir: &Path) -> Result<Vec<Self>, StudyError> {
        let Some(p) = [dir.join("eval.csv"), dir.join("eval.csv.gz")].into_iter().find(|p| p.exists()) else {
            return Ok(Vec::new());
        };
        let text = crate::log::read_text(&p).map_err(|e| file_err(&p, e))?;
        Self::parse_all(&text).map_err(|e| file_err(&p, e))
    }
}

/// The rows of the last evaluation point (the final policy's).
pub fn final_rows(rows: &[EvalRow]) -> &[EvalRow] {
    let last = rows.last().map_or(0, |r| r.train_episode);
    let start = rows.iter().position(|r| r.train_episode == last).unwrap_or(rows.len());
    &rows[start..]
}

/// The mean of `f` over the final policy's held-out episodes ([`final_rows`]), in the
/// units of `f`; NaN when the run has no evaluation rows.
///
/// ```
/// use airis_study::eval::{EvalRow, final_mean};
/// let row = |train_episode, ret| {
///     let mut r = EvalRow { train_episode, episode: 0, m: Default::default() };
///     r.m.ret = ret;
///     r
/// };
/// let rows = [row(100, 1.0), row(200, 2.0), row(200, 4.0)];
/// assert_eq!(final_mean(&rows, |m| m.ret), 3.0);
/// assert!(final_mean(&[], |m| m.ret).is_nan());
/// ```
pub fn final_mean(rows: &[EvalRow], f: impl Fn(&EvalEpisode) -> f64) -> f64 {
    let last = final_rows(rows);
    last.iter().map(|e| f(&e.m)).sum::<f64>() / last.len() as f64
}

/// Evaluates `policy` on the first `episodes` held-out episodes of `cfg`, after
/// `train_episode` training episodes. A non-finite figure is an error naming it.
pub fn evaluate_policy(
    policy: &mut dyn Policy,
    cfg: &UavIrsConfig,
    episodes: usize,
    train_episode: usize,
) -> Result<Vec<EvalRow>, StudyError> {
    let mut env = UavIrsEnv::new(cfg.clone())?;
    (0..episodes)
        .map(|k| {
            let mut m = EpisodeMetrics::default();
            policy_episode(policy, &mut env, Some(held_out_seed(k)), |r, info| {
                m.observe(r, info);
                Ok::<(), StudyError>(())
            })?;
            let row = EvalRow { train_episode, episode: k, m: m.summary() };
            check_finite(&row.m)?;
            Ok(row)
        })
        .collect()
}

/// An error naming the first non-finite figure of `m`.
pub fn check_finite(m: &EvalEpisode) -> Result<(), StudyError> {
    let named = [
        ("return", m.ret),
        ("rate_mbps", m.rate_mbps),
        ("energy_j", m.energy_j),
        ("speed_m_s", m.speed_m_s),
        ("blocked", m.blocked),
        ("violations", m.violations),
    ];
    match named.iter().find(|(_, v)| !v.is_finite()) {
        Some((what, _)) => Err(StudyError::NonFinite { what: format!("evaluation {what}") }),
        None => Ok(()),
    }
}
