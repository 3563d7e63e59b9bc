//! The city: street grid, buildings and flight box, generated from a seed or loaded.
//!
//! Implementation details (model.md, "City and blockage"):
//! 1. The area is `[0, size_x_m] x [0, size_y_m]`; roads of width `road_width_m` run
//!    the full length of the area along the centre lines `road_x_m` (north-south
//!    roads) and `road_y_m` (east-west roads).
//! 2. The roads cut the area into blocks. Each block, shrunk by `setback_m` on every
//!    side, is split along its longer side into `buildings_per_block` equal slots,
//!    separated by `setback_m`.
//! 3. Each slot holds one building: its side on each axis is a uniform fraction in
//!    `[min_fill, 1]` of the slot side, at a uniform offset inside the slot; its
//!    height is uniform in `[height_min_m, height_max_m]`.
//! 4. All draws come from `ChaCha8Rng::seed_from_u64(seed)`, in block order (x
//!    outer, y inner), then slot order; the city depends on nothing else.
//!
//! The defaults give the paper's city: 5 x 5 roads, 6 x 6 blocks, 72 buildings.

use crate::building::Building;
use crate::error::{GeomError, non_negative, positive};
use crate::los::LineOfSight;
use crate::math::Point2;
use crate::math::{Point3, Real};
use crate::osm::{District, OsmConfig};
use crate::prism::Prism;
use crate::roads::RoadNetwork;
use crate::streets::StreetGraph;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The largest city side or flight ceiling, in metres (1000 km).
pub const MAX_EXTENT_M: Real = 1e6;
/// The most roads along one axis.
pub const MAX_ROADS: usize = 256;
/// The most buildings a city holds (drawn or loaded).
pub const MAX_BUILDINGS: usize = 100_000;

/// Parameters of a city: the area, the flight box, the street grid and how the
/// buildings are drawn. Defaults follow model.md.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CityConfig {
    /// Extent of the area along x, in metres (default 620).
    pub size_x_m: Real,
    /// Extent of the area along y, in metres (default 620).
    pub size_y_m: Real,
    /// Lowest UAV altitude of the flight box Z_min, in metres (default 80).
    pub z_min_m: Real,
    /// Highest UAV altitude of the flight box Z_max, in metres (default 120).
    pub z_max_m: Real,
    /// Centre lines x = c of the north-south roads, in metres, strictly increasing
    /// (default 105, 205, 305, 405, 505).
    pub road_x_m: Vec<Real>,
    /// Centre lines y = c of the east-west roads, in metres, strictly increasing
    /// (default 105, 205, 305, 405, 505).
    pub road_y_m: Vec<Real>,
    /// Width of every road, in metres (default 10).
    pub road_width_m: Real,
    /// Clearance between a building and the road edge or its neighbour, in metres
    /// (default 2).
    pub setback_m: Real,
    /// Buildings per block (default 2, so 72 in the default 6 x 6 blocks). 0 gives an
    /// open city with no buildings, where every link has line of sight (a diagnostic).
    pub buildings_per_block: usize,
    /// Smallest fraction of its slot side a building covers, in (0, 1] (default 0.5).
    pub min_fill: Real,
    /// Lowest roof height, in metres (default 20).
    pub height_min_m: Real,
    /// Highest roof height, in metres (default 70).
    pub height_max_m: Real,
    /// Seed of the city's own RNG (default 0).
    pub seed: u64,
    /// Where the city comes from: `"generated"` (the default: the street grid and
    /// drawn boxes above) or `"osm"` (a real district, `[city.osm]`; the area's size
    /// is then the district's box, and the grid fields are unused).
    #[serde(skip_serializing_if = "CitySource::is_generated")]
    pub source: CitySource,
    /// The district, when `source = "osm"`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub osm: Option<OsmConfig>,
}

/// Where a city comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CitySource {
    /// The street grid, with buildings drawn from the seed (or loaded boxes).
    #[default]
    Generated,
    /// A real district from OpenStreetMap or GeoJSON ([`crate::osm`]).
    Osm,
}

impl CitySource {
    /// Whether this is the default, generated city.
    pub fn is_generated(&self) -> bool {
        *self == CitySource::Generated
    }
}

impl Default for CityConfig {
    fn default() -> Self {
        let roads = vec![105.0, 205.0, 305.0, 405.0, 505.0];
        Self {
            size_x_m: 620.0,
            size_y_m: 620.0,
            z_min_m: 80.0,
            z_max_m: 120.0,
            road_x_m: roads.clone(),
            road_y_m: roads,
            road_width_m: 10.0,
            setback_m: 2.0,
            buildings_per_block: 2,
            min_fill: 0.5,
            height_min_m: 20.0,
            height_max_m: 70.0,
            seed: 0,
            source: CitySource::Generated,
            osm: None,
        }
    }
}

