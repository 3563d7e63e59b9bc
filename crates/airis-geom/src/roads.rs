//! The street graph and road-bound user mobility.
//!
//! Implementation details (model.md, "City and blockage"):
//! 1. Users walk on road centre lines: the vertical lines x = `road_x_m[i]` and the
//!    horizontal lines y = `road_y_m[j]`, each running across the whole area.
//! 2. The nodes are the intersections and the road ends on the area's edge.
//! 3. A [`Walker`] moves at constant speed toward the next node along its heading.
//!    On reaching a node it picks, uniformly from its RNG, one of the headings the
//!    node offers other than straight back; it turns back only at a dead end (a
//!    road end on the area's edge).
//! 4. Positions on nodes are snapped exactly to the node coordinates, so a walker
//!    never drifts off the centre line, and never leaves the area.

use crate::error::GeomError;
use crate::math::{Point2, Real};
use crate::streets::StreetGraph;
use rand::{Rng, RngExt};
use serde::{Deserialize, Serialize};

/// A walking direction along a road.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Heading {
    /// +x.
    East,
    /// -x.
    West,
    /// +y.
    North,
    /// -y.
    South,
}

impl Heading {
    /// The opposite heading.
    pub fn reverse(self) -> Self {
        match self {
            Heading::East => Heading::West,
            Heading::West => Heading::East,
            Heading::North => Heading::South,
            Heading::South => Heading::North,
        }
    }
}

/// A user walking on the road network: a ground position (metres) and a heading.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Walker {
    /// Position on a road centre line, in metres.
    pub position: Point2,
    /// Current walking direction on a street grid (unused on a street graph).
    pub heading: Heading,
    /// On a street graph ([`crate::StreetGraph`]): the edge walked, `[from, to]`
    /// node indices, toward `to`. `None` on a street grid.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub edge: Option<[u32; 2]>,
}

/// Points within this distance (metres) of a centre line count as on it.
pub const ON_ROAD_TOLERANCE_M: Real = 1e-6;

/// The street graph of a city.
///
/// ```
/// use airis_geom::{CityConfig, RoadNetwork, Point2};
/// use rand::SeedableRng;
/// let roads = CityConfig::default().road_network().unwrap();
/// let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
/// let mut w = roads.spawn(Point2::new(305.0, 205.0), &mut rng).unwrap();
/// for _ in 0..1000 {
///     roads.advance(&mut w, 2.0, &mut rng);
///     assert!(roads.is_on_road(&w.position));
/// }
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct RoadNetwork {
    /// A real street graph, when the city is a real district; the grid fields are
    /// then empty.
    graph: Option<StreetGraph>,
    road_x: Vec<Real>,
    road_y: Vec<Real>,
    size_x: Real,
    size_y: Real,
    /// Node coordinates along x (area edges and road_x), sorted.
    node_x: Vec<Real>,
    /// Node coordinates along y (area edges and road_y), sorted.
    node_y: Vec<Real>,
}

impl RoadNetwork {
    /// The graph of the roads `x = road_x[i]` and `y = road_y[j]` over the area
    /// `[0, size_x] x [0, size_y]`, in metres, from a validated city config
    /// ([`crate::CityConfig::road_network`] is the checked way in).
    pub(crate) fn from_lines(road_x: Vec<Real>, road_y: Vec<Real>, size_x: Real, size_y: Real) -> Self {
        let nodes = |roads: &[Real], size: Real| {
            let mut v = vec![0.0];
            v.extend(roads.iter().copied().filter(|&c| c > 0.0 && c < size));
            v.push(size);
            v
        };
        Self {
            graph: None,
            node_x: nodes(&road_x, size_x),
            node_y: nodes(&road_y, size_y),
            road_x,
            road_y,
            size_x,
            size_y,
        }
    }

    /// The network of a real street graph over a `size_x x size_y` area (metres).
    pub fn from_graph(graph: StreetGraph, size_x: Real, size_y: Real) -> Self {
        let none = Vec::new();
        Self {
            graph: Some(graph),
            road_x: none.clone(),
            road_y: none.clone(),
            size_x,
            size_y,
            node_x: none.clone(),
            node_y: none,
        }
    }

    /// The street graph, when this is a real district's network.
    pub fn graph(&self) -> Option<&StreetGraph> {
        self.graph.as_ref()
    }

    /// Centre lines x = c of the north-south roads, in metres.
    pub fn road_x(&self) -> &[Real] {
        &self.road_x
    }

    /// Centre lines y = c of the east-west roads, in metres.
    pub fn road_y(&self) -> &[Real] {
        &self.road_y
    }

    fn snap(roads: &[Real], v: Real) -> Option<Real> {
        roads.iter().copied().find(|&c| (c - v).abs() <= ON_ROAD_TOLERANCE_M)
    }

