//! `POST /v1/trajectory`: the path of the fall, as JSON, CSV, GeoJSON or an SVG plot.

use axum::extract::{RawQuery, State};
use axum::http::HeaderMap;
use axum::response::{IntoResponse, Response};

use super::AppState;
use super::extract::JsonBody;
use crate::api::error::{Problem, ProblemDocument, Problems};
use crate::api::formats::geojson::{self, FeatureCollection};
use crate::api::formats::json::Json;
use crate::api::formats::{Format, FormatQuery, csv, svg};
use crate::api::middleware::access::Charge;
use crate::api::ops::trajectory;
use crate::api::wire::TrajectoryRequest;
use crate::api::wire::TrajectoryResponse;

/// The formats this operation answers in, the default first.
pub const FORMATS: [Format; 4] = [Format::Json, Format::Csv, Format::Geojson, Format::Svg];

/// The trajectory sampled in time from release to impact, as JSON (default), as CSV with a
/// header row (`Accept: text/csv` or `?format=csv`), or as GeoJSON (`Accept:
/// application/geo+json` or `?format=geojson`; positions on the earth needed): the path as a
/// LineString of [lon, lat, altitude] and the release and impact points; or as an SVG plot
/// (`Accept: image/svg+xml` or `?format=svg`): a side view and a plan view with the wind.
#[utoipa::path(
    post,
    path = "/v1/trajectory",
    tag = "ballistics",
    params(FormatQuery),
    request_body(content = TrajectoryRequest, examples(
        ("Local frame" = (summary = "Positions in the local east-north-up frame", value = json!(crate::api::openapi::examples::trajectory_local()))),
        ("Geodetic" = (summary = "Positions as WGS84 latitude and longitude", value = json!(crate::api::openapi::examples::trajectory_geodetic())))
    )),
    responses(
        (status = 200, description = "The trajectory", content(
            (TrajectoryResponse = "application/json"),
            (String = "text/csv", example = json!("t_s,east_m,north_m,up_m,altitude_msl_m,east_mps,north_mps,up_mps,speed_mps\n0.0,0.0,0.0,200.0,200.0,50.0,0.0,0.0,50.0\n")),
            (FeatureCollection = "application/geo+json"),
            (String = "image/svg+xml", example = json!("<svg width=\"800\" height=\"600\" viewBox=\"0 0 800 600\" xmlns=\"http://www.w3.org/2000/svg\">...</svg>"))
        )),
        (status = 406, description = "None of JSON, CSV, GeoJSON and SVG is acceptable to the client", body = ProblemDocument, content_type = "application/problem+json"),
        Problems
    )
)]
pub async fn trajectory(
    State(state): State<AppState>,
    charge: Charge,
    RawQuery(query): RawQuery,
    headers: HeaderMap,
    JsonBody(request): JsonBody<TrajectoryRequest>,
) -> Result<Response, Problem> {
    let format = Format::negotiate(query.as_deref(), &headers, &FORMATS)?;
    let trajectory::Answer { response, geodetic, bands, relief } =
        state.answer::<trajectory::Prepared>(&charge, request).await?;
    Ok(match format {
        // NDJSON is not offered here.
        Format::Json | Format::Ndjson => Json(response).into_response(),
        Format::Svg => svg::response(svg::trajectory(&response, &bands, relief.as_ref())?),
        Format::Csv => csv::trajectory(&response, geodetic),
        Format::Geojson => geojson::response(geojson::trajectory(&response.samples, &response.impact)?),
    })
}
