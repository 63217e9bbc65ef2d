//! WGS84 latitude and longitude to and from the local east-north-up frame of a request.
//!
//! The ballistics core works on a flat earth in a local frame. A request that gives positions
//! geodetically is placed in the east-north-up tangent plane at its frame origin (geodetic to
//! ECEF to ENU on the WGS84 ellipsoid, with the `map_3d` crate), and local results are mapped
//! back the same way. Heights stay flat-earth heights: `up_m` above the ground plane, and
//! `altitude_msl_m` = `ground_elevation_m` + `up_m`. A local point's latitude and longitude are
//! those of the ground point under it: the point at the ground elevation whose east and north
//! in the tangent plane are the local ones (the tangent plane drops below the ellipsoid by 8 cm
//! at 1 km and 196 m at 50 km, so the height of that point is solved for). The geoid-ellipsoid
//! separation is ignored: it moves horizontal positions by far less than a millimetre.

use map_3d::Ellipsoid;

use super::error::FieldProblem;

/// WGS84's semi-major axis, m, and first eccentricity squared.
const WGS84_A_M: f64 = 6_378_137.0;
const WGS84_E2: f64 = 6.694_379_990_14e-3;

/// Below WGS84's smallest radius of curvature (the meridian's at the equator, 6,335,439 m), m:
/// the angle between the verticals of two ground points `d` apart is at most `d` over it.
const MIN_CURVATURE_RADIUS_M: f64 = 6_300_000.0;

/// A ground point is solved until the height still unsolved could move it along the ground by
/// less than this, m.
const GROUND_POINT_TOLERANCE_M: f64 = 1e-9;

/// A geodetic point on WGS84, degrees.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GeoPoint {
    /// Latitude, degrees north, [-90, 90].
    pub lat_deg: f64,
    /// Longitude, degrees east, [-180, 180].
    pub lon_deg: f64,
}

impl GeoPoint {
    /// A point with a checked latitude and longitude, given at `pointer`; errors point at its
    /// `lat_deg` and `lon_deg`.
    pub fn new(pointer: &str, lat_deg: f64, lon_deg: f64) -> Result<Self, Vec<FieldProblem>> {
        let mut errors = Vec::new();
        if !(lat_deg.is_finite() && (-90.0..=90.0).contains(&lat_deg)) {
            let detail = format!("must be a latitude in [-90, 90] degrees, got {lat_deg}");
            errors.push(FieldProblem::new(format!("{pointer}/lat_deg"), detail));
        }
        if !(lon_deg.is_finite() && (-180.0..=180.0).contains(&lon_deg)) {
            let detail = format!("must be a longitude in [-180, 180] degrees, got {lon_deg}");
            errors.push(FieldProblem::new(format!("{pointer}/lon_deg"), detail));
        }
        if errors.is_empty() { Ok(Self { lat_deg, lon_deg }) } else { Err(errors) }
    }
}

/// The east-north-up tangent plane at a geodetic origin on the ground plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalFrame {
    origin: GeoPoint,
    /// Height of the origin above the ellipsoid, m (the ground elevation).
    elevation_m: f64,
    /// The origin in ECEF, m.
    origin_ecef: (f64, f64, f64),
    /// Sine and cosine of the origin's latitude, then of its longitude.
    turn: [(f64, f64); 2],
    /// The ellipsoid's radii of curvature at the origin, north and east (meridian, prime
    /// vertical), m.
    curvature_m: (f64, f64),
}

impl LocalFrame {
    /// The frame whose origin is `origin`, on a ground plane at `elevation_m`.
    pub fn new(origin: GeoPoint, elevation_m: f64) -> Self {
        let (lat, lon) = (origin.lat_deg.to_radians(), origin.lon_deg.to_radians());
        let origin_ecef = map_3d::geodetic2ecef(lat, lon, elevation_m, Ellipsoid::WGS84);
        let w2 = 1.0 - WGS84_E2 * lat.sin().powi(2);
        let prime_vertical = WGS84_A_M / w2.sqrt();
        let meridian = prime_vertical * (1.0 - WGS84_E2) / w2;
        Self {
            origin,
            elevation_m,
            origin_ecef,
            turn: [lat.sin_cos(), lon.sin_cos()],
            curvature_m: (meridian, prime_vertical),
        }
    }

