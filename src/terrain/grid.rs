//! One elevation model in memory: a north-up grid of samples on latitude and longitude.

use std::fmt;

/// WGS84's semi-major axis, metres.
const WGS84_A_M: f64 = 6_378_137.0;
/// WGS84's first eccentricity squared.
const WGS84_E2: f64 = 6.694_379_990_14e-3;

/// Metres per degree of longitude (east) and of latitude (north) at a latitude on WGS84.
pub fn metres_per_degree(lat_deg: f64) -> (f64, f64) {
    let sin = lat_deg.to_radians().sin();
    let w = 1.0 - WGS84_E2 * sin * sin;
    let prime_vertical = WGS84_A_M / w.sqrt();
    let meridian = WGS84_A_M * (1.0 - WGS84_E2) / (w * w.sqrt());
    let per_radian = std::f64::consts::PI / 180.0;
    (per_radian * prime_vertical * lat_deg.to_radians().cos(), per_radian * meridian)
}

/// Where a raster's samples stand on the earth.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sampling {
    /// GeoTIFF's PixelIsArea: a sample stands for the centre of its cell, and the model covers
    /// its cells, half a cell beyond the outer samples (where the edge values hold).
    Area,
    /// GeoTIFF's PixelIsPoint and SRTM `.hgt`: a sample is a point, and the model covers the
    /// rectangle of its outer samples.
    Point,
}

/// A rectangle of latitude and longitude, degrees.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    /// The western edge's longitude.
    pub west_deg: f64,
    /// The southern edge's latitude.
    pub south_deg: f64,
    /// The eastern edge's longitude.
    pub east_deg: f64,
    /// The northern edge's latitude.
    pub north_deg: f64,
}

impl Bounds {
    /// Whether the point is inside or on the edge.
    pub fn contains(&self, lat_deg: f64, lon_deg: f64) -> bool {
        (self.south_deg..=self.north_deg).contains(&lat_deg) && (self.west_deg..=self.east_deg).contains(&lon_deg)
    }

    /// The smallest rectangle holding both.
    pub fn union(&self, other: &Bounds) -> Bounds {
        Bounds {
            west_deg: self.west_deg.min(other.west_deg),
            south_deg: self.south_deg.min(other.south_deg),
            east_deg: self.east_deg.max(other.east_deg),
            north_deg: self.north_deg.max(other.north_deg),
        }
    }
}

/// Where a grid's first sample is and how far apart its samples are.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placement {
    /// Longitude of the first (western) column of samples, degrees.
    pub first_lon_deg: f64,
    /// Latitude of the first (northern) row of samples, degrees.
    pub first_lat_deg: f64,
    /// Longitude from one column to the next (east), degrees, above 0.
    pub step_lon_deg: f64,
    /// Latitude from one row to the next (south), degrees, above 0.
    pub step_lat_deg: f64,
}

/// One model: its file's name, where its samples are, and the samples (metres above mean sea
/// level, row by row from the north, NaN where void).
#[derive(Clone)]
pub struct Grid {
    name: String,
    sampling: Sampling,
    placement: Placement,
    width: usize,
    height: usize,
    samples: Vec<f32>,
    range: Option<(f32, f32)>,
}

impl fmt::Debug for Grid {
    /// The model without its samples (a million of them would flood a log).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Grid")
            .field("name", &self.name)
            .field("sampling", &self.sampling)
            .field("placement", &self.placement)
            .field("size", &(self.width, self.height))
            .field("range", &self.range)
            .finish_non_exhaustive()
    }
}

/// Latitudes and longitudes a model may reach, with room for rounding in a file's tags.
const SLACK_DEG: f64 = 1e-6;