/// [`GeomError::BoundsOrder`] naming both fields when the lower bound exceeds the upper.
fn ordered((min_field, min): (&'static str, Real), (max_field, max): (&'static str, Real)) -> Result<(), GeomError> {
    if min > max { Err(GeomError::BoundsOrder { min_field, min, max_field, max }) } else { Ok(()) }
}

impl CityConfig {
    /// A `k x k` tiling of the default city (same block pattern, `k` times wider and
    /// taller), with `72 k^2` buildings. Used by the scaling benches.
    pub fn tiled(k: usize) -> Self {
        let base = Self::default();
        let pitch = 100.0;
        let n = 6 * k.max(1);
        let roads: Vec<Real> = (1..n).map(|i| 5.0 + pitch * i as Real).collect();
        Self {
            size_x_m: pitch * n as Real + 20.0,
            size_y_m: pitch * n as Real + 20.0,
            road_x_m: roads.clone(),
            road_y_m: roads,
            ..base
        }
    }

    /// The street graph of this config's roads, once the config validates.
    pub fn road_network(&self) -> Result<RoadNetwork, GeomError> {
        self.validate()?;
        Ok(RoadNetwork::from_lines(self.road_x_m.clone(), self.road_y_m.clone(), self.size_x_m, self.size_y_m))
    }

    /// Checks every field; returns the first problem found.
    pub fn validate(&self) -> Result<(), GeomError> {
        match (self.source, &self.osm) {
            (CitySource::Osm, None) => {
                return Err(GeomError::File("`source = \"osm\"` needs a `[city.osm]` table (file and box)".into()));
            }
            (CitySource::Generated, Some(_)) => {
                return Err(GeomError::File("`[city.osm]` is given but `source` is not \"osm\"".into()));
            }
            (CitySource::Osm, Some(o)) => {
                non_negative("z_min_m", self.z_min_m)?;
                positive("z_max_m", self.z_max_m)?;
                ordered(("z_min_m", self.z_min_m), ("z_max_m", self.z_max_m))?;
                let (_, r) = o.frame()?;
                // The area is the district's box: the config states it, so that every
                // check of a position against the area uses the same numbers.
                for (field, v, want) in
                    [("size_x_m", self.size_x_m, r[2] - r[0]), ("size_y_m", self.size_y_m, r[3] - r[1])]
                {
                    if (v - want).abs().is_nan() || (v - want).abs() > 1e-3 {
                        return Err(GeomError::InvalidValue {
                            field: format!("{field} (the district box's side is {want:?} m)"),
                            value: v,
                            allowed: "the district box's side, to 1 mm (source = \"osm\")",
                        });
                    }
                }
                return Ok(());
            }
            (CitySource::Generated, None) => {}
        }
        positive("size_x_m", self.size_x_m)?;
        positive("size_y_m", self.size_y_m)?;
        for (field, v) in [("size_x_m", self.size_x_m), ("size_y_m", self.size_y_m), ("z_max_m", self.z_max_m)] {
            if v > MAX_EXTENT_M {
                return Err(GeomError::InvalidValue { field: field.into(), value: v, allowed: "at most 1e6 m" });
            }
        }
        for (field, n) in [("road_x_m", self.road_x_m.len()), ("road_y_m", self.road_y_m.len())] {
            if n > MAX_ROADS {
                return Err(GeomError::InvalidValue {
                    field: field.into(),
                    value: n as Real,
                    allowed: "at most 256 roads",
                });
            }
        }
        let blocks = (self.road_x_m.len() + 1) * (self.road_y_m.len() + 1);
        if self.buildings_per_block.checked_mul(blocks).is_none_or(|n| n > MAX_BUILDINGS) {
            return Err(GeomError::InvalidValue {
                field: "buildings_per_block".into(),
                value: self.buildings_per_block as Real,
                allowed: "at most 100000 buildings in all (buildings_per_block x blocks)",
            });
        }
        non_negative("z_min_m", self.z_min_m)?;
        positive("z_max_m", self.z_max_m)?;
        ordered(("z_min_m", self.z_min_m), ("z_max_m", self.z_max_m))?;
        positive("road_width_m", self.road_width_m)?;
        non_negative("setback_m", self.setback_m)?;
        non_negative("height_min_m", self.height_min_m)?;
        positive("height_max_m", self.height_max_m)?;
        ordered(("height_min_m", self.height_min_m), ("height_max_m", self.height_max_m))?;
        if !(self.min_fill.is_finite() && self.min_fill > 0.0 && self.min_fill <= 1.0) {
            return Err(GeomError::InvalidValue {
                field: "min_fill".into(),
                value: self.min_fill,
                allowed: "in (0, 1]",
            });
        }
        check_roads("road_x_m", &self.road_x_m, self.size_x_m, self.road_width_m)?;
        check_roads("road_y_m", &self.road_y_m, self.size_y_m, self.road_width_m)?;
        Ok(())
    }

