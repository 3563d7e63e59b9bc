//! Reference planners: what is achievable on an episode, by search on the model.
//!
//! A planner flies the UAV through the env with closed-form phase control; its
//! return is the env's own reward for the actions it takes (the search only chooses
//! the actions). Implementation details (model.md 4.8):
//! 1. Two searches ([`Method`]): the exact [`LatticeSearch`] (dynamic programming
//!    over a lattice of positions, refined, then touched up; the yardstick), and the
//!    fast [`BeamSearch`] (a beam over a few headings and speeds).
//! 2. They differ in what they know of the users:
//!    - [`Foresight::Clairvoyant`]: the city and the users' true future paths
//!      ([`UavIrsEnv::future_user_paths`]; the paths are exogenous). The upper
//!      reference. The lattice plans the whole episode once, from the start.
//!    - [`Foresight::Causal`]: only what a learner sees at each slot: the (fixed)
//!      city and the positions observed so far. The beam predicts each user at
//!      constant velocity (the last observed step; at rest before the first). The
//!      lattice predicts the same, and folds the straight walk back at the area's
//!      edge, where every road ends and a walker turns back: the prediction is
//!      exact until the user next turns at an intersection.
//! 3. Receding horizon. The beam plans `horizon` slots at every slot and flies the
//!    first move. The lattice plans `horizon` slots (by default the rest of the
//!    episode) and flies its plan while the plan holds: it plans again when the users
//!    leave their predicted positions, when the UAV is not where the plan put it
//!    (another policy flew, as under DAgger), or, with a shorter horizon, when half
//!    of the plan is flown.
//! 4. An action is the planned displacement over `D_max` (norm below 1, so never
//!    rescaled), taken from the UAV's actual position each slot.
//! 5. The planners need `phase_mode = "control"`: the env sets the phases.

pub mod lattice;
pub mod model;
pub mod search;

pub use lattice::{LatticeConfig, LatticeSearch};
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
    /// The users' true future paths (module docs, item 2).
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

/// How a planner searches, with its effort (module docs, item 1). In a file it is
/// tagged by `search`: `{"search": "lattice", "cell_m": 10.0, ...}`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "search", rename_all = "snake_case")]
pub enum Method {
    /// The exact lattice dynamic program (the yardstick).
    Lattice(LatticeConfig),
    /// The receding-horizon beam search (the fast planner).
    Beam(SearchConfig),
}

impl Method {
    /// The name used in tables and files: `lattice` or `beam`.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Lattice(_) => "lattice",
            Self::Beam(_) => "beam",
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
    /// Slot evaluations of the model the search took (rate terms, for the lattice).
    pub evals: usize,
    /// Plans made (1 per slot for the beam; once plus each re-plan for the lattice).
    pub plans: usize,
}

/// A reference planner: a foresight and a search with its effort.
///
/// The exact lattice planner, on a short episode:
///
/// ```
/// use airis_env::{UavIrsConfig, UavIrsEnv};
/// use airis_env::uav_irs::planner::{Foresight, LatticeConfig, Planner};
/// let cfg = UavIrsConfig { horizon: 30, ..UavIrsConfig::single_user() };
/// let mut env = UavIrsEnv::new(cfg)?;
/// let effort = LatticeConfig { cell_m: 20.0, levels: 3, refine: 1, ..LatticeConfig::default() };
/// let planner = Planner::lattice(Foresight::Clairvoyant, effort)?;
/// let ep = planner.fly(&mut env, 3, |_, _| {})?;
/// assert_eq!((ep.actions.len(), ep.plans), (30, 1));
/// assert!(ep.ret > 0.0);
/// # Ok::<(), airis_env::EnvError>(())
/// ```
///
/// The beam search:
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
    method: Method,
}

fn bad(field: &str, reason: impl Into<String>) -> EnvError {
    EnvError::Config { field: field.into(), reason: reason.into() }
}

/// The widest beam, in cells kept per depth.
pub const MAX_BEAM: usize = 4096;
/// The most headings of the beam search.
pub const MAX_HEADINGS: usize = 360;
/// The longest beam-search horizon, in slots.
pub const MAX_SEARCH_HORIZON: usize = 300;
/// The smallest merging or lattice cell, in metres: finer cells merge nothing a
/// metre-scale channel could tell apart.
pub const MIN_CELL_M: f64 = 1e-3;
/// The largest merging or lattice cell, in metres: a coarser cell merges a whole
/// district into one state.
pub const MAX_CELL_M: f64 = 1e4;

/// Checks a cell side: finite, from [`MIN_CELL_M`] to [`MAX_CELL_M`].
pub(crate) fn check_cell(cell_m: f64) -> Result<(), EnvError> {
    if !(MIN_CELL_M..=MAX_CELL_M).contains(&cell_m) {
        return Err(bad(
            "planner.cell_m",
            format!("{}: must be {MIN_CELL_M} to {MAX_CELL_M} m", airis_validate::show(cell_m)),
        ));
    }
    Ok(())
}

