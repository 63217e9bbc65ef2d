//! `POST /v1/release-point`: where to release so that the cargo lands on the target.

use axum::Json;

use crate::api::convert;
use crate::api::extract::JsonBody;
use crate::api::present;
use crate::api::problem::{Problem, Problems};
use crate::api::requests::ReleasePointRequest;
use crate::api::responses::ReleasePointResponse;
use crate::ballistics::{PlanError, PlanRequest, plan};

/// The computed air release point for a target, verified by a forward simulation, and, from
/// the aircraft's current position, the distance and time until release.
#[utoipa::path(
    post,
    path = "/v1/release-point",
    tag = "ballistics",
    request_body = ReleasePointRequest,
    responses((status = 200, description = "The release point", body = ReleasePointResponse), Problems)
)]
pub async fn release_point(
    JsonBody(request): JsonBody<ReleasePointRequest>,
) -> Result<Json<ReleasePointResponse>, Problem> {
    let plan_request = PlanRequest::try_from(&request).map_err(Problem::invalid)?;
    let plan = plan(&plan_request).map_err(|error| match error {
        PlanError::Invalid(errors) => Problem::invalid(convert::plan_problems(errors)),
        PlanError::Solve(error) => error.into(),
    })?;
    present::release_point(&plan).map(Json)
}