    /// The blocks between roads as `(x0, x1, y0, y1)` in metres, x outer, y inner.
    fn blocks(&self) -> Vec<(Real, Real, Real, Real)> {
        let edges = |roads: &[Real], size: Real| {
            let h = self.road_width_m / 2.0;
            let mut v = Vec::with_capacity(roads.len() + 1);
            let mut lo = 0.0;
            for &c in roads {
                v.push((lo, c - h));
                lo = c + h;
            }
            v.push((lo, size));
            v.retain(|(a, b)| b > a);
            v
        };
        let xs = edges(&self.road_x_m, self.size_x_m);
        let ys = edges(&self.road_y_m, self.size_y_m);
        let mut out = Vec::with_capacity(xs.len() * ys.len());
        for &(x0, x1) in &xs {
            for &(y0, y1) in &ys {
                out.push((x0, x1, y0, y1));
            }
        }
        out
    }
}

fn check_roads(field: &'static str, roads: &[Real], size: Real, width: Real) -> Result<(), GeomError> {
    if roads.is_empty() {
        return Err(GeomError::EmptyGrid { field });
    }
    let mut prev = Real::NEG_INFINITY;
    for (index, &c) in roads.iter().enumerate() {
        if !c.is_finite() || c - width / 2.0 < 0.0 || c + width / 2.0 > size {
            return Err(GeomError::BadRoad {
                field,
                index,
                value: c,
                allowed: "finite, with the whole road width inside the area",
            });
        }
        if c - prev < width {
            return Err(GeomError::BadRoad {
                field,
                index,
                value: c,
                allowed: "at least one road width apart from the previous road",
            });
        }
        prev = c;
    }
    Ok(())
}

/// The buildings file format: `{"buildings": [{"min": [x, y, z], "max": [x, y, z]}, ...]}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BuildingsFile {
    /// The buildings, in metres.
    pub buildings: Vec<Building>,
}

/// A city: its config (area, flight box, roads), its buildings, the line-of-sight
/// index over them and the road network users walk on.
///
/// ```
/// use airis_geom::{City, CityConfig, Point3};
/// let city = City::generate(&CityConfig::default()).unwrap();
/// assert_eq!(city.buildings().len(), 72);
/// // High above every roof, nothing blocks.
/// let a = Point3::new(0.0, 0.0, 100.0);
/// let b = Point3::new(620.0, 620.0, 100.0);
/// assert!(!city.los().is_blocked(&a, &b));
/// ```
#[derive(Debug, Clone)]
pub struct City {
    config: CityConfig,
    los: LineOfSight,
    roads: RoadNetwork,
}

impl City {
    /// Draws the buildings from `config.seed` (see the module docs) and indexes them;
    /// `height_max_m` may not exceed the flight ceiling `z_max_m`. With `source =
    /// "osm"`, loads the district instead ([`City::from_district`]).
    pub fn generate(config: &CityConfig) -> Result<Self, GeomError> {
        config.validate()?;
        if let (CitySource::Osm, Some(o)) = (config.source, &config.osm) {
            return Self::from_district(config, &District::load(o)?);
        }
        if config.buildings_per_block == 0 {
            return Self::from_buildings(config, Vec::new());
        }
        ordered(("height_max_m", config.height_max_m), ("z_max_m", config.z_max_m))?;
        let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
        let s = config.setback_m;
        let k = config.buildings_per_block;
        let blocks = config.blocks();
        let mut buildings = Vec::with_capacity(blocks.len() * k);
        for (x0, x1, y0, y1) in blocks {
            let (x0, x1, y0, y1) = (x0 + s, x1 - s, y0 + s, y1 - s);
            let along_x = x1 - x0 >= y1 - y0;
            let long = if along_x { x1 - x0 } else { y1 - y0 };
            let slot = (long - s * (k as Real - 1.0)) / k as Real;
            let short = if along_x { y1 - y0 } else { x1 - x0 };
            if slot <= 0.0 || short <= 0.0 {
                return Err(GeomError::BlockTooSmall { size_m: long.min(short + 2.0 * s), setback_m: s, per_block: k });
            }
            for j in 0..k {
                let lo_long = (if along_x { x0 } else { y0 }) + j as Real * (slot + s);
                let lo_short = if along_x { y0 } else { x0 };
                let (a0, a1) = draw_span(&mut rng, lo_long, slot, config.min_fill);
                let (b0, b1) = draw_span(&mut rng, lo_short, short, config.min_fill);
                let h = if config.height_max_m > config.height_min_m {
                    rng.random_range(config.height_min_m..=config.height_max_m)
                } else {
                    config.height_min_m
                };
                let (bx0, bx1, by0, by1) = if along_x { (a0, a1, b0, b1) } else { (b0, b1, a0, a1) };
                buildings.push(Building { min: Point3::new(bx0, by0, 0.0), max: Point3::new(bx1, by1, h) });
            }
        }
        Self::from_buildings(config, buildings)
    }

