//! The paper's MDP: one UAV carrying an IRS serves 1 to 8 walking users.
//!
//! Implementation details (model.md, "Decision process"):
//! 1. Observation: UAV (x, y, z), then each user's (x, y), each scaled to [-1, 1]
//!    by the flight-box bounds; then, with `obs_relative`, each user's (x, y) relative
//!    to the UAV over the box's width; with `obs_los`, the current line-of-sight
//!    flags (source hop, then each user's, +1 clear, -1 blocked); with
//!    `obs_velocity`, the last slot's moves (the UAV's flown displacement, then each
//!    user's step, over `D_max`); then `t / T` if `time_in_obs`. Users' z (always 0) is left out.
//! 2. Action: `a in [-1, 1]^3` (control mode) or `[-1, 1]^(3+M)` (learned mode).
//!    With `action_mode = "velocity"` (an airis extension) the first three entries are
//!    heading `pi a_0`, horizontal speed `v* (1 + a_1)` and climb `D_max a_2 / 3` per
//!    slot, made into the displacement below ([`super::config::ActionMode`]).
//!    Entries outside [-1, 1] are clipped. The displacement is `D_max a_{0..3}`,
//!    scaled to norm `D_max` when `||a_{0..3}|| > 1` (paper C1). Learned phases are
//!    `omega_i = pi a_{3+i}`. NaN or infinite entries are an error.
//! 3. A move that leaves the flight box is clipped to it and counts as a violation.
//!    Energy is charged for the displacement actually flown (Eq. E2).
//! 4. Users then walk `v_u t_d` metres along the roads.
//! 5. Line of sight on both hops (SU-UAV and UAV-user) from airis-geom, handed to
//!    the channel's path-loss model, which decides whether the hop exists (the
//!    default log-distance model: a blocked hop gives rate 0, and its fading is not
//!    drawn; the 3GPP UMi model: a blocked hop is NLoS, with its own loss and
//!    Rayleigh fading). Each slot's fading (and random phases, and estimate errors)
//!    for each link comes from a counter-based stream keyed by (episode, slot, link):
//!    the episode's fading key with the ChaCha8 stream number `((t + 1) << 8) | l`
//!    (`l` = 0 for the source hop, `1 + k` for user `k`). So the same slot of the
//!    same episode sees the same draws whatever the UAV did before, and two policies
//!    (or a learner and a planner) on one episode share their fading: common random
//!    numbers. Under `gauss_markov` the innovations are keyed the same way; a slot
//!    without a link still restarts the process, so two flights share the fading
//!    exactly over the slots where both keep a link since the same slot.
//! 6. TDMA rates with the phases set per served user (control) or the learned
//!    phases for everyone.
//! 7. Reward `r_t = xi_t sum_u R_{u,t} / E_t - p_o 1[violation]` in Mbit/s per joule
//!    (model.md Eq. M1), `xi_t` Jain's index; the rate term is 0 when no user has
//!    a link.
//! 8. The episode truncates after T slots and never terminates.
//! 9. Reset: the UAV starts uniformly in the flight box, users at their starts with
//!    random headings. Three seeded streams (`ChaCha8Rng`) drive an episode, each
//!    from `child_seed(reset seed, purpose, 0)`: the start state
//!    ([`SeedPurpose::EpisodeStart`]), the users' turns ([`SeedPurpose::UserMobility`])
//!    and the fading and random phases ([`SeedPurpose::Fading`], a key that no draw
//!    advances, see 5). The users' paths are therefore exogenous: fixed by the seed,
//!    whatever the UAV does ([`UavIrsEnv::future_user_paths`] reads them ahead).
//!    `reset(None)` continues the start and mobility streams, and draws the next
//!    episode's fading and CSI keys from the old keys' reserved stream `u64::MAX`. The city has its own seed and stays fixed. With
//!    `[channel.irs] csi_error_variance > 0` a fourth stream
//!    ([`SeedPurpose::CsiError`]) draws the channel-estimate errors the phase control
//!    sees (airis-channel's `hardware` module); at 0 it draws nothing.
//! 10. On built IRS hardware (`[channel.irs]`: phase bits, practical amplitude,
//!     estimate error) the phases are set by `ChannelModel::set_phases`; learned
//!     phases are rounded to the surface's levels and take its amplitude. The action
//!     space stays the Box `[-1, 1]^(3 + M)`: entry `a_i` means the level nearest to
//!     `pi a_i`.