impl Planner {
    /// A beam-search planner. Checks the effort: `beam` 1 to [`MAX_BEAM`],
    /// `headings` 1 to [`MAX_HEADINGS`], `horizon` 1 to [`MAX_SEARCH_HORIZON`],
    /// `cell_m` from [`MIN_CELL_M`] to [`MAX_CELL_M`], `climb_m_s` finite and
    /// non-negative.
    pub fn new(foresight: Foresight, search: SearchConfig) -> Result<Self, EnvError> {
        let count = |field: &str, v: usize, max: usize| {
            if v == 0 || v > max { Err(bad(field, format!("{v}: must be 1 to {max}"))) } else { Ok(()) }
        };
        count("planner.beam", search.beam, MAX_BEAM)?;
        count("planner.headings", search.headings, MAX_HEADINGS)?;
        count("planner.horizon", search.horizon, MAX_SEARCH_HORIZON)?;
        check_cell(search.cell_m)?;
        if !(search.climb_m_s.is_finite() && search.climb_m_s >= 0.0) {
            return Err(bad("planner.climb_m_s", format!("{}: must be finite and non-negative", search.climb_m_s)));
        }
        Ok(Self { foresight, method: Method::Beam(search) })
    }

    /// A lattice planner; the effort is checked by [`LatticeConfig::validate`].
    pub fn lattice(foresight: Foresight, effort: LatticeConfig) -> Result<Self, EnvError> {
        effort.validate()?;
        Ok(Self { foresight, method: Method::Lattice(effort) })
    }

    /// A planner of either method, its effort checked.
    pub fn with_method(foresight: Foresight, method: Method) -> Result<Self, EnvError> {
        match method {
            Method::Lattice(l) => Self::lattice(foresight, l),
            Method::Beam(b) => Self::new(foresight, b),
        }
    }

    /// The foresight.
    pub fn foresight(&self) -> Foresight {
        self.foresight
    }

    /// The search and its effort.
    pub fn method(&self) -> Method {
        self.method
    }

