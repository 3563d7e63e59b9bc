//! Real cities from OpenStreetMap: `.osm.pbf` (the `osmpbf` crate) or GeoJSON
//! (georust's `geojson`) footprints, projected onto a local tangent plane, clipped to
//! a box, as prisms ([`crate::Prism`]) and walkable streets.
//!
//! Implementation details (docs/model.md 1.5):
//! 1. The file is read into raw buildings and streets ([`RawFile`]): `.osm.pbf`
//!    by the `osmpbf` crate, GeoJSON by `geojson`.
//! 2. The box is given in longitude and latitude (`box_lonlat`) or as a centre and a
//!    size in metres (`centre_lonlat`, `size_m`). The tangent plane
//!    ([`TangentPlane`]) sits at its centre; a longitude-latitude box becomes the
//!    metre rectangle through the projections of its four edges' midpoints. Each side
//!    must be at most [`MAX_DISTRICT_SIDE_M`].
//! 3. The district's frame is the city frame: x east and y north, in metres, from
//!    the box's south-west corner; z up from the ground.
//! 4. Each building is projected, its consecutive repeated positions dropped, and
//!    checked as a prism: every outline with the holes inside it. Heights follow
//!    [`heights`]. A building with any vertex outside the box is dropped (counted as
//!    "crosses the box edge", or "outside the box" when every vertex is).
//! 5. A building that fails a check is dropped, and its error counted by class in
//!    the [`LoadReport`], unless `strict` is set: then the first error (in element
//!    order) is returned. Either way nothing panics, and a box with no building is an
//!    error.
//! 6. Streets are clipped to the box (the runs of consecutive positions inside it).

mod error;
mod geojson;
mod pbf;
mod projection;
mod raw;
mod rings;
mod tags;

pub use error::{OsmError, OsmId};
pub use projection::{TangentPlane, WGS84_A_M, WGS84_F, ecef};
pub use raw::{RawBuilding, RawFile, RawRing, RawStreet, Tags};
pub use rings::join_rings;
pub use tags::{FOOT_M, parse_length_m, parse_levels};

use crate::math::{Point2, Real};
use crate::prism::Prism;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The largest side of a district's box, in metres.
pub const MAX_DISTRICT_SIDE_M: Real = 5000.0;
/// The largest file the loader reads, in bytes (a district extract, not a country).
pub const MAX_FILE_BYTES: u64 = 256 << 20;

/// Where a district comes from and how its buildings get their heights.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OsmConfig {
    /// The `.osm.pbf` or GeoJSON (`.geojson`, `.json`) file.
    pub file: PathBuf,
    /// The box `[west, south, east, north]` in degrees (or give `centre_lonlat` and `size_m`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub box_lonlat: Option<[Real; 4]>,
    /// The box's centre `[lon, lat]` in degrees, with `size_m`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub centre_lonlat: Option<[Real; 2]>,
    /// The box's size `[east-west, north-south]` in metres, with `centre_lonlat`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub size_m: Option<[Real; 2]>,
    /// Height of one level, for `building:levels` and `building:min_level`, in metres (default 3).
    #[serde(default = "default_level_height")]
    pub level_height_m: Real,
    /// Roof height of a building with no height or level tag, in metres (default 9).
    #[serde(default = "default_height")]
    pub default_height_m: Real,
    /// Refuse the whole district on the first bad building, rather than drop it and
    /// count it (default false).
    #[serde(default)]
    pub strict: bool,
}

fn default_level_height() -> Real {
    3.0
}
fn default_height() -> Real {
    9.0
}

impl OsmConfig {
    /// A config for `file` and the box `[west, south, east, north]` (degrees), with
    /// the default heights.
    pub fn new(file: impl Into<PathBuf>, box_lonlat: [Real; 4]) -> Self {
        Self {
            file: file.into(),
            box_lonlat: Some(box_lonlat),
            centre_lonlat: None,
            size_m: None,
            level_height_m: default_level_height(),
            default_height_m: default_height(),
            strict: false,
        }
    }