use super::config::{ActionMode, FadingStream, PhaseMode, UavIrsConfig};
use super::fairness::jain_index;
use crate::env::{Env, Step, StepInfo};
use crate::error::{EnvError, check_action};
use crate::seeding::{SeedPurpose, child_seed};
use crate::snapshot::{Snapshot, state_err};
use crate::space::BoxSpace;
use airis_channel::{ChannelModel, Link, PhaseControl, PhaseShifts};
use airis_energy::PropulsionModel;
use airis_geom::{City, Point2, Point3, Walker};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// What one step of [`UavIrsEnv`] reports. It deserialises without its phases
/// (they come back empty).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UavIrsInfo {
    /// Slot index after this step (0 after reset).
    pub t: usize,
    /// Each user's rate, in Mbit/s.
    pub rates_mbps: Vec<f64>,
    /// Whether each user's UAV-user hop is clear.
    pub user_los: Vec<bool>,
    /// Whether the SU-UAV hop is clear.
    pub source_los: bool,
    /// Propulsion energy of the slot, in joules.
    pub energy_j: f64,
    /// Whether the move was clipped at the flight box.
    pub violation: bool,
    /// Whether the displacement was scaled to the full `D_max` (paper C1:
    /// `||a_{0..3}|| > 1` after clipping).
    #[serde(default)]
    pub full_move: bool,
    /// The UAV's speed over the slot, in m/s (displacement actually flown / t_d).
    #[serde(default)]
    pub speed_m_s: f64,
    /// Jain's index over the users' rates.
    pub fairness: f64,
    /// The reward's rate term `xi sum R / E`, in Mbit/s per joule.
    pub rate_term: f64,
    /// UAV position, in metres.
    pub uav_m: [f64; 3],
    /// Users' positions, in metres (z = 0).
    pub users_m: Vec<[f64; 3]>,
    /// The IRS phases used for each user, in radians.
    #[serde(default, skip_deserializing)]
    pub phases: Vec<PhaseShifts>,
}

impl UavIrsInfo {
    /// The info before the first step for `n` users: zeros, no LoS, each user's
    /// phases `phases`.
    fn empty(n: usize, phases: PhaseShifts) -> Self {
        Self {
            t: 0,
            rates_mbps: vec![0.0; n],
            user_los: vec![false; n],
            source_los: false,
            energy_j: 0.0,
            violation: false,
            full_move: false,
            speed_m_s: 0.0,
            fairness: 0.0,
            rate_term: 0.0,
            uav_m: [0.0; 3],
            users_m: vec![[0.0; 3]; n],
            phases: vec![phases; n],
        }
    }
}

impl StepInfo for UavIrsInfo {
    fn scalar_names(&self) -> Vec<String> {
        let mut v: Vec<String> =
            ["rate_sum_mbps", "energy_j", "violation", "fairness", "source_los", "full_move", "speed_m_s"]
                .iter()
                .map(|s| s.to_string())
                .collect();
        v.extend((0..self.rates_mbps.len()).map(|u| format!("rate_u{u}_mbps")));
        v
    }

    fn scalars(&self, out: &mut [f64]) {
        out[0] = self.rates_mbps.iter().sum();
        out[1] = self.energy_j;
        out[2] = self.violation as u8 as f64;
        out[3] = self.fairness;
        out[4] = self.source_los as u8 as f64;
        out[5] = self.full_move as u8 as f64;
        out[6] = self.speed_m_s;
        for (o, r) in out[7..].iter_mut().zip(&self.rates_mbps) {
            *o = *r;
        }
    }
}

/// The random streams of an episode (module docs, item 9).
#[derive(Debug, Clone)]
struct Streams {
    start: ChaCha8Rng,
    mobility: ChaCha8Rng,
    fading: ChaCha8Rng,
    csi: ChaCha8Rng,
    /// Scratch for the keyed streams of one slot and link (set from the keys with
    /// [`set_keyed`]; never part of the state).
    slot_fading: ChaCha8Rng,
    slot_csi: ChaCha8Rng,
}

/// The stream of slot `slot`'s draws for link `link` (0 the source hop, `1 + k` user
/// `k`'s) under the episode key `base`: the key's ChaCha8 stream number
/// `((slot + 1) << 8) | link`, from its first word. Counter-based: the draw depends
/// on (episode, slot, link) only, never on how many draws earlier slots took.
/// Sets `r` to it (a copy of `base`, without allocating) and returns it.
fn set_keyed<'a>(r: &'a mut ChaCha8Rng, base: &ChaCha8Rng, slot: usize, link: usize) -> &'a mut ChaCha8Rng {
    r.clone_from(base);
    r.set_stream(((slot as u64 + 1) << 8) | link as u64);
    r.set_word_pos(0);
    r
}

/// The key of the episode after the one keyed by `base`, from `base`'s stream
/// `u64::MAX` (reserved: slot streams stop at `(MAX_HORIZON + 1) << 8`).
fn next_key(base: &ChaCha8Rng) -> ChaCha8Rng {
    let mut r = base.clone();
    r.set_stream(u64::MAX);
    r.set_word_pos(0);
    ChaCha8Rng::seed_from_u64(r.random::<u64>())
}

