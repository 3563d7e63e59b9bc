//! A street graph from real streets (OpenStreetMap's walkable ways), and users
//! walking on it.
//!
//! Implementation details (docs/model.md 1.5):
//! 1. Every position of every street polyline is a node; two polylines meet where
//!    they share a position exactly (OpenStreetMap ways share their junction nodes,
//!    GeoJSON lines their coordinates). Consecutive positions make an edge.
//! 2. A node inside a building's footprint, and an edge whose midpoint is, are
//!    dropped (passages through buildings, footways in courtyards), so that no user
//!    walks inside a building. Only the largest connected component is kept.
//! 3. A walker walks an edge toward its far node at constant speed. At a node it
//!    goes on along one of the node's other edges, drawn uniformly from its RNG when
//!    there is more than one (a junction), with no draw at a bend; it turns back only
//!    at a dead end. This is the grid's mobility model on an irregular graph.
//! 4. Positions on nodes are the nodes' coordinates exactly; between nodes they are
//!    interpolated on the edge, so a walker never leaves the streets.

use crate::error::GeomError;
use crate::math::{Point2, Real};
use crate::roads::{Heading, ON_ROAD_TOLERANCE_M, Walker};
use rand::{Rng, RngExt};
use std::collections::HashMap;

/// A street graph: nodes (metres, city frame) and their neighbours.
#[derive(Debug, Clone, PartialEq)]
pub struct StreetGraph {
    nodes: Vec<Point2>,
    /// CSR offsets: node `k`'s neighbours are `adj[start[k]..start[k + 1]]`.
    start: Vec<u32>,
    adj: Vec<u32>,
}

/// The distance from `p` to the segment `a b`, and the nearest point on it.
fn to_segment(p: &Point2, a: &Point2, b: &Point2) -> (Real, Point2) {
    let d = b - a;
    let len2 = d.norm_squared();
    let t = if len2 > 0.0 { ((p - a).dot(&d) / len2).clamp(0.0, 1.0) } else { 0.0 };
    let q = a + d * t;
    ((p - q).norm(), q)
}

impl StreetGraph {
    /// The graph of `lines` (polylines in metres), less the nodes and edges for
    /// which `inside_building` holds, reduced to its largest connected component.
    pub fn from_polylines(lines: &[Vec<Point2>], inside_building: impl Fn(&Point2) -> bool) -> Result<Self, GeomError> {
        let key = |p: &Point2| (p.x.to_bits(), p.y.to_bits());
        let mut index: HashMap<(u64, u64), u32> = HashMap::new();
        let mut nodes: Vec<Point2> = Vec::new();
        let mut keep: Vec<bool> = Vec::new();
        let mut edges: Vec<(u32, u32)> = Vec::new();
        for line in lines {
            let mut prev: Option<u32> = None;
            for p in line {
                if !(p.x.is_finite() && p.y.is_finite()) {
                    prev = None;
                    continue;
                }
                let k = *index.entry(key(p)).or_insert_with(|| {
                    nodes.push(*p);
                    keep.push(!inside_building(p));
                    (nodes.len() - 1) as u32
                });
                if let Some(j) = prev
                    && j != k
                {
                    let mid = Point2::from((nodes[j as usize].coords + nodes[k as usize].coords) * 0.5);
                    if keep[j as usize] && keep[k as usize] && !inside_building(&mid) {
                        edges.push((j.min(k), j.max(k)));
                    }
                }
                prev = Some(k);
            }
        }
        edges.sort_unstable();
        edges.dedup();
        // The largest connected component, by breadth-first search.
        let n = nodes.len();
        let mut nb: Vec<Vec<u32>> = vec![Vec::new(); n];
        for &(a, b) in &edges {
            nb[a as usize].push(b);
            nb[b as usize].push(a);
        }
        let mut comp = vec![u32::MAX; n];
        let mut best = (0usize, 0u32);
        for s in 0..n {
            if comp[s] != u32::MAX || nb[s].is_empty() {
                continue;
            }
            let id = s as u32;
            let mut queue = vec![s as u32];
            comp[s] = id;
            let mut size = 0;
            while let Some(u) = queue.pop() {
                size += 1;
                for &v in &nb[u as usize] {
                    if comp[v as usize] == u32::MAX {
                        comp[v as usize] = id;
                        queue.push(v);
                    }
                }
            }
            if size > best.0 {
                best = (size, id);
            }
        }
        if best.0 < 2 {
            return Err(GeomError::File(
                "no walkable street inside the district (after dropping those inside buildings)".into(),
            ));
        }
        let mut renum = vec![u32::MAX; n];
        let mut kept = Vec::new();
        for k in 0..n {
            if comp[k] == best.1 {
                renum[k] = kept.len() as u32;
                kept.push(nodes[k]);
            }
        }
        let mut start = vec![0u32; kept.len() + 1];
        let mut adj = Vec::new();
        for k in 0..n {
            if comp[k] == best.1 {
                let mut v: Vec<u32> = nb[k].iter().map(|&j| renum[j as usize]).collect();
                v.sort_unstable();
                adj.extend(v);
                start[renum[k] as usize + 1] = adj.len() as u32;
            }
        }
        Ok(Self { nodes: kept, start, adj })
    }

