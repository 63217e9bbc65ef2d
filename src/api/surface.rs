//! The loaded elevation models as a ground surface of one request's local frame: heights above
//! its reference plane at local east and north, and the pieces the solver bounds a path over.
//!
//! A local point is the ground point of the frame's geodesy ([`LocalFrame::to_geodetic`], through
//! the fast [`GroundMap`] near the frame's origin); its height is the models' bilinear surface
//! there, minus the reference elevation. Over a small
//! rectangle the map from the local frame to a model's grid is affine to within the curvature
//! of the earth (a departure of about `d^2 / R` over a distance `d`); that departure, times the
//! surface's gradient, is added to the remainder a [`Patch::Smooth`] states, and the rectangle's
//! latitude and longitude bounds are widened by it.

use std::sync::Arc;

use super::geodesy::{GeoPoint, LocalFrame};
use super::ground_map::GroundMap;
use crate::ballistics::ground::{OffSurface, Patch, Rectangle, Surface};
use crate::terrain::{Bounds, Lookup, Piece, Terrain};

/// Mean earth radius, for the curvature margin, m.
const EARTH_RADIUS_M: f64 = 6_371_000.0;
/// Most cells each way a rectangle spanning pieces may cover for the surface over it to be
/// bounded from its own corners and grid lines (else from the samples around it).
const MAX_SPANNED: f64 = 4.0;
/// The relative margin on a cell's steepest gradient for the map's variation over a rectangle.
const STEEPEST_MARGIN: f64 = 1e-3;
/// Lines each way of such a rectangle: its two edges and the grid lines strictly between them.
const MAX_LINES: usize = MAX_SPANNED as usize + 2;

/// The models seen from one frame, heights above its reference plane.
#[derive(Debug)]
pub struct FrameSurface {
    terrain: Arc<Terrain>,
    map: GroundMap,
    reference_m: f64,
}

impl FrameSurface {
    /// The surface of `terrain` in `frame`, heights above `reference_m` (above mean sea level).
    pub fn new(terrain: Arc<Terrain>, frame: LocalFrame, reference_m: f64) -> Self {
        Self { terrain, map: GroundMap::new(frame), reference_m }
    }

    /// The piece of the surface under a local point.
    fn piece(&self, east_m: f64, north_m: f64) -> Result<(GeoPoint, Piece), OffSurface> {
        let point = self.map.point(east_m, north_m);
        match self.terrain.piece(point.lat_deg, point.lon_deg) {
            Ok(piece) => Ok((point, piece)),
            Err(lookup) => Err(OffSurface { east_m, north_m, void: matches!(lookup, Lookup::Void { .. }) }),
        }
    }

    /// The highest the surface of model `index` (the only one there) gets over `bounds`, when
    /// they span at most [`MAX_SPANNED`] of its cells each way: bilinear on each piece, the
    /// surface is highest over a piece's part of the bounds at one of that part's corners, so
    /// the bounds' corners, where their edges cross grid lines and the samples inside them
    /// hold the maximum. This bound tightens to the surface's height as the bounds shrink, also
    /// where they straddle a line between pieces (a path along a row of samples), which the
    /// models' scan of the samples around the bounds does not.
    fn highest_within(&self, index: usize, bounds: &Bounds) -> Option<Result<f64, Lookup>> {
        let (west, north) = self.grid_at(index, GeoPoint { lat_deg: bounds.north_deg, lon_deg: bounds.west_deg });
        let (east, south) = self.grid_at(index, GeoPoint { lat_deg: bounds.south_deg, lon_deg: bounds.east_deg });
        if east - west > MAX_SPANNED || south - north > MAX_SPANNED {
            return None;
        }
        // The bounds' edges and the grid lines strictly between them (at most MAX_SPANNED).
        let lines = |from: f64, to: f64| {
            let mut lines = [from; MAX_LINES];
            lines[1] = to;
            let mut count = 2;
            for k in from.floor() as i64 + 1..=to.ceil() as i64 - 1 {
                let k = k as f64;
                if k > from && k < to && count < MAX_LINES {
                    lines[count] = k;
                    count += 1;
                }
            }
            (lines, count)
        };
        let ((columns, across), (rows, down)) = (lines(west, east), lines(north, south));
        let p = self.terrain.models()[index].placement();
        let mut highest = f64::NEG_INFINITY;
        for &row in &rows[..down] {
            for &column in &columns[..across] {
                let (lat, lon) = (p.first_lat_deg - row * p.step_lat_deg, p.first_lon_deg + column * p.step_lon_deg);
                let piece = match self.terrain.piece(lat, lon) {
                    Ok(piece) => piece,
                    Err(lookup) => return Some(Err(lookup)),
                };
                let (x, y) = self.grid_at(piece.model, GeoPoint { lat_deg: lat, lon_deg: lon });
                highest = highest.max(bilinear(&piece, x, y).0);
            }
        }
        Some(Ok(highest))
    }