/// Whether `r` is an episode key (stream 0, at its first word): the fading and CSI
/// streams are keys that no draw advances.
fn is_key(r: &ChaCha8Rng) -> bool {
    r.get_stream() == 0 && r.get_word_pos() == 0
}

impl Streams {
    fn from_seed(seed: u64) -> Self {
        let rng = |p| ChaCha8Rng::seed_from_u64(child_seed(seed, p, 0));
        let (fading, csi) = (rng(SeedPurpose::Fading), rng(SeedPurpose::CsiError));
        Self {
            start: rng(SeedPurpose::EpisodeStart),
            mobility: rng(SeedPurpose::UserMobility),
            slot_fading: fading.clone(),
            slot_csi: csi.clone(),
            fading,
            csi,
        }
    }
}

/// The UAV-IRS environment.
///
/// ```
/// use airis_env::{Env, UavIrsConfig, UavIrsEnv};
/// let mut env = UavIrsEnv::new(UavIrsConfig::single_user())?;
/// let (obs, _) = env.reset(Some(0));
/// assert_eq!(obs.len(), 5);
/// let s = env.step(&[0.0, 0.0, 0.0])?; // hover
/// assert!((s.info.energy_j - 288.06).abs() < 1e-9);
/// # Ok::<(), airis_env::EnvError>(())
/// ```
#[derive(Debug, Clone)]
pub struct UavIrsEnv {
    cfg: UavIrsConfig,
    city: City,
    channel: ChannelModel,
    energy: PropulsionModel,
    /// The level-flight speed of least power v*, in m/s (the velocity action's zero).
    least_power_speed: f64,
    source: Point3,
    box_lo: Point3,
    box_hi: Point3,
    obs_space: BoxSpace,
    act_space: BoxSpace,
    streams: Streams,
    uav: Point3,
    walkers: Vec<Walker>,
    g: Link,
    h: Vec<Link>,
    user_blocked: Vec<bool>,
    /// With `obs_velocity`: the last slot's moves over `D_max`, UAV (x, y, z) then
    /// each user's (x, y); empty otherwise.
    moves: Vec<f64>,
    rates_bps: Vec<f64>,
    obs: Vec<f64>,
    info: UavIrsInfo,
    t: usize,
    needs_reset: bool,
}

/// The scenario's city, generated or loaded, with every user start on a road.
fn city_of(cfg: &UavIrsConfig) -> Result<City, EnvError> {
    let city = match &cfg.buildings_file {
        Some(p) => City::from_json_file(&cfg.city, p)?,
        None => City::generate(&cfg.city)?,
    };
    for (i, u) in cfg.users_m.iter().enumerate() {
        if !city.roads().is_on_road(&Point2::new(u[0], u[1])) {
            return Err(EnvError::Config {
                field: format!("users_m[{i}]"),
                reason: format!("({}, {}) is not on a road centre line", u[0], u[1]),
            });
        }
    }
    Ok(city)
}

/// The observation's width: the paper's `3 + 2N` positions, then the options'
/// slots in their order (relative positions, LoS flags, the last moves, the time).
fn obs_width(cfg: &UavIrsConfig) -> usize {
    let n = cfg.users_m.len();
    let moves = if cfg.obs_velocity { 3 + 2 * n } else { 0 };
    3 + 2 * n + 2 * n * cfg.obs_relative as usize + (1 + n) * cfg.obs_los as usize + moves + cfg.time_in_obs as usize
}

impl UavIrsEnv {
    /// Validates `cfg`, builds (or loads) the city and the models.
    pub fn new(cfg: UavIrsConfig) -> Result<Self, EnvError> {
        cfg.validate()?;
        let city = city_of(&cfg)?;
        let channel = ChannelModel::new(cfg.channel)?;
        let energy = PropulsionModel::new(cfg.energy)?;
        let (box_lo, box_hi) = city.flight_box();
        let n = cfg.users_m.len();
        let m = channel.elements();
        let moves = if cfg.obs_velocity { 3 + 2 * n } else { 0 };
        let obs_dim = obs_width(&cfg);
        let act_dim = 3 + if cfg.phase_mode == PhaseMode::Learned { m } else { 0 };
        let mut streams = Streams::from_seed(0);
        let walkers = cfg
            .users_m
            .iter()
            .map(|u| city.roads().spawn(Point2::new(u[0], u[1]), &mut streams.start))
            .collect::<Result<Vec<_>, _>>()?;
        let info = UavIrsInfo::empty(n, channel.phases());
        Ok(Self {
            source: Point3::from(cfg.source_m),
            obs_space: BoxSpace::uniform(obs_dim, -1.0, 1.0),
            act_space: BoxSpace::uniform(act_dim, -1.0, 1.0),
            streams,
            uav: box_lo,
            walkers,
            g: channel.link(),
            h: vec![channel.link(); n],
            user_blocked: vec![true; n],
            moves: vec![0.0; moves],
            rates_bps: vec![0.0; n],
            obs: vec![0.0; obs_dim],
            info,
            t: 0,
            needs_reset: true,
            box_lo,
            box_hi,
            cfg,
            city,
            channel,
            least_power_speed: energy.min_power_speed().0,
            energy,
        })
    }

