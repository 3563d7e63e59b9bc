//! Reading GeoJSON footprints (georust's `geojson` crate) into raw buildings and
//! streets.
//!
//! Implementation details:
//! 1. Every `Polygon` or `MultiPolygon` feature is a building (a footprint file
//!    need not tag `building`), unless its `building` property is `"no"`. A polygon's
//!    first ring is its outline and the others are holes; each ring must repeat its
//!    first position last (RFC 7946), or it is an unclosed ring.
//! 2. A `LineString` or `MultiLineString` feature with a walkable `highway` property
//!    is a street.
//! 3. Properties are read as OpenStreetMap tags (`height`, `building:levels`,
//!    `min_height`, ...): strings as they are, numbers in their decimal form.
//! 4. A feature is named by its `id`, or `#k` for the k-th feature without one.

use super::error::{OsmError, OsmId};
use super::raw::{RawBuilding, RawFile, RawRing, RawStreet, Tags};
use geojson::{GeoJson, GeometryValue, PolygonType, Position};
use std::path::Path;

/// Reads the buildings and streets of a GeoJSON file, with the problems found.
pub(crate) fn read(path: &Path) -> Result<RawFile, OsmError> {
    let file_err = |reason: String| OsmError::File { path: path.display().to_string(), reason };
    let text = std::fs::read_to_string(path).map_err(|e| file_err(e.to_string()))?;
    let gj: GeoJson = text.parse().map_err(|e: geojson::Error| file_err(e.to_string()))?;
    let features = match gj {
        GeoJson::FeatureCollection(fc) => fc.features,
        GeoJson::Feature(f) => vec![f],
        GeoJson::Geometry(_) => {
            return Err(file_err("a bare geometry: expected a Feature or a FeatureCollection".into()));
        }
    };
    let (mut buildings, mut streets, mut problems) = (Vec::new(), Vec::new(), Vec::new());
    for (k, f) in features.into_iter().enumerate() {
        let id = OsmId::Feature(match &f.id {
            Some(geojson::feature::Id::String(s)) => s.clone(),
            Some(geojson::feature::Id::Number(n)) => n.to_string(),
            None => format!("#{k}"),
        });
        let tags: Tags = f
            .properties
            .iter()
            .flatten()
            .filter_map(|(key, v)| match v {
                serde_json::Value::String(s) => Some((key.clone(), s.clone())),
                serde_json::Value::Number(n) => Some((key.clone(), n.to_string())),
                serde_json::Value::Bool(b) => Some((key.clone(), if *b { "yes" } else { "no" }.to_string())),
                _ => None,
            })
            .collect();
        let Some(geometry) = f.geometry else { continue };
        let position = |p: &Position| {
            let s = p.as_slice();
            [s[0], s.get(1).copied().unwrap_or(f64::NAN)]
        };
        let polygons: Vec<&PolygonType> = match &geometry.value {
            GeometryValue::Polygon { coordinates } => vec![coordinates],
            GeometryValue::MultiPolygon { coordinates } => coordinates.iter().collect(),
            GeometryValue::LineString { coordinates } if super::is_walkable(&tags) => {
                streets.push(RawStreet { id, lonlat: coordinates.iter().map(position).collect() });
                continue;
            }
            GeometryValue::MultiLineString { coordinates } if super::is_walkable(&tags) => {
                for line in coordinates {
                    streets.push(RawStreet { id: id.clone(), lonlat: line.iter().map(position).collect() });
                }
                continue;
            }
            _ => continue,
        };
        if tags.get("building").map(String::as_str) == Some("no") {
            continue;
        }
        let mut rings = Vec::new();
        let mut closed = true;
        for polygon in polygons {
            for (r, ring) in polygon.iter().enumerate() {
                let mut lonlat: Vec<[f64; 2]> = ring.iter().map(position).collect();
                if lonlat.len() < 2 || lonlat.first() != lonlat.last() {
                    closed = false;
                }
                lonlat.pop();
                rings.push(RawRing { inner: r > 0, lonlat });
            }
        }
        if closed {
            buildings.push(RawBuilding { id, rings, tags });
        } else {
            problems.push(OsmError::UnclosedRing { element: id });
        }
    }
    Ok(RawFile { buildings, streets, problems })
}
