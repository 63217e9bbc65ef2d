//! `GET /v1/parachutes`: the catalogue of named canopies.

use crate::api::catalogue::catalogue;
use crate::api::formats::json::Json;
use crate::api::wire::CanopyCatalogue;

/// The catalogue of standard canopies a stage may name (`"canopy": "T-11"`): only the figures a
/// public source publishes, each with its value as published and its source. A figure no source
/// gave is absent.
#[utoipa::path(
    get,
    path = "/v1/parachutes",
    tag = "ballistics",
    responses((status = 200, description = "The catalogue", body = CanopyCatalogue))
)]
pub async fn parachutes() -> Json<&'static CanopyCatalogue> {
    Json(catalogue())
}