    /// The scenario config.
    pub fn config(&self) -> &UavIrsConfig {
        &self.cfg
    }

    /// The city.
    pub fn city(&self) -> &City {
        &self.city
    }

    /// The channel model.
    pub fn channel(&self) -> &ChannelModel {
        &self.channel
    }

    /// The propulsion model.
    pub fn energy(&self) -> &PropulsionModel {
        &self.energy
    }

    /// Number of users.
    pub fn users(&self) -> usize {
        self.walkers.len()
    }

    /// The UAV position, in metres.
    pub fn uav(&self) -> Point3 {
        self.uav
    }

    /// The last info.
    pub fn info(&self) -> &UavIrsInfo {
        &self.info
    }

    /// The users' ground positions (metres) over the next `slots` slots, as the env
    /// will move them: entry `[t][u]` is user `u` after `t + 1` more steps. The
    /// paths are exogenous (module docs, item 9), so this is exact whatever the UAV
    /// does; it reads a copy of the mobility stream and changes nothing. The
    /// clairvoyant planner uses it; a causal policy must not.
    ///
    /// ```
    /// use airis_env::{Env, UavIrsConfig, UavIrsEnv};
    /// let mut env = UavIrsEnv::new(UavIrsConfig::single_user())?;
    /// env.reset(Some(4));
    /// let ahead = env.future_user_paths(3);
    /// env.step(&[1.0, 0.0, 0.0])?;
    /// env.step(&[0.0, -1.0, 0.0])?;
    /// let u = env.info().users_m[0];
    /// assert_eq!([u[0], u[1]], [ahead[1][0].x, ahead[1][0].y]);
    /// # Ok::<(), airis_env::EnvError>(())
    /// ```
    pub fn future_user_paths(&self, slots: usize) -> Vec<Vec<Point2>> {
        let mut rng = self.streams.mobility.clone();
        let mut walkers = self.walkers.clone();
        let walk = self.cfg.user_speed_m_s * self.cfg.slot_s;
        (0..slots)
            .map(|_| {
                walkers
                    .iter_mut()
                    .map(|w| {
                        self.city.roads().advance(w, walk, &mut rng);
                        w.position
                    })
                    .collect()
            })
            .collect()
    }

    /// The users' ground positions now, in metres.
    pub fn user_positions(&self) -> impl Iterator<Item = Point2> + '_ {
        self.walkers.iter().map(|w| w.position)
    }

    /// Puts the UAV at `p` (clipped to the flight box), for hand-built scenarios
    /// and tests; returns the new observation.
    pub fn set_uav(&mut self, p: Point3) -> &[f64] {
        self.uav = Point3::new(
            p.x.clamp(self.box_lo.x, self.box_hi.x),
            p.y.clamp(self.box_lo.y, self.box_hi.y),
            p.z.clamp(self.box_lo.z, self.box_hi.z),
        );
        self.write_obs();
        &self.obs
    }

    fn scale(v: f64, lo: f64, hi: f64) -> f64 {
        if hi > lo { 2.0 * (v - lo) / (hi - lo) - 1.0 } else { 0.0 }
    }

    fn write_obs(&mut self) {
        let (lo, hi) = (self.box_lo, self.box_hi);
        self.obs[0] = Self::scale(self.uav.x, lo.x, hi.x);
        self.obs[1] = Self::scale(self.uav.y, lo.y, hi.y);
        self.obs[2] = Self::scale(self.uav.z, lo.z, hi.z);
        for (k, w) in self.walkers.iter().enumerate() {
            self.obs[3 + 2 * k] = Self::scale(w.position.x, lo.x, hi.x);
            self.obs[4 + 2 * k] = Self::scale(w.position.y, lo.y, hi.y);
        }
        let mut k = 3 + 2 * self.walkers.len();
        if self.cfg.obs_relative {
            for w in &self.walkers {
                self.obs[k] = ((w.position.x - self.uav.x) / (hi.x - lo.x)).clamp(-1.0, 1.0);
                self.obs[k + 1] = ((w.position.y - self.uav.y) / (hi.y - lo.y)).clamp(-1.0, 1.0);
                k += 2;
            }
        }
        if self.cfg.obs_los {
            let flag = |clear: bool| if clear { 1.0 } else { -1.0 };
            self.obs[k] = flag(self.info.source_los);
            for (o, l) in self.obs[k + 1..].iter_mut().zip(&self.info.user_los) {
                *o = flag(*l);
            }
        }
        let k = k + if self.cfg.obs_los { 1 + self.walkers.len() } else { 0 };
        self.obs[k..k + self.moves.len()].copy_from_slice(&self.moves);
        if self.cfg.time_in_obs {
            let last = self.obs.len() - 1;
            self.obs[last] = self.t as f64 / self.cfg.horizon as f64;
        }
        self.info.t = self.t;
        self.info.uav_m = [self.uav.x, self.uav.y, self.uav.z];
        for (p, w) in self.info.users_m.iter_mut().zip(&self.walkers) {
            *p = [w.position.x, w.position.y, 0.0];
        }
    }
}

