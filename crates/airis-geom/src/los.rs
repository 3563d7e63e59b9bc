//! Exact segment-versus-building line of sight, accelerated by a uniform 2-D grid.
//!
//! Implementation details:
//! 1. A link is blocked when the **open** segment between its end points meets a
//!    **closed** building (model.md 1.2): a box, or a prism over a polygon footprint
//!    ([`crate::prism`], model.md 1.4). Walls, roofs and edges all block, and an end
//!    point that merely touches a wall is not enough on its own only if the segment
//!    leaves at once — the slab test (or the prism test) decides.
//! 2. Buildings are binned into a uniform grid over their ground footprint, with a
//!    cell side of `sqrt(area / n)` (about one building per cell). A building is
//!    inserted into every cell its bounding box, grown by 1 micrometre, overlaps, so
//!    that rounding in the traversal cannot skip it. Boxes come first in the index,
//!    then prisms: building `k` is box `k` for `k < boxes`, prism `k - boxes` after.
//! 3. A query clips the segment to the grid, then walks the cells it crosses in
//!    order (Amanatides and Woo 1987). A cell whose tallest roof lies below the
//!    segment's lowest point over that cell is skipped without testing its boxes.
//! 4. Each candidate box gets an exact slab test. The cost grows with the number
//!    of cells crossed, not with the number of buildings.
//! 5. [`LineOfSight::is_blocked`] orders its end points canonically before the
//!    walk, so it is exactly symmetric, bit for bit.

use crate::building::Building;
use crate::math::{Point3, Real};
use crate::prism::Prism;

/// Where a segment first meets a building.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    /// Index of the building: `k < buildings().len()` is box `k` of
    /// [`LineOfSight::buildings`], a larger `k` is prism `k - buildings().len()` of
    /// [`LineOfSight::prisms`].
    pub building: usize,
    /// Segment parameter of the first contact, in [0, 1) (0 = the start point).
    pub t: Real,
    /// The contact point, in metres.
    pub point: Point3,
}

/// The line-of-sight index: the buildings and a uniform grid over them.
///
/// ```
/// use airis_geom::{Building, LineOfSight, Point3};
/// let b = Building::new(Point3::new(10.0, -5.0, 0.0), Point3::new(20.0, 5.0, 30.0)).unwrap();
/// let los = LineOfSight::new(vec![b]);
/// let user = Point3::new(0.0, 0.0, 0.0);
/// let uav = Point3::new(40.0, 0.0, 20.0);
/// let hit = los.first_hit(&user, &uav).unwrap();
/// assert_eq!(hit.building, 0);
/// assert_eq!(hit.t, 0.25);
/// assert!(!los.is_blocked(&Point3::new(0.0, 0.0, 40.0), &uav.map(|c| c + 20.0)));
/// ```
#[derive(Debug, Clone)]
pub struct LineOfSight {
    buildings: Vec<Building>,
    prisms: Vec<Prism>,
    origin: [Real; 2],
    cell: Real,
    inv_cell: Real,
    nx: usize,
    ny: usize,
    /// CSR offsets: the buildings of cell `c` are `items[start[c]..start[c + 1]]`.
    start: Vec<u32>,
    items: Vec<u32>,
    /// Tallest roof per cell, in metres (`-inf` for an empty cell).
    top: Vec<Real>,
    max_height: Real,
}

const INSERT_MARGIN: Real = 1e-6;

/// The most (cell, building) entries plus cells the grid index may hold (16 Mi,
/// 64 MiB of `u32`): overlapping buildings make the grid coarser, never larger.
pub const MAX_INDEX_ENTRIES: u64 = 1 << 24;

/// A uniform grid over the buildings' ground footprint: its corner, size in cells
/// and inverse cell side.
#[derive(Debug, Clone, Copy)]
struct Grid {
    x0: Real,
    y0: Real,
    nx: usize,
    ny: usize,
    inv_cell: Real,
}

impl Grid {
    /// The grid of `cell`-metre cells over a `w x h` rectangle from `(x0, y0)`.
    fn new(x0: Real, y0: Real, w: Real, h: Real, cell: Real) -> Self {
        let nx = ((w / cell).ceil() as usize).max(1);
        let ny = ((h / cell).ceil() as usize).max(1);
        Self { x0, y0, nx, ny, inv_cell: 1.0 / cell }
    }

