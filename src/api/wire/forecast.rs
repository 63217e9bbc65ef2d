//! The answer of `POST /v1/soundings` to a GRIB2 forecast: the model's profile at a point as
//! the levels of the JSON `sounding`, and where it came from.

use serde::Serialize;
use utoipa::ToSchema;

use super::{SoundingLevelInput, SoundingTableResponse};

/// What `POST /v1/soundings` answers: a table's levels, or a forecast's profile.
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
#[serde(untagged)]
pub enum SoundingsResponse {
    /// A Wyoming table (a `text/plain` body).
    Table(SoundingTableResponse),
    /// A GRIB2 forecast (an `application/x-grib` body).
    Forecast(Box<ForecastProfileResponse>),
}

/// A forecast's profile at a point, as the levels of the JSON `sounding`.
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
pub struct ForecastProfileResponse {
    /// The levels, lowest first: the model's surface when the file has it (orography, surface
    /// pressure, 2 m temperature and humidity, 10 m wind), then each isobaric level above it.
    /// Heights geometric above mean sea level (from geopotential, to the millimetre), winds
    /// turned to true north where the file's are relative to its grid.
    pub levels: Vec<SoundingLevelInput>,
    /// Where the profile came from.
    pub source: ForecastSourceOutput,
    /// Isobaric levels left out (below the model's surface, or without a value at the point).
    pub skipped_levels: Vec<SkippedLevelOutput>,
    /// How the profile was made.
    pub notes: Vec<String>,
}

/// An isobaric level left out of a profile.
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
pub struct SkippedLevelOutput {
    /// Its pressure, hPa.
    #[schema(example = 1000.0)]
    pub pressure_hpa: f64,
    /// Why it was left out.
    #[schema(example = "below the model's surface: the surface pressure there is 843.21 hPa")]
    pub reason: String,
}

/// Where a forecast profile came from.
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
pub struct ForecastSourceOutput {
    /// The originating centre's number (WMO common code table C-11; 7 is NCEP).
    #[schema(example = 7)]
    pub centre: u16,
    /// The centre's name, when the server knows it.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = "US National Weather Service, National Centres for Environmental Prediction (NCEP)")]
    pub centre_name: Option<String>,
    /// The reference time (analysis, or start of the forecast), RFC 3339.
    #[schema(example = "2011-01-10T12:00:00Z")]
    pub reference_time: String,
    /// The time the profile is valid at, RFC 3339.
    #[schema(example = "2011-01-15T12:00:00Z")]
    pub valid_time: String,
    /// The grid.
    pub grid: ForecastGridOutput,
    /// The point asked for.
    pub point: ForecastPointOutput,
    /// The four grid points around it, with their distances and bilinear weights.
    pub neighbours: Vec<GridForecastPointOutput>,
    /// The model's orography at the point, geometric height above mean sea level, m.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = 1601.2)]
    pub orography_m: Option<f64>,
}

/// A forecast's grid.
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
pub struct ForecastGridOutput {
    /// The grid definition template: `3.0` (regular latitude/longitude) or `3.30` (Lambert conformal).
    #[schema(example = "3.0")]
    pub template: String,
    /// Points along a row.
    #[schema(example = 144)]
    pub columns: usize,
    /// Rows.
    #[schema(example = 73)]
    pub rows: usize,
    /// The spacing of the grid, in words (`2.5 x 2.5 deg`, `81270.5 x 81270.5 m`).
    #[schema(example = "2.5 x 2.5 deg")]
    pub resolution: String,
    /// The radius of the sphere the grid is on (and distances are measured on), m.
    #[schema(example = 6371229.0)]
    pub earth_radius_m: f64,
    /// Whether the file's winds are relative to the grid's axes (then turned to east and north).
    #[schema(example = true)]
    pub grid_relative_winds: bool,
    /// How far the grid's axes turn from east and north at the point, degrees (0 when the
    /// winds are earth-relative).
    #[schema(example = 0.0)]
    pub wind_rotation_deg: f64,
    /// The point's fractional column and row in the grid (from 0).
    pub index: [f64; 2],
}

/// A point on the earth.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, ToSchema)]
pub struct ForecastPointOutput {
    /// Latitude, degrees north.
    #[schema(example = 39.74)]
    pub lat_deg: f64,
    /// Longitude, degrees east.
    #[schema(example = -104.99)]
    pub lon_deg: f64,
}

/// A grid point near the point asked for.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, ToSchema)]
pub struct GridForecastPointOutput {
    /// Its column (from 0).
    #[schema(example = 102)]
    pub column: usize,
    /// Its row (from 0).
    #[schema(example = 20)]
    pub row: usize,
    /// Latitude, degrees north.
    #[schema(example = 40.0)]
    pub lat_deg: f64,
    /// Longitude, degrees east, in [-180, 180).
    #[schema(example = -105.0)]
    pub lon_deg: f64,
    /// Great-circle distance from the point, m.
    #[schema(example = 29050.3)]
    pub distance_m: f64,
    /// Its weight in the bilinear interpolation.
    #[schema(example = 0.25)]
    pub weight: f64,
}

/// A GRIB2 file, as bytes (the request body of `POST /v1/soundings` for a forecast).
#[derive(Debug, Clone, PartialEq, ToSchema)]
#[schema(value_type = String, format = Binary)]
pub struct GribFile(pub Vec<u8>);
