//! The terrain endpoints' answers: the loaded elevation models as GeoJSON, and the terrain at a
//! point.

use serde::{Deserialize, Serialize};
use utoipa::{IntoParams, ToSchema};

/// The point of `GET /v1/terrain/elevation`, WGS84 degrees.
#[derive(Debug, Clone, Copy, Deserialize, IntoParams)]
#[into_params(parameter_in = Query)]
pub struct TerrainPoint {
    /// Latitude, degrees north, in [-90, 90].
    #[param(minimum = -90.0, maximum = 90.0, example = 40.3)]
    pub lat_deg: f64,
    /// Longitude, degrees east, in [-180, 180].
    #[param(minimum = -180.0, maximum = 180.0, example = 40.4)]
    pub lon_deg: f64,
}

/// The terrain at a point.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct ElevationResponse {
    /// The point's latitude, degrees.
    #[schema(example = 39.5)]
    pub lat_deg: f64,
    /// The point's longitude, degrees.
    #[schema(example = 40.4)]
    pub lon_deg: f64,
    /// The terrain's height above mean sea level, metres, bilinear between the four samples
    /// around the point, as the model gives it (a geoid height, not above the WGS84 ellipsoid).
    #[schema(example = 2185.5)]
    pub elevation_msl_m: f64,
    /// The file name of the model it came from.
    #[schema(example = "srtm_ref.tif")]
    pub model: String,
    /// The slope of the bilinear surface there, degrees from horizontal.
    #[schema(example = 31.4)]
    pub slope_deg: f64,
    /// The downhill direction, degrees true in [0, 360); absent where the surface is level.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = 206.1)]
    pub aspect_deg: Option<f64>,
}

/// GeoJSON's `FeatureCollection`.
#[derive(Debug, Clone, Copy, Serialize, ToSchema)]
pub enum FeatureCollectionType {
    /// The only value.
    FeatureCollection,
}

/// GeoJSON's `Feature`.
#[derive(Debug, Clone, Copy, Serialize, ToSchema)]
pub enum FeatureType {
    /// The only value.
    Feature,
}

/// GeoJSON's `Polygon`.
#[derive(Debug, Clone, Copy, Deserialize, Serialize, ToSchema)]
pub enum PolygonType {
    /// The only value.
    Polygon,
}

/// The loaded elevation models, a GeoJSON FeatureCollection (RFC 7946) of one Polygon each.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct TerrainModels {
    /// `FeatureCollection`.
    #[serde(rename = "type")]
    pub kind: FeatureCollectionType,
    /// The models, in their precedence between equal resolutions, lowest first.
    pub features: Vec<TerrainModel>,
}

/// One model: what it covers and its properties.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct TerrainModel {
    /// `Feature`.
    #[serde(rename = "type")]
    pub kind: FeatureType,
    /// The rectangle it covers.
    pub geometry: Rectangle,
    /// What the model is.
    pub properties: TerrainModelProperties,
}

/// A rectangle of longitude and latitude as a GeoJSON Polygon: one ring of five positions,
/// counter-clockwise from the south-west corner.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct Rectangle {
    /// `Polygon`.
    #[serde(rename = "type")]
    pub kind: PolygonType,
    /// One ring of `[longitude, latitude]` positions, degrees.
    #[schema(example = json!([[[40.0, 39.1667], [40.8333, 39.1667], [40.8333, 40.0], [40.0, 40.0], [40.0, 39.1667]]]))]
    pub coordinates: Vec<Vec<[f64; 2]>>,
}

/// A model's properties.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct TerrainModelProperties {
    /// Its file's name.
    #[schema(example = "srtm_ref.tif")]
    pub file: String,
    /// The east-west size of a cell at the model's middle latitude, metres.
    #[schema(example = 71.4)]
    pub resolution_east_m: f64,
    /// The north-south size of a cell, metres.
    #[schema(example = 92.6)]
    pub resolution_north_m: f64,
    /// The lowest sample, metres above mean sea level (absent when every sample is void).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = 1111.0)]
    pub min_elevation_msl_m: Option<f64>,
    /// The highest sample, metres above mean sea level (absent when every sample is void).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = 3270.0)]
    pub max_elevation_msl_m: Option<f64>,
    /// Columns of samples.
    #[schema(example = 1000)]
    pub columns: usize,
    /// Rows of samples.
    #[schema(example = 1000)]
    pub rows: usize,
    /// `area` (a sample stands for its cell, GeoTIFF's PixelIsArea) or `point` (PixelIsPoint,
    /// SRTM `.hgt`).
    #[schema(example = "area")]
    pub sampling: String,
}
