//! Beam search over displacements: the planners' optimiser.
//!
//! Implementation details (model.md, "Reference planners"):
//! 1. Candidate moves: hover, plus `headings` directions x the horizontal speeds
//!    `{v*/2, v*, 3v*/2, 2v*, D_max/t_d}` (`v*` the speed of least power), each level
//!    or climbing or descending at `climb_m_s`; a move longer than `D_max` is cut to
//!    it. A target outside the flight box is clamped into it (1 micrometre inside,
//!    so the env never counts a violation).
//! 2. Depth `t` expands every kept node by every move and scores it with the
//!    [`SlotModel`] reward of slot `t`. Nodes whose positions fall in the same cell
//!    (`cell_m` on a side) merge, keeping the best value: dynamic programming on a
//!    lattice, with continuous positions inside cells.
//! 3. The `beam` best cells survive each depth, ranked by their value less a
//!    guide for the slots still to be lost reaching a served position: for each
//!    user, `r_ref d / D_max` with `d` the distance to the nearest *clear spot* of
//!    that depth (rings of 160 positions around the user, 20 to 200 m out, at the
//!    lowest and highest altitude, kept where both hops are in line of sight; the
//!    user itself when none is), averaged over users. `r_ref` is the modelled
//!    reward of hovering 80 m over a user in line of sight at the least power.
//!    Without it, nodes that have no link yet tie at 0 and the beam keeps an
//!    arbitrary few. Ties are broken by order of creation, so the search is
//!    deterministic. The best leaf by the same rank gives the returned path.

use super::model::SlotModel;
use airis_geom::{Point2, Point3, Vector3};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;

/// The search effort: how wide, how fine, and how far.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SearchConfig {
    /// Cells kept per depth (at least 1).
    pub beam: usize,
    /// Directions of horizontal flight (at least 1).
    pub headings: usize,
    /// Vertical speed of the climbing and descending moves, in m/s (0: level only).
    pub climb_m_s: f64,
    /// Side of the merging cells, in metres (positive).
    pub cell_m: f64,
    /// Slots planned ahead at each slot (at least 1).
    pub horizon: usize,
}

impl Default for SearchConfig {
    fn default() -> Self {
        Self { beam: 16, headings: 12, climb_m_s: 5.0, cell_m: 4.0, horizon: 10 }
    }
}

#[derive(Debug, Clone, Copy)]
struct Node {
    pos: Point3,
    value: f64,
    parent: u32,
}

/// A reusable beam search over one scenario (module docs).
#[derive(Debug, Clone)]
pub struct BeamSearch {
    cfg: SearchConfig,
    moves: Vec<Vector3>,
    lo: Point3,
    hi: Point3,
    layers: Vec<Vec<Node>>,
    cells: HashMap<(i64, i64, i64), u32>,
    rates: Vec<f64>,
    /// The guide's reward per slot lost (module docs, item 3).
    r_ref: f64,
    d_max: f64,
    /// The clear spots of each depth, per user (module docs, item 3).
    spots: Vec<Vec<Vec<Point3>>>,
    /// The ring the clear spots are taken from, relative to the user.
    ring: Vec<Vector3>,
    /// Pruning buffers, reused across depths: each node's rank, their order, the kept.
    rank: Vec<f64>,
    order: Vec<usize>,
    kept: Vec<Node>,
}

