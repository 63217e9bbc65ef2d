//! The intake: the body is read within its route's size limit (413; a GRIB2 body of
//! `/v1/soundings` has its own, and an upload deadline scaled to it), the upload deadline (408,
//! and the connection closed) and the memory budget of bodies (503 with `retry-after`), of which
//! one client (its key, or its address) may hold at most its share; then the concurrency limit,
//! which counts only requests whose body has arrived (past it, 503 with `retry-after`). Stalled
//! uploads therefore hold no place, and hold only the bytes they sent: a body holds its declared
//! length (at most the ordinary body limit) before it is read, and more only as its bytes come.
//! A body in a content coding is a 415 and an expectation other than `100-continue` a 417. Probes
//! and metrics pass untouched.

use std::net::Ipv4Addr;
use std::sync::Arc;
use std::time::Duration;

use axum::body::{Body, Bytes};
use axum::extract::{MatchedPath, Request};
use axum::http::{HeaderMap, HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use http_body_util::BodyExt;
use tokio::sync::Semaphore;

use super::errors::humane;
use crate::api::error::Problem;
use crate::api::http::extract::may_be_grib;
use crate::api::jobs::RETRY_AFTER_S;
use crate::shares::Client;
use crate::shares::{Budget, Hold, Over};

/// The route whose bodies may be as large as the batch limit.
const BATCH_ROUTE: &str = "/v1/batch";
/// The route whose GRIB2 bodies may be as large as the GRIB limit.
pub const SOUNDINGS_ROUTE: &str = "/v1/soundings";

/// Routes that are never shed: probes and scrapes must answer when the API is saturated.
pub const OPERATIONAL_ROUTES: [&str; 3] = ["/healthz", "/readyz", "/metrics"];

/// What the intake enforces: requests served at once, bodies' size, upload time and memory.
#[derive(Debug, Clone)]
pub struct Intake {
    /// Places for requests whose body has arrived.
    pub permits: Arc<Semaphore>,
    /// How many places there are.
    pub max: usize,
    /// Bytes of bodies held at once, and by one client.
    pub uploads: Arc<Budget<Client>>,
    /// Longest a body may take to arrive.
    pub upload_timeout: Duration,
    /// Largest body of the ordinary routes; also the most a body holds before its bytes come.
    pub body_limit: usize,
    /// Largest body of the batch route.
    pub batch_body_limit: usize,
    /// Largest GRIB2 body of the soundings route.
    pub grib_body_limit: usize,
    /// Longest a GRIB2 body may take to arrive.
    pub grib_upload_timeout: Duration,
}

/// Why a body was not read whole.
enum Unread {
    TooLarge,
    Over(Over),
    Broken(axum::Error),
}

/// Reads the body (see the module documentation), then serves the request if a place is free.
pub async fn take_in(intake: &Intake, request: Request, next: impl AsyncFnOnce(Request) -> Response) -> Response {
    let route = request.extensions().get::<MatchedPath>().map(MatchedPath::as_str);
    if route.is_some_and(|route| OPERATIONAL_ROUTES.contains(&route)) {
        return next(request).await;
    }
    if let Some(refusal) = unmet(request.headers()) {
        return refusal;
    }
    let (limit, upload_timeout) = if route == Some(BATCH_ROUTE) {
        (intake.batch_body_limit, intake.upload_timeout)
    } else if route == Some(SOUNDINGS_ROUTE) && may_be_grib(request.headers()) {
        (intake.grib_body_limit, intake.grib_upload_timeout)
    } else {
        (intake.body_limit, intake.upload_timeout)
    };
    let client = request.extensions().get::<Client>().cloned().unwrap_or(Client::Address(Ipv4Addr::UNSPECIFIED.into()));
    let (parts, body) = request.into_parts();
    let hint = http_body::Body::size_hint(&body);
    if hint.lower() > limit as u64 {
        return too_large(limit);
    }
    let before_bytes = hint.upper().map_or(limit, |upper| usize::try_from(upper).unwrap_or(limit)).min(limit);
    let mut hold = match intake.uploads.take(client, before_bytes.min(intake.body_limit)) {
        Ok(hold) => hold,
        Err(over) => return refused(&intake.uploads, over),
    };
    let bytes = match tokio::time::timeout(upload_timeout, read(body, limit, &mut hold)).await {
        Ok(Ok(bytes)) => bytes,
        Ok(Err(Unread::TooLarge)) => return too_large(limit),
        Ok(Err(Unread::Over(over))) => return closing(refused(&intake.uploads, over)),
        Ok(Err(Unread::Broken(error))) => {
            return Problem::new(StatusCode::BAD_REQUEST, format!("the body could not be read: {error}"))
                .into_response();
        }
        Err(_) => {
            tracing::info!(timeout_ms = upload_timeout.as_millis() as u64, "upload too slow; closing");
            let detail =
                format!("the body did not arrive within the server's upload limit of {}", humane(upload_timeout));
            return closing(Problem::new(StatusCode::REQUEST_TIMEOUT, detail).into_response());
        }
    };
    let Ok(_permit) = intake.permits.clone().try_acquire_owned() else {
        tracing::warn!(limit = intake.max, "concurrency limit reached; shedding the request");
        return busy(format!(
            "the server is answering its limit of {} requests at once; retry in {RETRY_AFTER_S} s",
            intake.max
        ));
    };
    let response = next(Request::from_parts(parts, Body::from(bytes))).await;
    drop(hold);
    response
}

/// Reads `body` whole, at most `limit` bytes, `hold` growing with the buffer that keeps them.
async fn read(mut body: Body, limit: usize, hold: &mut Hold<Client>) -> Result<Bytes, Unread> {
    let mut bytes = Vec::new();
    while let Some(frame) = body.frame().await {
        let Ok(data) = frame.map_err(Unread::Broken)?.into_data() else {
            continue;
        };
        let length = bytes.len() + data.len();
        if length > limit {
            return Err(Unread::TooLarge);
        }
        if length > bytes.capacity() {
            let capacity = length.max(2 * bytes.capacity()).min(limit);
            hold.grow(capacity.saturating_sub(hold.units())).map_err(Unread::Over)?;
            bytes.reserve_exact(capacity - bytes.len());
        }
        bytes.extend_from_slice(&data);
    }
    Ok(bytes.into())
}

/// 417 for an expectation other than `100-continue` (which hyper meets), 415 for a body in a
/// content coding other than `identity`; `None` when the request has neither.
fn unmet(headers: &HeaderMap) -> Option<Response> {
    let others = |name: header::HeaderName, accepted: &[u8]| {
        headers
            .get_all(name)
            .iter()
            .flat_map(|value| value.as_bytes().split(|byte| *byte == b','))
            .map(<[u8]>::trim_ascii)
            .any(|item| !item.is_empty() && !item.eq_ignore_ascii_case(accepted))
    };
    if others(header::EXPECT, b"100-continue") {
        let detail = "the server meets no expectation but `Expect: 100-continue`";
        return Some(closing(Problem::new(StatusCode::EXPECTATION_FAILED, detail).into_response()));
    }
    if others(header::CONTENT_ENCODING, b"identity") {
        let detail =
            "the server reads bodies without a content coding: send the JSON as it is, without `Content-Encoding`";
        let mut response = closing(Problem::new(StatusCode::UNSUPPORTED_MEDIA_TYPE, detail).into_response());
        response.headers_mut().insert(header::ACCEPT_ENCODING, HeaderValue::from_static("identity"));
        return Some(response);
    }
    None
}

/// 503 for bytes of a body that do not fit the budget of uploads, or the client's share of it.
fn refused(uploads: &Budget<Client>, over: Over) -> Response {
    let detail = match over {
        Over::Limit => {
            tracing::warn!(budget = uploads.limit(), "the memory budget of request bodies is in use; refusing a body");
            format!(
                "the server holds its limit of {} bytes of request bodies; retry in {RETRY_AFTER_S} s",
                uploads.limit()
            )
        }
        Over::Share => {
            tracing::warn!(share = uploads.share(), "a client holds its share of request bodies; refusing a body");
            format!(
                "your uploads hold this client's share of {} bytes of request bodies; retry in {RETRY_AFTER_S} s",
                uploads.share()
            )
        }
    };
    busy(detail)
}

/// `response`, with the connection closed after it (its body was not read whole).
fn closing(mut response: Response) -> Response {
    response.headers_mut().insert(header::CONNECTION, HeaderValue::from_static("close"));
    response
}

/// 413 for a body over `limit` bytes.
fn too_large(limit: usize) -> Response {
    let detail = format!("the body is larger than the {limit} bytes the server accepts on this route");
    closing(Problem::new(StatusCode::PAYLOAD_TOO_LARGE, detail).into_response())
}

/// 503 with `retry-after`.
fn busy(detail: String) -> Response {
    Problem::new(StatusCode::SERVICE_UNAVAILABLE, detail).with_retry_after(RETRY_AFTER_S).into_response()
}
