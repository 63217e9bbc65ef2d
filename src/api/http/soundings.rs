//! `POST /v1/soundings`: a University of Wyoming sounding table, or a GRIB2 forecast read at a
//! point, into JSON levels ready to send as `sounding`.

use axum::extract::{RawQuery, State};
use axum::http::StatusCode;

use super::AppState;
use crate::api::check::forecast::{ForecastPoint, ForecastQuery, point};
use crate::api::error::{FieldProblem, Problem, ProblemDocument, Problems};
use crate::api::formats::json::Json;
use crate::api::formats::wyoming;
use crate::api::http::extract::SoundingBody;
use crate::api::jobs::{Budgets, Cost, Halt};
use crate::api::middleware::access::Charge;
use crate::api::view;
use crate::api::wire::{ForecastProfileResponse, GribFile, SoundingTableResponse, SoundingsResponse};
use crate::ballistics::Work;
use crate::ballistics::sounding::MAX_LEVELS;
use crate::forecast::{self, ForecastError};

/// Reads a University of Wyoming "TEXT:LIST" sounding table (as downloaded from
/// weather.uwyo.edu, `text/plain`), or a GRIB2 forecast (`application/x-grib`, or
/// `application/octet-stream` starting with `GRIB`) at `lat_deg`, `lon_deg` and, when the file
/// holds several, `valid_time`: the model's profile there, interpolated bilinearly between the
/// four grid points around the point, on the regular latitude/longitude (3.0) and Lambert
/// conformal (3.30) grids, its winds turned to true north where the file's are grid-relative.
/// Either answer's `levels` is ready to send as `sounding`.
#[utoipa::path(
    post,
    path = "/v1/soundings",
    tag = "weather",
    params(ForecastQuery),
    request_body(description = "A Wyoming table as published (`text/plain`), or a GRIB2 file (`application/x-grib`; `application/octet-stream` starting with `GRIB`), at most the server's GRIB body limit (32 MiB by default)", content(
        (String = "text/plain", example = json!(crate::api::openapi::examples::SOUNDING_TABLE)),
        (GribFile = "application/x-grib"),
        (GribFile = "application/octet-stream")
    )),
    responses(
        Problems,
        (status = 200, description = "The table's levels, or the forecast's profile at the point", body = SoundingsResponse),
        (status = 400, description = "A query parameter of a GRIB2 body is missing, malformed, given twice or unknown: the detail names it; or the body cannot be read", body = ProblemDocument, content_type = "application/problem+json"),
        (status = 408, description = "The body did not arrive in time, or the answer took too long", body = ProblemDocument, content_type = "application/problem+json"),
        (status = 413, description = "The body is larger than the server accepts (the GRIB body limit for a GRIB2 file)", body = ProblemDocument, content_type = "application/problem+json"),
        (status = 415, description = "The body is neither text/plain nor GRIB2", body = ProblemDocument, content_type = "application/problem+json"),
        (status = 422, description = "The table or the file gives no sounding: the detail says why (not GRIB2, truncated, a grid or packing the server does not read, a missing field, the point outside the grid, a valid time the file does not have, over the work budget)", body = ProblemDocument, content_type = "application/problem+json")
    )
)]
pub async fn soundings(
    State(state): State<AppState>,
    charge: Charge,
    RawQuery(query): RawQuery,
    body: SoundingBody,
) -> Result<Json<SoundingsResponse>, Problem> {
    match body {
        SoundingBody::Text(text) => table(&text).map(|table| Json(SoundingsResponse::Table(table))),
        SoundingBody::Grib(bytes) => {
            let at = point(query.as_deref())?;
            state
                .admission
                .run(&charge, 0, move |work, budgets| profile(&bytes, at, work, budgets))
                .await
                .map(|profile| Json(SoundingsResponse::Forecast(Box::new(profile))))
        }
    }
}

/// The levels of a Wyoming table.
fn table(text: &str) -> Result<SoundingTableResponse, Problem> {
    let table = wyoming::parse(text).map_err(|error| {
        let detail = match error.line {
            0 => error.message,
            line => format!("line {line}: {}", error.message),
        };
        Problem::invalid(vec![FieldProblem::new("", detail)])
    })?;
    if table.levels.len() > MAX_LEVELS {
        return Err(Problem::invalid(vec![FieldProblem::new(
            "",
            format!(
                "the table has {} levels with a temperature; a sounding takes at most {MAX_LEVELS}",
                table.levels.len()
            ),
        )]));
    }
    Ok(SoundingTableResponse { title: table.title, levels: table.levels, skipped_rows: table.skipped_rows })
}

/// The profile of the GRIB2 file `bytes` at `at`: its fields checked and chosen (cheap), then
/// decoded under `work`, each decode counting its grid points (more than the inline attempt
/// allows moves it to the heavy pool; more than the work budget is a 422).
fn profile(bytes: &[u8], at: ForecastPoint, work: &Work, budgets: &Budgets) -> Result<ForecastProfileResponse, Halt> {
    let plan = forecast::plan(bytes, (at.lat_deg, at.lon_deg), at.valid_time).map_err(refusal)?;
    let points = plan.points();
    if points > budgets.evaluations {
        return Err(Halt::Refused(Problem::new(
            StatusCode::UNPROCESSABLE_ENTITY,
            format!(
                "the fields the profile needs hold {points} grid points, more than this server's work budget of {} \
                 per request: cut the file to a smaller region (see the README: NCEP's filter service)",
                budgets.evaluations
            ),
        )));
    }
    budgets.admit(&Cost::new().solves("", points, 1, "grid points decoded"), work)?;
    let profile = plan.read(bytes, |points| work.spend(points)).map_err(Halt::Stopped)?.map_err(refusal)?;
    Ok(view::forecast::profile(&profile)?)
}

/// The 422 of a file that gives no profile.
fn refusal(error: ForecastError) -> Halt {
    Halt::Refused(Problem::new(StatusCode::UNPROCESSABLE_ENTITY, error.detail()))
}
