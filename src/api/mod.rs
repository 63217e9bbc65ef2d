//! The HTTP API, in folders that follow a request's path:
//!
//! - [`middleware`]: the layers every request passes, in order (request id, logs, metrics,
//!   compression, CORS, access and rate limits, errors, timeout, the intake of bodies);
//! - [`http`]: the extractors and one thin handler per endpoint: extract, negotiate the format,
//!   run the operation, format the answer;
//! - [`ops`]: one file per operation behind one trait (prepare, cost, answer), run by [`jobs`]
//!   (costs, budgets, admission, the heavy pool) inline or on the pool;
//! - [`check`]: request bodies into core values, all validation; [`view`]: core results into
//!   response bodies; both on [`wire`], the serde + utoipa types, and [`geodesy`], the local
//!   frame on WGS84;
//! - [`formats`]: every answer that is not JSON, and the negotiation;
//! - [`openapi`](mod@openapi): the document, its exact rules and examples; [`error`]: the one error type;
//! - [`catalogue`]: the named canopies, a data file embedded in the binary.
//!
//! Imports run one way: http -> ops -> {check, view} -> wire; ops -> jobs; formats -> wire;
//! everything may use error; check and http -> catalogue -> wire; api -> ballistics, never back.

pub mod catalogue;
pub mod check;
pub mod error;
pub mod formats;
pub mod geodesy;
pub mod ground_map;
pub mod http;
pub mod jobs;
pub mod metrics;
pub mod middleware;
pub mod openapi;
pub mod ops;
pub mod surface;
pub mod view;
pub mod wire;

use std::sync::Arc;

use axum::Router;
use axum::body::Bytes;
use axum::extract::DefaultBodyLimit;
use axum::http::{StatusCode, header};
use axum::routing::get;
use utoipa_swagger_ui::SwaggerUi;

use crate::config::Config;
use error::Problem;
use http::{App, AppState};
use jobs::{Admission, AdmissionSettings, Budgets};
use metrics::Metrics;
use ops::Settings;

/// The OpenAPI document of the service, as a default server serves it.
pub fn openapi() -> serde_json::Value {
    openapi::document(Config::default().max_trajectory_points)
}

/// The service's router: the API (the terrain endpoints on `config.terrain`), `/healthz`, `/readyz`, `/metrics`, `/openapi.json`, Swagger UI
/// at `/docs`, and problem+json answers for unknown routes and methods, all behind the
/// middleware of [`middleware`] (request ids, logs, metrics, limits, compression, CORS).
pub fn router(config: &Config) -> Router {
    let metrics = Arc::new(Metrics::new().with_terrain(&config.terrain));
    let settings = AdmissionSettings {
        workers: config.workers,
        queue: config.work_queue,
        budgets: Budgets { evaluations: config.work_budget_evaluations, output_points: config.output_budget_points },
        request_timeout: config.request_timeout,
    };
    // Threads that cannot start leave nothing to serve with: a failure of the start, like the runtime's.
    let admission = Admission::new(settings, metrics.work.clone()).expect("cannot start the heavy work pool");
    let state = AppState(Arc::new(App {
        settings: Settings { max_trajectory_points: config.max_trajectory_points, terrain: config.terrain.clone() },
        admission,
        metrics: metrics.clone(),
        readiness: config.readiness.clone(),
        terrain: config.terrain.clone(),
    }));
    let (api, document) = http::routes(openapi::base()).split_for_parts();
    let api = api.with_state(state);
    let document = Bytes::from(openapi::rules::exact(document, config.max_trajectory_points).to_string());
    let served = move || {
        let document = document.clone();
        async move { ([(header::CONTENT_TYPE, "application/json")], document) }
    };
    let app = api
        .route("/openapi.json", get(served))
        .route("/", get(http::page::index))
        .route("/planner/app.js", get(http::page::script))
        .route("/planner/style.css", get(http::page::style))
        .merge(
            Router::from(SwaggerUi::new("/docs").config(utoipa_swagger_ui::Config::from("/openapi.json")))
                .layer(axum::middleware::map_response(http::page::docs_headers)),
        )
        .fallback(|| async { Problem::new(StatusCode::NOT_FOUND, "no such route; see /docs for the API") })
        .method_not_allowed_fallback(|| async {
            Problem::new(StatusCode::METHOD_NOT_ALLOWED, "this method is not allowed on this path; see /docs")
        })
        // The intake layer reads every body, within its route's limit (see `middleware`).
        .layer(DefaultBodyLimit::disable());
    middleware::apply(app, config, metrics)
}