    /// Builds a city from explicit buildings. The buildings must be valid boxes,
    /// inside the area, below the flight ceiling `z_max_m` and clear of every road
    /// strip; `config`'s generation fields
    /// (`seed`, heights, fill) are ignored.
    pub fn from_buildings(config: &CityConfig, buildings: Vec<Building>) -> Result<Self, GeomError> {
        config.validate()?;
        if buildings.len() > MAX_BUILDINGS {
            return Err(GeomError::File(format!("{} buildings: at most {MAX_BUILDINGS}", buildings.len())));
        }
        let h = config.road_width_m / 2.0;
        for (index, b) in buildings.iter().enumerate() {
            b.check(index)?;
            if b.min.x < 0.0 || b.min.y < 0.0 || b.max.x > config.size_x_m || b.max.y > config.size_y_m || b.min.z < 0.0
            {
                return Err(GeomError::BadBuilding {
                    index,
                    reason: "the building leaves the area (or goes below ground)".into(),
                });
            }
            if b.max.z > config.z_max_m {
                return Err(GeomError::BadBuilding {
                    index,
                    reason: format!(
                        "its roof at {} m is above the flight ceiling `z_max_m` = {} m",
                        b.max.z, config.z_max_m
                    ),
                });
            }
            for &c in &config.road_x_m {
                if b.max.x > c - h && b.min.x < c + h {
                    return Err(GeomError::BuildingOnRoad {
                        index,
                        axis: "x",
                        centre_m: c,
                        width_m: config.road_width_m,
                    });
                }
            }
            for &c in &config.road_y_m {
                if b.max.y > c - h && b.min.y < c + h {
                    return Err(GeomError::BuildingOnRoad {
                        index,
                        axis: "y",
                        centre_m: c,
                        width_m: config.road_width_m,
                    });
                }
            }
        }
        let los = LineOfSight::new(buildings);
        let roads = config.road_network()?;
        Ok(Self { config: config.clone(), los, roads })
    }

    /// A real district's city: its prisms, its street graph (the walkable streets
    /// clear of the buildings, [`StreetGraph::from_polylines`]) and the area of its
    /// box. Every roof must lie below the flight floor `z_min_m`, so that the UAV
    /// flies over the city ([`District::flight_band_m`] gives the floor the roofs ask
    /// for).
    pub fn from_district(config: &CityConfig, d: &District) -> Result<Self, GeomError> {
        if let Some((k, p)) = d.prisms.iter().enumerate().max_by(|a, b| a.1.roof_m().total_cmp(&b.1.roof_m()))
            && p.roof_m() >= config.z_min_m
        {
            return Err(GeomError::BadBuilding {
                index: k,
                reason: format!(
                    "{}: its roof at {} m is not below the flight floor `z_min_m` = {} m",
                    d.ids[k],
                    p.roof_m(),
                    config.z_min_m
                ),
            });
        }
        if d.prisms.len() > MAX_BUILDINGS {
            return Err(GeomError::File(format!("{} buildings: at most {MAX_BUILDINGS}", d.prisms.len())));
        }
        let los = LineOfSight::with_prisms(Vec::new(), d.prisms.clone());
        // A ground point lies in a footprint exactly when a vertical segment through it,
        // from below the ground to above every roof, meets a prism: the grid answers.
        let top = los.prisms().iter().map(Prism::roof_m).fold(0.0, Real::max) + 1.0;
        let inside = |q: &Point2| los.is_blocked(&Point3::new(q.x, q.y, -1.0), &Point3::new(q.x, q.y, top));
        let lines: Vec<Vec<Point2>> = d.streets.iter().map(|(_, l)| l.clone()).collect();
        let graph = StreetGraph::from_polylines(&lines, inside).map_err(|_| crate::osm::OsmError::NoStreets)?;
        let mut config = config.clone();
        (config.size_x_m, config.size_y_m) = (d.size_m[0], d.size_m[1]);
        let roads = RoadNetwork::from_graph(graph, d.size_m[0], d.size_m[1]);
        Ok(Self { config, los, roads })
    }