    /// Whether `p` lies on a road centre line inside the area.
    pub fn is_on_road(&self, p: &Point2) -> bool {
        if let Some(g) = &self.graph {
            return g.is_on_road(p);
        }
        let inside = (0.0..=self.size_x).contains(&p.x) && (0.0..=self.size_y).contains(&p.y);
        inside && (Self::snap(&self.road_x, p.x).is_some() || Self::snap(&self.road_y, p.y).is_some())
    }

    /// Puts a walker at `p` (snapped onto the centre line) with a heading drawn
    /// uniformly from those available there. `p` must be on a road.
    pub fn spawn<R: Rng + ?Sized>(&self, p: Point2, rng: &mut R) -> Result<Walker, GeomError> {
        if let Some(g) = &self.graph {
            return g.spawn(p, rng);
        }
        if !self.is_on_road(&p) {
            return Err(GeomError::OffRoad { field: "position".into(), x: p.x, y: p.y });
        }
        let mut q = p;
        if let Some(x) = Self::snap(&self.road_x, p.x) {
            q.x = x;
        }
        if let Some(y) = Self::snap(&self.road_y, p.y) {
            q.y = y;
        }
        let mut w = Walker { position: q, heading: Heading::East, edge: None };
        w.heading = self.choose(&q, None, rng);
        Ok(w)
    }

    /// The headings available at `p`, written into `out`; returns how many.
    fn options(&self, p: &Point2, out: &mut [Heading; 4]) -> usize {
        let mut n = 0;
        let on_h = self.road_y.contains(&p.y);
        let on_v = self.road_x.contains(&p.x);
        if on_h && p.x < self.size_x {
            out[n] = Heading::East;
            n += 1;
        }
        if on_h && p.x > 0.0 {
            out[n] = Heading::West;
            n += 1;
        }
        if on_v && p.y < self.size_y {
            out[n] = Heading::North;
            n += 1;
        }
        if on_v && p.y > 0.0 {
            out[n] = Heading::South;
            n += 1;
        }
        n
    }

    /// Draws a heading at `p`, avoiding the reverse of `from` unless it is the only one.
    fn choose<R: Rng + ?Sized>(&self, p: &Point2, from: Option<Heading>, rng: &mut R) -> Heading {
        let mut opts = [Heading::East; 4];
        let n = self.options(p, &mut opts);
        let mut keep = [Heading::East; 4];
        let mut m = 0;
        for &h in &opts[..n] {
            if Some(h.reverse()) != from {
                keep[m] = h;
                m += 1;
            }
        }
        if m == 0 {
            return from.map(Heading::reverse).unwrap_or(Heading::East);
        }
        keep[if m == 1 { 0 } else { rng.random_range(0..m) }]
    }

    /// The next node coordinate strictly ahead of `w` along its heading.
    fn next_node(&self, w: &Walker) -> Real {
        let (x, y) = (w.position.x, w.position.y);
        match w.heading {
            Heading::East => self.node_x[self.node_x.partition_point(|&c| c <= x).min(self.node_x.len() - 1)],
            Heading::West => self.node_x[self.node_x.partition_point(|&c| c < x).saturating_sub(1)],
            Heading::North => self.node_y[self.node_y.partition_point(|&c| c <= y).min(self.node_y.len() - 1)],
            Heading::South => self.node_y[self.node_y.partition_point(|&c| c < y).saturating_sub(1)],
        }
    }

    /// Moves `w` by `distance` metres along the roads, turning at nodes by `rng`.
    /// A non-finite or negative distance leaves the walker where it is.
    pub fn advance<R: Rng + ?Sized>(&self, w: &mut Walker, distance: Real, rng: &mut R) {
        if let Some(g) = &self.graph {
            return g.advance(w, distance, rng);
        }
        if !(distance.is_finite() && distance > 0.0) {
            return;
        }
        let mut left = distance;
        // Each pass either finishes the move or reaches a node; a node pass always
        // makes progress, and the bound guards against degenerate graphs.
        for _ in 0..10_000 {
            let target = self.next_node(w);
            let here = match w.heading {
                Heading::East | Heading::West => w.position.x,
                Heading::North | Heading::South => w.position.y,
            };
            let gap = (target - here).abs();
            if gap == 0.0 {
                w.heading = self.choose(&w.position, Some(w.heading), rng);
                continue;
            }
            let sign = match w.heading {
                Heading::East | Heading::North => 1.0,
                Heading::West | Heading::South => -1.0,
            };
            let (step, at_node) = if left < gap { (left, false) } else { (gap, true) };
            let coord = if at_node { target } else { here + sign * step };
            match w.heading {
                Heading::East | Heading::West => w.position.x = coord,
                Heading::North | Heading::South => w.position.y = coord,
            }
            left -= step;
            if at_node {
                w.heading = self.choose(&w.position, Some(w.heading), rng);
            }
            if left <= 0.0 {
                return;
            }
        }
    }
}
