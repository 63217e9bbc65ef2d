//! The surface over the loaded models: which model answers at a point, and the bilinear height,
//! slope and aspect there.

use super::grid::{Bounds, Grid, Sampling, metres_per_degree};

/// The terrain at a point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Elevation {
    /// Height above mean sea level, metres, as the model gives it (a geoid height).
    pub height_msl_m: f64,
    /// The slope, degrees from horizontal, of the bilinear surface.
    pub slope_deg: f64,
    /// The downhill direction, degrees true in [0, 360); none where the surface is level.
    pub aspect_deg: Option<f64>,
    /// The index of the model it came from in [`Terrain::models`].
    pub model: usize,
}

/// What the surface says at a point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Lookup {
    /// No model covers the point.
    Outside,
    /// The model that covers it (its index in [`Terrain::models`]) has a void among the four
    /// samples around it.
    Void {
        /// The model's index.
        model: usize,
    },
    /// The terrain there.
    Found(Elevation),
}

/// Another model on the same grid as one model: its index and where its first sample is in the
/// one model's columns and rows.
#[derive(Debug, Clone, Copy)]
struct Neighbour {
    model: usize,
    column: i64,
    row: i64,
}

/// The loaded models as one surface. Models are kept in the order of precedence between equal
/// resolutions, lowest first: the one named last on the command line (then the later file
/// name) wins.
#[derive(Debug, Clone, Default)]
pub struct Terrain {
    models: Vec<Grid>,
    /// For each model, the other models on its grid, highest precedence first.
    neighbours: Vec<Vec<Neighbour>>,
}

/// The bilinear piece of the surface around a point: one cell of one model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Piece {
    /// The model's index in [`Terrain::models`].
    pub model: usize,
    /// The point's column and row in the model's grid (fractional, from its first sample).
    pub x: f64,
    /// See `x`.
    pub y: f64,
    /// The cell's first column and row: the surface is bilinear for `x` in `[column, column + 1]`
    /// and `y` in `[row, row + 1]`.
    pub column: f64,
    /// See `column`.
    pub row: f64,
    /// The samples at the cell's corners: north-west, north-east, south-west, south-east, m.
    pub corners: [f64; 4],
}

/// Most samples [`Terrain::highest`] reads of one model before it takes the model's highest.
const MAX_SCANNED: usize = 65_536;

/// Cell sizes (and grid offsets, in cells) closer than this are the same.
const SAME: f64 = 1e-6;

impl Terrain {
    /// The surface over `models`, lowest precedence first.
    pub fn new(models: Vec<Grid>) -> Self {
        let neighbours = models
            .iter()
            .enumerate()
            .map(|(index, grid)| {
                let mut on_grid: Vec<Neighbour> = models
                    .iter()
                    .enumerate()
                    .filter(|&(other, _)| other != index)
                    .filter_map(|(other, candidate)| {
                        offset(grid, candidate).map(|(column, row)| Neighbour { model: other, column, row })
                    })
                    .collect();
                on_grid.reverse();
                on_grid
            })
            .collect();
        Self { models, neighbours }
    }

    /// The models, lowest precedence first.
    pub fn models(&self) -> &[Grid] {
        &self.models
    }

    /// Whether no model is loaded.
    pub fn is_empty(&self) -> bool {
        self.models.is_empty()
    }

    /// Bytes the samples of every model take in memory.
    pub fn bytes(&self) -> usize {
        self.models.iter().map(Grid::bytes).sum()
    }

    /// The rectangle around every model (none without models).
    pub fn bounds(&self) -> Option<Bounds> {
        self.models.iter().map(Grid::bounds).reduce(|a, b| a.union(&b))
    }

    /// The model that answers at a point: of those that cover it the finest, and between equal
    /// ones the one of highest precedence.
    fn model_at(&self, lat_deg: f64, lon_deg: f64) -> Option<usize> {
        let mut best: Option<usize> = None;
        for (index, grid) in self.models.iter().enumerate() {
            if !grid.bounds().contains(lat_deg, lon_deg) {
                continue;
            }
            let finer_or_equal =
                best.is_none_or(|b| grid.cell_area_deg2() <= self.models[b].cell_area_deg2() * (1.0 + SAME));
            if finer_or_equal {
                best = Some(index);
            }
        }
        best
    }

