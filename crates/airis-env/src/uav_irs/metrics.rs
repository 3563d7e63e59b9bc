//! What one evaluation episode of the UAV-IRS env gave, in the units the tables use:
//! the return, the mean sum rate, the energy per slot, the speed, the blocked
//! fraction and the violations. Learners' evaluations and the planners fill it from
//! the same infos, so their rows compare like for like.

use super::env::UavIrsInfo;
use serde::{Deserialize, Serialize};

/// The per-episode evaluation figures ([`EpisodeMetrics::summary`]).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct EvalEpisode {
    /// Undiscounted return (Mbit/J, less the penalties).
    pub ret: f64,
    /// Mean over slots of the sum rate, in Mbit/s.
    pub rate_mbps: f64,
    /// Mean propulsion energy per slot, in joules.
    pub energy_j: f64,
    /// Mean UAV speed, in m/s.
    pub speed_m_s: f64,
    /// Share of user-slots whose cascade is not in line of sight on both hops
    /// (SU-UAV and UAV-user), in `[0, 1]`.
    pub blocked: f64,
    /// Slots whose move was clipped at the flight box.
    pub violations: f64,
}

/// Accumulates an episode's infos ([`EpisodeMetrics::observe`]) into an
/// [`EvalEpisode`].
///
/// ```
/// use airis_env::{Env, UavIrsConfig, UavIrsEnv};
/// use airis_env::uav_irs::metrics::EpisodeMetrics;
/// let mut env = UavIrsEnv::new(UavIrsConfig::single_user())?;
/// let mut m = EpisodeMetrics::default();
/// m.observe(None, env.reset(Some(1)).1);
/// for _ in 0..300 {
///     let s = env.step(&[0.0, 0.0, 0.0])?; // hover
///     m.observe(Some(s.reward), s.info);
/// }
/// let e = m.summary();
/// assert!((e.energy_j - 288.06).abs() < 0.01 && e.speed_m_s == 0.0);
/// assert!((0.0..=1.0).contains(&e.blocked) && e.violations == 0.0);
/// # Ok::<(), airis_env::EnvError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EpisodeMetrics {
    ret: f64,
    slots: usize,
    rate: f64,
    energy: f64,
    speed: f64,
    blocked: usize,
    user_slots: usize,
    violations: usize,
}

impl EpisodeMetrics {
    /// Adds one step (`reward` `Some`) or starts over at a reset (`None`).
    pub fn observe(&mut self, reward: Option<f64>, info: &UavIrsInfo) {
        let Some(r) = reward else {
            *self = Self::default();
            return;
        };
        self.ret += r;
        self.slots += 1;
        self.rate += info.rates_mbps.iter().sum::<f64>();
        self.energy += info.energy_j;
        self.speed += info.speed_m_s;
        self.blocked += info.user_los.iter().filter(|l| !(info.source_los && **l)).count();
        self.user_slots += info.user_los.len();
        self.violations += info.violation as usize;
    }

    /// The episode's figures so far (zeros before the first step).
    pub fn summary(&self) -> EvalEpisode {
        let per = |x: f64, n: usize| if n > 0 { x / n as f64 } else { 0.0 };
        EvalEpisode {
            ret: self.ret,
            rate_mbps: per(self.rate, self.slots),
            energy_j: per(self.energy, self.slots),
            speed_m_s: per(self.speed, self.slots),
            blocked: per(self.blocked as f64, self.user_slots),
            violations: self.violations as f64,
        }
    }
}
