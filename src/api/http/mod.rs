//! The HTTP edge: the extractors, one thin handler per endpoint (extract, negotiate the format,
//! run the operation, format the answer), and the planner page.

pub mod batch;
pub mod dispersion;
pub mod extract;
pub mod health;
pub mod impact;
pub mod metrics;
pub mod page;
pub mod parachutes;
pub mod release_point;
pub mod soundings;
pub mod terrain;
pub mod time_to_target;
pub mod trajectory;

use std::ops::Deref;
use std::sync::Arc;

use axum::extract::FromRef;
use utoipa_axum::router::OpenApiRouter;
use utoipa_axum::routes;

use crate::api::error::Problem;
use crate::api::jobs::Admission;
use crate::api::metrics::Metrics;
use crate::api::middleware::access::Charge;
use crate::api::ops::{self, Operation, Settings};
use crate::config::Readiness;
use crate::terrain::Terrain;

/// The documented routes on the document `base`, before their state.
pub fn routes(base: utoipa::openapi::OpenApi) -> OpenApiRouter<AppState> {
    OpenApiRouter::with_openapi(base)
        .routes(routes!(impact::impact))
        .routes(routes!(time_to_target::time_to_target))
        .routes(routes!(release_point::release_point))
        .routes(routes!(trajectory::trajectory))
        .routes(routes!(dispersion::dispersion))
        .routes(routes!(batch::batch))
        .routes(routes!(soundings::soundings))
        .routes(routes!(parachutes::parachutes))
        .routes(routes!(terrain::models))
        .routes(routes!(terrain::elevation))
        .routes(routes!(health::healthz))
        .routes(routes!(health::readyz))
        .routes(routes!(metrics::metrics))
}

/// What the handlers share: one per instance.
#[derive(Debug)]
pub struct App {
    /// What the operations take from the settings.
    pub settings: Settings,
    /// The budgets and the heavy work pool.
    pub admission: Admission,
    /// The metrics registry, for `/metrics`.
    pub metrics: Arc<Metrics>,
    /// Whether the instance takes new requests, for `/readyz`.
    pub readiness: Readiness,
    /// The elevation models loaded at start.
    pub terrain: Arc<Terrain>,
}

/// The handlers' state: the instance's [`App`].
#[derive(Debug, Clone)]
pub struct AppState(pub Arc<App>);

impl Deref for AppState {
    type Target = App;

    fn deref(&self) -> &App {
        &self.0
    }
}

impl FromRef<AppState> for Arc<Metrics> {
    fn from_ref(state: &AppState) -> Self {
        state.metrics.clone()
    }
}

impl FromRef<AppState> for Readiness {
    fn from_ref(state: &AppState) -> Self {
        state.readiness.clone()
    }
}

impl FromRef<AppState> for Arc<Terrain> {
    fn from_ref(state: &AppState) -> Self {
        state.terrain.clone()
    }
}

impl AppState {
    /// The answer to `request` as operation `O`: inline, or on the heavy pool when it needs
    /// more, its cost charged to `charge`.
    pub async fn answer<O>(&self, charge: &Charge, request: O::Request) -> Result<O::Answer, Problem>
    where
        O: Operation,
        O::Request: Send + 'static,
        O::Answer: Send + 'static,
    {
        let falls = O::falls(&request);
        let settings = self.settings.clone();
        self.admission
            .run(charge, falls, move |work, budgets| ops::answer::<O>(&request, &settings, work, budgets))
            .await
    }
}
