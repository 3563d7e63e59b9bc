//! Exact dynamic programming over a lattice of UAV positions: the planners'
//! optimiser that reaches what the task allows.
//!
//! Implementation details (model.md 4.8, "Lattice planner"):
//! 1. The [`SlotModel`] reward of a slot, `xi sum R / E` (Eq. M1), is a function of
//!    the position `q` after the move (the rate term `xi sum R`, with the users at
//!    their positions of that slot) over a function of the move `q - p` (the energy,
//!    Eq. E2). So the planner's state is the UAV position alone, for any number of
//!    users, and the return of a path is additive over its slots.
//! 2. A stage is a lattice of spacing `(h_x, h_y, h_z)` spanning the flight box (1
//!    micrometre inside, so no move is a violation), and per slot a *window* of it:
//!    a box of lattice indices the position of that slot must lie in. Its moves are
//!    every lattice offset no longer than `D_max` (cut by 1e-9 relative, so an
//!    action never has norm above 1). With `G_t(a)` the best return of the slots
//!    after `t` from `a`, the backward recursion
//!
//!    `G_t(a) = max_{b in W_{t+1}, |b - a| <= D_max} [ S_{t+1}(b) / E(b - a) + G_{t+1}(b) ]`,  `G_{T-1} = 0`
//!
//!    is exact on the stage's lattice: its path is the best of all lattice paths
//!    inside the windows (a test compares it with brute force on a tiny box). The
//!    first move, from the UAV's actual (continuous) position, is to the best point
//!    of the first window in reach. Per slot it is a max over moves per state: for
//!    each move, the states whose target lies in the next window form one index box,
//!    swept in contiguous rows. Ties go to the earlier move (hover first, then by
//!    length), so the planner is deterministic.
//! 3. Stage 1 (coarse): `cell_m` horizontally and `levels` altitudes, every slot's
//!    window the whole flight box.
//! 4. Stages 2 onward (`refine` of them): each halves the previous spacings, and its
//!    window at slot `t` is the `window` cells around the previous stage's position
//!    of slot `t`. The finer lattice holds the coarser one, so each stage's path is
//!    at least as good as the one before.
//! 5. Touch-up (`touch_up` passes): coordinate search on the continuous path. Each
//!    pass tries every waypoint `+- delta` along x, y and z (`delta` half the finest
//!    spacing, halved each pass), keeping a move that raises the return of the two
//!    slots it touches and keeps both moves within `D_max` and the box. Local, not
//!    exact.
//! 6. The source hop of every coarse lattice point is computed once per scenario;
//!    without a source link a point's rate term is 0 and no user's line of sight is
//!    queried.

use super::model::SlotModel;
use crate::error::EnvError;
use airis_channel::Hop;
use airis_geom::{Point2, Point3};
use serde::{Deserialize, Serialize};

/// The effort of the lattice planner (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LatticeConfig {
    /// Horizontal spacing of the coarse lattice, in metres (default 10).
    pub cell_m: f64,
    /// Altitudes of the coarse lattice, from the floor to the ceiling of the flight
    /// box (default 5: 10 m apart in the default box; at least 2).
    pub levels: usize,
    /// Refinement stages after the coarse one, each at half the spacing (default 2).
    pub refine: usize,
    /// Half-width of a refinement window, in that stage's cells (default 4).
    pub window: usize,
    /// Passes of the continuous touch-up (default 4; 0: none).
    pub touch_up: usize,
    /// Slots planned ahead by a causal planner (0, the default: the rest of the
    /// episode). A clairvoyant planner always plans the whole episode.
    pub horizon: usize,
}

impl Default for LatticeConfig {
    fn default() -> Self {
        Self { cell_m: 10.0, levels: 5, refine: 2, window: 4, touch_up: 4, horizon: 0 }
    }
}

/// Most moves a stage may have.
const MAX_MOVES: usize = 60_000;

/// Most lattice points a stage's window may have.
const MAX_POINTS: usize = 4_000_000;

fn bad(field: &str, reason: impl Into<String>) -> EnvError {
    EnvError::Config { field: field.into(), reason: reason.into() }
}

