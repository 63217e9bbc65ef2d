//! `POST /v1/time-to-target`: the time of fall, with the seed paper's analysis.

use axum::Json;

use crate::api::convert::{CheckedScenario, ScenarioFields};
use crate::api::extract::JsonBody;
use crate::api::present;
use crate::api::problem::{Problem, Problems};
use crate::api::requests::ScenarioRequest;
use crate::api::responses::{ModelTime, TimeToTargetResponse};
use crate::ballistics::{Model, SolveError, paper_analysis, simulate};

/// Time of fall under the requested model, the paper's t0, B0, Gr and T_t, and the time of every
/// model, with how far the closed form is from the full model.
#[utoipa::path(
    post,
    path = "/v1/time-to-target",
    tag = "ballistics",
    request_body(content = ScenarioRequest, examples(
        ("Local frame" = (summary = "Positions in the local east-north-up frame", value = json!(crate::api::examples::scenario_local()))),
        ("Geodetic" = (summary = "Positions as WGS84 latitude and longitude", value = json!(crate::api::examples::scenario_geodetic())))
    )),
    responses((status = 200, description = "The time to target", body = TimeToTargetResponse), Problems)
)]
pub async fn time_to_target(
    JsonBody(request): JsonBody<ScenarioRequest>,
) -> Result<Json<TimeToTargetResponse>, Problem> {
    answer(&request).map(Json)
}

/// The answer to a time-to-target request.
pub fn answer(request: &ScenarioRequest) -> Result<TimeToTargetResponse, Problem> {
    let checked = CheckedScenario::try_from(ScenarioFields::from(request)).map_err(Problem::invalid)?;
    let scenario = &checked.scenario;
    let requested = simulate(scenario, checked.model)?;
    let analysis = paper_analysis(scenario, requested.time_of_fall_s());
    let numerical =
        if checked.model == Model::Numerical { requested.clone() } else { simulate(scenario, Model::Numerical)? };
    let analytic = match simulate(scenario, Model::Analytic) {
        Ok(impact) => Ok(impact),
        Err(SolveError::Unsupported(reason)) => Err(reason),
        Err(error) => return Err(error.into()),
    };
    let vacuum = simulate(scenario, Model::Vacuum)?;
    let time = |model: Model, result: Result<f64, String>| match result {
        Ok(t) => ModelTime {
            model: model.into(),
            time_of_fall_s: Some(t),
            dimensionless_time: Some(t / analysis.t0_s),
            unavailable: None,
        },
        Err(reason) => {
            ModelTime { model: model.into(), time_of_fall_s: None, dimensionless_time: None, unavailable: Some(reason) }
        }
    };
    let drag = scenario.cargo().drag_per_mass(scenario.release_density_kg_m3());
    Ok(TimeToTargetResponse {
        model: checked.model.into(),
        time_of_fall_s: requested.time_of_fall_s(),
        t0_s: analysis.t0_s,
        b0: analysis.b0,
        gr: analysis.gr,
        dimensionless_time: analysis.dimensionless_time,
        terminal_speed_mps: (drag > 0.0).then(|| (scenario.environment().gravity_mps2() / drag).sqrt()),
        models: vec![
            time(Model::Numerical, Ok(numerical.time_of_fall_s())),
            time(Model::Analytic, analytic.as_ref().map(|a| a.time_of_fall_s()).map_err(Clone::clone)),
            time(Model::Vacuum, Ok(vacuum.time_of_fall_s())),
        ],
        analytic_relative_error: analytic
            .as_ref()
            .ok()
            .map(|a| (a.time_of_fall_s() - numerical.time_of_fall_s()) / numerical.time_of_fall_s()),
        analytic_impact_offset_m: analytic.as_ref().ok().map(|a| (a.at.position - numerical.at.position).norm()),
        dispersion: present::linearized_dispersion(&checked)?,
        notes: present::notes(scenario, checked.model),
    })
}