    /// The frame's origin.
    pub fn origin(&self) -> GeoPoint {
        self.origin
    }

    /// East and north of `point` in this frame, m.
    pub fn to_local(&self, point: GeoPoint) -> (f64, f64) {
        let (e, n, _) = map_3d::geodetic2enu(
            point.lat_deg.to_radians(),
            point.lon_deg.to_radians(),
            self.elevation_m,
            self.origin.lat_deg.to_radians(),
            self.origin.lon_deg.to_radians(),
            self.elevation_m,
            Ellipsoid::WGS84,
        );
        (e, n)
    }

    /// The ground point (at the ground elevation) whose tangent-plane east and north are
    /// `(east_m, north_m)`: the inverse of [`LocalFrame::to_local`].
    pub fn to_geodetic(&self, east_m: f64, north_m: f64) -> GeoPoint {
        if east_m == 0.0 && north_m == 0.0 {
            return self.origin;
        }
        // The ground lies below the tangent plane by about the normal sections' d^2 / 2R; Newton
        // steps on the height (whose derivative along the plane's up axis is about 1) find it. A
        // height left unsolved by `excess` moves the point along the ground by at most
        // `excess d / R` (the angle between its vertical and the frame's), so the steps stop
        // when that is under the tolerance.
        let (meridian, prime_vertical) = self.curvature_m;
        let mut up = -0.5 * (north_m * north_m / meridian + east_m * east_m / prime_vertical);
        let along_ground = east_m.hypot(north_m) / MIN_CURVATURE_RADIUS_M;
        let [(sin_lat, cos_lat), (sin_lon, cos_lon)] = self.turn;
        let (x0, y0, z0) = self.origin_ecef;
        let mut point = (0.0, 0.0);
        for _ in 0..6 {
            // map_3d's enu2ecef, with the origin's ECEF and rotation computed once.
            let t = cos_lat * up - sin_lat * north_m;
            let (x, y, z) = (
                x0 + cos_lon * t - sin_lon * east_m,
                y0 + sin_lon * t + cos_lon * east_m,
                z0 + sin_lat * up + cos_lat * north_m,
            );
            let (lat, lon, height) = map_3d::ecef2geodetic(x, y, z, Ellipsoid::WGS84);
            point = (lat, lon);
            let excess = height - self.elevation_m;
            if excess.abs() * along_ground < GROUND_POINT_TOLERANCE_M {
                break;
            }
            up -= excess;
        }
        let lon_deg = point.1.to_degrees();
        GeoPoint { lat_deg: point.0.to_degrees(), lon_deg: if lon_deg > 180.0 { lon_deg - 360.0 } else { lon_deg } }
    }

    /// The derivatives of the ground point's latitude and longitude with respect to east and
    /// north, at the ground point `at` of this frame: `[[dlat/de, dlat/dn], [dlon/de, dlon/dn]]`,
    /// degrees per metre. Exact for the map [`LocalFrame::to_geodetic`] solves: a step along the
    /// plane moves the ground point along the plane plus the frame's up axis, so that its height
    /// stays the elevation (the height's gradient is the ellipsoid's normal there); latitude and
    /// longitude follow through the radii of curvature at `at`.
    pub fn ground_jacobian(&self, at: GeoPoint) -> [[f64; 2]; 2] {
        let [(sin_lat0, cos_lat0), (sin_lon0, cos_lon0)] = self.turn;
        let east0 = [-sin_lon0, cos_lon0, 0.0];
        let north0 = [-sin_lat0 * cos_lon0, -sin_lat0 * sin_lon0, cos_lat0];
        let up0 = [cos_lat0 * cos_lon0, cos_lat0 * sin_lon0, sin_lat0];
        let ((sin_lat, cos_lat), (sin_lon, cos_lon)) =
            (at.lat_deg.to_radians().sin_cos(), at.lon_deg.to_radians().sin_cos());
        let up = [cos_lat * cos_lon, cos_lat * sin_lon, sin_lat];
        let north = [-sin_lat * cos_lon, -sin_lat * sin_lon, cos_lat];
        let east = [-sin_lon, cos_lon, 0.0];
        let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        let w2 = 1.0 - WGS84_E2 * sin_lat * sin_lat;
        let prime_vertical = WGS84_A_M / w2.sqrt();
        let meridian = prime_vertical * (1.0 - WGS84_E2) / w2;
        let per_lat = (meridian + self.elevation_m).recip().to_degrees();
        let per_lon = ((prime_vertical + self.elevation_m) * cos_lat).recip().to_degrees();
        // The ground point's motion for a metre along `axis` of the plane.
        let moved = |axis: [f64; 3]| {
            let rise = -dot(up, axis) / dot(up, up0);
            [axis[0] + rise * up0[0], axis[1] + rise * up0[1], axis[2] + rise * up0[2]]
        };
        let (along_east, along_north) = (moved(east0), moved(north0));
        [
            [per_lat * dot(north, along_east), per_lat * dot(north, along_north)],
            [per_lon * dot(east, along_east), per_lon * dot(east, along_north)],
        ]
    }
}