    /// The cells `(i0, i1, j0, j1)`, inclusive, that `b`'s footprint (widened by
    /// [`INSERT_MARGIN`]) covers.
    fn span(&self, b: &Building) -> (usize, usize, usize, usize) {
        let clampi = |v: Real, n: usize| (v.floor().max(0.0) as usize).min(n - 1);
        (
            clampi((b.min.x - INSERT_MARGIN - self.x0) * self.inv_cell, self.nx),
            clampi((b.max.x + INSERT_MARGIN - self.x0) * self.inv_cell, self.nx),
            clampi((b.min.y - INSERT_MARGIN - self.y0) * self.inv_cell, self.ny),
            clampi((b.max.y + INSERT_MARGIN - self.y0) * self.inv_cell, self.ny),
        )
    }

    /// The (cell, building) entries and cells the index of `buildings` would hold.
    fn entries(&self, buildings: &[Building]) -> u64 {
        let covered: u64 = buildings
            .iter()
            .map(|b| {
                let (i0, i1, j0, j1) = self.span(b);
                (i1 - i0 + 1) as u64 * (j1 - j0 + 1) as u64
            })
            .sum();
        covered + (self.nx * self.ny) as u64
    }

    /// The CSR index of `buildings`: offsets per cell, building indices, and the
    /// tallest roof per cell.
    fn index(&self, buildings: &[Building]) -> (Vec<u32>, Vec<u32>, Vec<Real>) {
        let cells = self.nx * self.ny;
        let mut count = vec![0u32; cells];
        let mut top = vec![Real::NEG_INFINITY; cells];
        self.visit(buildings, |c, _, b| {
            count[c] += 1;
            top[c] = top[c].max(b.max.z);
        });
        let mut start = vec![0u32; cells + 1];
        for c in 0..cells {
            start[c + 1] = start[c] + count[c];
        }
        let mut fill = start.clone();
        let mut items = vec![0u32; start[cells] as usize];
        self.visit(buildings, |c, k, _| {
            items[fill[c] as usize] = k as u32;
            fill[c] += 1;
        });
        (start, items, top)
    }

    /// Calls `f(cell, k, building)` for every cell each building `k` covers, building
    /// by building, `i` then `j`.
    fn visit(&self, buildings: &[Building], mut f: impl FnMut(usize, usize, &Building)) {
        for (k, b) in buildings.iter().enumerate() {
            let (i0, i1, j0, j1) = self.span(b);
            for i in i0..=i1 {
                for j in j0..=j1 {
                    f(j * self.nx + i, k, b);
                }
            }
        }
    }
}

/// The buildings' ground bounds `[x0, y0, x1, y1]` and tallest roof, in metres.
fn footprint(buildings: &[Building]) -> ([Real; 4], Real) {
    let mut r = [Real::INFINITY, Real::INFINITY, Real::NEG_INFINITY, Real::NEG_INFINITY];
    let mut max_height = Real::NEG_INFINITY;
    for b in buildings {
        r = [r[0].min(b.min.x), r[1].min(b.min.y), r[2].max(b.max.x), r[3].max(b.max.y)];
        max_height = max_height.max(b.max.z);
    }
    (r, max_height)
}

impl LineOfSight {
    /// Indexes `buildings` (which must be valid boxes; [`crate::City`] checks them).
    pub fn new(buildings: Vec<Building>) -> Self {
        Self::with_prisms(buildings, Vec::new())
    }

