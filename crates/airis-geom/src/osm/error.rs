//! What can go wrong loading a district, each case naming the element at fault.

use std::fmt;

/// An OpenStreetMap element (or a GeoJSON feature), as an error names it.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum OsmId {
    /// A node.
    Node(i64),
    /// A way.
    Way(i64),
    /// A relation.
    Relation(i64),
    /// A GeoJSON feature: its `id`, or `#k` for the k-th feature when it has none.
    Feature(String),
}

impl fmt::Display for OsmId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            OsmId::Node(i) => write!(f, "node {i}"),
            OsmId::Way(i) => write!(f, "way {i}"),
            OsmId::Relation(i) => write!(f, "relation {i}"),
            OsmId::Feature(s) => write!(f, "feature {s}"),
        }
    }
}

/// Why a district could not be loaded, or why one building or street was dropped.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum OsmError {
    /// The file could not be read or parsed.
    #[error("{path}: {reason}")]
    File {
        /// The file.
        path: String,
        /// What failed.
        reason: String,
    },
    /// A config field is out of range.
    #[error("invalid `{field}` = {value}: must be {allowed}")]
    InvalidValue {
        /// The field, e.g. `level_height_m`.
        field: &'static str,
        /// The value given, as written.
        value: String,
        /// What is allowed.
        allowed: &'static str,
    },
    /// A ring that does not close (a building way whose last node is not its first,
    /// or multipolygon members that do not join into closed rings).
    #[error("{element}: a ring does not close")]
    UnclosedRing {
        /// The way or relation.
        element: OsmId,
    },
    /// A ring that is not a simple polygon, or holes that do not fit.
    #[error("{element}: {reason}")]
    BadRing {
        /// The way or relation.
        element: OsmId,
        /// What is wrong (self-intersecting, zero area, ...).
        reason: String,
    },
    /// A coordinate that is NaN, infinite, or outside [-180, 180] x [-90, 90].
    #[error("{element}: coordinate (lon {lon}, lat {lat}) is not a finite WGS84 position")]
    BadCoordinate {
        /// The element holding it.
        element: OsmId,
        /// Longitude, degrees.
        lon: f64,
        /// Latitude, degrees.
        lat: f64,
    },
    /// A way refers to a node the file does not hold.
    #[error("{element}: refers to node {node}, which the file does not hold")]
    MissingNode {
        /// The way.
        element: OsmId,
        /// The missing node.
        node: i64,
    },
    /// A height or level tag that is present but unreadable.
    #[error("{element}: tag `{key}` = {value:?} is not {allowed}")]
    BadTag {
        /// The element.
        element: OsmId,
        /// The tag, e.g. `height`.
        key: String,
        /// Its value.
        value: String,
        /// What is allowed.
        allowed: &'static str,
    },
    /// A building whose base is not below its roof.
    #[error("{element}: base {base_m} m is not below roof {roof_m} m")]
    BadHeights {
        /// The element.
        element: OsmId,
        /// Base height, metres.
        base_m: f64,
        /// Roof height, metres.
        roof_m: f64,
    },
    /// The clipping box holds no building.
    #[error("the box holds no building ({dropped} dropped: {reasons})")]
    NoBuildings {
        /// Buildings dropped.
        dropped: usize,
        /// The reasons, with counts.
        reasons: String,
    },
    /// The clipping box is larger than the limit.
    #[error("the box is {width_m:.0} m x {height_m:.0} m: each side must be at most {limit_m} m")]
    TooLarge {
        /// East-west side, metres.
        width_m: f64,
        /// North-south side, metres.
        height_m: f64,
        /// The limit, metres.
        limit_m: f64,
    },
    /// The district's walkable streets give no connected graph inside the box.
    #[error("the box holds no walkable street (highway=* ways clear of the buildings)")]
    NoStreets,
}

impl OsmError {
    /// A short class of the error, for the load report's counts of dropped elements.
    pub fn class(&self) -> &'static str {
        match self {
            OsmError::File { .. } => "file",
            OsmError::InvalidValue { .. } => "config",
            OsmError::UnclosedRing { .. } => "unclosed ring",
            OsmError::BadRing { .. } => "not a simple polygon",
            OsmError::BadCoordinate { .. } => "bad coordinate",
            OsmError::MissingNode { .. } => "missing node",
            OsmError::BadTag { .. } => "unreadable height tag",
            OsmError::BadHeights { .. } => "base not below roof",
            OsmError::NoBuildings { .. } => "no buildings",
            OsmError::TooLarge { .. } => "too large",
            OsmError::NoStreets => "no streets",
        }
    }
}