    /// The name used in tables and files: `clairvoyant` or `causal` for the lattice
    /// (the yardstick), `clairvoyant_beam` or `causal_beam` for the beam search.
    pub fn name(&self) -> String {
        match self.method {
            Method::Lattice(_) => self.foresight.name().to_string(),
            Method::Beam(_) => format!("{}_beam", self.foresight.name()),
        }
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
        let mut ep =
            PlannedEpisode { actions: Vec::with_capacity(horizon), ret: 0.0, modelled_ret: 0.0, evals: 0, plans: 0 };
        let mut pilot = self.pilot(env)?;
        for _ in 0..horizon {
            let (a, modelled, evals) = pilot.plan(env);
            ep.evals += evals;
            ep.plans += (evals > 0) as usize;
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
        Self::check_config(env.config())
    }

    /// Refuses a scenario the planners cannot fly, before any env is built: learned
    /// phases (`phase_mode` other than `"control"`), or velocity actions.
    pub fn check_config(cfg: &crate::UavIrsConfig) -> Result<(), EnvError> {
        if cfg.phase_mode != PhaseMode::Control {
            return Err(bad("phase_mode", "the planners need phase_mode = \"control\" (the env sets the phases)"));
        }
        if !cfg.action_mode.is_displacement() {
            return Err(bad("action_mode", "the planners fly displacements: they need action_mode = \"displacement\""));
        }
        Ok(())
    }

    /// An upper estimate of the memory one flight holds, in bytes: the beam search's
    /// move set and candidates for every depth (48 bytes each); the lattice's own
    /// bound is checked when its search is built.
    pub fn memory_estimate(&self) -> u64 {
        match self.method {
            Method::Beam(s) => {
                let moves = (1 + 5 * s.headings as u64) * 3;
                (s.beam as u64).saturating_mul(moves).saturating_mul(s.horizon as u64).saturating_mul(48)
            }
            Method::Lattice(_) => 0,
        }
    }

    /// A pilot for the episode `env` has just been reset to: it plans one slot at a
    /// time from whatever state the env is in, so it can fly the episode itself
    /// ([`Planner::fly`]) or label the states another policy flies into (DAgger).
    /// Call [`Pilot::plan`] once per slot, in order.
    pub fn pilot(&self, env: &UavIrsEnv) -> Result<Pilot, EnvError> {
        self.check(env)?;
        let model = SlotModel::new(env);
        let search = match self.method {
            Method::Beam(b) => Search::Beam(Box::new(BeamSearch::new(&model, b))),
            Method::Lattice(l) => Search::Lattice(Box::new(LatticeSearch::new(&model, l)?)),
        };
        Ok(Pilot {
            planner: *self,
            search,
            path: Vec::new(),
            last: env.user_positions().collect(),
            ahead: Vec::new(),
            rates: vec![0.0; env.users()],
            plan_t: 0,
        })
    }
}

#[derive(Debug, Clone)]
enum Search {
    Beam(Box<BeamSearch>),
    Lattice(Box<LatticeSearch>),
}

/// A planner flying one episode slot by slot ([`Planner::pilot`]).
#[derive(Debug, Clone)]
pub struct Pilot {
    planner: Planner,
    search: Search,
    /// The plan: the UAV's positions after each slot from `plan_t` on.
    path: Vec<Point3>,
    /// The users' positions at the previous slot (the causal prediction's velocity).
    last: Vec<Point2>,
    /// The users' positions the plan was made for, one entry per slot of `path`.
    ahead: Vec<Vec<Point2>>,
    rates: Vec<f64>,
    /// The slot at which the lattice plan was made (`env.info().t` then).
    plan_t: usize,
}

/// The causal prediction (module docs, item 2): each user's next `slots` positions
/// walking on at the velocity of its last step, folded back into `[0, size]` on
/// each axis if `fold`.
fn predict(now: &[Point2], last: &[Point2], slots: usize, fold: Option<(f64, f64)>, out: &mut Vec<Vec<Point2>>) {
    let reflect = |v: f64, size: f64| {
        if size.is_nan() || size <= 0.0 {
            return v;
        }
        let m = v.rem_euclid(2.0 * size);
        if m > size { 2.0 * size - m } else { m }
    };
    out.resize_with(slots, Vec::new);
    for (k, slot) in out.iter_mut().enumerate() {
        slot.clear();
        slot.extend(now.iter().zip(last).map(|(p, q)| {
            let r = p + (p - q) * (k + 1) as f64;
            match fold {
                Some((sx, sy)) => Point2::new(reflect(r.x, sx), reflect(r.y, sy)),
                None => r,
            }
        }));
    }
}

impl Pilot {
    /// The planner's action for the env's current state (in the env's action space),
    /// the modelled reward of its first slot, and the slot evaluations it took (0
    /// when it flew on an earlier plan).
    pub fn plan(&mut self, env: &UavIrsEnv) -> ([f64; 3], f64, usize) {
        let here = env.uav();
        let now: Vec<Point2> = env.user_positions().collect();
        let model = SlotModel::new(env);
        let (target, users, evals) = match &mut self.search {
            Search::Beam(beam) => {
                let h = beam.config().horizon.min(env.config().horizon.saturating_sub(env.info().t)).max(1);
                match self.planner.foresight {
                    Foresight::Clairvoyant => self.ahead = env.future_user_paths(h),
                    Foresight::Causal => predict(&now, &self.last, h, None, &mut self.ahead),
                }
                let (_, evals) = beam.plan(&model, here, &self.ahead, &mut self.path);
                (self.path[0], &self.ahead[0], evals)
            }
            Search::Lattice(_) => {
                let evals = self.lattice_plan(env, &model, &now);
                let k = env.info().t - self.plan_t;
                (self.path[k], &self.ahead[k], evals)
            }
        };
        let modelled = model.reward(&here, &target, users, &mut self.rates);
        self.last = now;
        let d = target - here;
        let d_max = env.config().max_displacement_m;
        ([d.x / d_max, d.y / d_max, d.z / d_max], modelled, evals)
    }

    /// Keeps the lattice plan while it holds, or plans again (module docs, item 3);
    /// returns the rate terms evaluated.
    fn lattice_plan(&mut self, env: &UavIrsEnv, model: &SlotModel<'_>, now: &[Point2]) -> usize {
        let Search::Lattice(search) = &mut self.search else { return 0 };
        let t = env.info().t;
        let remaining = env.config().horizon.saturating_sub(t).max(1);
        let here = env.uav();
        let k = t.wrapping_sub(self.plan_t);
        let horizon = match self.planner.foresight {
            Foresight::Clairvoyant => remaining,
            Foresight::Causal => match search.config().horizon {
                0 => remaining,
                h => h.min(remaining),
            },
        };
        let holds = !self.path.is_empty()
            && t >= self.plan_t
            && k < self.path.len()
            && (k == 0 || (self.path[k - 1] - here).norm() <= 1e-6)
            && (k == 0 || self.ahead[k - 1].iter().zip(now).all(|(a, b)| (a - b).norm() <= 1e-6))
            && (self.path.len() == remaining + k || 2 * k < self.path.len());
        if holds && k > 0 {
            return 0;
        }
        match self.planner.foresight {
            Foresight::Clairvoyant => self.ahead = env.future_user_paths(horizon),
            Foresight::Causal => {
                let c = env.city().config();
                predict(now, &self.last, horizon, Some((c.size_x_m, c.size_y_m)), &mut self.ahead)
            }
        }
        self.plan_t = t;
        let (_, evals) = search.plan(model, here, &self.ahead, &mut self.path);
        evals.max(1)
    }
}
