//! The grid of section 3, and a point's place in it: the regular latitude/longitude grid
//! (template 3.0) and the Lambert conformal grid (template 3.30, on a sphere). A point is found
//! in the grid's own index space (fractional column and row), where the values are interpolated
//! bilinearly; the Lambert grid also says how far its axes turn from true north at a point.

use std::f64::consts::FRAC_PI_4;

use super::ForecastError;
use super::scan::{signed, unsigned};

/// Degrees per unit of a GRIB2 angle (micro-degrees).
const MICRO_DEGREE: f64 = 1e-6;
/// The earth's radius when section 3 gives none (shape 6, the one NCEP uses), m.
const NCEP_RADIUS_M: f64 = 6_371_229.0;

/// A grid the profile can be read on.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    /// Columns (points along a row).
    pub ni: usize,
    /// Rows.
    pub nj: usize,
    /// The projection and where its first point is.
    pub kind: Kind,
    /// Whether u and v are along the grid's axes rather than east and north.
    pub grid_relative_winds: bool,
    /// Whether the first row runs toward decreasing i (west).
    pub i_negative: bool,
    /// Whether rows follow each other toward increasing j (north).
    pub j_positive: bool,
    /// The radius of the sphere the grid is on (or NCEP's, for a latitude/longitude grid on an
    /// ellipsoid), m: for distances, and the Lambert projection.
    pub radius_m: f64,
}

/// The projection of a [`Grid`].
#[derive(Debug, Clone, PartialEq)]
pub enum Kind {
    /// Template 3.0: rows of latitude, columns of longitude.
    LatLon {
        /// The first point's latitude and longitude, degrees.
        first: (f64, f64),
        /// The spacing of columns and rows, degrees (positive).
        step: (f64, f64),
        /// Whether the columns go round the earth (the last column's neighbour is the first).
        global: bool,
    },
    /// Template 3.30: Lambert conformal conic.
    Lambert(Lambert),
}

/// Template 3.30's projection on a sphere.
#[derive(Debug, Clone, PartialEq)]
pub struct Lambert {
    /// The first point's latitude and longitude, degrees.
    pub first: (f64, f64),
    /// The orientation: the meridian parallel to the grid's y axis, degrees.
    pub lov_deg: f64,
    /// The standard parallels, degrees.
    pub latin_deg: (f64, f64),
    /// The spacing along x and y at the standard parallels, m.
    pub step_m: (f64, f64),
}

/// Where a point is in a grid: its fractional column and row, and the four grid points around it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cell {
    /// The point's fractional column and row.
    pub at: (f64, f64),
    /// The indices (in the file's order) of the four grid points, with their bilinear weights:
    /// (i0, j0), (i1, j0), (i0, j1), (i1, j1).
    pub corners: [(usize, usize, f64); 4],
}

