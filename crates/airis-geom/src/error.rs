//! The error type of airis-geom.

/// What went wrong when building or loading a city. Each variant names the field
/// at fault and what is allowed.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum GeomError {
    /// A scalar field is NaN, infinite or outside its allowed range.
    #[error("invalid `{field}` = {value}: must be {allowed}")]
    InvalidValue {
        /// The config field, e.g. `road_width_m`.
        field: String,
        /// The value given.
        value: f64,
        /// What is allowed, e.g. "finite and > 0".
        allowed: &'static str,
    },
    /// Two bounds are in the wrong order, e.g. `height_min_m > height_max_m`.
    #[error("`{min_field}` = {min} must not exceed `{max_field}` = {max}")]
    BoundsOrder {
        /// The lower-bound field.
        min_field: &'static str,
        /// Its value.
        min: f64,
        /// The upper-bound field.
        max_field: &'static str,
        /// Its value.
        max: f64,
    },
    /// The road grid has no road along one axis.
    #[error("`{field}` is empty: the street grid needs at least one road along each axis")]
    EmptyGrid {
        /// `road_x_m` or `road_y_m`.
        field: &'static str,
    },
    /// The roads along one axis are not strictly increasing, overlap, or leave the area.
    #[error("`{field}`[{index}] = {value}: road centres must be strictly increasing, {allowed}")]
    BadRoad {
        /// `road_x_m` or `road_y_m`.
        field: &'static str,
        /// Index of the road in that list.
        index: usize,
        /// The centre given, in metres.
        value: f64,
        /// What is allowed.
        allowed: &'static str,
    },
    /// A building overlaps a road strip.
    #[error(
        "building {index} overlaps the road at {axis} = {centre_m} m (road width {width_m} m): buildings must keep clear of roads"
    )]
    BuildingOnRoad {
        /// Index of the building.
        index: usize,
        /// `x` or `y`: the axis whose road is crossed.
        axis: &'static str,
        /// The road centre line, in metres.
        centre_m: f64,
        /// The road width, in metres.
        width_m: f64,
    },
    /// A building is degenerate or leaves the area.
    #[error("building {index}: {reason}")]
    BadBuilding {
        /// Index of the building.
        index: usize,
        /// What is wrong with it.
        reason: String,
    },
    /// A block is too small to hold its buildings with the configured setback.
    #[error(
        "a block of {size_m} m cannot hold buildings with `setback_m` = {setback_m} and `buildings_per_block` = {per_block}"
    )]
    BlockTooSmall {
        /// Smallest block side, in metres.
        size_m: f64,
        /// The setback from the road edge, in metres.
        setback_m: f64,
        /// Buildings per block.
        per_block: usize,
    },
    /// A point that must lie on a road does not.
    #[error("`{field}` = ({x}, {y}) is not on a road centre line inside the area")]
    OffRoad {
        /// The field, e.g. `users[2]`.
        field: String,
        /// x in metres.
        x: f64,
        /// y in metres.
        y: f64,
    },
    /// A buildings file could not be read or parsed.
    #[error("buildings file: {0}")]
    File(String),
    /// A real district could not be loaded (`source = "osm"`), naming the element.
    #[error("osm: {0}")]
    Osm(#[from] crate::osm::OsmError),
}

impl From<airis_validate::Invalid<'_>> for GeomError {
    fn from(e: airis_validate::Invalid<'_>) -> Self {
        GeomError::InvalidValue { field: e.field.to_string(), value: e.value, allowed: e.allowed }
    }
}

/// Checks that `value` is finite and strictly positive (see [`airis_validate`]).
pub(crate) fn positive(field: &str, value: f64) -> Result<f64, GeomError> {
    Ok(airis_validate::positive(field, value)?)
}

/// Checks that `value` is finite and non-negative (see [`airis_validate`]).
pub(crate) fn non_negative(field: &str, value: f64) -> Result<f64, GeomError> {
    Ok(airis_validate::non_negative(field, value)?)
}
