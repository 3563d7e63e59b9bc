//! Buildings and streets as read from a file, before projection and checks.

use super::error::OsmId;
use std::collections::BTreeMap;

/// An element's tags (or a GeoJSON feature's properties).
pub type Tags = BTreeMap<String, String>;

/// One ring of a building, in (longitude, latitude) degrees, not closed (the first
/// position is not repeated).
#[derive(Debug, Clone, PartialEq)]
pub struct RawRing {
    /// A hole (a multipolygon's `inner` member, a GeoJSON polygon's later ring).
    pub inner: bool,
    /// The positions, `[lon, lat]` in degrees.
    pub lonlat: Vec<[f64; 2]>,
}

/// A building as read: its element, rings and tags.
#[derive(Debug, Clone, PartialEq)]
pub struct RawBuilding {
    /// The way, relation or feature.
    pub id: OsmId,
    /// Its rings: outlines and holes.
    pub rings: Vec<RawRing>,
    /// Its tags.
    pub tags: Tags,
}

/// A walkable street as read: its element and polyline.
#[derive(Debug, Clone, PartialEq)]
pub struct RawStreet {
    /// The way or feature.
    pub id: OsmId,
    /// Its positions, `[lon, lat]` in degrees.
    pub lonlat: Vec<[f64; 2]>,
}

/// What a file gives: its buildings and streets, and the problems already found
/// (each naming its element).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RawFile {
    /// The buildings.
    pub buildings: Vec<RawBuilding>,
    /// The walkable streets.
    pub streets: Vec<RawStreet>,
    /// Buildings that could not be read (a missing node, an unclosed ring).
    pub problems: Vec<super::OsmError>,
}