impl Grid {
    /// The grid of section 3 (`section`, whole), or why it cannot be read.
    pub fn parse(section: &[u8]) -> Result<Self, ForecastError> {
        let number = |at: usize, n: usize| {
            unsigned(section, at - 1, n).ok_or_else(|| ForecastError::Malformed("section 3 is cut short".into()))
        };
        let angle = |at: usize| {
            signed(section, at - 1, 4)
                .map(|value| value as f64 * MICRO_DEGREE)
                .ok_or_else(|| ForecastError::Malformed("section 3 is cut short".into()))
        };
        let template = number(13, 2)?;
        if number(6, 1)? != 0 || number(11, 1)? != 0 {
            return Err(ForecastError::Unsupported(
                "section 3 defines its grid by a predefined number or a list of points per row".into(),
            ));
        }
        let radius_m = radius(number(15, 1)?, number(16, 1)?, number(17, 4)?);
        let dimension = |at: usize| -> Result<usize, ForecastError> {
            match number(at, 4)? {
                0 => Err(ForecastError::Malformed("section 3 declares a grid of no rows or columns".into())),
                n => Ok(n as usize),
            }
        };
        let (ni, nj) = (dimension(31)?, dimension(35)?);
        let (flags, scanning, kind) = match template {
            0 => {
                if !matches!(number(39, 4)?, 0 | 0xffff_ffff) {
                    return Err(ForecastError::Unsupported(
                        "a latitude/longitude grid in units other than micro-degrees (section 3's basic angle)".into(),
                    ));
                }
                let first = (angle(47)?, angle(51)?);
                let last = (angle(56)?, angle(60)?);
                let flags = number(55, 1)?;
                let scanning = number(72, 1)?;
                let di = number(64, 4)? as f64 * MICRO_DEGREE;
                let dj = number(68, 4)? as f64 * MICRO_DEGREE;
                // Increments not given (flags bits 3 and 4): from the first and last points.
                let di = if flags & 0x20 != 0 && di > 0.0 {
                    di
                } else {
                    (last.1 - first.1).rem_euclid(360.0) / (ni.max(2) - 1) as f64
                };
                let dj =
                    if flags & 0x10 != 0 && dj > 0.0 { dj } else { (last.0 - first.0).abs() / (nj.max(2) - 1) as f64 };
                if !(di > 0.0 && dj > 0.0) {
                    return Err(ForecastError::Malformed("section 3's grid spacing is 0".into()));
                }
                let global = ((ni as f64 * di) - 360.0).abs() < 1e-3;
                (flags, scanning, Kind::LatLon { first, step: (di, dj), global })
            }
            30 => {
                let earth = number(15, 1)?;
                if !matches!(earth, 0 | 1 | 6 | 8) {
                    return Err(ForecastError::Unsupported(format!(
                        "a Lambert conformal grid on an ellipsoid (shape of the earth {earth}, code table 3.2): the server reads it on a sphere only"
                    )));
                }
                let lambert = Lambert {
                    first: (angle(39)?, angle(43)?),
                    lov_deg: angle(52)?,
                    latin_deg: (angle(66)?, angle(70)?),
                    step_m: (number(56, 4)? as f64 * 1e-3, number(60, 4)? as f64 * 1e-3),
                };
                if !(lambert.step_m.0 > 0.0 && lambert.step_m.1 > 0.0) || lambert.latin_deg.0.abs() >= 90.0 {
                    return Err(ForecastError::Malformed(
                        "section 3's Lambert grid has no spacing or a pole as standard parallel".into(),
                    ));
                }
                if lambert.latin_deg.0 == 0.0 && lambert.latin_deg.1 == 0.0 {
                    return Err(ForecastError::Malformed(
                        "section 3's Lambert grid has the equator as its standard parallels".into(),
                    ));
                }
                (number(47, 1)?, number(65, 1)?, Kind::Lambert(lambert))
            }
            other => {
                return Err(ForecastError::Unsupported(format!(
                    "grid definition template 3.{other}: the server reads the regular latitude/longitude grid (3.0) and the Lambert conformal grid (3.30)"
                )));
            }
        };
        if scanning & 0x30 != 0 {
            return Err(ForecastError::Unsupported(format!(
                "scanning mode {scanning:#010b}: the server reads grids stored row by row, every row in the same direction"
            )));
        }
        if ni.checked_mul(nj).is_none_or(|points| points > super::scan::MAX_POINTS) {
            return Err(ForecastError::TooLarge(format!("a grid of {ni} x {nj} points")));
        }
        Ok(Self {
            ni,
            nj,
            kind,
            grid_relative_winds: flags & 0x08 != 0,
            i_negative: scanning & 0x80 != 0,
            j_positive: scanning & 0x40 != 0,
            radius_m,
        })
    }

    /// The template number (0 or 30).
    pub fn template(&self) -> u16 {
        match self.kind {
            Kind::LatLon { .. } => 0,
            Kind::Lambert(_) => 30,
        }
    }