impl Env for UavIrsEnv {
    type Info = UavIrsInfo;

    fn observation_space(&self) -> &BoxSpace {
        &self.obs_space
    }

    fn action_space(&self) -> &BoxSpace {
        &self.act_space
    }

    fn reset(&mut self, seed: Option<u64>) -> (&[f64], &UavIrsInfo) {
        match seed {
            Some(s) => self.streams = Streams::from_seed(s),
            // The next episode's keys, drawn from the old keys' reserved stream (no slot
            // reaches it): no two episodes of a continued stream share their draws.
            None if self.cfg.fading_stream == FadingStream::Keyed => {
                self.streams.fading = next_key(&self.streams.fading);
                self.streams.csi = next_key(&self.streams.csi);
            }
            None => {}
        }
        let (lo, hi) = (self.box_lo, self.box_hi);
        let rng = &mut self.streams.start;
        self.uav =
            Point3::new(rng.random_range(lo.x..=hi.x), rng.random_range(lo.y..=hi.y), rng.random_range(lo.z..=hi.z));
        for (w, u) in self.walkers.iter_mut().zip(&self.cfg.users_m) {
            // The starts were checked in `new`, so spawn cannot fail here.
            if let Ok(nw) = self.city.roads().spawn(Point2::new(u[0], u[1]), &mut self.streams.start) {
                *w = nw;
            }
        }
        self.t = 0;
        self.needs_reset = false;
        self.moves.fill(0.0);
        self.g.reset_fading();
        self.h.iter_mut().for_each(Link::reset_fading);
        // The start state's line of sight (geometry only: no stream is drawn from); the
        // rates and energy stay 0, since no slot has been served or flown yet.
        let los = self.city.los();
        self.info.source_los = !los.is_blocked(&self.source, &self.uav);
        for (l, w) in self.info.user_los.iter_mut().zip(&self.walkers) {
            *l = !los.is_blocked(&Point3::new(w.position.x, w.position.y, 0.0), &self.uav);
        }
        self.info.rates_mbps.fill(0.0);
        self.info.energy_j = 0.0;
        self.info.violation = false;
        self.info.full_move = false;
        self.info.speed_m_s = 0.0;
        self.info.fairness = 0.0;
        self.info.rate_term = 0.0;
        for p in &mut self.info.phases {
            p.set_zero();
        }
        self.write_obs();
        (&self.obs, &self.info)
    }

    fn step(&mut self, action: &[f64]) -> Result<Step<'_, UavIrsInfo>, EnvError> {
        check_action(action, self.act_space.dim())?;
        if self.needs_reset {
            return Err(EnvError::NeedsReset(if self.t == 0 { "before the first reset" } else { "after truncation" }));
        }
        let flight = self.fly(action);
        self.walk_users();
        let (source_blocked, any_link) = self.update_links(action);
        // 5. Reward (M1).
        for (r, b) in self.info.rates_mbps.iter_mut().zip(&self.rates_bps) {
            *r = b / 1e6;
        }
        let fairness = jain_index(&self.info.rates_mbps);
        let rate_sum: f64 = self.info.rates_mbps.iter().sum();
        let rate_term = if any_link { fairness * rate_sum / flight.energy_j } else { 0.0 };
        let reward = rate_term - if flight.violation { self.cfg.penalty } else { 0.0 };
        self.t += 1;
        let truncated = self.t >= self.cfg.horizon;
        self.needs_reset = truncated;
        for (l, b) in self.info.user_los.iter_mut().zip(&self.user_blocked) {
            *l = !b;
        }
        self.info.source_los = !source_blocked;
        self.info.energy_j = flight.energy_j;
        self.info.violation = flight.violation;
        self.info.full_move = flight.full_move;
        self.info.speed_m_s = flight.flown.norm() / self.cfg.slot_s;
        self.info.fairness = fairness;
        self.info.rate_term = rate_term;
        self.write_obs();
        Ok(Step { obs: &self.obs, reward, terminated: false, truncated, info: &self.info })
    }
}