impl LatticeConfig {
    /// Checks the effort: `cell_m` from [`super::MIN_CELL_M`] to [`super::MAX_CELL_M`],
    /// `levels` at least 2, at most
    /// 6 refinement stages and a window of 1 to 16 cells.
    pub fn validate(&self) -> Result<(), EnvError> {
        super::check_cell(self.cell_m)?;
        if self.levels < 2 || self.levels > 1000 {
            return Err(bad("planner.levels", format!("{}: must be 2 to 1000", self.levels)));
        }
        if self.refine > 6 {
            return Err(bad("planner.refine", format!("{}: must be 0 to 6", self.refine)));
        }
        if self.window == 0 || self.window > 16 {
            return Err(bad("planner.window", format!("{}: must be 1 to 16", self.window)));
        }
        if self.touch_up > 64 {
            return Err(bad("planner.touch_up", format!("{}: must be 0 to 64", self.touch_up)));
        }
        Ok(())
    }
}

/// A lattice over the flight box: `n[i]` points along axis `i`, `step[i]` apart.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Grid {
    origin: Point3,
    step: [f64; 3],
    n: [usize; 3],
}

impl Grid {
    /// The lattice over `[lo, hi]` with about `cell` metres horizontally and `levels`
    /// altitudes, refined `k` times (each halves the spacing).
    fn new(lo: Point3, hi: Point3, cell: f64, levels: usize, k: usize) -> Self {
        let span = [hi.x - lo.x, hi.y - lo.y, hi.z - lo.z];
        let cells = |s: f64, c: f64| ((s / c).round().max(1.0) as usize) << k;
        let c = [cells(span[0], cell), cells(span[1], cell), (levels.max(2) - 1) << k];
        let step = |i: usize| if span[i] > 0.0 { span[i] / c[i] as f64 } else { 0.0 };
        let n = |i: usize| if span[i] > 0.0 { c[i] + 1 } else { 1 };
        Self { origin: lo, step: [step(0), step(1), step(2)], n: [n(0), n(1), n(2)] }
    }

    fn point(&self, i: [usize; 3]) -> Point3 {
        Point3::new(
            self.origin.x + i[0] as f64 * self.step[0],
            self.origin.y + i[1] as f64 * self.step[1],
            self.origin.z + i[2] as f64 * self.step[2],
        )
    }

    /// The nearest lattice index to `p` (clamped to the lattice).
    fn nearest(&self, p: &Point3) -> [usize; 3] {
        let c = [p.x - self.origin.x, p.y - self.origin.y, p.z - self.origin.z];
        std::array::from_fn(|i| {
            if self.step[i] > 0.0 { ((c[i] / self.step[i]).round().max(0.0) as usize).min(self.n[i] - 1) } else { 0 }
        })
    }

    fn whole(&self) -> Window {
        Window { lo: [0; 3], hi: [self.n[0] - 1, self.n[1] - 1, self.n[2] - 1] }
    }

    /// The window of `w` cells around index `c`, clipped to the lattice.
    fn around(&self, c: [usize; 3], w: usize) -> Window {
        Window {
            lo: std::array::from_fn(|i| c[i].saturating_sub(w)),
            hi: std::array::from_fn(|i| (c[i] + w).min(self.n[i] - 1)),
        }
    }

    /// Every lattice offset no longer than `reach` metres, hover first, then by length
    /// (ties in index order).
    fn moves(&self, reach: f64) -> Vec<[i64; 3]> {
        let r = |i: usize| if self.step[i] > 0.0 { (reach / self.step[i]).floor() as i64 } else { 0 };
        let (rx, ry, rz) = (r(0), r(1), r(2));
        let mut out = Vec::new();
        for dz in -rz..=rz {
            for dy in -ry..=ry {
                for dx in -rx..=rx {
                    let d = self.offset(&[dx, dy, dz]);
                    if d.norm() <= reach {
                        out.push([dx, dy, dz]);
                    }
                }
            }
        }
        let len = |m: &[i64; 3]| self.offset(m).norm();
        out.sort_by(|a, b| len(a).total_cmp(&len(b)));
        out
    }

    fn offset(&self, d: &[i64; 3]) -> airis_geom::Vector3 {
        airis_geom::Vector3::new(d[0] as f64 * self.step[0], d[1] as f64 * self.step[1], d[2] as f64 * self.step[2])
    }
}