    /// The point's fractional column and row from the first point, toward increasing index.
    fn index(&self, lat: f64, lon: f64) -> (f64, f64) {
        let (x, y) = match &self.kind {
            Kind::LatLon { first, step, .. } => {
                let east = (lon - first.1).rem_euclid(360.0) / step.0;
                let east = if self.i_negative { ((first.1 - lon).rem_euclid(360.0)) / step.0 } else { east };
                let north = (lat - first.0) / step.1;
                (east, if self.j_positive { north } else { -north })
            }
            Kind::Lambert(lambert) => {
                let (x, y) = lambert.project(self.radius_m, lat, lon);
                let (x0, y0) = lambert.project(self.radius_m, lambert.first.0, lambert.first.1);
                let (i, j) = ((x - x0) / lambert.step_m.0, (y - y0) / lambert.step_m.1);
                (if self.i_negative { -i } else { i }, if self.j_positive { j } else { -j })
            }
        };
        (x, y)
    }

    /// Where the point `lat`, `lon` (degrees) is in the grid, or `None` outside it.
    pub fn locate(&self, lat: f64, lon: f64) -> Option<Cell> {
        let (x, y) = self.index(lat, lon);
        let global = matches!(self.kind, Kind::LatLon { global: true, .. });
        let last_i = (self.ni - 1) as f64;
        let last_j = (self.nj - 1) as f64;
        // A tolerance of a millionth of a cell keeps a point on the grid's edge inside it.
        let slack = 1e-6;
        let x = if x > last_i && x < last_i + slack && !global { last_i } else { x };
        let x = if x < 0.0 && x > -slack { 0.0 } else { x };
        let y = if y < 0.0 && y > -slack {
            0.0
        } else if y > last_j && y < last_j + slack {
            last_j
        } else {
            y
        };
        let inside_i = if global { (0.0..self.ni as f64).contains(&x) } else { (0.0..=last_i).contains(&x) };
        if !(inside_i && (0.0..=last_j).contains(&y)) {
            return None;
        }
        let i0 = (x.floor() as usize).min(if global { self.ni - 1 } else { self.ni.saturating_sub(2) });
        let j0 = (y.floor() as usize).min(self.nj.saturating_sub(2));
        let i1 = if global { (i0 + 1) % self.ni } else { (i0 + 1).min(self.ni - 1) };
        let j1 = (j0 + 1).min(self.nj - 1);
        let (fx, fy) = (x - i0 as f64, y - j0 as f64);
        Some(Cell {
            at: (x, y),
            corners: [
                (i0, j0, (1.0 - fx) * (1.0 - fy)),
                (i1, j0, fx * (1.0 - fy)),
                (i0, j1, (1.0 - fx) * fy),
                (i1, j1, fx * fy),
            ],
        })
    }

    /// The position in the file's value order of grid point (`i`, `j`).
    pub fn offset(&self, i: usize, j: usize) -> usize {
        j * self.ni + i
    }

    /// The latitude and longitude of grid point (`i`, `j`), degrees (longitude in [-180, 180)).
    pub fn point(&self, i: usize, j: usize) -> (f64, f64) {
        let di = if self.i_negative { -(i as f64) } else { i as f64 };
        let dj = if self.j_positive { j as f64 } else { -(j as f64) };
        let (lat, lon) = match &self.kind {
            Kind::LatLon { first, step, .. } => (first.0 + dj * step.1, first.1 + di * step.0),
            Kind::Lambert(lambert) => {
                let (x0, y0) = lambert.project(self.radius_m, lambert.first.0, lambert.first.1);
                lambert.unproject(self.radius_m, x0 + di * lambert.step_m.0, y0 + dj * lambert.step_m.1)
            }
        };
        (lat, (lon + 180.0).rem_euclid(360.0) - 180.0)
    }