    /// The tangent plane and the box as a metre rectangle `[x0, y0, x1, y1]` in it.
    pub fn frame(&self) -> Result<(TangentPlane, [Real; 4]), OsmError> {
        let bad = |field: &'static str, value: String, allowed: &'static str| OsmError::InvalidValue {
            field,
            value,
            allowed,
        };
        let lonlat_ok =
            |lon: Real, lat: Real| lon.is_finite() && lat.is_finite() && lon.abs() <= 180.0 && lat.abs() < 90.0;
        let (plane, rect) = match (self.box_lonlat, self.centre_lonlat, self.size_m) {
            (Some([w, s, e, n]), None, None) => {
                if !(lonlat_ok(w, s) && lonlat_ok(e, n) && w < e && s < n) {
                    return Err(bad(
                        "box_lonlat",
                        format!("{:?}", [w, s, e, n]),
                        "[west, south, east, north] in degrees, west < east, south < north",
                    ));
                }
                let (lon0, lat0) = (0.5 * (w + e), 0.5 * (s + n));
                let plane = TangentPlane::new(lon0, lat0);
                let rect = [
                    plane.project(w, lat0).x,
                    plane.project(lon0, s).y,
                    plane.project(e, lat0).x,
                    plane.project(lon0, n).y,
                ];
                (plane, rect)
            }
            (None, Some([lon0, lat0]), Some([sx, sy])) => {
                if !lonlat_ok(lon0, lat0) {
                    return Err(bad("centre_lonlat", format!("{:?}", [lon0, lat0]), "[lon, lat] in degrees"));
                }
                if !(sx.is_finite() && sy.is_finite() && sx > 0.0 && sy > 0.0) {
                    return Err(bad(
                        "size_m",
                        format!("{:?}", [sx, sy]),
                        "[east-west, north-south] in metres, each > 0",
                    ));
                }
                (TangentPlane::new(lon0, lat0), [-0.5 * sx, -0.5 * sy, 0.5 * sx, 0.5 * sy])
            }
            _ => {
                return Err(bad(
                    "box_lonlat",
                    "(with centre_lonlat and size_m)".into(),
                    "given alone, or else centre_lonlat and size_m together",
                ));
            }
        };
        let (wm, hm) = (rect[2] - rect[0], rect[3] - rect[1]);
        if wm > MAX_DISTRICT_SIDE_M || hm > MAX_DISTRICT_SIDE_M {
            return Err(OsmError::TooLarge { width_m: wm, height_m: hm, limit_m: MAX_DISTRICT_SIDE_M });
        }
        for (field, v) in [("level_height_m", self.level_height_m), ("default_height_m", self.default_height_m)] {
            if !(v.is_finite() && v > 0.0 && v <= 1000.0) {
                return Err(bad(field, v.to_string(), "finite, > 0 and <= 1000"));
            }
        }
        Ok((plane, rect))
    }
}

/// Where a building's roof height came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
pub enum HeightSource {
    /// The `height` tag.
    Height,
    /// `building:levels` times the level height.
    Levels,
    /// The stated default.
    Default,
}

/// What a load kept and dropped.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct LoadReport {
    /// Buildings read from the file (ways and relations), before any check.
    pub buildings_read: usize,
    /// Buildings kept (elements; a multipolygon of several outlines is one building
    /// and several prisms).
    pub buildings_kept: usize,
    /// Prisms kept (one per outline).
    pub prisms: usize,
    /// Buildings dropped, by reason (an error class, "outside the box", "crosses the box edge").
    pub dropped: BTreeMap<String, usize>,
    /// The kept buildings' roof-height sources, with counts.
    pub heights: BTreeMap<String, usize>,
    /// The first errors met (at most 20), for the user to look up by element.
    pub errors: Vec<String>,
    /// Street polylines kept inside the box.
    pub streets_kept: usize,
}

/// A district: its frame, its buildings as prisms (with their elements) and its
/// streets, in the city frame (metres from the box's south-west corner).
#[derive(Debug, Clone)]
pub struct District {
    /// The tangent plane at the box's centre.
    pub plane: TangentPlane,
    /// The box's size `[east-west, north-south]`, in metres.
    pub size_m: [Real; 2],
    /// The buildings.
    pub prisms: Vec<Prism>,
    /// Each building's element.
    pub ids: Vec<OsmId>,
    /// Each building's height source.
    pub height_sources: Vec<HeightSource>,
    /// The walkable streets' polylines inside the box, in metres, with their elements.
    pub streets: Vec<(OsmId, Vec<Point2>)>,
    /// What was kept and dropped.
    pub report: LoadReport,
}

