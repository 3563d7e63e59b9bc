//! Type aliases on nalgebra, used by every query in this crate.
//!
//! Coordinates are in metres, in the city frame: x east, y north, z up, origin at
//! the city's lower-left ground corner (see `docs/conventions.md`).

/// The scalar type of every coordinate and distance, in metres.
pub type Real = f64;
/// A point in the 3-D city frame, in metres.
pub type Point3 = nalgebra::Point3<Real>;
/// A vector in the 3-D city frame, in metres (or metres per second where stated).
pub type Vector3 = nalgebra::Vector3<Real>;
/// A point on the ground plane (x, y), in metres.
pub type Point2 = nalgebra::Point2<Real>;
/// A vector on the ground plane (x, y), in metres.
pub type Vector2 = nalgebra::Vector2<Real>;
