#![doc = include_str!("../README.md")]
#![cfg_attr(docsrs, feature(doc_cfg))]
//!
//! ## Conventions
//! Cartesian frame in metres, z up, the city's lower-left ground corner at the
//! origin (see `docs/conventions.md` in the repository). A link is blocked when the
//! open segment between its end points meets a closed building box.
//!
//! ## Example
//! ```
//! use airis_geom::{City, CityConfig, Point3};
//! let city = City::generate(&CityConfig::default())?;
//! assert_eq!(city.buildings().len(), 72);
//! let su = Point3::new(-200.0, 0.0, 25.0);
//! let uav = Point3::new(300.0, 200.0, 100.0);
//! let user = Point3::new(305.0, 205.0, 0.0);
//! // The query is symmetric in its end points.
//! assert_eq!(city.los().is_blocked(&su, &uav), city.los().is_blocked(&uav, &su));
//! // A user right below the UAV on a road sees it.
//! assert!(!city.los().is_blocked(&user, &Point3::new(305.0, 205.0, 100.0)));
//! # Ok::<(), airis_geom::GeomError>(())
//! ```
//!
//! ## Modules
//! - [`math`] — type aliases.
//! - [`building`] — the box and its slab test.
//! - [`prism`] — footprint buildings: prisms over polygons with holes, and their exact test.
//! - [`osm`] — real cities: OpenStreetMap (`.osm.pbf`) and GeoJSON districts, projected and clipped.
//! - [`city`] — config, generation, loading and validation.
//! - [`los`] — the grid-accelerated query.
//! - [`roads`] — the street grid and user mobility.
//! - [`streets`] — a real street graph (OpenStreetMap) and user mobility on it.
//! - `strategies` (feature `proptest`) — proptest strategies for valid geometry, for
//!   property tests of other code against airis's.

pub mod building;
pub mod city;
pub mod error;
pub mod los;
pub mod math;
pub mod osm;
pub mod prism;
pub mod roads;
#[cfg(feature = "proptest")]
pub mod strategies;
pub mod streets;

pub use building::Building;
pub use city::{BuildingsFile, City, CityConfig, CitySource};
pub use error::GeomError;
pub use los::{Hit, LineOfSight};
pub use math::{Point2, Point3, Real, Vector2, Vector3};
pub use prism::Prism;
pub use roads::{Heading, RoadNetwork, Walker};
pub use streets::StreetGraph;