/// Where a request's local frame lies: its geodetic origin, when the request gave one, and the
/// elevation of its ground plane above mean sea level.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placement {
    /// The local frame on WGS84; `None` when every position was local and no origin was given.
    pub frame: Option<LocalFrame>,
    /// Elevation of the ground plane above mean sea level, m.
    pub ground_elevation_m: f64,
}

#[cfg(test)]
mod tests {
    use geographiclib_rs::{Geodesic, InverseGeodesic};

    use super::*;

    #[test]
    fn geodetic_to_ecef_matches_the_published_geographiclib_example() {
        // GeographicLib's CartConvert documentation: 33.3 44.4 6000 -> 3816209.60 3737108.55 3485109.57.
        let (x, y, z) = map_3d::geodetic2ecef(33.3_f64.to_radians(), 44.4_f64.to_radians(), 6000.0, Ellipsoid::WGS84);
        assert!((x - 3816209.60).abs() < 0.01 && (y - 3737108.55).abs() < 0.01 && (z - 3485109.57).abs() < 0.01);
        // And its local-frame example: origin 33 44 20 -> 37288.97 33374.29 5783.64.
        let (e, n, u) = map_3d::geodetic2enu(
            33.3_f64.to_radians(),
            44.4_f64.to_radians(),
            6000.0,
            33.0_f64.to_radians(),
            44.0_f64.to_radians(),
            20.0,
            Ellipsoid::WGS84,
        );
        assert!(
            (e - 37288.97).abs() < 0.01 && (n - 33374.29).abs() < 0.01 && (u - 5783.64).abs() < 0.01,
            "{e} {n} {u}"
        );
    }

    const PLACES: [(f64, f64); 6] =
        [(0.0, 0.0), (47.3769, 8.5417), (-33.9, 151.2), (64.8, -147.7), (-77.85, 166.67), (12.0, 179.9)];
    const OFFSETS: [(f64, f64, f64); 4] =
        [(50_000.0, 0.0, 0.0), (-35_000.0, 35_000.0, 200.0), (0.0, -50_000.0, 1000.0), (123.4, 5.6, 10.0)];

    #[test]
    fn geodetic_ecef_enu_round_trips_stay_under_a_millimetre_within_50_km() {
        for (lat0, lon0) in PLACES {
            let (lat0, lon0) = (f64::to_radians(lat0), f64::to_radians(lon0));
            for (e, n, u) in OFFSETS {
                let (lat, lon, h) = map_3d::enu2geodetic(e, n, u, lat0, lon0, 350.0, Ellipsoid::WGS84);
                let (e2, n2, u2) = map_3d::geodetic2enu(lat, lon, h, lat0, lon0, 350.0, Ellipsoid::WGS84);
                let error = ((e2 - e).powi(2) + (n2 - n).powi(2) + (u2 - u).powi(2)).sqrt();
                assert!(error < 1e-3, "{error} m at ({lat0}, {lon0}) ({e}, {n}, {u})");
            }
        }
    }