/// What one slot's flight did (step 1 of [`UavIrsEnv`]'s step).
struct Flight {
    /// The displacement actually flown, in metres.
    flown: airis_geom::Vector3,
    /// Whether the move was clipped to the flight box.
    violation: bool,
    /// Whether the action asked for more than `D_max` (scaled down).
    full_move: bool,
    /// The slot's propulsion energy, in joules (Eq. E2).
    energy_j: f64,
}

impl UavIrsEnv {
    /// Step 1: moves the UAV by `action` (C1, or the velocity action), clipped to the
    /// flight box, and charges the energy of the move flown (E2).
    fn fly(&mut self, action: &[f64]) -> Flight {
        let cfg = &self.cfg;
        // 1. Move the UAV (C1), clip to the box.
        let mut a = [action[0].clamp(-1.0, 1.0), action[1].clamp(-1.0, 1.0), action[2].clamp(-1.0, 1.0)];
        if cfg.action_mode == ActionMode::Velocity {
            // Heading, speed and climb, as the displacement over D_max they make.
            let heading = std::f64::consts::PI * a[0];
            let flown_h = (self.least_power_speed * (1.0 + a[1]) * cfg.slot_s).min(cfg.max_displacement_m);
            a = [
                flown_h * heading.cos() / cfg.max_displacement_m,
                flown_h * heading.sin() / cfg.max_displacement_m,
                a[2] / 3.0,
            ];
        }
        let norm = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
        let full_move = norm > 1.0;
        if full_move {
            a.iter_mut().for_each(|v| *v /= norm);
        }
        let d = cfg.max_displacement_m;
        let want = Point3::new(self.uav.x + d * a[0], self.uav.y + d * a[1], self.uav.z + d * a[2]);
        let (lo, hi) = (self.box_lo, self.box_hi);
        let new = Point3::new(want.x.clamp(lo.x, hi.x), want.y.clamp(lo.y, hi.y), want.z.clamp(lo.z, hi.z));
        let violation = new != want;
        let flown = new - self.uav;
        self.uav = new;
        let v_h = (flown.x * flown.x + flown.y * flown.y).sqrt() / cfg.slot_s;
        let v_v = flown.z.abs() / cfg.slot_s;
        let energy_j = self.energy.power_unchecked(v_h, v_v) * cfg.slot_s;
        if let Some(m) = self.moves.get_mut(..3) {
            (m[0], m[1], m[2]) = (flown.x / d, flown.y / d, flown.z / d);
        }
        Flight { flown, violation, full_move, energy_j }
    }

    /// Step 2: the users walk one slot along the roads (and, with `obs_velocity`, the
    /// slot's moves are kept).
    fn walk_users(&mut self) {
        let cfg = &self.cfg;
        let d = cfg.max_displacement_m;
        let walk = cfg.user_speed_m_s * cfg.slot_s;
        for (k, w) in self.walkers.iter_mut().enumerate() {
            let before = w.position;
            self.city.roads().advance(w, walk, &mut self.streams.mobility);
            if let Some(m) = self.moves.get_mut(3 + 2 * k..5 + 2 * k) {
                (m[0], m[1]) = ((w.position.x - before.x) / d, (w.position.y - before.y) / d);
            }
        }
    }