/// A box of lattice indices, both ends included.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Window {
    lo: [usize; 3],
    hi: [usize; 3],
}

impl Window {
    fn dims(&self) -> [usize; 3] {
        std::array::from_fn(|i| self.hi[i] + 1 - self.lo[i])
    }

    fn len(&self) -> usize {
        self.dims().iter().product()
    }

    /// The lattice index of local index `k` (x fastest, then y, then z).
    fn index(&self, k: usize) -> [usize; 3] {
        let d = self.dims();
        [self.lo[0] + k % d[0], self.lo[1] + (k / d[0]) % d[1], self.lo[2] + k / (d[0] * d[1])]
    }

    fn local(&self, i: [usize; 3]) -> usize {
        let d = self.dims();
        (i[0] - self.lo[0]) + d[0] * ((i[1] - self.lo[1]) + d[1] * (i[2] - self.lo[2]))
    }
}

/// One stage's moves: their offsets and the reciprocal of their energy.
#[derive(Debug, Clone)]
struct Moves {
    offsets: Vec<[i64; 3]>,
    inv_energy: Vec<f64>,
}

impl Moves {
    fn new(model: &SlotModel<'_>, grid: &Grid, reach: f64) -> Self {
        let offsets = grid.moves(reach);
        let zero = Point3::origin();
        let inv_energy = offsets.iter().map(|d| 1.0 / model.energy_j(&zero, &(zero + grid.offset(d)))).collect();
        Self { offsets, inv_energy }
    }
}

/// The lattice planner's search over one scenario (module docs).
#[derive(Debug, Clone)]
pub struct LatticeSearch {
    cfg: LatticeConfig,
    lo: Point3,
    hi: Point3,
    reach: f64,
    /// Each stage's lattice and moves.
    stages: Vec<(Grid, Moves)>,
    /// The coarse lattice's source hops (module docs, item 6).
    coarse_source: Vec<(Hop, bool)>,
    /// Per slot, each window state's value `G_t` (module docs, item 2).
    values: Vec<Vec<f64>>,
    windows: Vec<Window>,
    /// The rate terms of the window being swept into.
    rate_next: Vec<f64>,
    rates: Vec<f64>,
}

impl LatticeSearch {
    /// The search for `model`'s scenario with effort `cfg` (checked: see
    /// [`LatticeConfig::validate`]; a lattice or move set too large for memory is an
    /// error naming `planner.cell_m`).
    pub fn new(model: &SlotModel<'_>, cfg: LatticeConfig) -> Result<Self, EnvError> {
        cfg.validate()?;
        let env = model.env();
        let (lo, hi) = env.city().flight_box();
        let eps = airis_geom::Vector3::new(1e-6, 1e-6, 1e-6);
        let (lo, hi) = (lo + eps, hi - eps);
        let reach = env.config().max_displacement_m * (1.0 - 1e-9);
        let mut stages = Vec::new();
        for k in 0..=cfg.refine {
            let grid = Grid::new(lo, hi, cfg.cell_m, cfg.levels, k);
            let window = if k == 0 { grid.whole() } else { grid.around([cfg.window; 3], cfg.window) };
            let radius: Vec<f64> = (0..3).map(|i| reach / grid.step[i].max(f64::MIN_POSITIVE)).collect();
            let move_bound: f64 = radius.iter().map(|r| 2.0 * r.min(1e6) + 1.0).product();
            if window.len() > MAX_POINTS || move_bound > 8.0 * MAX_MOVES as f64 {
                return Err(bad(
                    "planner.cell_m",
                    format!(
                        "{}: stage {k}'s lattice is too fine for the flight box (at most {MAX_POINTS} points a window)",
                        cfg.cell_m
                    ),
                ));
            }
            let moves = Moves::new(model, &grid, reach);
            if moves.offsets.len() > MAX_MOVES {
                return Err(bad(
                    "planner.cell_m",
                    format!("{}: stage {k} has {} moves (at most {MAX_MOVES})", cfg.cell_m, moves.offsets.len()),
                ));
            }
            stages.push((grid, moves));
        }
        let coarse = stages[0].0;
        let whole = coarse.whole();
        let coarse_source = (0..whole.len()).map(|k| model.source_hop(&coarse.point(whole.index(k)))).collect();
        Ok(Self {
            cfg,
            lo,
            hi,
            reach,
            stages,
            coarse_source,
            values: Vec::new(),
            windows: Vec::new(),
            rate_next: Vec::new(),
            rates: vec![0.0; env.users()],
        })
    }