    /// How far the grid's axes are turned from east and north at longitude `lon`, radians (0 for
    /// a latitude/longitude grid): an earth-relative wind is (u cos a + v sin a, -u sin a + v cos a).
    pub fn rotation(&self, lon: f64) -> f64 {
        match &self.kind {
            Kind::LatLon { .. } => 0.0,
            Kind::Lambert(lambert) => {
                lambert.cone() * ((lon - lambert.lov_deg + 180.0).rem_euclid(360.0) - 180.0).to_radians()
            }
        }
    }
}

impl Lambert {
    /// The cone constant n: sin(Latin1) for a tangent cone, the secant formula otherwise.
    pub fn cone(&self) -> f64 {
        let (phi1, phi2) = (self.latin_deg.0.to_radians(), self.latin_deg.1.to_radians());
        if (phi1 - phi2).abs() < 1e-12 {
            phi1.sin()
        } else {
            (phi1.cos() / phi2.cos()).ln() / ((FRAC_PI_4 + phi2 / 2.0).tan() / (FRAC_PI_4 + phi1 / 2.0).tan()).ln()
        }
    }

    /// R F, the scale of the radius on the cone, m (Snyder 1987, eq. 15-2 and 15-3).
    fn scale(&self, radius_m: f64) -> f64 {
        let n = self.cone();
        let phi1 = self.latin_deg.0.to_radians();
        radius_m * phi1.cos() * (FRAC_PI_4 + phi1 / 2.0).tan().powf(n) / n
    }

    /// The point's x and y on the cone's plane, from the pole, m.
    fn project(&self, radius_m: f64, lat: f64, lon: f64) -> (f64, f64) {
        let n = self.cone();
        let rho = self.scale(radius_m) / (FRAC_PI_4 + lat.to_radians() / 2.0).tan().powf(n);
        let theta = n * ((lon - self.lov_deg + 180.0).rem_euclid(360.0) - 180.0).to_radians();
        (rho * theta.sin(), -rho * theta.cos())
    }

    /// The latitude and longitude of a point of the plane, degrees (the inverse of `project`).
    fn unproject(&self, radius_m: f64, x: f64, y: f64) -> (f64, f64) {
        let n = self.cone();
        let rho = n.signum() * x.hypot(y);
        let theta = (n.signum() * x).atan2(-n.signum() * y);
        let lat = 2.0 * (self.scale(radius_m) / rho).powf(1.0 / n).atan() - std::f64::consts::FRAC_PI_2;
        (lat.to_degrees(), self.lov_deg + (theta / n).to_degrees())
    }
}

/// The radius of the sphere of code table 3.2's `shape`, m (with section 3's scaled radius for
/// shape 1); NCEP's 6,371,229 m for an ellipsoid (used only for distances).
fn radius(shape: u64, scale: u64, value: u64) -> f64 {
    match shape {
        0 => 6_367_470.0,
        1 if value > 0 => value as f64 / 10f64.powi(scale as i32),
        8 => 6_371_200.0,
        _ => NCEP_RADIUS_M,
    }
}

