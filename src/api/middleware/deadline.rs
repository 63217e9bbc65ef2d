//! The request timeout: a request not answered within it gets a bare 408 (made problem+json by
//! the layer above) and its work is dropped. A GRIB2 upload to `/v1/soundings`, whose upload
//! deadline is longer than others', has as much longer.

use std::time::Duration;

use axum::extract::{MatchedPath, Request};
use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};

use super::intake::SOUNDINGS_ROUTE;
use crate::api::http::extract::may_be_grib;

/// The request timeouts.
#[derive(Debug, Clone, Copy)]
pub struct Deadline {
    /// Longest a request may take.
    pub request: Duration,
    /// How much longer a GRIB2 upload's request may take.
    pub grib_extra: Duration,
}

/// Answers `request` within its deadline, else 408 without a body.
pub async fn limit(deadline: Deadline, request: Request, next: impl AsyncFnOnce(Request) -> Response) -> Response {
    let grib = request.extensions().get::<MatchedPath>().is_some_and(|route| route.as_str() == SOUNDINGS_ROUTE)
        && may_be_grib(request.headers());
    let limit = if grib { deadline.request + deadline.grib_extra } else { deadline.request };
    match tokio::time::timeout(limit, next(request)).await {
        Ok(response) => response,
        Err(_) => StatusCode::REQUEST_TIMEOUT.into_response(),
    }
}