/// Whether tags make a building: `building` present, and not `no`.
pub fn is_building(tags: &Tags) -> bool {
    tags.get("building").is_some_and(|v| v != "no")
}

/// The `highway` values users may walk on: every value except motor roads
/// (`motorway`, `trunk` and their links), roads being built or planned, and the
/// like; and not when `foot=no` or `access=no|private`.
pub fn is_walkable(tags: &Tags) -> bool {
    const NOT: [&str; 11] = [
        "motorway",
        "motorway_link",
        "trunk",
        "trunk_link",
        "construction",
        "proposed",
        "raceway",
        "bus_guideway",
        "escape",
        "abandoned",
        "elevator",
    ];
    let Some(h) = tags.get("highway") else { return false };
    let no = |k: &str, vals: &[&str]| tags.get(k).is_some_and(|v| vals.contains(&v.as_str()));
    !NOT.contains(&h.as_str()) && !no("foot", &["no"]) && !no("access", &["no", "private"])
}

/// A building's base and roof heights from its tags, in metres.
pub fn heights(id: &OsmId, tags: &Tags, config: &OsmConfig) -> Result<(Real, Real, HeightSource), OsmError> {
    let bad = |key: &str, value: &str, allowed: &'static str| OsmError::BadTag {
        element: id.clone(),
        key: key.into(),
        value: value.into(),
        allowed,
    };
    let length = |key: &str| -> Result<Option<Real>, OsmError> {
        tags.get(key)
            .map(|v| parse_length_m(v).ok_or_else(|| bad(key, v, "a length (12, 12.5 m, 40 ft, 12'6\")")))
            .transpose()
    };
    let levels = |key: &str| -> Result<Option<Real>, OsmError> {
        tags.get(key)
            .map(|v| {
                parse_levels(v).map(|l| l * config.level_height_m).ok_or_else(|| bad(key, v, "a number of levels"))
            })
            .transpose()
    };
    let (roof, source) = match (length("height")?, levels("building:levels")?) {
        (Some(h), _) => (h, HeightSource::Height),
        (None, Some(h)) => (h, HeightSource::Levels),
        (None, None) => (config.default_height_m, HeightSource::Default),
    };
    let base = match length("min_height")? {
        Some(b) => b,
        None => levels("building:min_level")?.unwrap_or(0.0),
    };
    if base >= roof {
        return Err(OsmError::BadHeights { element: id.clone(), base_m: base, roof_m: roof });
    }
    Ok((base, roof, source))
}

/// Reads the raw buildings and streets of a file: `.osm.pbf` by its extension,
/// GeoJSON otherwise.
pub fn read_file(path: &Path) -> Result<RawFile, OsmError> {
    let meta = std::fs::metadata(path)
        .map_err(|e| OsmError::File { path: path.display().to_string(), reason: e.to_string() })?;
    if meta.len() > MAX_FILE_BYTES {
        return Err(OsmError::File {
            path: path.display().to_string(),
            reason: format!("{} bytes: at most {MAX_FILE_BYTES} (cut a district extract first)", meta.len()),
        });
    }
    if path.to_string_lossy().ends_with(".pbf") { pbf::read(path) } else { geojson::read(path) }
}

impl District {
    /// Loads the district of `config`.
    ///
    /// ```
    /// use airis_geom::osm::{District, OsmConfig};
    /// let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/osm/helsinki.osm.pbf");
    /// let d = District::load(&OsmConfig::new(root, [24.935, 60.164, 24.950, 60.172])).unwrap();
    /// assert!(d.prisms.len() > 50);
    /// assert!(d.size_m[0] > 800.0 && d.size_m[0] < 900.0);
    /// ```
    pub fn load(config: &OsmConfig) -> Result<Self, OsmError> {
        let (plane, rect) = config.frame()?;
        Self::from_raw(config, plane, rect, read_file(&config.file)?)
    }

