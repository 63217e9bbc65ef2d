//! A frame's ground-point map near its origin, fast: the latitude and longitude of
//! [`LocalFrame::to_geodetic`] as Chebyshev interpolants over a square around the origin.
//!
//! The exact map solves for the ground point with Newton steps through a geodetic conversion
//! (about 0.2 us); a terrain fall asks it for every surface check. The map is analytic at the
//! earth's scale, so within [`HALF_SIDE_M`] of the origin a series of total degree 5 in east and north (21 terms)
//! follows it to the rounding of a degree's last bit, a few nanometres (the interpolation's own
//! error scales as `(HALF_SIDE_M / R)^6 R`; degree 4 is off by 13 nm at 78 degrees). Each map
//! is checked against the exact one at points between the nodes when it is built, and serves
//! only when it agrees there to [`TOLERANCE_M`]; beyond the square, or where the check fails
//! (next to a pole), the exact map answers.

use super::geodesy::{GeoPoint, LocalFrame};

/// Half the side of the square around the origin the interpolants cover, m.
pub const HALF_SIDE_M: f64 = 5_000.0;
/// Chebyshev nodes each way (the degree plus one).
const NODES: usize = 6;
/// The largest distance on the ground between the interpolated and the exact points at the
/// check points for the interpolants to serve, m: a few times what the last bit of a latitude
/// or longitude in degrees stands for (0.8 to 3 nm), the exact map's own rounding.
pub const TOLERANCE_M: f64 = 1e-8;
/// Where the check compares, as fractions of [`HALF_SIDE_M`] east and north: near the square's
/// edges, where an interpolant's error peaks, and between nodes inside.
const CHECKS: [f64; 3] = [-0.98, 0.13, 0.98];
/// Metres per degree of latitude, roughly: for the check's distance only.
const METRES_PER_DEGREE: f64 = 111_000.0;

/// Chebyshev coefficients of a function of the square, `[j][i]` for `T_i(x) T_j(y)` with `x`,
/// `y` the east and north over [`HALF_SIDE_M`].
type Series = [[f64; NODES]; NODES];

/// The ground-point map of one frame: interpolated near its origin, exact elsewhere.
#[derive(Debug, Clone)]
pub struct GroundMap {
    frame: LocalFrame,
    /// The latitude's and the longitude's offsets from the origin, degrees; none when the check
    /// found them off.
    series: Option<[Series; 2]>,
}

/// `T_i(x)` and their derivatives `T_i'(x)`, `i < NODES`.
fn chebyshev(x: f64) -> ([f64; NODES], [f64; NODES]) {
    let (mut t, mut dt) = ([0.0; NODES], [0.0; NODES]);
    // T_i' = i U_(i-1), with U the polynomials of the second kind.
    let mut u = [0.0; NODES];
    t[0] = 1.0;
    u[0] = 1.0;
    t[1] = x;
    u[1] = 2.0 * x;
    for i in 2..NODES {
        t[i] = 2.0 * x * t[i - 1] - t[i - 2];
        u[i] = 2.0 * x * u[i - 1] - u[i - 2];
    }
    for i in 1..NODES {
        dt[i] = i as f64 * u[i - 1];
    }
    (t, dt)
}

/// `sum c_ij a_i b_j` over `i + j < NODES`: the terms of higher total degree are below the
/// rounding (a term of degree `k` is of the order `(HALF_SIDE_M / R)^k R`).
fn sum(series: &Series, a: &[f64; NODES], b: &[f64; NODES]) -> f64 {
    series
        .iter()
        .zip(b)
        .enumerate()
        .map(|(j, (row, bj))| bj * row[..NODES - j].iter().zip(a).map(|(c, ai)| c * ai).sum::<f64>())
        .sum()
}

/// `lon - origin`, degrees, into (-180, 180].
fn offset_deg(lon_deg: f64, origin_deg: f64) -> f64 {
    let offset = lon_deg - origin_deg;
    if offset > 180.0 {
        offset - 360.0
    } else if offset <= -180.0 {
        offset + 360.0
    } else {
        offset
    }
}

