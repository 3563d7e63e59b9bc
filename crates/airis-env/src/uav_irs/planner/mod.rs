//! Reference planners: what is achievable on an episode, by search on the model.
//!
//! Two planners fly the UAV through the env with closed-form phase control; their
//! returns are the env's own rewards for the actions they take (the search only
//! chooses the actions). Implementation details (model.md, "Reference planners"):
//! Both plan by receding horizon: at each slot a [`BeamSearch`] on the
//! [`SlotModel`] over the next `horizon` slots (fewer near the end), then the first
//! move is flown. They differ in what they know of the users:
//! 1. [`Foresight::Clairvoyant`]: the city and the users' true future paths
//!    ([`UavIrsEnv::future_user_paths`]; the paths are exogenous). The upper
//!    reference.
//! 2. [`Foresight::Causal`]: only what a learner sees at each slot: the (fixed)
//!    city and the positions observed so far. It predicts each user at constant
//!    velocity (the last observed step; at rest before the first). The fair
//!    reference.
//! 3. An action is the planned displacement over `D_max` (norm at most 1, so never
//!    rescaled), taken from the UAV's actual position each slot.
//! 4. The planners need `phase_mode = "control"`: the env sets the phases.

pub mod model;
pub mod search;

pub use model::SlotModel;
pub use search::{BeamSearch, SearchConfig};

use crate::env::Env;
use crate::error::EnvError;
use crate::uav_irs::config::PhaseMode;
use crate::uav_irs::env::{UavIrsEnv, UavIrsInfo};
use airis_geom::{Point2, Point3};
use serde::{Deserialize, Serialize};

/// What a planner knows of the users' future.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Foresight {
    /// The users' true future paths (module docs, item 1).
    Clairvoyant,
    /// Only the past (item 2).
    Causal,
}

impl Foresight {
    /// The name used in tables and files: `clairvoyant` or `causal`.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Clairvoyant => "clairvoyant",
            Self::Causal => "causal",
        }
    }
}

/// One planned episode: the actions taken and the env's return for them.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannedEpisode {
    /// The actions, one per slot, in the env's action space.
    pub actions: Vec<[f64; 3]>,
    /// The env's undiscounted return.
    pub ret: f64,
    /// The sum of the flown slots' modelled rewards (with the planner's view of
    /// the users).
    pub modelled_ret: f64,
    /// Slot evaluations of the model the search took.
    pub evals: usize,
}

/// A reference planner: a foresight and a search effort.
///
/// ```
/// use airis_env::{UavIrsConfig, UavIrsEnv};
/// use airis_env::uav_irs::planner::{Foresight, Planner, SearchConfig};
/// let cfg = UavIrsConfig { horizon: 40, ..UavIrsConfig::single_user() };
/// let mut env = UavIrsEnv::new(cfg)?;
/// let search = SearchConfig { beam: 8, headings: 8, horizon: 4, ..SearchConfig::default() };
/// let planner = Planner::new(Foresight::Clairvoyant, search)?;
/// let ep = planner.fly(&mut env, 3, |_, _| {})?;
/// assert_eq!(ep.actions.len(), 40);
/// assert!(ep.ret > 0.0);
/// # Ok::<(), airis_env::EnvError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Planner {
    foresight: Foresight,
    search: SearchConfig,
}

fn bad(field: &str, reason: impl Into<String>) -> EnvError {
    EnvError::Config { field: field.into(), reason: reason.into() }
}

impl Planner {
    /// Checks the effort: `beam`, `headings` and `horizon` at least 1,
    /// `cell_m` positive and finite, `climb_m_s` finite and non-negative.
    pub fn new(foresight: Foresight, search: SearchConfig) -> Result<Self, EnvError> {
        if search.beam == 0 {
            return Err(bad("planner.beam", "0: must be at least 1"));
        }
        if search.headings == 0 {
            return Err(bad("planner.headings", "0: must be at least 1"));
        }
        if !(search.cell_m.is_finite() && search.cell_m > 0.0) {
            return Err(bad("planner.cell_m", format!("{}: must be positive and finite", search.cell_m)));
        }
        if !(search.climb_m_s.is_finite() && search.climb_m_s >= 0.0) {
            return Err(bad("planner.climb_m_s", format!("{}: must be finite and non-negative", search.climb_m_s)));
        }
        if search.horizon == 0 {
            return Err(bad("planner.horizon", "0: must be at least 1"));
        }
        Ok(Self { foresight, search })
    }

