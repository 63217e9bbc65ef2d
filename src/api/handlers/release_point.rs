//! `POST /v1/release-point`: where to release so that the cargo lands on the target.

use axum::Json;
use axum::extract::RawQuery;
use axum::http::{HeaderMap, HeaderValue, header};
use axum::response::{IntoResponse, Response};

use crate::api::convert::{self, CheckedPlan};
use crate::api::extract::{Format, FormatQuery, JsonBody};
use crate::api::geojson::{self, FeatureCollection};
use crate::api::present;
use crate::api::problem::{FieldProblem, Problem, ProblemDocument, Problems};
use crate::api::requests::{OptimizeName, ReleasePointRequest};
use crate::api::responses::{OptimizationOutput, ReleasePointResponse, ReleaseWindowOutput};
use crate::ballistics::{
    HeadingRange, LandingRadius, PlanError, Probability, ReleasePlan, linearized, optimal_heading, plan,
    probable_release_window, release_window,
};

/// The probability of a release window when the request names none.
const DEFAULT_PROBABILITY: f64 = 0.9;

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
        ("Geodetic" = (summary = "Positions as WGS84 latitude and longitude", value = json!(crate::api::examples::release_point_geodetic()))),
        ("Optimized" = (summary = "The heading with the smallest CEP90, and the release window", value = json!(crate::api::examples::release_point_optimized())))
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
    // A heading search or a window takes tens of milliseconds: off the async runtime.
    let response = super::off_runtime(move || answer(&request)).await?;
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
    let target = checked.request.target;
    let (plan, optimization, dispersion) = match request.optimize {
        Some(OptimizeName::Dispersion) => {
            let uncertainty = checked.uncertainty.as_ref().ok_or_else(|| {
                Problem::invalid(vec![FieldProblem::new(
                    "/uncertainty",
                    "optimizing the dispersion needs an uncertainty",
                )])
            })?;
            let range = request
                .heading_range
                .as_ref()
                .map(|r| HeadingRange::new(r.from_deg, r.to_deg))
                .transpose()
                .map_err(|errors| Problem::invalid(convert::plan_problems(errors)).within("/heading_range"))?;
            let best = optimal_heading(&checked.request, uncertainty, range)?;
            let optimization = OptimizationOutput {
                heading_deg: best.heading_deg,
                cep90_m: best.dispersion.cep_around_target.cep90_m,
                into_wind_heading_deg: best.into_wind.map(|h| h.heading_deg),
                into_wind_cep90_m: best.into_wind.map(|h| h.cep90_m),
                headings_evaluated: best.headings_evaluated,
            };
            (best.plan, Some(optimization), Some(best.dispersion))
        }
        None => {
            if request.heading_range.is_some() {
                return Err(Problem::invalid(vec![FieldProblem::new(
                    "/heading_range",
                    "a heading range only bounds an optimization: give \"optimize\": \"dispersion\" too",
                )]));
            }
            let plan = plan(&checked.request).map_err(|error| match error {
                PlanError::Invalid(errors) => Problem::invalid(convert::plan_problems(errors)),
                PlanError::Solve(error) => error.into(),
            })?;
            let dispersion =
                checked.uncertainty.as_ref().map(|u| linearized(&plan.scenario, u, Some(target))).transpose()?;
            (plan, None, dispersion)
        }
    };
    let mut response = present::release_point(&plan, &checked.request, &checked.placement)?;
    response.dispersion = dispersion.map(|d| checked.placement.dispersion(&d));
    response.optimization = optimization;
    response.release_window = window(request, &checked, &plan)?;
    Ok(response)
}

/// The release window, when the request gave a landing radius.
fn window(
    request: &ReleasePointRequest,
    checked: &CheckedPlan,
    plan: &ReleasePlan,
) -> Result<Option<ReleaseWindowOutput>, Problem> {
    let Some(radius_m) = request.target_radius_m else {
        if request.probability.is_some() {
            return Err(Problem::invalid(vec![FieldProblem::new(
                "/probability",
                "a probability needs a target_radius_m",
            )]));
        }
        return Ok(None);
    };
    let radius = LandingRadius::new(radius_m).map_err(|e| Problem::invalid(convert::plan_problems(vec![e])))?;
    let target = checked.request.target;
    let exact = release_window(plan, target, radius)?;
    let probable = match (&checked.uncertainty, request.probability) {
        (Some(uncertainty), probability) => {
            let probability = Probability::new(probability.unwrap_or(DEFAULT_PROBABILITY))
                .map_err(|e| Problem::invalid(convert::plan_problems(vec![e])))?;
            Some(probable_release_window(plan, target, radius, uncertainty, probability)?)
        }
        (None, Some(_)) => {
            return Err(Problem::invalid(vec![FieldProblem::new(
                "/probability",
                "a probability needs an uncertainty",
            )]));
        }
        (None, None) => None,
    };
    Ok(Some(ReleaseWindowOutput {
        target_radius_m: radius_m,
        exact: exact.as_ref().map(present::window),
        probability: probable.as_ref().map(|p| p.probability),
        probable: probable.as_ref().and_then(|p| p.window.as_ref()).map(present::window),
        best_probability: probable.as_ref().map(|p| p.best_probability),
    }))
}