    /// The image of a local rectangle on the models' latitude and longitude: affine about its
    /// centre, by the map's derivatives there, within a margin for the earth's curvature.
    fn image(&self, rectangle: &Rectangle) -> Image {
        let (centre_east, centre_north) = rectangle.centre();
        let diagonal = rectangle.diagonal();
        // How far the earth's curvature takes the rectangle from an affine image, with room.
        let curvature_m = 4.0 * (diagonal * diagonal + 1.0) / EARTH_RADIUS_M;
        let (centre, [lat_per, lon_per]) = self.map.point_with_jacobian(centre_east, centre_north);
        let (half_east, half_north) =
            (0.5 * (rectangle.east.1 - rectangle.east.0), 0.5 * (rectangle.north.1 - rectangle.north.0));
        let reach = |[along_east, along_north]: [f64; 2]| along_east.abs() * half_east + along_north.abs() * half_north;
        let (reach_lon, reach_lat) = (reach(lon_per), reach(lat_per));
        // A displacement of `curvature_m` in any direction moves latitude and longitude by at
        // most that times the sum of their derivatives' sizes.
        let spread = |[along_east, along_north]: [f64; 2]| curvature_m * (along_east.abs() + along_north.abs());
        let (margin_lon, margin_lat) = (spread(lon_per), spread(lat_per));
        let bounds = Bounds {
            west_deg: centre.lon_deg - reach_lon - margin_lon,
            east_deg: centre.lon_deg + reach_lon + margin_lon,
            south_deg: centre.lat_deg - reach_lat - margin_lat,
            north_deg: centre.lat_deg + reach_lat + margin_lat,
        };
        Image { centre, lat_per, lon_per, curvature_m, bounds }
    }

    /// The grid coordinates (column, row) of a geodetic point in model `index`.
    fn grid_at(&self, index: usize, point: GeoPoint) -> (f64, f64) {
        let p = self.terrain.models()[index].placement();
        ((point.lon_deg - p.first_lon_deg) / p.step_lon_deg, (p.first_lat_deg - point.lat_deg) / p.step_lat_deg)
    }
}

/// A local rectangle's image on latitude and longitude ([`FrameSurface::image`]).
struct Image {
    /// The image of its centre.
    centre: GeoPoint,
    /// The latitude's derivatives there, degrees per metre east and north.
    lat_per: [f64; 2],
    /// The longitude's, likewise.
    lon_per: [f64; 2],
    /// How far the earth's curvature may take the image from the affine one, m.
    curvature_m: f64,
    /// The bounds that hold the image.
    bounds: Bounds,
}

/// Where `rectangle` has no height, as the models' `lookup` says: at its centre.
fn off_at(rectangle: &Rectangle, lookup: Lookup) -> OffSurface {
    let (east_m, north_m) = rectangle.centre();
    OffSurface { east_m, north_m, void: matches!(lookup, Lookup::Void { .. }) }
}

/// The bilinear height of `piece` at grid coordinates `(x, y)` and its gradient in them.
fn bilinear(piece: &Piece, x: f64, y: f64) -> (f64, f64, f64) {
    let [z00, z10, z01, z11] = piece.corners;
    let (fx, fy) = (x - piece.column, y - piece.row);
    let height = z00 * (1.0 - fx) * (1.0 - fy) + z10 * fx * (1.0 - fy) + z01 * (1.0 - fx) * fy + z11 * fx * fy;
    let per_x = (z10 - z00) * (1.0 - fy) + (z11 - z01) * fy;
    let per_y = (z01 - z00) * (1.0 - fx) + (z11 - z10) * fx;
    (height, per_x, per_y)
}

impl Surface for FrameSurface {
    fn height_m(&self, east_m: f64, north_m: f64) -> Result<f64, OffSurface> {
        let (point, piece) = self.piece(east_m, north_m)?;
        let (x, y) = self.grid_at(piece.model, point);
        Ok(bilinear(&piece, x, y).0 - self.reference_m)
    }

