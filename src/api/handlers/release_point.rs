//! `POST /v1/release-point`: where to release so that the cargo lands on the target.

use axum::Json;
use axum::extract::RawQuery;
use axum::http::{HeaderMap, HeaderValue, header};
use axum::response::{IntoResponse, Response};

use crate::api::convert::{self, CheckedPlan};
use crate::api::extract::{Format, FormatQuery, JsonBody};
use crate::api::geojson::{self, FeatureCollection};
use crate::api::present;
use crate::api::problem::{Problem, ProblemDocument, Problems};
use crate::api::requests::ReleasePointRequest;
use crate::api::responses::ReleasePointResponse;
use crate::ballistics::{PlanError, plan};

/// The formats this operation answers in, the default first.
const FORMATS: [Format; 2] = [Format::Json, Format::Geojson];

/// The computed air release point for a target, verified by a forward simulation, and, from
/// the aircraft's current position, the distance and time until release. As GeoJSON
/// (`Accept: application/geo+json` or `?format=geojson`, positions on the earth needed): the
/// target, the release point, the predicted impact and the run-in line.
#[utoipa::path(
    post,
    path = "/v1/release-point",
    tag = "ballistics",
    params(FormatQuery),
    request_body(content = ReleasePointRequest, examples(
        ("Local frame" = (summary = "Positions in the local east-north-up frame", value = json!(crate::api::examples::release_point_local()))),
        ("Geodetic" = (summary = "Positions as WGS84 latitude and longitude", value = json!(crate::api::examples::release_point_geodetic())))
    )),
    responses(
        (status = 200, description = "The release point", content(
            (ReleasePointResponse = "application/json"),
            (FeatureCollection = "application/geo+json")
        )),
        (status = 406, description = "Neither JSON nor GeoJSON is acceptable to the client", body = ProblemDocument, content_type = "application/problem+json"),
        Problems
    )
)]
pub async fn release_point(
    RawQuery(query): RawQuery,
    headers: HeaderMap,
    JsonBody(request): JsonBody<ReleasePointRequest>,
) -> Result<Response, Problem> {
    let format = Format::negotiate(query.as_deref(), &headers, &FORMATS)?;
    let response = answer(&request)?;
    Ok(match format {
        Format::Geojson => {
            let collection = geojson::release_point(&response)?;
            ([(header::CONTENT_TYPE, HeaderValue::from_static(geojson::GEO_JSON))], Json(collection)).into_response()
        }
        _ => Json(response).into_response(),
    })
}

/// The JSON answer to a release-point request.
pub fn answer(request: &ReleasePointRequest) -> Result<ReleasePointResponse, Problem> {
    let checked = CheckedPlan::try_from(request).map_err(Problem::invalid)?;
    let plan = plan(&checked.request).map_err(|error| match error {
        PlanError::Invalid(errors) => Problem::invalid(convert::plan_problems(errors)),
        PlanError::Solve(error) => error.into(),
    })?;
    present::release_point(&plan, &checked.request, &checked.placement)
}