    #[test]
    fn the_ground_jacobian_is_the_maps_derivative() {
        for (lat0, lon0) in PLACES {
            let frame = LocalFrame::new(GeoPoint { lat_deg: lat0, lon_deg: lon0 }, 350.0);
            for (e, n, _) in OFFSETS {
                let at = frame.to_geodetic(e, n);
                let jacobian = frame.ground_jacobian(at);
                // Central differences of 1 m: their error is about 1 m^2 / R^2 of the derivative.
                let step = |de: f64, dn: f64| {
                    let (plus, minus) = (frame.to_geodetic(e + de, n + dn), frame.to_geodetic(e - de, n - dn));
                    let lon = (plus.lon_deg - minus.lon_deg + 540.0).rem_euclid(360.0) - 180.0;
                    [(plus.lat_deg - minus.lat_deg) / 2.0, lon / 2.0]
                };
                let (by_east, by_north) = (step(1.0, 0.0), step(0.0, 1.0));
                let scale = 1.0 / 111_000.0 / at.lat_deg.to_radians().cos();
                for (row, differences) in [(0, [by_east[0], by_north[0]]), (1, [by_east[1], by_north[1]])] {
                    for column in 0..2 {
                        let error = (jacobian[row][column] - differences[column]).abs();
                        assert!(error < 1e-6 * scale, "({lat0}, {lon0}) ({e}, {n}) [{row}][{column}]: {error}");
                    }
                }
            }
        }
    }

    #[test]
    fn local_ground_points_round_trip_under_a_millimetre_within_50_km() {
        for (lat, lon) in PLACES {
            let frame = LocalFrame::new(GeoPoint::new("", lat, lon).unwrap(), 350.0);
            for (e, n, _) in OFFSETS {
                let (e2, n2) = frame.to_local(frame.to_geodetic(e, n));
                assert!((e2 - e).hypot(n2 - n) < 1e-3, "({lat}, {lon}) ({e}, {n}): ({e2}, {n2})");
            }
            let target = GeoPoint::new("", lat + 0.3, lon - 0.2).unwrap();
            let (e, n) = frame.to_local(target);
            let back = frame.to_geodetic(e, n);
            assert!((back.lat_deg - target.lat_deg).abs() < 1e-9 && (back.lon_deg - target.lon_deg).abs() < 1e-9);
        }
    }

    #[test]
    fn local_distance_and_bearing_match_the_geodesic_at_1_km() {
        let geodesic = Geodesic::wgs84();
        for (lat, lon) in [(0.0, 0.0), (47.3769, 8.5417), (-33.9, 151.2), (70.0, 25.0)] {
            let frame = LocalFrame::new(GeoPoint::new("", lat, lon).unwrap(), 0.0);
            for bearing in [0.0_f64, 37.0, 90.0, 200.0, 315.0] {
                let (e, n) = (1000.0 * bearing.to_radians().sin(), 1000.0 * bearing.to_radians().cos());
                let point = frame.to_geodetic(e, n);
                let (distance, azimuth, _, _): (f64, f64, f64, f64) =
                    geodesic.inverse(lat, lon, point.lat_deg, point.lon_deg);
                assert!((distance - 1000.0).abs() < 0.01, "distance {distance} at ({lat}, {lon}) bearing {bearing}");
                let azimuth = azimuth.rem_euclid(360.0);
                let cross = 1000.0 * ((azimuth - bearing + 540.0).rem_euclid(360.0) - 180.0).to_radians();
                assert!(cross.abs() < 0.01, "azimuth {azimuth} vs {bearing}: {cross} m across");
            }
        }
    }

    #[test]
    fn latitudes_and_longitudes_are_checked() {
        assert_eq!(GeoPoint::new("/origin", 91.0, 0.0).unwrap_err()[0].pointer.as_str(), "/origin/lat_deg");
        assert_eq!(GeoPoint::new("/origin", 0.0, -181.0).unwrap_err()[0].pointer.as_str(), "/origin/lon_deg");
        assert_eq!(GeoPoint::new("/origin", f64::NAN, f64::INFINITY).unwrap_err().len(), 2);
        assert!(GeoPoint::new("/origin", -90.0, 180.0).is_ok());
    }

    #[test]
    fn longitudes_wrap_across_the_antimeridian() {
        let frame = LocalFrame::new(GeoPoint::new("", 0.0, 179.999).unwrap(), 0.0);
        let point = frame.to_geodetic(1000.0, 0.0);
        assert!(point.lon_deg < -179.99 && point.lon_deg >= -180.0, "{}", point.lon_deg);
    }
}
