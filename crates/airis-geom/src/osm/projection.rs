//! The local tangent plane: WGS84 longitude and latitude to metres east and north of
//! a district's centre.
//!
//! Implementation details:
//! 1. A point at longitude `lon`, latitude `lat` on the WGS84 ellipsoid (height 0)
//!    goes to Earth-centred Cartesian coordinates (ECEF):
//!    `N = a / sqrt(1 - e^2 sin^2 lat)`, `X = N cos lat cos lon`,
//!    `Y = N cos lat sin lon`, `Z = N (1 - e^2) sin lat`.
//! 2. Its offset from the centre's ECEF point is rotated into the centre's east,
//!    north, up frame (ENU); east and north are kept, up is dropped. This is the
//!    orthographic projection onto the tangent plane.
//! 3. Error at district scale: a point at geodesic distance `s` from the centre lands
//!    at about `R sin(s / R)`, short by `s^3 / (6 R^2)`: 4 micrometres at 1 km,
//!    0.1 mm at 3 km. Distances between two points of a 3 km district agree with the
//!    ellipsoid's geodesic distances to better than 1e-6 relative (`tests/osm.rs`
//!    checks them against Vincenty's inverse formula). The dropped up component is
//!    the ground's fall below the plane, `s^2 / (2 R)`: 8 cm at 1 km, which is far
//!    below the buildings' height errors, so the ground stays at z = 0.

use crate::math::{Point2, Real};

/// WGS84 semi-major axis, in metres.
pub const WGS84_A_M: Real = 6_378_137.0;
/// WGS84 flattening.
pub const WGS84_F: Real = 1.0 / 298.257_223_563;

/// The tangent plane at a centre: east and north in metres from longitude and
/// latitude in degrees.
///
/// ```
/// use airis_geom::osm::TangentPlane;
/// let plane = TangentPlane::new(24.94, 60.17);
/// let p = plane.project(24.94, 60.17 + 0.001);
/// assert!(p.x.abs() < 1e-9);
/// // 0.001 degree of latitude at 60 N is about 111.4 m.
/// assert!((p.y - 111.42).abs() < 0.01, "{}", p.y);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TangentPlane {
    lon0_deg: Real,
    lat0_deg: Real,
    centre: [Real; 3],
    /// Rows of the ECEF-to-ENU rotation (east, north).
    east: [Real; 3],
    north: [Real; 3],
}

/// The ECEF point (metres) of longitude and latitude in degrees, at height 0.
pub fn ecef(lon_deg: Real, lat_deg: Real) -> [Real; 3] {
    let e2 = WGS84_F * (2.0 - WGS84_F);
    let (lon, lat) = (lon_deg.to_radians(), lat_deg.to_radians());
    let n = WGS84_A_M / (1.0 - e2 * lat.sin().powi(2)).sqrt();
    [n * lat.cos() * lon.cos(), n * lat.cos() * lon.sin(), n * (1.0 - e2) * lat.sin()]
}

impl TangentPlane {
    /// The tangent plane at longitude `lon0_deg`, latitude `lat0_deg` (degrees).
    pub fn new(lon0_deg: Real, lat0_deg: Real) -> Self {
        let (lon, lat) = (lon0_deg.to_radians(), lat0_deg.to_radians());
        Self {
            lon0_deg,
            lat0_deg,
            centre: ecef(lon0_deg, lat0_deg),
            east: [-lon.sin(), lon.cos(), 0.0],
            north: [-lat.sin() * lon.cos(), -lat.sin() * lon.sin(), lat.cos()],
        }
    }

    /// The centre, `(lon, lat)` in degrees.
    pub fn centre(&self) -> (Real, Real) {
        (self.lon0_deg, self.lat0_deg)
    }

    /// East and north of the centre, in metres.
    pub fn project(&self, lon_deg: Real, lat_deg: Real) -> Point2 {
        let p = ecef(lon_deg, lat_deg);
        let d = [p[0] - self.centre[0], p[1] - self.centre[1], p[2] - self.centre[2]];
        let dot = |r: &[Real; 3]| r[0] * d[0] + r[1] * d[1] + r[2] * d[2];
        Point2::new(dot(&self.east), dot(&self.north))
    }
}