    /// The effort.
    pub fn config(&self) -> LatticeConfig {
        self.cfg
    }

    /// The points of the coarse lattice.
    pub fn coarse_points(&self) -> usize {
        self.stages[0].0.whole().len()
    }

    /// The number of moves of each stage.
    pub fn moves(&self) -> Vec<usize> {
        self.stages.iter().map(|(_, m)| m.offsets.len()).collect()
    }

    /// The best path from `start` over `users.len()` slots, `users[t]` the users'
    /// positions after slot `t`'s walk: writes the UAV's positions after each slot
    /// into `path` and returns the modelled return and the number of slot rate terms
    /// it evaluated (module docs).
    pub fn plan(
        &mut self,
        model: &SlotModel<'_>,
        start: Point3,
        users: &[Vec<Point2>],
        path: &mut Vec<Point3>,
    ) -> (f64, usize) {
        path.clear();
        if users.is_empty() {
            return (0.0, 0);
        }
        let start = self.clamp(start);
        let mut evals = 0;
        let mut best = f64::NEG_INFINITY;
        for k in 0..self.stages.len() {
            let (grid, _) = self.stages[k];
            self.windows.clear();
            if k == 0 {
                self.windows.resize(users.len(), grid.whole());
            } else {
                let w = self.cfg.window;
                self.windows.extend(path.iter().map(|p| grid.around(grid.nearest(p), w)));
            }
            let mut stage_path = Vec::with_capacity(users.len());
            let (value, n) = self.solve(model, k, start, users, &mut stage_path);
            evals += n;
            // A finer stage holds the coarser path, so it can only tie or improve;
            // keep the earlier path on a tie or on rounding.
            if value > best || path.is_empty() {
                best = value;
                *path = stage_path;
            }
        }
        let (value, n) = self.touch_up(model, start, users, path);
        (value, evals + n)
    }

    /// Stage `k`'s exact DP over `self.windows` (module docs, item 2): the path into
    /// `path`, its modelled return, and the rate terms evaluated. The backward pass
    /// keeps only the values; the forward pass finds each slot's best move again
    /// from them, by the same arithmetic, so it picks the move the max took.
    fn solve(
        &mut self,
        model: &SlotModel<'_>,
        k: usize,
        start: Point3,
        users: &[Vec<Point2>],
        path: &mut Vec<Point3>,
    ) -> (f64, usize) {
        let slots = users.len();
        self.values.resize_with(slots, Vec::new);
        let mut evals = 0;
        let last = self.windows[slots - 1].len();
        self.values[slots - 1].clear();
        self.values[slots - 1].resize(last, 0.0);
        for t in (0..slots - 1).rev() {
            let (win, next) = (self.windows[t], self.windows[t + 1]);
            evals += self.fill_rate_terms(model, k, &next, &users[t + 1]);
            let (done, later) = self.values.split_at_mut(t + 1);
            let value = &mut done[t];
            value.clear();
            value.resize(win.len(), f64::NEG_INFINITY);
            sweep(&self.stages[k].1, &win, &next, &self.rate_next, &later[0], value);
        }
        // The first move, from the continuous start, to the best point in reach.
        let (grid, _) = self.stages[k];
        let first = self.windows[0];
        evals += self.fill_rate_terms(model, k, &first, &users[0]);
        let mut pick = None;
        for j in 0..first.len() {
            let q = grid.point(first.index(j));
            let g = self.values[0][j];
            if (q - start).norm() > self.reach || g == f64::NEG_INFINITY {
                continue;
            }
            let v = self.rate_next[j] / model.energy_j(&start, &q) + g;
            if pick.is_none_or(|(_, b)| v > b) {
                pick = Some((j, v));
            }
        }
        let Some((j, value)) = pick else { return (f64::NEG_INFINITY, evals) };
        let mut at = first.index(j);
        path.push(grid.point(at));
        for t in 0..slots - 1 {
            let next = self.windows[t + 1];
            let mut best: Option<([usize; 3], f64)> = None;
            let (offsets, inv_energy) = (&self.stages[k].1.offsets, &self.stages[k].1.inv_energy);
            for (d, inv_e) in offsets.iter().zip(inv_energy) {
                let b: [i64; 3] = std::array::from_fn(|a| at[a] as i64 + d[a]);
                if (0..3).any(|a| b[a] < next.lo[a] as i64 || b[a] > next.hi[a] as i64) {
                    continue;
                }
                let b = b.map(|v| v as usize);
                let g = self.values[t + 1][next.local(b)];
                if g == f64::NEG_INFINITY {
                    continue;
                }
                let r = rate_term_at(model, &grid, k, &self.coarse_source, b, &users[t + 1], &mut self.rates);
                evals += 1;
                let c = r * inv_e + g;
                if best.is_none_or(|(_, v)| c > v) {
                    best = Some((b, c));
                }
            }
            // A state of finite value has a move of that value: the backward max took it.
            let Some((b, _)) = best else { return (f64::NEG_INFINITY, evals) };
            at = b;
            path.push(grid.point(at));
        }
        (value, evals)
    }