    /// Steps 3 and 4: line of sight on both hops, then the channels and the TDMA rates;
    /// returns whether the source hop is blocked and whether any user has a link.
    fn update_links(&mut self, action: &[f64]) -> (bool, bool) {
        let cfg = &self.cfg;
        // 3. Line of sight on both hops.
        let los = self.city.los();
        let source_blocked = los.is_blocked(&self.source, &self.uav);
        for (b, w) in self.user_blocked.iter_mut().zip(&self.walkers) {
            *b = los.is_blocked(&Point3::new(w.position.x, w.position.y, 0.0), &self.uav);
        }
        // 4. Channel and TDMA rates. Which hops exist is the path-loss model's call
        // (log-distance: only those in line of sight); an absent hop has rate 0.
        let ch = &self.channel;
        let any_link = ch.link_exists(!source_blocked) && self.user_blocked.iter().any(|b| ch.link_exists(!b));
        // Each slot's fading and estimate errors come from streams keyed by (episode,
        // slot, link): the same slot of the same episode sees the same draws whatever
        // the UAV did before (common random numbers across policies).
        // (`fading_stream = "sequential"` keeps the one in-order stream of before.)
        let (slot, seq) = (self.t, cfg.fading_stream == FadingStream::Sequential);
        // The CSI stream is keyed only where the IRS has an estimate error (it draws
        // nothing otherwise).
        let csi_used = cfg.channel.irs.csi_error_variance > 0.0;
        if any_link {
            let st = &mut self.streams;
            let rng = if seq { &mut st.fading } else { set_keyed(&mut st.slot_fading, &st.fading, slot, 0) };
            self.channel.update_link(&mut self.g, &self.uav, &self.source, !source_blocked, rng);
        } else {
            self.g.mark_absent();
        }
        let control = match cfg.phase_mode {
            PhaseMode::Control => cfg.phase_control,
            PhaseMode::Learned => {
                let pi = std::f64::consts::PI;
                // Entries are finite (checked above) and clipped to [-1, 1].
                let (first, rest) = self.info.phases.split_at_mut(1);
                first[0].set_angles_iter(action[3..].iter().map(|v| pi * v.clamp(-1.0, 1.0)));
                first[0].realise(&cfg.channel.irs);
                for p in rest {
                    p.copy_from(&first[0]);
                }
                PhaseControl::External
            }
        };
        for (k, w) in self.walkers.iter().enumerate() {
            let los = !self.user_blocked[k];
            if any_link && self.channel.link_exists(los) {
                let user = Point3::new(w.position.x, w.position.y, 0.0);
                let st = &mut self.streams;
                let (rng, csi) = if seq {
                    (&mut st.fading, &mut st.csi)
                } else {
                    let rng = set_keyed(&mut st.slot_fading, &st.fading, slot, 1 + k);
                    let csi =
                        if csi_used { set_keyed(&mut st.slot_csi, &st.csi, slot, 1 + k) } else { &mut st.slot_csi };
                    (rng, csi)
                };
                self.channel.update_link(&mut self.h[k], &self.uav, &user, los, rng);
                self.channel.set_phases(&mut self.info.phases[k], control, &self.g, &self.h[k], rng, csi);
            } else {
                self.h[k].mark_absent();
            }
            self.rates_bps[k] = self.channel.rate_bps(&self.g, &self.info.phases[k], &self.h[k]);
        }
        (source_blocked, any_link)
    }
}

/// The dynamic state of a [`UavIrsEnv`] (see [`Snapshot`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UavIrsState {
    /// The episode's start-state stream (seed, stream and word position).
    pub start_rng: ChaCha8Rng,
    /// The users' mobility stream.
    pub mobility_rng: ChaCha8Rng,
    /// The episode's fading key: each slot's draws for each link come from its
    /// stream `((slot + 1) << 8) | link`; the key itself never advances (a snapshot
    /// whose key has advanced was written before the keyed draws, and is refused).
    pub fading_rng: ChaCha8Rng,
    /// The channel-estimate error stream, present when the scenario's IRS has a CSI
    /// error (`[channel.irs] csi_error_variance > 0`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub csi_rng: Option<ChaCha8Rng>,
    /// Slots done in this episode.
    pub t: usize,
    /// Whether `step` needs a `reset` first.
    pub needs_reset: bool,
    /// The users' walkers (positions in metres, headings).
    pub walkers: Vec<Walker>,
    /// The last step's info; the UAV position is its `uav_m`. Its phases are not
    /// restored (they describe the last step only).
    pub info: UavIrsInfo,
    /// With `obs_velocity`: the last slot's moves over `D_max` (absent otherwise).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub moves: Vec<f64>,
    /// With a stateful fading model (`gauss_markov`): each link's scattered term, the
    /// source hop's first, then each user's (`None` where it starts afresh); absent
    /// otherwise.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub fading: Vec<Option<Vec<[f64; 2]>>>,
}

impl UavIrsEnv {
    /// Checks a snapshot's fading part: one state per link (source hop, then each
    /// user's) under a stateful fading model, none otherwise, each of M finite
    /// entries.
    fn check_fading_state(&self, fading: &[Option<Vec<[f64; 2]>>]) -> Result<(), EnvError> {
        let links = if self.cfg.channel.fading.has_state() { 1 + self.h.len() } else { 0 };
        let m = self.g.len();
        let fits = |st: &Option<Vec<[f64; 2]>>| {
            st.as_ref().is_none_or(|v| v.len() == m && v.iter().flatten().all(|x| x.is_finite()))
        };
        if fading.len() != links || !fading.iter().all(fits) {
            let why =
                format!("{} link states; this env's fading keeps {links}, each of {m} finite entries", fading.len());
            return Err(state_err("fading", why));
        }
        Ok(())
    }
}

impl Snapshot for UavIrsEnv {
    type State = UavIrsState;