    /// Builds a district from raw buildings and streets (as [`read_file`] gives, or
    /// from any other source), with problems already found counted as dropped.
    pub fn from_raw(config: &OsmConfig, plane: TangentPlane, rect: [Real; 4], raw: RawFile) -> Result<Self, OsmError> {
        let RawFile { buildings, streets, problems } = raw;
        let mut report = LoadReport { buildings_read: buildings.len() + problems.len(), ..LoadReport::default() };
        let mut errors: Vec<OsmError> = problems;
        let (x0, y0, x1, y1) = (rect[0], rect[1], rect[2], rect[3]);
        let to_city = |p: Point2| Point2::new(p.x - x0, p.y - y0);
        let inside = |p: &Point2| p.x >= x0 && p.x <= x1 && p.y >= y0 && p.y <= y1;
        let mut out = Self {
            plane,
            size_m: [x1 - x0, y1 - y0],
            prisms: Vec::new(),
            ids: Vec::new(),
            height_sources: Vec::new(),
            streets: Vec::new(),
            report: LoadReport::default(),
        };
        let count = |report: &mut LoadReport, reason: &str| *report.dropped.entry(reason.to_string()).or_insert(0) += 1;
        for b in buildings {
            let projected = match project_rings(&plane, &b) {
                Ok(r) => r,
                Err(e) => {
                    errors.push(e);
                    continue;
                }
            };
            let n_inside = projected.iter().flat_map(|(_, r)| r).filter(|p| inside(p)).count();
            let n_all: usize = projected.iter().map(|(_, r)| r.len()).sum();
            if n_inside < n_all {
                count(&mut report, if n_inside == 0 { "outside the box" } else { "crosses the box edge" });
                continue;
            }
            match build_prisms(&b, projected, config, &to_city) {
                Ok(prisms) => {
                    report.buildings_kept += 1;
                    for (p, source) in prisms {
                        out.prisms.push(p);
                        out.ids.push(b.id.clone());
                        out.height_sources.push(source);
                        *report.heights.entry(format!("{source:?}")).or_insert(0) += 1;
                    }
                }
                Err(e) => errors.push(e),
            }
        }
        if config.strict
            && let Some(e) = errors.iter().min_by(|a, b| element_of(a).cmp(&element_of(b)))
        {
            return Err(e.clone());
        }
        errors.sort_by_key(element_of);
        for e in &errors {
            count(&mut report, e.class());
        }
        report.errors = errors.iter().take(20).map(ToString::to_string).collect();
        report.prisms = out.prisms.len();
        if out.prisms.is_empty() {
            let dropped = report.dropped.values().sum();
            let reasons = report.dropped.iter().map(|(k, v)| format!("{v} {k}")).collect::<Vec<_>>().join(", ");
            return Err(OsmError::NoBuildings { dropped, reasons });
        }
        for s in streets {
            let mut run: Vec<Point2> = Vec::new();
            for &[lon, lat] in &s.lonlat {
                if !(lon.is_finite() && lat.is_finite()) {
                    run.clear();
                    continue;
                }
                let p = plane.project(lon, lat);
                if inside(&p) {
                    let c = to_city(p);
                    if run.last() != Some(&c) {
                        run.push(c);
                    }
                } else if run.len() >= 2 {
                    out.streets.push((s.id.clone(), std::mem::take(&mut run)));
                } else {
                    run.clear();
                }
            }
            if run.len() >= 2 {
                out.streets.push((s.id.clone(), run));
            }
        }
        report.streets_kept = out.streets.len();
        out.report = report;
        Ok(out)
    }
}

/// The element an error names (for ordering); files and configs first.
fn element_of(e: &OsmError) -> Option<OsmId> {
    match e {
        OsmError::UnclosedRing { element }
        | OsmError::BadRing { element, .. }
        | OsmError::BadCoordinate { element, .. }
        | OsmError::MissingNode { element, .. }
        | OsmError::BadTag { element, .. }
        | OsmError::BadHeights { element, .. } => Some(element.clone()),
        _ => None,
    }
}

/// A building's rings on the tangent plane (metres), with their hole flags; the
/// consecutive repeated positions dropped.
fn project_rings(plane: &TangentPlane, b: &RawBuilding) -> Result<Vec<(bool, Vec<Point2>)>, OsmError> {
    b.rings
        .iter()
        .map(|r| {
            let mut pts: Vec<Point2> = Vec::with_capacity(r.lonlat.len());
            for &[lon, lat] in &r.lonlat {
                if !(lon.is_finite() && lat.is_finite() && lon.abs() <= 180.0 && lat.abs() <= 90.0) {
                    return Err(OsmError::BadCoordinate { element: b.id.clone(), lon, lat });
                }
                let p = plane.project(lon, lat);
                if pts.last() != Some(&p) {
                    pts.push(p);
                }
            }
            if pts.len() > 1 && pts.first() == pts.last() {
                pts.pop();
            }
            Ok((r.inner, pts))
        })
        .collect()
}