impl BeamSearch {
    /// The search for `model`'s scenario with effort `cfg` (checked by the caller).
    pub fn new(model: &SlotModel<'_>, cfg: SearchConfig) -> Self {
        let env = model.env();
        let c = env.config();
        let (v_star, _) = env.energy().min_power_speed();
        let d_max = c.max_displacement_m;
        let mut moves = vec![Vector3::zeros()];
        let speeds = [0.5 * v_star, v_star, 1.5 * v_star, 2.0 * v_star, d_max / c.slot_s];
        let climbs = if cfg.climb_m_s > 0.0 { vec![0.0, cfg.climb_m_s, -cfg.climb_m_s] } else { vec![0.0] };
        for vz in &climbs {
            if *vz != 0.0 {
                moves.push(Vector3::new(0.0, 0.0, vz * c.slot_s));
            }
            for v in speeds {
                for k in 0..cfg.headings {
                    let a = std::f64::consts::TAU * k as f64 / cfg.headings as f64;
                    let mut d = Vector3::new(v * a.cos(), v * a.sin(), *vz) * c.slot_s;
                    if d.norm() > d_max * (1.0 - 1e-9) {
                        d *= d_max * (1.0 - 1e-9) / d.norm();
                    }
                    moves.push(d);
                }
            }
        }
        let (lo, hi) = env.city().flight_box();
        let eps = Vector3::new(1e-6, 1e-6, 1e-6);
        let su = Point3::from(c.source_m);
        let user = c.users_m.first().map_or(Point3::new(lo.x, lo.y, 0.0), |u| Point3::new(u[0], u[1], 0.0));
        let over = Point3::new(user.x, user.y, lo.z.max(user.z + 80.0).min(hi.z));
        let (g, h) = (airis_channel::Hop::between(&su, &over), airis_channel::Hop::between(&user, &over));
        let rate = env.channel().mean_aligned_rate_bps(&g, true, &h, true) / 1e6;
        let r_ref = rate * c.users_m.len() as f64 / (env.energy().power_unchecked(v_star, 0.0) * c.slot_s);
        let mut ring = Vec::new();
        for r in [20.0, 45.0, 80.0, 130.0, 200.0] {
            for k in 0..16 {
                let a = std::f64::consts::TAU * k as f64 / 16.0;
                for z in [lo.z, hi.z] {
                    ring.push(Vector3::new(r * a.cos(), r * a.sin(), z));
                }
            }
        }
        Self {
            r_ref,
            d_max,
            spots: Vec::new(),
            ring,
            rank: Vec::new(),
            order: Vec::new(),
            kept: Vec::new(),
            cfg,
            moves,
            lo: lo + eps,
            hi: hi - eps,
            layers: Vec::new(),
            cells: HashMap::new(),
            rates: vec![0.0; env.users()],
        }
    }

    /// The effort.
    pub fn config(&self) -> SearchConfig {
        self.cfg
    }

    /// The number of candidate moves per node.
    pub fn moves(&self) -> usize {
        self.moves.len()
    }

    /// The best path from `start` over `users.len()` slots, `users[t]` the users'
    /// positions after slot `t`'s walk; writes the UAV's positions after each slot
    /// into `path` and returns the modelled return and the number of slot
    /// evaluations it took.
    pub fn plan(
        &mut self,
        model: &SlotModel<'_>,
        start: Point3,
        users: &[Vec<Point2>],
        path: &mut Vec<Point3>,
    ) -> (f64, usize) {
        path.clear();
        let depth = users.len();
        if depth == 0 {
            return (0.0, 0);
        }
        self.layers.resize_with(depth + 1, Vec::new);
        self.layers[0].clear();
        let pos = self.clamp(start);
        self.layers[0].push(Node { pos, value: 0.0, parent: 0 });
        self.find_spots(model, users);
        let mut evals = 0;
        for (t, us) in users.iter().enumerate() {
            evals += self.expand(model, us, t);
            self.prune(t);
        }
        let best = self.backtrack(depth, path);
        (best, evals)
    }

    /// Expands layer `t` into layer `t + 1`: every node by every move, the users at
    /// `users_t`; one node per cell, the best. Returns the slot evaluations.
    fn expand(&mut self, model: &SlotModel<'_>, users_t: &[Point2], t: usize) -> usize {
        let (lo, hi, s) = (self.lo, self.hi, self.cfg.cell_m);
        let (done, rest) = self.layers.split_at_mut(t + 1);
        let (prev, next) = (&done[t], &mut rest[0]);
        next.clear();
        self.cells.clear();
        let mut evals = 0;
        for (pi, n) in prev.iter().enumerate() {
            for d in &self.moves {
                let p = n.pos + d;
                let to = Point3::new(p.x.clamp(lo.x, hi.x), p.y.clamp(lo.y, hi.y), p.z.clamp(lo.z, hi.z));
                let value = n.value + model.reward(&n.pos, &to, users_t, &mut self.rates);
                evals += 1;
                let key = ((to.x / s).floor() as i64, (to.y / s).floor() as i64, (to.z / s).floor() as i64);
                let node = Node { pos: to, value, parent: pi as u32 };
                match self.cells.get(&key) {
                    Some(&i) if next[i as usize].value >= value => {}
                    Some(&i) => next[i as usize] = node,
                    None => {
                        self.cells.insert(key, next.len() as u32);
                        next.push(node);
                    }
                }
            }
        }
        evals
    }