    /// Indexes boxes and prisms together (the boxes must be valid; a [`Prism`] is
    /// valid by construction).
    pub fn with_prisms(buildings: Vec<Building>, prisms: Vec<Prism>) -> Self {
        let bounds: Vec<Building> = buildings.iter().copied().chain(prisms.iter().map(|p| *p.bounds())).collect();
        let n = bounds.len();
        if n == 0 {
            return Self {
                buildings,
                prisms,
                origin: [0.0; 2],
                cell: 1.0,
                inv_cell: 1.0,
                nx: 0,
                ny: 0,
                start: vec![0],
                items: Vec::new(),
                top: Vec::new(),
                max_height: Real::NEG_INFINITY,
            };
        }
        let ([x0, y0, x1, y1], max_height) = footprint(&bounds);
        let (w, h) = ((x1 - x0).max(1e-3), (y1 - y0).max(1e-3));
        // About one building per cell; coarser (doubling the cell) while overlapping
        // buildings would put more than MAX_INDEX_ENTRIES entries in the index, so
        // its memory stays bounded and its u32 offsets cannot wrap. One cell over the
        // whole city holds each building once, so the loop ends.
        let mut cell = (w * h / n as Real).sqrt().max(1e-3);
        loop {
            let g = Grid::new(x0, y0, w, h, cell);
            if g.entries(&bounds) <= MAX_INDEX_ENTRIES || g.nx * g.ny == 1 {
                break;
            }
            cell *= 2.0;
        }
        let g = Grid::new(x0, y0, w, h, cell);
        let (start, items, top) = g.index(&bounds);
        Self {
            buildings,
            prisms,
            origin: [x0, y0],
            cell,
            inv_cell: g.inv_cell,
            nx: g.nx,
            ny: g.ny,
            start,
            items,
            top,
            max_height,
        }
    }

    /// The indexed boxes.
    pub fn buildings(&self) -> &[Building] {
        &self.buildings
    }

    /// The indexed prisms.
    pub fn prisms(&self) -> &[Prism] {
        &self.prisms
    }

    /// The number of buildings, boxes and prisms together.
    pub fn len(&self) -> usize {
        self.buildings.len() + self.prisms.len()
    }

    /// Whether there are no buildings at all.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Where the open segment from `a` to `b` first meets building `k` (numbered as
    /// in [`Hit::building`]), as [`Building::segment_hit`].
    #[inline]
    pub fn segment_hit(&self, k: usize, a: &Point3, b: &Point3) -> Option<Real> {
        match self.buildings.get(k) {
            Some(bd) => bd.segment_hit(a, b),
            None => self.prisms[k - self.buildings.len()].segment_hit(a, b),
        }
    }

    /// The grid's cell side, in metres, and its size in cells `(nx, ny)`.
    pub fn grid(&self) -> (Real, usize, usize) {
        (self.cell, self.nx, self.ny)
    }

    /// Whether any building blocks the open segment between `a` and `b`.
    /// Exactly symmetric: `is_blocked(a, b) == is_blocked(b, a)`.
    #[inline]
    pub fn is_blocked(&self, a: &Point3, b: &Point3) -> bool {
        let (p, q) = if (a.x, a.y, a.z) <= (b.x, b.y, b.z) { (a, b) } else { (b, a) };
        self.walk(p, q, true).is_some()
    }

    /// The first building the segment from `a` to `b` meets, seen from `a`.
    pub fn first_hit(&self, a: &Point3, b: &Point3) -> Option<Hit> {
        self.walk(a, b, false).map(|(building, t)| Hit { building, t, point: a + (b - a) * t })
    }

    /// Reference answer: tests every building, with no index. For tests and benches.
    pub fn is_blocked_brute_force(&self, a: &Point3, b: &Point3) -> bool {
        self.buildings.iter().any(|bd| bd.blocks(a, b)) || self.prisms.iter().any(|p| p.blocks(a, b))
    }

    /// Reference answer for [`LineOfSight::first_hit`], with no index.
    pub fn first_hit_brute_force(&self, a: &Point3, b: &Point3) -> Option<Hit> {
        let mut best: Option<(usize, Real)> = None;
        for k in 0..self.len() {
            if let Some(t) = self.segment_hit(k, a, b)
                && best.is_none_or(|(_, bt)| t < bt)
            {
                best = Some((k, t));
            }
        }
        best.map(|(building, t)| Hit { building, t, point: a + (b - a) * t })
    }