    /// Writes the rate term of every point of `win` (stage `k`) with the users at
    /// `users` into `self.rate_next`; returns how many it computed.
    fn fill_rate_terms(&mut self, model: &SlotModel<'_>, k: usize, win: &Window, users: &[Point2]) -> usize {
        let grid = self.stages[k].0;
        self.rate_next.clear();
        for j in 0..win.len() {
            let r = rate_term_at(model, &grid, k, &self.coarse_source, win.index(j), users, &mut self.rates);
            self.rate_next.push(r);
        }
        win.len()
    }

    /// Module docs, item 5: improves `path` in place; returns its modelled return and
    /// the rate terms evaluated.
    fn touch_up(
        &mut self,
        model: &SlotModel<'_>,
        start: Point3,
        users: &[Vec<Point2>],
        path: &mut [Point3],
    ) -> (f64, usize) {
        let slots = path.len();
        let mut term: Vec<f64> = Vec::with_capacity(slots);
        for (p, u) in path.iter().zip(users) {
            term.push(model.rate_term(p, u, &mut self.rates));
        }
        let mut evals = slots;
        let finest = self.stages.last().map_or([1.0; 3], |(g, _)| g.step);
        let mut delta = finest.map(|s| 0.5 * s);
        let before = |path: &[Point3], t: usize| if t == 0 { start } else { path[t - 1] };
        for _ in 0..self.cfg.touch_up {
            for t in 0..slots {
                for axis in 0..3 {
                    if delta[axis] <= 0.0 {
                        continue;
                    }
                    for sign in [1.0, -1.0] {
                        let (p, q) = (before(path, t), path[t]);
                        let local = |q: &Point3, r_q: f64, path: &[Point3]| {
                            let mut v = r_q / model.energy_j(&p, q);
                            if t + 1 < slots {
                                v += term[t + 1] / model.energy_j(q, &path[t + 1]);
                            }
                            v
                        };
                        let mut c = q;
                        c[axis] = (c[axis] + sign * delta[axis]).clamp(self.lo[axis], self.hi[axis]);
                        if c == q
                            || (c - p).norm() > self.reach
                            || path.get(t + 1).is_some_and(|n| (n - c).norm() > self.reach)
                        {
                            continue;
                        }
                        let r_c = model.rate_term(&c, &users[t], &mut self.rates);
                        evals += 1;
                        if local(&c, r_c, path) > local(&q, term[t], path) {
                            path[t] = c;
                            term[t] = r_c;
                        }
                    }
                }
            }
            delta = delta.map(|d| 0.5 * d);
        }
        let mut value = 0.0;
        for t in 0..slots {
            value += term[t] / model.energy_j(&before(path, t), &path[t]);
        }
        (value, evals)
    }

    fn clamp(&self, p: Point3) -> Point3 {
        Point3::new(p.x.clamp(self.lo.x, self.hi.x), p.y.clamp(self.lo.y, self.hi.y), p.z.clamp(self.lo.z, self.hi.z))
    }
}