/// The prisms of one building: one per outline, each with the holes inside it.
fn build_prisms(
    b: &RawBuilding,
    rings: Vec<(bool, Vec<Point2>)>,
    config: &OsmConfig,
    to_city: &dyn Fn(Point2) -> Point2,
) -> Result<Vec<(Prism, HeightSource)>, OsmError> {
    let (base, roof, source) = heights(&b.id, &b.tags, config)?;
    let city = |r: Vec<Point2>| r.into_iter().map(to_city).collect::<Vec<_>>();
    let (inner, outer): (Vec<_>, Vec<_>) = rings.into_iter().partition(|(i, _)| *i);
    let outers: Vec<Vec<Point2>> = outer.into_iter().map(|(_, r)| city(r)).collect();
    if outers.is_empty() {
        return Err(OsmError::BadRing { element: b.id.clone(), reason: "no outer ring".into() });
    }
    let mut holes: Vec<Vec<Vec<Point2>>> = vec![Vec::new(); outers.len()];
    for (_, h) in inner {
        let h = city(h);
        let Some(first) = h.first() else { continue };
        // The hole belongs to the outline that holds its first vertex.
        let owner = outers.iter().position(|o| {
            Prism::new(o.clone(), vec![], 0.0, 1.0).is_ok_and(|p| p.footprint_contains(first.x, first.y))
        });
        match owner {
            Some(k) => holes[k].push(h),
            None => {
                return Err(OsmError::BadRing {
                    element: b.id.clone(),
                    reason: "an inner ring lies outside every outer ring".into(),
                });
            }
        }
    }
    outers
        .into_iter()
        .zip(holes)
        .map(|(o, h)| {
            Prism::new(o, h, base, roof)
                .map(|p| (p, source))
                .map_err(|e| OsmError::BadRing { element: b.id.clone(), reason: bad_reason(e) })
        })
        .collect()
}

fn bad_reason(e: crate::GeomError) -> String {
    match e {
        crate::GeomError::BadBuilding { reason, .. } => reason,
        other => other.to_string(),
    }
}

impl District {
    /// The flight band the roofs ask for: the floor `clearance_m` above the tallest
    /// roof, rounded up to a metre, and the ceiling `band_m` above it, in metres.
    ///
    /// The Helsinki scenario uses a 10 m clearance and the paper's 40 m band.
    pub fn flight_band_m(&self, clearance_m: Real, band_m: Real) -> (Real, Real) {
        let top = self.prisms.iter().map(Prism::roof_m).fold(0.0, Real::max);
        let floor = (top + clearance_m).ceil();
        (floor, floor + band_m)
    }

    /// The base station by the documented rule: on the roof of the tallest building
    /// whose footprint's bounding-box centre lies within `radius_m` of the box's
    /// south-west corner, `mast_m` above its roof, at the mean of its outline's
    /// vertices when that lies on the footprint (else at its first vertex). `None`
    /// when no building is that close. Metres, city frame.
    ///
    /// The Helsinki scenario uses a 250 m radius and a 3 m mast.
    pub fn base_station_m(&self, radius_m: Real, mast_m: Real) -> Option<crate::Point3> {
        let near = |p: &&Prism| {
            let b = p.bounds();
            (0.5 * (b.min.x + b.max.x)).hypot(0.5 * (b.min.y + b.max.y)) <= radius_m
        };
        let p = self.prisms.iter().filter(near).max_by(|a, b| a.roof_m().total_cmp(&b.roof_m()))?;
        let o = p.outer();
        let mean = o.iter().fold(Point2::origin(), |acc, q| acc + q.coords) / o.len() as Real;
        let at = if p.footprint_contains(mean.x, mean.y) { mean } else { o[0] };
        Some(crate::Point3::new(at.x, at.y, p.roof_m() + mast_m))
    }
}