    /// The segment's parameter range `[ts, te]` whose ground track lies over the grid
    /// rectangle, or `None` when it misses it.
    #[inline]
    fn clip(&self, a: &Point3, b: &Point3) -> Option<(Real, Real)> {
        let d = b - a;
        let (gx0, gy0) = (self.origin[0], self.origin[1]);
        let (gx1, gy1) = (gx0 + self.cell * self.nx as Real, gy0 + self.cell * self.ny as Real);
        let (mut ts, mut te) = (0.0 as Real, 1.0 as Real);
        for (o, dd, lo, hi) in [(a.x, d.x, gx0, gx1), (a.y, d.y, gy0, gy1)] {
            if dd == 0.0 {
                if o < lo || o > hi {
                    return None;
                }
            } else {
                let (mut t0, mut t1) = ((lo - o) / dd, (hi - o) / dd);
                if t0 > t1 {
                    std::mem::swap(&mut t0, &mut t1);
                }
                ts = ts.max(t0);
                te = te.min(t1);
            }
        }
        (ts <= te).then_some((ts, te))
    }

    /// Tests the buildings of cell `c` against the segment, keeping the nearest hit in
    /// `best` (ties to the lower index); with `any`, returns the first hit at once.
    #[inline]
    fn scan(&self, c: usize, a: &Point3, b: &Point3, any: bool, best: &mut Option<(usize, Real)>) -> bool {
        for &k in &self.items[self.start[c] as usize..self.start[c + 1] as usize] {
            let k = k as usize;
            if let Some(t) = self.segment_hit(k, a, b) {
                if any {
                    *best = Some((k, t));
                    return true;
                }
                if best.is_none_or(|(bk, bt)| t < bt || (t == bt && k < bk)) {
                    *best = Some((k, t));
                }
            }
        }
        false
    }

    /// Walks the grid cells crossed by the segment. With `any`, returns at the
    /// first blocking box; otherwise returns the box with the smallest entry `t`.
    fn walk(&self, a: &Point3, b: &Point3, any: bool) -> Option<(usize, Real)> {
        if self.nx == 0 || a.z.min(b.z) > self.max_height {
            return None;
        }
        let d = b - a;
        let (ts, te) = self.clip(a, b)?;
        let (gx0, gy0) = (self.origin[0], self.origin[1]);
        let tm = 0.5 * (ts + te);
        let cell_of = |v: Real, o: Real, n: usize| (((v - o) * self.inv_cell).floor().max(0.0) as usize).min(n - 1);
        // Start in the cell of the clipped start point (midpoint guard for grazing starts).
        let ps = a + d * ts;
        let mut ix = cell_of(if ts == te { (a + d * tm).x } else { ps.x }, gx0, self.nx) as isize;
        let mut iy = cell_of(if ts == te { (a + d * tm).y } else { ps.y }, gy0, self.ny) as isize;
        let axis = |dd: Real, o: Real, g0: Real, i: isize| -> (isize, Real, Real) {
            if dd > 0.0 {
                (1, (g0 + (i + 1) as Real * self.cell - o) / dd, self.cell / dd)
            } else if dd < 0.0 {
                (-1, (g0 + i as Real * self.cell - o) / dd, -self.cell / dd)
            } else {
                (0, Real::INFINITY, Real::INFINITY)
            }
        };
        let (sx, mut tmx, dtx) = axis(d.x, a.x, gx0, ix);
        let (sy, mut tmy, dty) = axis(d.y, a.y, gy0, iy);
        let mut t_in = ts;
        let mut best: Option<(usize, Real)> = None;
        loop {
            let t_out = tmx.min(tmy).min(te);
            let c = iy as usize * self.nx + ix as usize;
            let z_lo = (a.z + d.z * t_in).min(a.z + d.z * t_out) - 1e-9;
            if z_lo <= self.top[c] && self.scan(c, a, b, any, &mut best) {
                return best;
            }
            // Everything nearer than this cell's exit has been seen.
            if best.is_some_and(|(_, bt)| bt <= t_out) || t_out >= te {
                return best;
            }
            if tmx <= tmy {
                ix += sx;
                tmx += dtx;
            } else {
                iy += sy;
                tmy += dty;
            }
            if ix < 0 || iy < 0 || ix as usize >= self.nx || iy as usize >= self.ny {
                return best;
            }
            t_in = t_out;
        }
    }
}