/// The rate term of lattice point `i` of stage `k` (the coarse stage reads its
/// source hop from `coarse_source`).
fn rate_term_at(
    model: &SlotModel<'_>,
    grid: &Grid,
    k: usize,
    coarse_source: &[(Hop, bool)],
    i: [usize; 3],
    users: &[Point2],
    rates: &mut [f64],
) -> f64 {
    let q = grid.point(i);
    let (g, src) = if k == 0 { coarse_source[grid.whole().local(i)] } else { model.source_hop(&q) };
    model.rate_term_via(&q, &g, src, users, rates)
}

/// One backward step (module docs, item 2): for every move, the states of `win`
/// whose target lies in `next`, row by row, take the max; `value` is `win`'s.
fn sweep(moves: &Moves, win: &Window, next: &Window, rate: &[f64], value_next: &[f64], value: &mut [f64]) {
    let (wd, nd) = (win.dims(), next.dims());
    for (d, &inv_e) in moves.offsets.iter().zip(&moves.inv_energy) {
        // The source range along each axis: a in win with a + d in next.
        let mut lo = [0usize; 3];
        let mut hi = [0usize; 3];
        let mut empty = false;
        for a in 0..3 {
            let l = (win.lo[a] as i64).max(next.lo[a] as i64 - d[a]);
            let h = (win.hi[a] as i64).min(next.hi[a] as i64 - d[a]);
            if l > h {
                empty = true;
                break;
            }
            lo[a] = l as usize;
            hi[a] = h as usize;
        }
        if empty {
            continue;
        }
        let run = hi[0] + 1 - lo[0];
        let bx = (lo[0] as i64 + d[0]) as usize;
        for z in lo[2]..=hi[2] {
            for y in lo[1]..=hi[1] {
                let a0 = (lo[0] - win.lo[0]) + wd[0] * ((y - win.lo[1]) + wd[1] * (z - win.lo[2]));
                let (by, bz) = ((y as i64 + d[1]) as usize, (z as i64 + d[2]) as usize);
                let b0 = (bx - next.lo[0]) + nd[0] * ((by - next.lo[1]) + nd[1] * (bz - next.lo[2]));
                let vs = &mut value[a0..a0 + run];
                let (rs, gs) = (&rate[b0..b0 + run], &value_next[b0..b0 + run]);
                for ((v, r), g) in vs.iter_mut().zip(rs).zip(gs) {
                    let c = r * inv_e + g;
                    *v = if c > *v { c } else { *v };
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::Env;
    use crate::{UavIrsConfig, UavIrsEnv};

    /// The best return over every lattice path inside `windows` from `start`, by
    /// enumeration: slot `t` moves from `from` to any point of `windows[t]` in reach.
    fn brute(model: &SlotModel<'_>, grid: &Grid, windows: &[Window], from: Point3, users: &[Vec<Point2>]) -> f64 {
        let Some((win, rest)) = windows.split_first() else { return 0.0 };
        let mut rates = vec![0.0; users[0].len()];
        let reach = model.env().config().max_displacement_m * (1.0 - 1e-9);
        let mut best = f64::NEG_INFINITY;
        for j in 0..win.len() {
            let q = grid.point(win.index(j));
            if (q - from).norm() > reach {
                continue;
            }
            let r = model.reward(&from, &q, &users[0], &mut rates);
            best = best.max(r + brute(model, grid, rest, q, &users[1..]));
        }
        best
    }

    /// The modelled return of a path from `start`.
    fn value_of(model: &SlotModel<'_>, start: Point3, path: &[Point3], users: &[Vec<Point2>]) -> f64 {
        let mut rates = vec![0.0; users[0].len()];
        let mut from = start;
        let mut v = 0.0;
        for (q, u) in path.iter().zip(users) {
            v += model.reward(&from, q, u, &mut rates);
            from = *q;
        }
        v
    }

    #[test]
    fn each_stage_is_exact_on_its_own_lattice() {
        // A coarse lattice and long moves, so that brute force over every path is cheap:
        // 5 x 5 x 2 points, 3 slots, moves up to 260 m; two users, so blockage and the
        // fairness index both matter.
        for seed in [3, 11] {
            let cfg = UavIrsConfig { horizon: 3, max_displacement_m: 260.0, ..UavIrsConfig::multi_user(2).unwrap() };
            let mut env = UavIrsEnv::new(cfg).unwrap();
            env.reset(Some(seed));
            let model = SlotModel::new(&env);
            let effort = LatticeConfig { cell_m: 155.0, levels: 2, refine: 1, window: 1, touch_up: 0, horizon: 0 };
            let mut search = LatticeSearch::new(&model, effort).unwrap();
            let users = env.future_user_paths(3);
            let start = search.clamp(env.uav());
            // Stage 1: the whole box at every slot.
            let grid = search.stages[0].0;
            assert_eq!(grid.n, [5, 5, 2]);
            search.windows = vec![grid.whole(); 3];
            let mut path = Vec::new();
            let (v, _) = search.solve(&model, 0, start, &users, &mut path);
            let want = brute(&model, &grid, &search.windows.clone(), start, &users);
            assert!(v > 0.0 && (v - want).abs() <= 1e-9 * want, "seed {seed}: DP {v} against brute force {want}");
            assert!((value_of(&model, start, &path, &users) - v).abs() <= 1e-9 * v, "the path earns its value");
            // Stage 2: half the spacing, windows of one cell around that path.
            let fine = search.stages[1].0;
            assert_eq!(fine.n, [9, 9, 3]);
            search.windows = path.iter().map(|p| fine.around(fine.nearest(p), 1)).collect();
            let mut refined = Vec::new();
            let (w, _) = search.solve(&model, 1, start, &users, &mut refined);
            let want = brute(&model, &fine, &search.windows.clone(), start, &users);
            assert!((w - want).abs() <= 1e-9 * want, "seed {seed}: refined DP {w} against brute force {want}");
            assert!(w >= v * (1.0 - 1e-12), "the finer lattice holds the coarser path: {w} < {v}");
            // The whole plan (with the touch-up) is no worse than its best stage.
            let mut planned = Vec::new();
            let (p, _) = LatticeSearch::new(&model, LatticeConfig { touch_up: 3, ..effort }).unwrap().plan(
                &model,
                start,
                &users,
                &mut planned,
            );
            assert!(p >= w * (1.0 - 1e-12) && (value_of(&model, start, &planned, &users) - p).abs() <= 1e-9 * p);
        }
    }

    #[test]
    fn moves_are_within_reach_and_hover_comes_first() {
        let env = UavIrsEnv::new(UavIrsConfig::single_user()).unwrap();
        let model = SlotModel::new(&env);
        let search = LatticeSearch::new(&model, LatticeConfig::default()).unwrap();
        assert_eq!(search.coarse_points(), 63 * 63 * 5);
        // 10 m lattice, 30 m reach: the offsets of norm at most 3 cells.
        assert_eq!(search.moves()[0], 123);
        for (grid, moves) in &search.stages {
            assert_eq!(moves.offsets[0], [0, 0, 0]);
            assert!(moves.offsets.iter().all(|d| grid.offset(d).norm() < 30.0));
        }
    }

    #[test]
    fn bad_efforts_are_typed_errors() {
        let env = UavIrsEnv::new(UavIrsConfig::single_user()).unwrap();
        let model = SlotModel::new(&env);
        let d = LatticeConfig::default();
        let cases = [
            (LatticeConfig { cell_m: 0.0, ..d }, "planner.cell_m"),
            (LatticeConfig { cell_m: f64::INFINITY, ..d }, "planner.cell_m"),
            (LatticeConfig { cell_m: 0.01, ..d }, "planner.cell_m"),
            (LatticeConfig { levels: 1, ..d }, "planner.levels"),
            (LatticeConfig { refine: 7, ..d }, "planner.refine"),
            (LatticeConfig { window: 0, ..d }, "planner.window"),
            (LatticeConfig { touch_up: 65, ..d }, "planner.touch_up"),
        ];
        for (c, want) in cases {
            match LatticeSearch::new(&model, c) {
                Err(EnvError::Config { field, .. }) => assert_eq!(field, want),
                other => panic!("{c:?}: {other:?}"),
            }
        }
    }
}