    /// The prisms of a real district (empty for a generated city).
    pub fn prisms(&self) -> &[Prism] {
        self.los.prisms()
    }

    /// Parses a buildings JSON document (see [`BuildingsFile`]) and builds the city.
    /// A parse error names the building and field (`buildings[3]: invalid length 2,
    /// expected 3 ...`).
    pub fn from_json_str(config: &CityConfig, json: &str) -> Result<Self, GeomError> {
        let v: serde_json::Value =
            serde_json::from_str(json).map_err(|e| GeomError::File(format!("not valid JSON: {e}")))?;
        let obj = v.as_object().ok_or_else(|| GeomError::File("expected an object {\"buildings\": [...]}".into()))?;
        if let Some(k) = obj.keys().find(|k| *k != "buildings") {
            return Err(GeomError::File(format!("unknown field `{k}`: expected only `buildings`")));
        }
        let list = obj
            .get("buildings")
            .and_then(|b| b.as_array())
            .ok_or_else(|| GeomError::File("`buildings`: missing, or not an array of {min, max}".into()))?;
        let buildings = list
            .iter()
            .enumerate()
            .map(|(i, b)| {
                serde_json::from_value::<Building>(b.clone())
                    .map_err(|e| GeomError::File(format!("buildings[{i}]: {e}")))
            })
            .collect::<Result<Vec<_>, _>>()?;
        Self::from_buildings(config, buildings)
    }

    /// Reads a buildings JSON file (see [`BuildingsFile`]) and builds the city.
    pub fn from_json_file(config: &CityConfig, path: impl AsRef<Path>) -> Result<Self, GeomError> {
        let path = path.as_ref();
        let shown = airis_validate::clip(&path.display().to_string());
        let text = airis_validate::read_input_file(path).map_err(|e| GeomError::File(format!("{shown}: {e}")))?;
        // A parse error names the file as well as the fault.
        Self::from_json_str(config, &text).map_err(|e| match e {
            GeomError::File(reason) => GeomError::File(format!("{shown}: {reason}")),
            other => other,
        })
    }

    /// The buildings as a JSON document that [`City::from_json_str`] reads back.
    pub fn to_json(&self) -> String {
        let file = BuildingsFile { buildings: self.buildings().to_vec() };
        serde_json::to_string_pretty(&file).unwrap_or_default()
    }

    /// The config this city was built from.
    pub fn config(&self) -> &CityConfig {
        &self.config
    }

    /// The buildings.
    pub fn buildings(&self) -> &[Building] {
        self.los.buildings()
    }

    /// The line-of-sight index over the buildings.
    pub fn los(&self) -> &LineOfSight {
        &self.los
    }

    /// The road network users walk on.
    pub fn roads(&self) -> &RoadNetwork {
        &self.roads
    }

    /// Whether `p` lies inside the flight box (x, y in the area, z in [Z_min, Z_max]).
    pub fn in_flight_box(&self, p: &Point3) -> bool {
        let c = &self.config;
        (0.0..=c.size_x_m).contains(&p.x) && (0.0..=c.size_y_m).contains(&p.y) && (c.z_min_m..=c.z_max_m).contains(&p.z)
    }

    /// The flight box as `(min, max)` corners, in metres.
    pub fn flight_box(&self) -> (Point3, Point3) {
        let c = &self.config;
        (Point3::new(0.0, 0.0, c.z_min_m), Point3::new(c.size_x_m, c.size_y_m, c.z_max_m))
    }
}

fn draw_span(rng: &mut ChaCha8Rng, lo: Real, len: Real, min_fill: Real) -> (Real, Real) {
    let frac = if min_fill < 1.0 { rng.random_range(min_fill..=1.0) } else { 1.0 };
    let w = frac * len;
    let off = if len > w { rng.random_range(0.0..=(len - w)) } else { 0.0 };
    (lo + off, lo + off + w)
}
