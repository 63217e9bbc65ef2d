//! The middleware every route runs behind: request ids, one log line per request, metrics, the
//! budget of answers and their compression, CORS, caught panics, load shedding and the request
//! timeout. Every error a layer produces is RFC 9457 problem+json, like the handlers' own.
//!
//! Outermost first, a request passes:
//!
//! 1. `x-request-id`: an acceptable incoming id is kept, otherwise a UUID is made; the response
//!    echoes it and the request's tracing span carries it, so every log line of the request has it.
//! 2. the trace layer: a span per request and one line when the response is ready (method,
//!    matched route, status, latency);
//! 3. metrics by matched route and status ([`crate::api::metrics`]);
//! 4. the answers: the budget of answer bytes being sent (503 with `retry-after`),
//!    and gzip of responses over 1 KiB when the client accepts it, large ones compressed off the
//!    async runtime;
//! 5. CORS, when origins are configured (preflight requests are answered here, without a key);
//! 6. access ([`crate::api::middleware::access`]): the key on the guarded routes (401) and the client's rate
//!    limit (429), before any body is read;
//! 7. problem+json for the bodiless error responses of the layers below (the timeout's);
//! 8. panics caught and answered 500;
//! 9. the request timeout: 408 (a GRIB2 upload to `/v1/soundings` has as much longer as its
//!    longer upload deadline);
//! 10. the intake: 417 for an expectation other than `100-continue`, 415 for a body
//!     in a content coding; the body is read, within its route's size limit (413), the upload
//!     deadline (408, and the connection closed) and the memory budget of bodies and the
//!     client's share of it (503 with `retry-after`), which a body holds as its bytes come; then
//!     the concurrency limit, which counts only requests whose body has arrived (past it, 503
//!     with `retry-after`). Stalled uploads therefore hold no place. Probes and metrics pass
//!     untouched.

pub mod access;
mod answers;
mod cors;
mod deadline;
mod errors;
mod intake;
mod logging;
mod metrics;
pub mod request_id;

use std::sync::Arc;

use axum::Router;
use axum::extract::{Request, State};
use axum::middleware::{self, Next};
use axum::response::Response;
use tokio::sync::Semaphore;
use tower::ServiceBuilder;
use tower::util::option_layer;
use tower_http::catch_panic::CatchPanicLayer;
use tower_http::request_id::{MakeRequestUuid, PropagateRequestIdLayer, SetRequestIdLayer};
use tower_http::trace::TraceLayer;

use crate::api::metrics::Metrics;
use crate::config::Config;
use crate::shares::Budget;
use access::Access;
use answers::Answers;
use intake::Intake;
use logging::{LogResponse, RequestSpan};
use request_id::REQUEST_ID;

/// The states of the steps written here (the others are tower-http's layers).
struct Layers {
    metrics: Arc<Metrics>,
    answers: Answers,
    access: Access,
    deadline: deadline::Deadline,
    intake: Intake,
}

/// Steps 3 and 4: metrics, then the answers.
async fn count_and_send(State(layers): State<Arc<Layers>>, request: Request, next: Next) -> Response {
    metrics::record(&layers.metrics, request, async |request| {
        answers::send(&layers.answers, request, |request| next.run(request)).await
    })
    .await
}

/// Steps 6 and 7: access, then problem+json for the bodiless errors below.
async fn admit(State(layers): State<Arc<Layers>>, request: Request, next: Next) -> Response {
    access::guard(&layers.access, request, async |request| {
        errors::problem_for_bare_errors(layers.deadline.request, request, |request| next.run(request)).await
    })
    .await
}

/// Steps 9 and 10: the request timeout, then the intake.
async fn take_in_on_time(State(layers): State<Arc<Layers>>, request: Request, next: Next) -> Response {
    deadline::limit(layers.deadline, request, async |request| {
        intake::take_in(&layers.intake, request, |request| next.run(request)).await
    })
    .await
}

/// Wraps every route of `router` (and its fallbacks) in the service's middleware.
pub fn apply(router: Router, config: &Config, metrics: Arc<Metrics>) -> Router {
    let intake = Intake {
        permits: Arc::new(Semaphore::new(config.max_concurrent_requests)),
        max: config.max_concurrent_requests,
        uploads: Budget::new(config.upload_budget_bytes, config.upload_budget_per_client_bytes),
        upload_timeout: config.upload_timeout,
        body_limit: config.body_limit_bytes,
        batch_body_limit: config.batch_body_limit_bytes,
        grib_body_limit: config.grib_body_limit_bytes,
        grib_upload_timeout: config.grib_upload_timeout(),
    };
    let answers = Answers {
        budget: Budget::new(config.answer_budget_bytes, config.answer_budget_bytes),
        compressions: Arc::new(Semaphore::new(config.workers.max(1))),
    };
    let layers = Arc::new(Layers {
        metrics,
        answers,
        access: Access::new(config.api_keys.clone(), config.protect_docs, config.rate_limit),
        // A GRIB2 upload may take longer than others: its request as much longer.
        deadline: deadline::Deadline {
            request: config.request_timeout,
            grib_extra: config.grib_upload_timeout().saturating_sub(config.upload_timeout),
        },
        intake,
    });
    // One layer made of the whole stack, outermost first: `Router::layer` then boxes the stack
    // once per route instead of once per layer, which halves the allocations of a request. The
    // steps next to each other run in one `from_fn` each: every `from_fn` clones the stack below
    // it for each request.
    let stack = ServiceBuilder::new()
        .map_request(request_id::drop_unusable_request_id)
        .layer(SetRequestIdLayer::new(REQUEST_ID, MakeRequestUuid))
        .layer(
            TraceLayer::new_for_http()
                .make_span_with(RequestSpan)
                .on_request(())
                .on_response(LogResponse)
                .on_body_chunk(())
                .on_eos(())
                .on_failure(()),
        )
        .layer(PropagateRequestIdLayer::new(REQUEST_ID))
        .layer(middleware::from_fn_with_state(layers.clone(), count_and_send))
        .layer(option_layer(cors::cors(&config.cors_allowed_origins)))
        .layer(middleware::from_fn_with_state(layers.clone(), admit))
        .layer(CatchPanicLayer::custom(errors::answer_panic))
        .layer(middleware::from_fn_with_state(layers, take_in_on_time));
    router.layer(stack)
}