    /// The nodes, in metres.
    pub fn nodes(&self) -> &[Point2] {
        &self.nodes
    }

    /// The neighbours of node `k`.
    pub fn neighbours(&self, k: usize) -> &[u32] {
        &self.adj[self.start[k] as usize..self.start[k + 1] as usize]
    }

    /// The edges `(a, b)`, `a < b`.
    pub fn edges(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        (0..self.nodes.len())
            .flat_map(move |a| self.neighbours(a).iter().map(move |&b| (a, b as usize)).filter(|(a, b)| a < b))
    }

    /// The total length of the streets, in metres.
    pub fn length_m(&self) -> Real {
        self.edges().map(|(a, b)| (self.nodes[b] - self.nodes[a]).norm()).sum()
    }

    /// The junction (a node with three or more neighbours) nearest to `p`.
    pub fn junction_near(&self, p: &Point2) -> Option<Point2> {
        (0..self.nodes.len())
            .filter(|&k| self.neighbours(k).len() >= 3)
            .min_by(|&a, &b| (self.nodes[a] - p).norm().total_cmp(&(self.nodes[b] - p).norm()))
            .map(|k| self.nodes[k])
    }

    /// The edge `(a, b)` holding `p` (within [`ON_ROAD_TOLERANCE_M`]), the lowest-numbered one.
    fn locate(&self, p: &Point2) -> Option<(usize, usize)> {
        self.edges().find(|&(a, b)| to_segment(p, &self.nodes[a], &self.nodes[b]).0 <= ON_ROAD_TOLERANCE_M)
    }

    /// Whether `p` lies on a street.
    pub fn is_on_road(&self, p: &Point2) -> bool {
        self.locate(p).is_some()
    }

    /// Puts a walker at `p` (a position on a street) walking toward one end of its
    /// edge, drawn uniformly; at a node, along one of its edges, drawn uniformly.
    pub fn spawn<R: Rng + ?Sized>(&self, p: Point2, rng: &mut R) -> Result<Walker, GeomError> {
        let (a, b) = self.locate(&p).ok_or_else(|| GeomError::OffRoad { field: "position".into(), x: p.x, y: p.y })?;
        let at = |k: usize| (self.nodes[k] - p).norm() <= ON_ROAD_TOLERANCE_M;
        let (from, to, position) = if at(a) || at(b) {
            let k = if at(a) { a } else { b };
            let nb = self.neighbours(k);
            (k, nb[rng.random_range(0..nb.len())] as usize, self.nodes[k])
        } else {
            let q = to_segment(&p, &self.nodes[a], &self.nodes[b]).1;
            if rng.random_range(0..2) == 0 { (a, b, q) } else { (b, a, q) }
        };
        Ok(Walker { position, heading: Heading::East, edge: Some([from as u32, to as u32]) })
    }

    /// Moves `w` by `distance` metres along the streets, choosing at junctions by
    /// `rng`. A non-finite or negative distance, or a walker not on this graph,
    /// leaves it where it is.
    pub fn advance<R: Rng + ?Sized>(&self, w: &mut Walker, distance: Real, rng: &mut R) {
        let Some([mut from, mut to]) = w.edge else { return };
        if !(distance.is_finite() && distance > 0.0) || to as usize >= self.nodes.len() {
            return;
        }
        let mut left = distance;
        for _ in 0..100_000 {
            let target = self.nodes[to as usize];
            let gap = (target - w.position).norm();
            if left < gap {
                w.position += (target - w.position) * (left / gap);
                break;
            }
            w.position = target;
            left -= gap;
            let nb = self.neighbours(to as usize);
            let others = nb.iter().filter(|&&k| k != from).count();
            let next = match others {
                0 => from,
                1 => *nb.iter().find(|&&k| k != from).unwrap_or(&from),
                m => {
                    let pick = rng.random_range(0..m);
                    *nb.iter().filter(|&&k| k != from).nth(pick).unwrap_or(&from)
                }
            };
            (from, to) = (to, next);
            if left <= 0.0 {
                break;
            }
        }
        w.edge = Some([from, to]);
    }
}