impl Grid {
    /// A grid of `width` x `height` samples (row by row from the north, NaN for void), or what
    /// is wrong with it in words.
    pub fn new(
        name: String,
        sampling: Sampling,
        placement: Placement,
        (width, height): (usize, usize),
        samples: Vec<f32>,
    ) -> Result<Self, String> {
        if width < 2 || height < 2 {
            return Err(format!("{width} x {height} samples: an elevation model needs at least 2 x 2"));
        }
        if width.checked_mul(height) != Some(samples.len()) {
            return Err(format!("{} samples for a grid of {width} x {height}", samples.len()));
        }
        let Placement { first_lon_deg, first_lat_deg, step_lon_deg, step_lat_deg } = placement;
        if ![first_lon_deg, first_lat_deg, step_lon_deg, step_lat_deg].iter().all(|v| v.is_finite())
            || step_lon_deg <= 0.0
            || step_lat_deg <= 0.0
        {
            return Err(format!(
                "the georeferencing is not a north-up grid with positive cell sizes (first sample at \
                 lon {first_lon_deg}, lat {first_lat_deg}; cells {step_lon_deg} x {step_lat_deg} deg)"
            ));
        }
        let mut range: Option<(f32, f32)> = None;
        for &value in samples.iter().filter(|v| !v.is_nan()) {
            range = Some(range.map_or((value, value), |(low, high)| (low.min(value), high.max(value))));
        }
        let grid = Self { name, sampling, placement, width, height, samples, range };
        let b = grid.bounds();
        if b.south_deg < -90.0 - SLACK_DEG
            || b.north_deg > 90.0 + SLACK_DEG
            || b.west_deg < -180.0 - SLACK_DEG
            || b.east_deg > 180.0 + SLACK_DEG
        {
            return Err(format!(
                "it reaches lon {} to {}, lat {} to {}: beyond the earth's latitudes and longitudes \
                 (is it really in EPSG:4326 degrees?)",
                b.west_deg, b.east_deg, b.south_deg, b.north_deg
            ));
        }
        Ok(grid)
    }

    /// The model's name: its file's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Where its samples stand.
    pub fn sampling(&self) -> Sampling {
        self.sampling
    }

    /// Where its first sample is and how far apart the samples are.
    pub fn placement(&self) -> Placement {
        self.placement
    }

    /// Columns and rows of samples.
    pub fn size(&self) -> (usize, usize) {
        (self.width, self.height)
    }

    /// What the model covers: its cells (PixelIsArea) or its outer samples (PixelIsPoint, `.hgt`).
    pub fn bounds(&self) -> Bounds {
        let p = self.placement;
        let half = match self.sampling {
            Sampling::Area => 0.5,
            Sampling::Point => 0.0,
        };
        let last_col = (self.width - 1) as f64;
        let last_row = (self.height - 1) as f64;
        Bounds {
            west_deg: p.first_lon_deg - half * p.step_lon_deg,
            east_deg: p.first_lon_deg + (last_col + half) * p.step_lon_deg,
            north_deg: p.first_lat_deg + half * p.step_lat_deg,
            south_deg: p.first_lat_deg - (last_row + half) * p.step_lat_deg,
        }
    }

    /// The lowest and highest height of its samples, metres (none when every sample is void).
    pub fn height_range(&self) -> Option<(f64, f64)> {
        self.range.map(|(low, high)| (f64::from(low), f64::from(high)))
    }

    /// The cell's size in metres, east and north, at the model's middle latitude.
    pub fn cell_m(&self) -> (f64, f64) {
        let b = self.bounds();
        let (east, north) = metres_per_degree((b.south_deg + b.north_deg) / 2.0);
        (self.placement.step_lon_deg * east, self.placement.step_lat_deg * north)
    }

    /// The degrees of latitude times longitude of one cell: the smaller, the finer the model.
    pub fn cell_area_deg2(&self) -> f64 {
        self.placement.step_lon_deg * self.placement.step_lat_deg
    }

    /// Bytes its samples take in memory.
    pub fn bytes(&self) -> usize {
        self.samples.len() * size_of::<f32>()
    }

    /// The sample at `column`, `row` (from the north-west one), NaN when void; none outside.
    pub fn sample(&self, column: i64, row: i64) -> Option<f32> {
        let column = usize::try_from(column).ok().filter(|&c| c < self.width)?;
        let row = usize::try_from(row).ok().filter(|&r| r < self.height)?;
        self.samples.get(row * self.width + column).copied()
    }

    /// The samples of `row` from column `columns.0` to `columns.1`, both included (empty where
    /// they are not all in the grid).
    pub fn row_samples(&self, row: usize, columns: (usize, usize)) -> &[f32] {
        let first = row * self.width;
        if row >= self.height || columns.1 >= self.width {
            return &[];
        }
        self.samples.get(first + columns.0..=first + columns.1).unwrap_or(&[])
    }
}
