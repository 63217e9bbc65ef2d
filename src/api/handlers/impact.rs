//! `POST /v1/impact`: where, when and how hard the cargo lands.

use axum::Json;

use crate::api::convert::{CheckedScenario, ScenarioFields};
use crate::api::extract::JsonBody;
use crate::api::present;
use crate::api::problem::{Problem, Problems};
use crate::api::requests::ScenarioRequest;
use crate::api::responses::ImpactResponse;
use crate::ballistics::simulate;

/// Impact point, impact velocity and energy of a released cargo.
#[utoipa::path(
    post,
    path = "/v1/impact",
    tag = "ballistics",
    request_body(content = ScenarioRequest, examples(
        ("Local frame" = (summary = "Positions in the local east-north-up frame", value = json!(crate::api::examples::scenario_local()))),
        ("Geodetic" = (summary = "Positions as WGS84 latitude and longitude", value = json!(crate::api::examples::scenario_geodetic())))
    )),
    responses((status = 200, description = "The impact", body = ImpactResponse), Problems)
)]
pub async fn impact(JsonBody(request): JsonBody<ScenarioRequest>) -> Result<Json<ImpactResponse>, Problem> {
    answer(&request).map(Json)
}

/// The answer to an impact request.
pub fn answer(request: &ScenarioRequest) -> Result<ImpactResponse, Problem> {
    let checked = CheckedScenario::try_from(ScenarioFields::from(request)).map_err(Problem::invalid)?;
    let impact = simulate(&checked.scenario, checked.model)?;
    let mut response = present::impact(&impact, &checked.scenario, &checked.placement);
    response.dispersion = present::linearized_dispersion(&checked)?;
    Ok(response)
}
