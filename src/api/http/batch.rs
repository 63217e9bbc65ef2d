//! `POST /v1/batch`: many requests of any of the four kinds in one, answered in order.

use std::sync::Arc;

use axum::body::Body;
use axum::extract::{RawQuery, State};
use axum::http::{HeaderMap, HeaderValue, header};
use axum::response::{IntoResponse, Response};
use tokio::sync::{mpsc, oneshot};

use super::AppState;
use super::extract::JsonBody;
use crate::api::check;
use crate::api::error::{Problem, ProblemDocument, Problems};
use crate::api::formats::batch::{Json, Lines, ndjson_line, ndjson_response};
use crate::api::formats::{self, Format, FormatQuery};
use crate::api::jobs::{Attempt, Budgets, Halt};
use crate::api::middleware::access::Charge;
use crate::api::ops::batch::run;
use crate::api::wire::{BatchRequest, BatchResponse, BatchResult};
use crate::ballistics::Work;

/// Streamed result lines waiting to be sent: a slow reader holds the heavy job back after this many.
const STREAM_BUFFER_LINES: usize = 4;

/// Many impact, time-to-target, release-point and trajectory requests in one: for automation
/// scripts that plan a whole sortie or sweep a parameter. Each item is answered as its own
/// endpoint would answer it, in the same order; one bad item does not fail the others. The whole
/// batch must fit the server's work and output budgets, checked before any item is answered.
/// With `Accept: application/x-ndjson` the results are streamed, one JSON object per line, each
/// as soon as its item is answered; a batch stopped on the way (its deadline passed) ends with a
/// line whose problem says so.
#[utoipa::path(
    post,
    path = "/v1/batch",
    tag = "ballistics",
    params(FormatQuery),
    request_body(content = BatchRequest, example = json!(crate::api::openapi::examples::batch())),
    responses(
        (status = 200, description = "One result per item", content(
            (BatchResponse = "application/json"),
            (BatchResult = "application/x-ndjson")
        )),
        (status = 406, description = "Neither JSON nor NDJSON is acceptable to the client", body = ProblemDocument, content_type = "application/problem+json"),
        Problems
    )
)]
pub async fn batch(
    State(state): State<AppState>,
    charge: Charge,
    RawQuery(query): RawQuery,
    headers: HeaderMap,
    JsonBody(request): JsonBody<BatchRequest>,
) -> Result<Response, Problem> {
    let streamed = Format::negotiate(query.as_deref(), &headers, &FORMATS)? == Format::Ndjson;
    let items = Arc::new(check::batch::items(request).map_err(Problem::invalid)?);
    let count = items.len();
    let settings = state.settings.clone();
    if !streamed {
        let body = state
            .admission
            .run(&charge, count as u64, move |work, budgets| {
                let mut json = Json::default();
                run(&items, &settings, work, budgets, &mut || {}, &mut |result| json.push(result))?;
                Ok(json.finish())
            })
            .await?;
        return Ok(([(header::CONTENT_TYPE, HeaderValue::from_static(formats::JSON))], body).into_response());
    }
    // Small batches are answered inline, their lines buffered; larger ones stream from the pool.
    let inline = |work: &Work, budgets: &Budgets| {
        let mut lines = Vec::new();
        run(&items, &settings, work, budgets, &mut || {}, &mut |result| ndjson_line(&mut lines, result))?;
        Ok(lines)
    };
    let estimate = match state.admission.attempt(&charge, count as u64, inline)? {
        Attempt::Answered(lines) => return Ok(ndjson_response(Body::from(lines))),
        Attempt::Heavy(estimate) => estimate,
    };
    let (lines, receiver) = mpsc::channel::<Vec<u8>>(STREAM_BUFFER_LINES);
    let (admitted, outcome) = oneshot::channel::<Result<(), Problem>>();
    let runtime = tokio::runtime::Handle::current();
    let cancel = state.admission.spawn(estimate, move |work, budgets| {
        // A reader slower than the work holds it back, but never past the deadline.
        let send = |line: Vec<u8>| match work.deadline() {
            // The timer is made inside the runtime's context.
            Some(deadline) => runtime
                .block_on(async { tokio::time::timeout_at(deadline.into(), lines.send(line)).await })
                .is_ok_and(|sent| sent.is_ok()),
            None => lines.blocking_send(line).is_ok(),
        };
        let mut admitted = Some(admitted);
        let mut on_admitted = || {
            if let Some(admitted) = admitted.take() {
                let _ = admitted.send(Ok(()));
            }
        };
        let mut emit = |result: &BatchResult| {
            let mut line = Vec::new();
            ndjson_line(&mut line, result) && send(line)
        };
        let result = run(&items, &settings, work, budgets, &mut on_admitted, &mut emit);
        // Freed before the last line wakes the reader (as `Admission::run` frees a job's).
        drop(items);
        let stop = result.as_ref().err().and_then(Halt::stop);
        match (result.map_err(Problem::from), admitted) {
            // Refused or failed before the first line: the handler answers the problem.
            (Err(problem), Some(admitted)) => {
                let _ = admitted.send(Err(problem));
            }
            // Stopped on the way: a last line says so.
            (Err(problem), None) => {
                let mut line = Vec::new();
                let stopped = BatchResult {
                    index: count,
                    id: None,
                    status: problem.status().as_u16(),
                    result: None,
                    problem: Some(problem.document()),
                };
                if ndjson_line(&mut line, &stopped) {
                    send(line);
                }
            }
            (Ok(_), _) => {}
        }
        stop
    })?;
    outcome.await.map_err(|_| Problem::internal("a heavy batch ended without an answer"))??;
    Ok(ndjson_response(Body::new(Lines::new(receiver, cancel))))
}

/// The formats this operation answers in, the default first.
pub const FORMATS: [Format; 2] = [Format::Json, Format::Ndjson];
