//! `GET /v1/terrain` (the loaded elevation models) and `GET /v1/terrain/elevation` (the terrain
//! at a point). Both answer inline: a lookup is four samples.

use std::sync::Arc;

use axum::extract::{RawQuery, State};
use axum::http::StatusCode;
use axum::response::Response;

use crate::api::check;
use crate::api::error::{Problem, ProblemDocument};
use crate::api::formats::json::Json;
use crate::api::formats::{GEO_JSON, json};
use crate::api::view;
use crate::api::wire::{ElevationResponse, TerrainModels, TerrainPoint};
use crate::terrain::{Lookup, Terrain};

/// The elevation models the server loaded at start (`--terrain`), as a GeoJSON
/// FeatureCollection: a Polygon per model with its file name, cell size in metres and height
/// range. Empty when none is loaded.
#[utoipa::path(
    get,
    path = "/v1/terrain",
    operation_id = "terrain_models",
    tag = "terrain",
    responses(
        (status = 200, description = "The loaded models", body = TerrainModels, content_type = "application/geo+json"),
        (status = 401, description = "The server needs an access key and the request has none, or not a valid one", body = ProblemDocument, content_type = "application/problem+json"),
        (status = 429, description = "The client is over its rate limit", body = ProblemDocument, content_type = "application/problem+json")
    )
)]
pub async fn models(State(terrain): State<Arc<Terrain>>) -> Response {
    json::body(&view::terrain::models(&terrain), GEO_JSON)
}

/// The terrain at a point: its height above mean sea level (bilinear between the four samples
/// around it, a geoid height as the model gives it), the model it came from, the slope and the
/// aspect (the downhill direction). Where models overlap the finer answers, then the one named
/// last at start.
#[utoipa::path(
    get,
    path = "/v1/terrain/elevation",
    operation_id = "terrain_elevation",
    tag = "terrain",
    params(TerrainPoint),
    responses(
        (status = 200, description = "The terrain there", body = ElevationResponse),
        (status = 400, description = "A parameter is missing, not a number, out of range, given twice or unknown: the detail names it", body = ProblemDocument, content_type = "application/problem+json"),
        (status = 401, description = "The server needs an access key and the request has none, or not a valid one", body = ProblemDocument, content_type = "application/problem+json"),
        (status = 404, description = "No model covers the point, or the model is void there", body = ProblemDocument, content_type = "application/problem+json"),
        (status = 429, description = "The client is over its rate limit", body = ProblemDocument, content_type = "application/problem+json")
    )
)]
pub async fn elevation(
    State(terrain): State<Arc<Terrain>>,
    RawQuery(query): RawQuery,
) -> Result<Json<ElevationResponse>, Problem> {
    let point = check::terrain::point(query.as_deref())?;
    let (lat, lon) = (point.lat_deg, point.lon_deg);
    match terrain.at(lat, lon) {
        Lookup::Found(found) => Ok(Json(view::terrain::elevation(&terrain, point, found))),
        Lookup::Void { model } => Err(Problem::new(
            StatusCode::NOT_FOUND,
            format!(
                "the terrain at lat {lat}, lon {lon} is void in {} (a void sample among the four around the point)",
                terrain.models().get(model).map_or("its model", |grid| grid.name())
            ),
        )),
        Lookup::Outside => Err(Problem::new(
            StatusCode::NOT_FOUND,
            format!(
                "no elevation model covers lat {lat}, lon {lon} ({} loaded; GET /v1/terrain lists them)",
                terrain.models().len()
            ),
        )),
    }
}
