//! `POST /v1/batch`: many requests of any of the four kinds in one, answered in order.

use axum::Json;
use axum::http::StatusCode;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use utoipa::ToSchema;

use crate::api::AppState;
use crate::api::extract::{JsonBody, from_value};
use crate::api::handlers::{impact, release_point, time_to_target, trajectory};
use crate::api::problem::{Problem, ProblemDocument, Problems};
use crate::api::requests::{ReleasePointRequest, ScenarioRequest, TrajectoryRequest};
use crate::api::responses::{ImpactResponse, ReleasePointResponse, TimeToTargetResponse, TrajectoryResponse};

/// Most items one batch may hold.
pub const MAX_ITEMS: usize = 1_000;

/// Which operation an item asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum BatchKind {
    /// As `POST /v1/impact`.
    Impact,
    /// As `POST /v1/time-to-target`.
    TimeToTarget,
    /// As `POST /v1/release-point`.
    ReleasePoint,
    /// As `POST /v1/trajectory` (JSON only).
    Trajectory,
}

/// The body of any of the four operations.
#[derive(Debug, Clone, Serialize, ToSchema)]
#[serde(untagged)]
pub enum BatchRequestBody {
    /// For `impact`, `time_to_target`.
    Scenario(ScenarioRequest),
    /// For `release_point`.
    ReleasePoint(ReleasePointRequest),
    /// For `trajectory`.
    Trajectory(TrajectoryRequest),
}

/// One item of a batch.
#[derive(Debug, Clone, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct BatchItem {
    /// The operation.
    pub kind: BatchKind,
    /// A label of yours, echoed in the result (a sortie leg, a sweep value).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(example = "leg-1")]
    pub id: Option<String>,
    /// The body the operation's own endpoint takes.
    #[schema(value_type = BatchRequestBody)]
    pub request: Value,
}

/// Up to 1,000 items, answered in the same order; one bad item does not fail the others.
#[derive(Debug, Clone, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!(crate::api::examples::batch()))]
pub struct BatchRequest {
    /// The items, 1 to 1,000 of them. Each is checked on its own: an item that is not an object
    /// with a valid `kind` and `request` gets its own problem.
    #[schema(value_type = Vec<BatchItem>)]
    pub items: Vec<Value>,
}

/// The answer of one operation.
#[derive(Debug, Clone, Serialize, ToSchema)]
#[serde(untagged)]
pub enum BatchOutput {
    /// An impact.
    Impact(Box<ImpactResponse>),
    /// A time to target.
    TimeToTarget(Box<TimeToTargetResponse>),
    /// A release point.
    ReleasePoint(Box<ReleasePointResponse>),
    /// A trajectory.
    Trajectory(Box<TrajectoryResponse>),
}

/// The result of one item: its answer or its problem.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct BatchResult {
    /// Position of the item in the batch, from 0.
    #[schema(example = 0)]
    pub index: usize,
    /// The item's label, when it had one.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = "leg-1")]
    pub id: Option<String>,
    /// The HTTP status the item's own endpoint would have answered.
    #[schema(example = 200)]
    pub status: u16,
    /// The answer, for status 200.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub result: Option<BatchOutput>,
    /// The problem (pointers relative to the batch body), otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub problem: Option<ProblemDocument>,
}

/// Every item's result, in order.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct BatchResponse {
    /// Items answered with status 200.
    #[schema(example = 1)]
    pub succeeded: usize,
    /// Items answered with a problem.
    #[schema(example = 1)]
    pub failed: usize,
    /// One result per item, in the order of the items.
    pub results: Vec<BatchResult>,
}

/// Many impact, time-to-target, release-point and trajectory requests in one: for automation
/// scripts that plan a whole sortie or sweep a parameter. Each item is answered as its own
/// endpoint would answer it, in the same order; one bad item does not fail the others.
#[utoipa::path(
    post,
    path = "/v1/batch",
    tag = "ballistics",
    request_body(content = BatchRequest, example = json!(crate::api::examples::batch())),
    responses((status = 200, description = "One result per item", body = BatchResponse), Problems)
)]
pub async fn batch(
    axum::extract::State(state): axum::extract::State<AppState>,
    JsonBody(request): JsonBody<BatchRequest>,
) -> Result<Json<BatchResponse>, Problem> {
    let count = request.items.len();
    if !(1..=MAX_ITEMS).contains(&count) {
        return Err(Problem::invalid(vec![crate::api::problem::FieldProblem::new(
            "/items",
            format!("must hold 1 to {MAX_ITEMS} items, got {count}"),
        )]));
    }
    let limit = state.max_trajectory_points;
    let results = super::off_runtime(move || {
        Ok(request.items.into_iter().enumerate().map(|(index, item)| answer(index, item, limit)).collect::<Vec<_>>())
    })
    .await?;
    let succeeded = results.iter().filter(|r| r.result.is_some()).count();
    Ok(Json(BatchResponse { succeeded, failed: count - succeeded, results }))
}

/// Answers one item as its own endpoint would.
fn answer(index: usize, item: Value, limit: usize) -> BatchResult {
    let prefix = format!("/items/{index}");
    let parsed = from_value::<BatchItem>(item).map_err(|problem| problem.within(&prefix));
    let id = parsed.as_ref().ok().and_then(|item| item.id.clone());
    let outcome = parsed.and_then(|item| {
        let within = |problem: Problem| problem.within(&format!("{prefix}/request"));
        match item.kind {
            BatchKind::Impact => from_value(item.request)
                .and_then(|r| impact::answer(&r))
                .map(|r| BatchOutput::Impact(Box::new(r)))
                .map_err(within),
            BatchKind::TimeToTarget => from_value(item.request)
                .and_then(|r| time_to_target::answer(&r))
                .map(|r| BatchOutput::TimeToTarget(Box::new(r)))
                .map_err(within),
            BatchKind::ReleasePoint => from_value(item.request)
                .and_then(|r| release_point::answer(&r))
                .map(|r| BatchOutput::ReleasePoint(Box::new(r)))
                .map_err(within),
            BatchKind::Trajectory => from_value(item.request)
                .and_then(|r| trajectory::answer(&r, limit))
                .map(|(response, _)| BatchOutput::Trajectory(Box::new(response)))
                .map_err(within),
        }
    });
    match outcome {
        Ok(result) => BatchResult { index, id, status: StatusCode::OK.as_u16(), result: Some(result), problem: None },
        Err(problem) => BatchResult {
            index,
            id,
            status: problem.status().as_u16(),
            result: None,
            problem: Some(problem.document()),
        },
    }
}