    fn patch(&self, rectangle: &Rectangle) -> Result<Patch, OffSurface> {
        let Image { centre, lat_per, lon_per, curvature_m, bounds } = self.image(rectangle);
        let lookup_off = |lookup| off_at(rectangle, lookup);
        let piece = self.terrain.piece(centre.lat_deg, centre.lon_deg).map_err(lookup_off)?;
        let grid = |lat: f64, lon: f64| self.grid_at(piece.model, GeoPoint { lat_deg: lat, lon_deg: lon });
        let (west, north) = grid(bounds.north_deg, bounds.west_deg);
        let (east, south) = grid(bounds.south_deg, bounds.east_deg);
        let inside =
            west >= piece.column && east <= piece.column + 1.0 && north >= piece.row && south <= piece.row + 1.0;
        let alone = self.terrain.alone_in(piece.model, &bounds);
        if !(inside && alone) {
            let highest = match alone.then(|| self.highest_within(piece.model, &bounds)).flatten() {
                Some(highest) => highest.map_err(lookup_off)?,
                None => self.terrain.highest(&bounds).map_err(lookup_off)?,
            };
            return Ok(Patch::Highest(highest - self.reference_m));
        }
        let (x, y) = self.grid_at(piece.model, centre);
        let (height, per_x, per_y) = bilinear(&piece, x, y);
        // The grid's coordinates per metre east and north, at the centre (rows run south).
        let p = self.terrain.models()[piece.model].placement();
        let (xe, xn) = (lon_per[0] / p.step_lon_deg, lon_per[1] / p.step_lon_deg);
        let (ye, yn) = (-lat_per[0] / p.step_lat_deg, -lat_per[1] / p.step_lat_deg);
        let slope = (per_x * xe + per_y * ye, per_x * xn + per_y * yn);
        let [z00, z10, z01, z11] = piece.corners;
        let twist = (z00 - z10 - z01 + z11).abs() * 0.25 * (east - west) * (south - north);
        let remainder_m = twist + (slope.0 * slope.0 + slope.1 * slope.1).sqrt() * curvature_m;
        // The gradient in the grid is bilinear's: its parts lie between their values on the
        // cell's edges; the map's derivatives vary over the rectangle by about its size over the
        // earth's radius (a margin of STEEPEST_MARGIN covers that for rectangles of kilometres).
        let (most_x, most_y) = ((z10 - z00).abs().max((z11 - z01).abs()), (z01 - z00).abs().max((z11 - z10).abs()));
        let (steepest_east, steepest_north) =
            (most_x * xe.abs() + most_y * ye.abs(), most_x * xn.abs() + most_y * yn.abs());
        let steepest =
            (steepest_east * steepest_east + steepest_north * steepest_north).sqrt() * (1.0 + STEEPEST_MARGIN);
        Ok(Patch::Smooth { height_m: height - self.reference_m, slope, remainder_m, steepest })
    }

    /// The highest sample around the rectangle's image (the models' scan): looser than its
    /// patch, and cheaper where the rectangle spans cells.
    fn highest_m(&self, rectangle: &Rectangle) -> Result<f64, OffSurface> {
        let highest = self.terrain.highest(&self.image(rectangle).bounds);
        highest.map(|h| h - self.reference_m).map_err(|lookup| off_at(rectangle, lookup))
    }
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;
    use crate::terrain::{self, Lookup};

    #[test]
    fn both_bounds_of_a_rectangle_hold_the_real_surface_over_it() {
        let srtm = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/terrain/srtm_ref.tif");
        let models = terrain::load(&[srtm], 256 << 20).expect("the model loads");
        let top = models.models()[0].height_range().expect("samples").1;
        let (lat_deg, lon_deg) = (39.5, 40.4);
        let Lookup::Found(found) = models.at(lat_deg, lon_deg) else { panic!("no terrain at the frame") };
        let frame = LocalFrame::new(GeoPoint { lat_deg, lon_deg }, found.height_msl_m);
        let surface = FrameSurface::new(Arc::new(models), frame, found.height_msl_m);
        let mut state = 7_u64;
        let mut uniform = || {
            state = state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
            (state >> 11) as f64 / (1_u64 << 53) as f64
        };
        for _ in 0..300 {
            let (east, north) = (6000.0 * uniform() - 3000.0, 6000.0 * uniform() - 3000.0);
            // Half-sides from a metre, inside a cell, to 400 m, across several.
            let (half_east, half_north) = (10f64.powf(2.6 * uniform()), 10f64.powf(2.6 * uniform()));
            let rectangle = Rectangle {
                east: (east - half_east, east + half_east),
                north: (north - half_north, north + half_north),
            };
            let cheap = surface.highest_m(&rectangle).expect("terrain over the rectangle");
            let patch = surface.patch(&rectangle).expect("terrain over the rectangle").highest(&rectangle);
            assert!(cheap <= top - found.height_msl_m, "{rectangle:?}: {cheap} above the model's top");
            for i in 0..=12 {
                for j in 0..=12 {
                    let (e, n) = (
                        rectangle.east.0 + f64::from(i) / 12.0 * 2.0 * half_east,
                        rectangle.north.0 + f64::from(j) / 12.0 * 2.0 * half_north,
                    );
                    let height = surface.height_m(e, n).expect("terrain at the point");
                    assert!(
                        cheap >= height && patch >= height,
                        "{rectangle:?} at {e}, {n}: {height} over {cheap}, {patch}"
                    );
                }
            }
        }
    }
}