/// A longitude into [-180, 180].
fn wrapped_deg(lon_deg: f64) -> f64 {
    if lon_deg > 180.0 {
        lon_deg - 360.0
    } else if lon_deg < -180.0 {
        lon_deg + 360.0
    } else {
        lon_deg
    }
}

impl GroundMap {
    /// The map of `frame`, its interpolants built from the exact map at the Chebyshev nodes and
    /// checked.
    pub fn new(frame: LocalFrame) -> Self {
        let origin = frame.origin();
        let nodes: [f64; NODES] =
            std::array::from_fn(|k| (std::f64::consts::PI * (k as f64 + 0.5) / NODES as f64).cos());
        let mut values = [[[0.0; NODES]; NODES]; 2];
        for (l, &y) in nodes.iter().enumerate() {
            for (k, &x) in nodes.iter().enumerate() {
                let point = frame.to_geodetic(x * HALF_SIDE_M, y * HALF_SIDE_M);
                values[0][l][k] = point.lat_deg - origin.lat_deg;
                values[1][l][k] = offset_deg(point.lon_deg, origin.lon_deg);
            }
        }
        // c_ij = (2 - [i = 0]) (2 - [j = 0]) / N^2 sum_kl f(x_k, y_l) T_i(x_k) T_j(y_l).
        let at_nodes = nodes.map(|x| chebyshev(x).0);
        let weight = |i: usize| if i == 0 { 1.0 } else { 2.0 } / NODES as f64;
        let series = values.map(|f| {
            let mut c = [[0.0; NODES]; NODES];
            for (j, row) in c.iter_mut().enumerate() {
                for (i, cij) in row.iter_mut().enumerate() {
                    let mut total = 0.0;
                    for (l, fl) in f.iter().enumerate() {
                        for (k, fkl) in fl.iter().enumerate() {
                            total += fkl * at_nodes[k][i] * at_nodes[l][j];
                        }
                    }
                    *cij = weight(i) * weight(j) * total;
                }
            }
            c
        });
        let mut map = Self { frame, series: Some(series) };
        let per_lon = METRES_PER_DEGREE * origin.lat_deg.to_radians().cos();
        let agrees = CHECKS.iter().all(|&y| {
            CHECKS.iter().all(|&x| {
                let (east, north) = (x * HALF_SIDE_M, y * HALF_SIDE_M);
                let (fast, exact) = (map.point(east, north), frame.to_geodetic(east, north));
                let along = (fast.lat_deg - exact.lat_deg) * METRES_PER_DEGREE;
                let across = offset_deg(fast.lon_deg, exact.lon_deg) * per_lon;
                along.hypot(across) <= TOLERANCE_M
            })
        });
        if !agrees {
            map.series = None;
        }
        map
    }

    /// The series and the square's fractions of a point, when the interpolants serve there.
    fn inside(&self, east_m: f64, north_m: f64) -> Option<(&[Series; 2], f64, f64)> {
        let (x, y) = (east_m / HALF_SIDE_M, north_m / HALF_SIDE_M);
        let series = self.series.as_ref()?;
        (x.abs() <= 1.0 && y.abs() <= 1.0).then_some((series, x, y))
    }

    /// The ground point under `(east_m, north_m)`: [`LocalFrame::to_geodetic`].
    pub fn point(&self, east_m: f64, north_m: f64) -> GeoPoint {
        let Some(([lat, lon], x, y)) = self.inside(east_m, north_m) else {
            return self.frame.to_geodetic(east_m, north_m);
        };
        self.at(lat, lon, &chebyshev(x).0, &chebyshev(y).0)
    }