    /// Keeps the `beam` nodes of layer `t + 1` that rank best by [`guided`] (ties to
    /// the earlier node), in their order.
    fn prune(&mut self, t: usize) {
        let next = &mut self.layers[t + 1];
        if next.len() <= self.cfg.beam {
            return;
        }
        let (r_ref, d_max) = (self.r_ref, self.d_max);
        let spots = &self.spots[t];
        let (rank, order) = (&mut self.rank, &mut self.order);
        rank.clear();
        rank.extend(next.iter().map(|n| guided(n, spots, r_ref, d_max)));
        order.clear();
        order.extend(0..next.len());
        order.sort_by(|&a, &b| rank[b].total_cmp(&rank[a]).then(a.cmp(&b)));
        order.truncate(self.cfg.beam);
        order.sort_unstable();
        self.kept.clear();
        self.kept.extend(order.iter().map(|&i| next[i]));
        std::mem::swap(next, &mut self.kept);
    }

    /// Writes the path to the last layer's best node (by [`guided`], ties to the
    /// earlier) into `path`; returns its modelled return (0 with no node).
    fn backtrack(&self, depth: usize, path: &mut Vec<Point3>) -> f64 {
        let last = &self.layers[depth];
        let (r_ref, d_max) = (self.r_ref, self.d_max);
        let Some((mut i, best)) = last
            .iter()
            .enumerate()
            .map(|(i, n)| (i, n.value, guided(n, &self.spots[depth - 1], r_ref, d_max)))
            .max_by(|(a, _, x), (b, _, y)| x.total_cmp(y).then(b.cmp(a)))
            .map(|(i, v, _)| (i, v))
        else {
            return 0.0;
        };
        for t in (1..=depth).rev() {
            let n = self.layers[t][i];
            path.push(n.pos);
            i = n.parent as usize;
        }
        path.reverse();
        best
    }

    /// The clear spots of every depth (module docs, item 3).
    fn find_spots(&mut self, model: &SlotModel<'_>, users: &[Vec<Point2>]) {
        let env = model.env();
        let los = env.city().los();
        let su = Point3::from(env.config().source_m);
        let (lo, hi) = (self.lo, self.hi);
        self.spots.resize_with(users.len(), Vec::new);
        for (spots, us) in self.spots.iter_mut().zip(users) {
            spots.resize_with(us.len(), Vec::new);
            for (s, u) in spots.iter_mut().zip(us) {
                s.clear();
                let ground = Point3::new(u.x, u.y, 0.0);
                for d in &self.ring {
                    let p = Point3::new(
                        (u.x + d.x).clamp(lo.x, hi.x),
                        (u.y + d.y).clamp(lo.y, hi.y),
                        d.z.clamp(lo.z, hi.z),
                    );
                    if !los.is_blocked(&su, &p) && !los.is_blocked(&ground, &p) {
                        s.push(p);
                    }
                }
                if s.is_empty() {
                    s.push(Point3::new(u.x, u.y, lo.z));
                }
            }
        }
    }

    fn clamp(&self, p: Point3) -> Point3 {
        Point3::new(p.x.clamp(self.lo.x, self.hi.x), p.y.clamp(self.lo.y, self.hi.y), p.z.clamp(self.lo.z, self.hi.z))
    }
}

/// A node's rank: its value less the guide (module docs, item 3).
fn guided(n: &Node, spots: &[Vec<Point3>], r_ref: f64, d_max: f64) -> f64 {
    if spots.is_empty() {
        return n.value;
    }
    let lost: f64 =
        spots.iter().map(|s| s.iter().map(|p| (p - n.pos).norm_squared()).fold(f64::INFINITY, f64::min).sqrt()).sum();
    n.value - r_ref * lost / (spots.len() as f64 * d_max)
}
