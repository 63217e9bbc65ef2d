//! `POST /v1/trajectory`: the path of the fall, as JSON or CSV.

use axum::Json;
use axum::extract::{RawQuery, State};
use axum::http::{HeaderMap, HeaderValue, header};
use axum::response::{IntoResponse, Response};

use crate::api::AppState;
use crate::api::convert::{CheckedScenario, ScenarioFields};
use crate::api::extract::{Format, FormatQuery, JsonBody};
use crate::api::present;
use crate::api::problem::{FieldProblem, Problem, Problems};
use crate::api::requests::{SamplingInput, TrajectoryRequest};
use crate::api::responses::{SampleOutput, TrajectoryResponse};
use crate::ballistics::{Sampling, trajectory as sample_path};

/// Points when the request gives no sampling.
const DEFAULT_POINTS: usize = 100;

/// The CSV header, in the order of [`csv_row`].
const CSV_HEADER: &str = "t_s,east_m,north_m,up_m,altitude_msl_m,east_mps,north_mps,up_mps,speed_mps\n";

/// The trajectory sampled in time from release to impact, as JSON (default) or as CSV with a
/// header row (`Accept: text/csv` or `?format=csv`).
#[utoipa::path(
    post,
    path = "/v1/trajectory",
    tag = "ballistics",
    params(FormatQuery),
    request_body = TrajectoryRequest,
    responses(
        (status = 200, description = "The trajectory", content(
            (TrajectoryResponse = "application/json"),
            (String = "text/csv", example = json!("t_s,east_m,north_m,up_m,altitude_msl_m,east_mps,north_mps,up_mps,speed_mps\n0,0,0,200,200,50,0,0,50\n"))
        )),
        (status = 406, description = "Neither JSON nor CSV is acceptable to the client", body = crate::api::problem::ProblemDocument, content_type = "application/problem+json"),
        Problems
    )
)]
pub async fn trajectory(
    State(state): State<AppState>,
    RawQuery(query): RawQuery,
    headers: HeaderMap,
    JsonBody(request): JsonBody<TrajectoryRequest>,
) -> Result<Response, Problem> {
    let format = Format::negotiate(query.as_deref(), &headers)?;
    let limit = state.max_trajectory_points;
    let checked = CheckedScenario::try_from(ScenarioFields::from(&request));
    let sampling = match &request.sampling {
        None => Ok(Sampling::Points(DEFAULT_POINTS.min(limit))),
        Some(SamplingInput::Interval(s)) => {
            Sampling::interval(s.interval_s).map_err(|e| FieldProblem::new("/sampling/interval_s", e.message))
        }
        Some(SamplingInput::Points(s)) => Sampling::points(usize::try_from(s.points).unwrap_or(usize::MAX), limit)
            .map_err(|e| FieldProblem::new("/sampling/points", e.message)),
    };
    let (checked, sampling) = match (checked, sampling) {
        (Ok(checked), Ok(sampling)) => (checked, sampling),
        (checked, sampling) => {
            let mut problems: Vec<FieldProblem> = checked.err().unwrap_or_default();
            problems.extend(sampling.err());
            return Err(Problem::invalid(problems));
        }
    };
    let path = sample_path(&checked.scenario, checked.model, sampling, limit)?;
    let samples: Vec<SampleOutput> =
        path.samples.iter().map(|s| present::sample(s, checked.ground_elevation_m)).collect();
    Ok(match format {
        Format::Json => Json(TrajectoryResponse {
            model: checked.model.into(),
            impact: present::impact(&path.impact, &checked.scenario),
            samples,
        })
        .into_response(),
        Format::Csv => {
            let mut csv = String::with_capacity(CSV_HEADER.len() + samples.len() * 120);
            csv.push_str(CSV_HEADER);
            samples.iter().for_each(|s| csv_row(&mut csv, s));
            ([(header::CONTENT_TYPE, HeaderValue::from_static("text/csv; charset=utf-8"))], csv).into_response()
        }
    })
}

/// One CSV row, numbers in the shortest form that reads back exactly (as in the JSON).
fn csv_row(csv: &mut String, s: &SampleOutput) {
    let mut buffer = ryu::Buffer::new();
    let values = [s.t_s, s.east_m, s.north_m, s.up_m, s.altitude_msl_m, s.east_mps, s.north_mps, s.up_mps, s.speed_mps];
    for (i, value) in values.into_iter().enumerate() {
        if i > 0 {
            csv.push(',');
        }
        csv.push_str(buffer.format_finite(value));
    }
    csv.push('\n');
}