    fn snapshot(&self) -> UavIrsState {
        UavIrsState {
            start_rng: self.streams.start.clone(),
            mobility_rng: self.streams.mobility.clone(),
            fading_rng: self.streams.fading.clone(),
            csi_rng: (self.cfg.channel.irs.csi_error_variance > 0.0).then(|| self.streams.csi.clone()),
            t: self.t,
            needs_reset: self.needs_reset,
            walkers: self.walkers.clone(),
            info: self.info.clone(),
            moves: self.moves.clone(),
            fading: if self.cfg.channel.fading.has_state() {
                std::iter::once(&self.g).chain(&self.h).map(Link::fading_state).collect()
            } else {
                Vec::new()
            },
        }
    }

    fn restore(&mut self, s: &UavIrsState) -> Result<(), EnvError> {
        let n = self.walkers.len();
        let i = &s.info;
        let lens = [
            ("walkers", s.walkers.len()),
            ("info.rates_mbps", i.rates_mbps.len()),
            ("info.user_los", i.user_los.len()),
        ];
        for (field, len) in lens {
            if len != n {
                return Err(state_err(field, format!("{len} entries, this env has {n} users")));
            }
        }
        if s.t > self.cfg.horizon {
            return Err(state_err("t", format!("{} is past the horizon {}", s.t, self.cfg.horizon)));
        }
        let (lo, hi) = (self.box_lo, self.box_hi);
        let inside = |v: f64, a: f64, b: f64| v.is_finite() && v >= a && v <= b;
        let u = i.uav_m;
        if !(inside(u[0], lo.x, hi.x) && inside(u[1], lo.y, hi.y) && inside(u[2], lo.z, hi.z)) {
            return Err(state_err("info.uav_m", format!("{u:?} is outside the flight box")));
        }
        if let Some(k) = s.walkers.iter().position(|w| !self.city.roads().is_on_road(&w.position)) {
            return Err(state_err(&format!("walkers[{k}]"), "not on a road centre line of this city"));
        }
        if [i.energy_j, i.fairness, i.rate_term].iter().chain(&i.rates_mbps).any(|v| !v.is_finite()) {
            return Err(state_err("info", "rates, energy, fairness and rate term must be finite"));
        }
        if s.moves.len() != self.moves.len() || s.moves.iter().any(|v| !(v.is_finite() && v.abs() <= 1.0 + 1e-9)) {
            let want = self.moves.len();
            return Err(state_err(
                "moves",
                format!("{} entries; this env needs {want}, each in [-1, 1]", s.moves.len()),
            ));
        }
        self.check_fading_state(&s.fading)?;
        let keyed = self.cfg.fading_stream == FadingStream::Keyed;
        if keyed && (!is_key(&s.fading_rng) || s.csi_rng.as_ref().is_some_and(|r| !is_key(r))) {
            return Err(state_err(
                "fading_rng",
                "an advanced stream: the snapshot was written before the fading draws were keyed by (episode, slot, link) (issue 45), and cannot continue exactly; retrain",
            ));
        }
        let csi = match (&s.csi_rng, self.cfg.channel.irs.csi_error_variance > 0.0) {
            (Some(r), true) => r.clone(),
            (None, false) => self.streams.csi.clone(),
            (got, _) => {
                let why = format!(
                    "{}; this env's IRS {} a channel-estimate error stream",
                    if got.is_some() { "present" } else { "absent" },
                    if got.is_some() { "has no CSI error and keeps no" } else { "has a CSI error and needs" }
                );
                return Err(state_err("csi_rng", why));
            }
        };
        self.streams = Streams {
            start: s.start_rng.clone(),
            mobility: s.mobility_rng.clone(),
            slot_fading: s.fading_rng.clone(),
            slot_csi: csi.clone(),
            fading: s.fading_rng.clone(),
            csi,
        };
        self.uav = Point3::new(u[0], u[1], u[2]);
        for (k, (link, st)) in std::iter::once(&mut self.g).chain(self.h.iter_mut()).zip(&s.fading).enumerate() {
            link.set_fading_state(st.as_deref()).map_err(|e| state_err(&format!("fading[{k}]"), e))?;
        }
        self.walkers.copy_from_slice(&s.walkers);
        self.moves.copy_from_slice(&s.moves);
        self.t = s.t;
        self.needs_reset = s.needs_reset;
        let me = &mut self.info;
        me.rates_mbps.copy_from_slice(&i.rates_mbps);
        me.user_los.copy_from_slice(&i.user_los);
        (me.source_los, me.energy_j, me.violation) = (i.source_los, i.energy_j, i.violation);
        (me.full_move, me.speed_m_s) = (i.full_move, i.speed_m_s);
        (me.fairness, me.rate_term) = (i.fairness, i.rate_term);
        self.write_obs();
        Ok(())
    }
}
