//! `GET /healthz`: the process is alive.

use axum::Json;

use crate::api::responses::HealthResponse;

/// Liveness: answers as long as the process serves requests.
#[utoipa::path(get, path = "/healthz", tag = "service", responses((status = 200, body = HealthResponse)))]
pub async fn healthz() -> Json<HealthResponse> {
    Json(HealthResponse { status: "ok".into(), version: env!("CARGO_PKG_VERSION").into() })
}