/// The great-circle distance between two points on a sphere of `radius_m`, m.
pub fn distance_m(radius_m: f64, a: (f64, f64), b: (f64, f64)) -> f64 {
    let (lat1, lat2) = (a.0.to_radians(), b.0.to_radians());
    let (dlat, dlon) = (lat2 - lat1, (b.1 - a.1).to_radians());
    let h = (dlat / 2.0).sin().powi(2) + lat1.cos() * lat2.cos() * (dlon / 2.0).sin().powi(2);
    2.0 * radius_m * h.sqrt().min(1.0).asin()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// NCEP's AWIPS grid 211 as the NAM sample gives it.
    fn grid_211() -> Grid {
        Grid {
            ni: 93,
            nj: 65,
            kind: Kind::Lambert(Lambert {
                first: (12.19, -133.459),
                lov_deg: 265.0,
                latin_deg: (25.0, 25.0),
                step_m: (81_270.5, 81_270.5),
            }),
            grid_relative_winds: true,
            i_negative: false,
            j_positive: true,
            radius_m: NCEP_RADIUS_M,
        }
    }

    #[test]
    fn grid_211_turns_its_winds_by_n_times_the_longitude_from_lov() {
        let grid = grid_211();
        // Denver: about -4.2 degrees.
        assert!((grid.rotation(-104.99).to_degrees() + 4.22).abs() < 0.01);
        // The grid's north-western and north-eastern corners: about -24 and +19 degrees.
        let west = grid.point(0, grid.nj - 1);
        let east = grid.point(grid.ni - 1, grid.nj - 1);
        assert!((grid.rotation(west.1).to_degrees() + 24.5).abs() < 0.5, "{west:?}");
        assert!((grid.rotation(east.1).to_degrees() - 19.3).abs() < 0.5, "{east:?}");
    }

    #[test]
    fn the_lambert_projection_inverts_and_locates_grid_points() {
        let grid = grid_211();
        let (lat, lon) = grid.point(40, 30);
        let cell = grid.locate(lat, lon).unwrap();
        assert!((cell.at.0 - 40.0).abs() < 1e-6 && (cell.at.1 - 30.0).abs() < 1e-6, "{cell:?}");
        // The first grid point as section 3 declares it (NCEP grid 211: 12.19 N, 133.459 W).
        let (lat, lon) = grid.point(0, 0);
        assert!((lat - 12.19).abs() < 1e-9 && (lon + 133.459).abs() < 1e-9, "{lat}, {lon}");
        assert!(grid.locate(0.0, -100.0).is_none());
    }

    #[test]
    fn a_secant_cone_uses_the_general_formula() {
        let lambert = Lambert { first: (0.0, 0.0), lov_deg: 0.0, latin_deg: (33.0, 45.0), step_m: (1.0, 1.0) };
        // Snyder's worked example: n = 0.6304777 for 33 and 45 degrees.
        assert!((lambert.cone() - 0.630_477_7).abs() < 1e-6);
    }

    #[test]
    fn a_global_grid_wraps_across_its_last_column() {
        let grid = Grid {
            ni: 144,
            nj: 73,
            kind: Kind::LatLon { first: (90.0, 0.0), step: (2.5, 2.5), global: true },
            grid_relative_winds: false,
            i_negative: false,
            j_positive: false,
            radius_m: NCEP_RADIUS_M,
        };
        let cell = grid.locate(45.0, -1.25).unwrap();
        assert_eq!((cell.corners[0].0, cell.corners[1].0), (143, 0));
        assert_eq!((cell.corners[0].1, cell.corners[2].1), (18, 19));
        // 45 N is row 18 exactly and -1.25 is halfway between 357.5 and 360 (0) degrees east.
        assert!((cell.corners[0].2 - 0.5).abs() < 1e-12 && (cell.corners[1].2 - 0.5).abs() < 1e-12, "{cell:?}");
        assert!((cell.corners.iter().map(|c| c.2).sum::<f64>() - 1.0).abs() < 1e-12);
        // Rows run from north to south: the first row is 90 N.
        assert_eq!(grid.point(0, 0), (90.0, 0.0));
        assert_eq!(grid.point(143, 36), (0.0, -2.5));
        // The same grid stored south to north.
        let south_first = Grid {
            kind: Kind::LatLon { first: (-90.0, 0.0), step: (2.5, 2.5), global: true },
            j_positive: true,
            ..grid
        };
        let cell = south_first.locate(-88.75, 1.25).unwrap();
        assert_eq!((cell.corners[0].0, cell.corners[0].1), (0, 0));
        assert!(cell.corners.iter().all(|c| (c.2 - 0.25).abs() < 1e-12));
    }

    #[test]
    fn distances_are_great_circles() {
        let quarter = distance_m(6_371_229.0, (0.0, 0.0), (0.0, 90.0));
        assert!((quarter - 6_371_229.0 * std::f64::consts::FRAC_PI_2).abs() < 1e-6);
    }
}