    /// The sample at `column`, `row` of model `index`'s grid: its own, or beyond its edge the
    /// sample of another model on the same grid (NaN when void, none when no model has it).
    fn sample(&self, index: usize, column: i64, row: i64) -> Option<f32> {
        self.models[index].sample(column, row).or_else(|| {
            self.neighbours[index].iter().find_map(|n| self.models[n.model].sample(column - n.column, row - n.row))
        })
    }

    /// The bilinear piece of the surface that holds a point (degrees on WGS84), or what is there
    /// instead ([`Lookup::Outside`] or [`Lookup::Void`]).
    pub fn piece(&self, lat_deg: f64, lon_deg: f64) -> Result<Piece, Lookup> {
        let Some(index) = self.model_at(lat_deg, lon_deg) else {
            return Err(Lookup::Outside);
        };
        let grid = &self.models[index];
        let p = grid.placement();
        let (width, height) = grid.size();
        let x = (lon_deg - p.first_lon_deg) / p.step_lon_deg;
        let y = (p.first_lat_deg - lat_deg) / p.step_lat_deg;
        let (mut column, mut row) = (x.floor(), y.floor());
        if grid.sampling() == Sampling::Point {
            // The outer samples bound the model: its last cell serves its last edge.
            column = column.clamp(0.0, (width - 2) as f64);
            row = row.clamp(0.0, (height - 2) as f64);
        }
        let (c0, r0) = (column as i64, row as i64);
        // A corner no model has (beyond a PixelIsArea raster's outer samples): the nearest
        // sample inside holds, so the edge values hold for the last half cell.
        let corner = |c: i64, r: i64, other_c: i64, other_r: i64| {
            self.sample(index, c, r)
                .or_else(|| self.sample(index, other_c, r))
                .or_else(|| self.sample(index, c, other_r))
                .or_else(|| self.sample(index, other_c, other_r))
        };
        let corners = [
            corner(c0, r0, c0 + 1, r0 + 1),
            corner(c0 + 1, r0, c0, r0 + 1),
            corner(c0, r0 + 1, c0 + 1, r0),
            corner(c0 + 1, r0 + 1, c0, r0),
        ];
        let [Some(z00), Some(z10), Some(z01), Some(z11)] = corners.map(|z| z.map(f64::from)) else {
            return Err(Lookup::Outside);
        };
        if [z00, z10, z01, z11].iter().any(|z| z.is_nan()) {
            return Err(Lookup::Void { model: index });
        }
        Ok(Piece { model: index, x, y, column, row, corners: [z00, z10, z01, z11] })
    }

    /// An upper bound of the surface over `bounds`: the highest sample of every model that
    /// reaches into it, around it (or a model's highest sample, when that part is large); an
    /// error where a corner has no model or a void sample is among them.
    pub fn highest(&self, bounds: &Bounds) -> Result<f64, Lookup> {
        for (lat, lon) in [
            (bounds.south_deg, bounds.west_deg),
            (bounds.south_deg, bounds.east_deg),
            (bounds.north_deg, bounds.west_deg),
            (bounds.north_deg, bounds.east_deg),
        ] {
            if self.model_at(lat, lon).is_none() {
                return Err(Lookup::Outside);
            }
        }
        let mut highest = f64::NEG_INFINITY;
        for (index, grid) in self.models.iter().enumerate() {
            let b = grid.bounds();
            if b.west_deg > bounds.east_deg
                || b.east_deg < bounds.west_deg
                || b.south_deg > bounds.north_deg
                || b.north_deg < bounds.south_deg
            {
                continue;
            }
            let p = grid.placement();
            let (width, height) = grid.size();
            let clamp = |v: f64, size: usize| v.clamp(0.0, (size - 1) as f64) as usize;
            let columns = (
                clamp(((bounds.west_deg - p.first_lon_deg) / p.step_lon_deg).floor() - 1.0, width),
                clamp(((bounds.east_deg - p.first_lon_deg) / p.step_lon_deg).ceil() + 1.0, width),
            );
            let rows = (
                clamp(((p.first_lat_deg - bounds.north_deg) / p.step_lat_deg).floor() - 1.0, height),
                clamp(((p.first_lat_deg - bounds.south_deg) / p.step_lat_deg).ceil() + 1.0, height),
            );
            let count = (columns.1 - columns.0 + 1) * (rows.1 - rows.0 + 1);
            if count > MAX_SCANNED {
                highest = highest.max(grid.height_range().map_or(f64::INFINITY, |(_, top)| top));
                continue;
            }
            for row in rows.0..=rows.1 {
                let (top, void) = grid
                    .row_samples(row, columns)
                    .iter()
                    .fold((f32::NEG_INFINITY, false), |(top, void), &z| (top.max(z), void | z.is_nan()));
                if void {
                    return Err(Lookup::Void { model: index });
                }
                highest = highest.max(f64::from(top));
            }
        }
        Ok(highest)
    }