    /// The ground point under `(east_m, north_m)` and the map's derivatives there,
    /// `[[dlat/de, dlat/dn], [dlon/de, dlon/dn]]`, degrees per metre:
    /// [`LocalFrame::ground_jacobian`].
    pub fn point_with_jacobian(&self, east_m: f64, north_m: f64) -> (GeoPoint, [[f64; 2]; 2]) {
        let Some(([lat, lon], x, y)) = self.inside(east_m, north_m) else {
            let point = self.frame.to_geodetic(east_m, north_m);
            return (point, self.frame.ground_jacobian(point));
        };
        let ((tx, dx), (ty, dy)) = (chebyshev(x), chebyshev(y));
        let derivatives = |series| [sum(series, &dx, &ty) / HALF_SIDE_M, sum(series, &tx, &dy) / HALF_SIDE_M];
        (self.at(lat, lon, &tx, &ty), [derivatives(lat), derivatives(lon)])
    }

    /// The point the series `lat` and `lon` give at the Chebyshev values `tx`, `ty`.
    fn at(&self, lat: &Series, lon: &Series, tx: &[f64; NODES], ty: &[f64; NODES]) -> GeoPoint {
        let origin = self.frame.origin();
        GeoPoint { lat_deg: origin.lat_deg + sum(lat, tx, ty), lon_deg: wrapped_deg(origin.lon_deg + sum(lon, tx, ty)) }
    }

    /// Whether the interpolants serve (the check at build passed).
    #[cfg(test)]
    fn interpolates(&self) -> bool {
        self.series.is_some()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The distance between two points on the ground, roughly, m.
    fn apart_m(a: GeoPoint, b: GeoPoint) -> f64 {
        let along = (a.lat_deg - b.lat_deg) * METRES_PER_DEGREE;
        let across = offset_deg(a.lon_deg, b.lon_deg) * METRES_PER_DEGREE * a.lat_deg.to_radians().cos();
        along.hypot(across)
    }

    #[test]
    fn the_interpolants_follow_the_exact_map_over_the_square() {
        for (lat_deg, lon_deg, elevation_m) in
            [(39.5, 40.4, 1600.0), (0.0, 0.0, 0.0), (-33.9, 151.2, 20.0), (78.2, 15.6, 400.0), (64.1, -179.99, 30.0)]
        {
            let frame = LocalFrame::new(GeoPoint { lat_deg, lon_deg }, elevation_m);
            let map = GroundMap::new(frame);
            assert!(map.interpolates(), "at {lat_deg}, {lon_deg}");
            let mut worst = (0.0_f64, 0.0_f64);
            for i in -20..=20 {
                for j in -20..=20 {
                    let (east, north) = (f64::from(i) * 250.0, f64::from(j) * 247.0);
                    let exact = frame.to_geodetic(east, north);
                    let (point, jacobian) = map.point_with_jacobian(east, north);
                    assert_eq!(point, map.point(east, north));
                    worst.0 = worst.0.max(apart_m(point, exact));
                    let exact_jacobian = frame.ground_jacobian(exact);
                    for (row, exact_row) in jacobian.iter().zip(&exact_jacobian) {
                        for (d, exact_d) in row.iter().zip(exact_row) {
                            worst.1 = worst.1.max((d - exact_d).abs() * METRES_PER_DEGREE);
                        }
                    }
                }
            }
            eprintln!("{lat_deg} {lon_deg}: {worst:?}");
            // Within the tolerance on the ground, and the derivatives to 1e-9 (m per m).
            assert!(worst.0 < TOLERANCE_M, "at {lat_deg}, {lon_deg}: {worst:?}");
            assert!(worst.1 < 1e-9, "at {lat_deg}, {lon_deg}: {worst:?}");
        }
    }

    #[test]
    fn beyond_the_square_and_next_to_a_pole_the_exact_map_answers() {
        let frame = LocalFrame::new(GeoPoint { lat_deg: 39.5, lon_deg: 40.4 }, 1600.0);
        let map = GroundMap::new(frame);
        let (east, north) = (HALF_SIDE_M + 1.0, -3000.0);
        assert_eq!(map.point(east, north), frame.to_geodetic(east, north));
        let polar = LocalFrame::new(GeoPoint { lat_deg: 89.99, lon_deg: 10.0 }, 0.0);
        let map = GroundMap::new(polar);
        assert!(!map.interpolates());
        assert_eq!(map.point(100.0, 200.0), polar.to_geodetic(100.0, 200.0));
    }
}