    /// The foresight.
    pub fn foresight(&self) -> Foresight {
        self.foresight
    }

    /// The search effort.
    pub fn search(&self) -> SearchConfig {
        self.search
    }

    /// Flies one episode of `env` reset with `seed`; `observe` sees the reset
    /// (`None`) and each step's reward and info, as [`crate::run_episode`]'s does.
    pub fn fly(
        &self,
        env: &mut UavIrsEnv,
        seed: u64,
        mut observe: impl FnMut(Option<f64>, &UavIrsInfo),
    ) -> Result<PlannedEpisode, EnvError> {
        self.check(env)?;
        let horizon = env.config().horizon;
        observe(None, env.reset(Some(seed)).1);
        let mut ep = PlannedEpisode { actions: Vec::with_capacity(horizon), ret: 0.0, modelled_ret: 0.0, evals: 0 };
        let mut pilot = self.pilot(env)?;
        for _ in 0..horizon {
            let (a, modelled, evals) = pilot.plan(env);
            ep.evals += evals;
            ep.modelled_ret += modelled;
            let s = env.step(&a)?;
            ep.ret += s.reward;
            observe(Some(s.reward), s.info);
            ep.actions.push(a);
            if s.done() {
                break;
            }
        }
        Ok(ep)
    }

    /// Refuses an env the planners cannot fly: learned phases, or velocity actions.
    fn check(&self, env: &UavIrsEnv) -> Result<(), EnvError> {
        if env.config().phase_mode != PhaseMode::Control {
            return Err(bad("phase_mode", "the planners need phase_mode = \"control\" (the env sets the phases)"));
        }
        if !env.config().action_mode.is_displacement() {
            return Err(bad("action_mode", "the planners fly displacements: they need action_mode = \"displacement\""));
        }
        Ok(())
    }

    /// A pilot for the episode `env` has just been reset to: it plans one slot at a
    /// time from whatever state the env is in, so it can fly the episode itself
    /// ([`Planner::fly`]) or label the states another policy flies into (DAgger).
    /// Call [`Pilot::plan`] once per slot, in order.
    pub fn pilot(&self, env: &UavIrsEnv) -> Result<Pilot, EnvError> {
        self.check(env)?;
        Ok(Pilot {
            planner: *self,
            search: BeamSearch::new(&SlotModel::new(env), self.search),
            path: Vec::new(),
            last: env.user_positions().collect(),
            ahead: Vec::new(),
            rates: vec![0.0; env.users()],
        })
    }
}

/// A planner flying one episode slot by slot ([`Planner::pilot`]).
#[derive(Debug, Clone)]
pub struct Pilot {
    planner: Planner,
    search: BeamSearch,
    path: Vec<Point3>,
    /// The users' positions at the previous slot (the causal prediction's velocity).
    last: Vec<Point2>,
    ahead: Vec<Vec<Point2>>,
    rates: Vec<f64>,
}

impl Pilot {
    /// The planner's action for the env's current state (in the env's action space),
    /// the modelled reward of its first slot, and the slot evaluations it took.
    pub fn plan(&mut self, env: &UavIrsEnv) -> ([f64; 3], f64, usize) {
        let here = env.uav();
        let horizon = env.config().horizon;
        let h = self.planner.search.horizon.min(horizon.saturating_sub(env.info().t)).max(1);
        let now: Vec<Point2> = env.user_positions().collect();
        self.ahead.resize_with(h, Vec::new);
        match self.planner.foresight {
            Foresight::Clairvoyant => self.ahead = env.future_user_paths(h),
            Foresight::Causal => {
                for (k, slot) in self.ahead.iter_mut().enumerate() {
                    slot.clear();
                    slot.extend(now.iter().zip(&self.last).map(|(p, q)| p + (p - q) * (k + 1) as f64));
                }
            }
        }
        self.last = now;
        let model = SlotModel::new(env);
        let (_, evals) = self.search.plan(&model, here, &self.ahead, &mut self.path);
        let modelled = model.reward(&here, &self.path[0], &self.ahead[0], &mut self.rates);
        let d = self.path[0] - here;
        let d_max = env.config().max_displacement_m;
        ([d.x / d_max, d.y / d_max, d.z / d_max], modelled, evals)
    }
}