    /// Whether model `index` is the only one that reaches into `bounds`.
    pub fn alone_in(&self, index: usize, bounds: &Bounds) -> bool {
        self.models.iter().enumerate().all(|(other, grid)| {
            let b = grid.bounds();
            other == index
                || b.west_deg > bounds.east_deg
                || b.east_deg < bounds.west_deg
                || b.south_deg > bounds.north_deg
                || b.north_deg < bounds.south_deg
        })
    }

    /// The terrain at a point (degrees on WGS84).
    pub fn at(&self, lat_deg: f64, lon_deg: f64) -> Lookup {
        let piece = match self.piece(lat_deg, lon_deg) {
            Ok(piece) => piece,
            Err(lookup) => return lookup,
        };
        let index = piece.model;
        let p = self.models[index].placement();
        let (fx, fy) = (piece.x - piece.column, piece.y - piece.row);
        let [z00, z10, z01, z11] = piece.corners;
        let height = z00 * (1.0 - fx) * (1.0 - fy) + z10 * fx * (1.0 - fy) + z01 * (1.0 - fx) * fy + z11 * fx * fy;
        let per_column = (z10 - z00) * (1.0 - fy) + (z11 - z01) * fy;
        let per_row = (z01 - z00) * (1.0 - fx) + (z11 - z10) * fx;
        let (east_m, north_m) = metres_per_degree(lat_deg);
        let toward_east = per_column / (p.step_lon_deg * east_m);
        let toward_north = -per_row / (p.step_lat_deg * north_m);
        let steepness = toward_east.hypot(toward_north);
        let aspect_deg = (steepness > 0.0).then(|| {
            let degrees = (-toward_east).atan2(-toward_north).to_degrees().rem_euclid(360.0);
            if degrees >= 360.0 { 0.0 } else { degrees }
        });
        Lookup::Found(Elevation {
            height_msl_m: height,
            slope_deg: steepness.atan().to_degrees(),
            aspect_deg,
            model: index,
        })
    }
}

/// Where `other`'s first sample is in `grid`'s columns and rows, when the two are on one grid
/// (the same cell size, whole cells apart).
fn offset(grid: &Grid, other: &Grid) -> Option<(i64, i64)> {
    let (a, b) = (grid.placement(), other.placement());
    let same = |x: f64, y: f64| (x - y).abs() <= SAME * x.abs();
    if !same(a.step_lon_deg, b.step_lon_deg) || !same(a.step_lat_deg, b.step_lat_deg) {
        return None;
    }
    let whole = |cells: f64| {
        let rounded = cells.round();
        ((cells - rounded).abs() <= SAME && rounded.abs() < 1e12).then_some(rounded as i64)
    };
    let column = whole((b.first_lon_deg - a.first_lon_deg) / a.step_lon_deg)?;
    let row = whole((a.first_lat_deg - b.first_lat_deg) / a.step_lat_deg)?;
    Some((column, row))
}
