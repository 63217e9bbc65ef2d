//! The one error type of the API: RFC 9457 `application/problem+json`.

use axum::http::{HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use serde::Serialize;
use utoipa::{IntoResponses, ToSchema};

use std::fmt;

use crate::ballistics::IntegrationError;
use crate::ballistics::{SolveError, Stop};

/// The media type of every error body.
pub const PROBLEM_JSON: &str = "application/problem+json";

/// A JSON pointer (RFC 6901) into a request body; empty for the whole body.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize)]
#[serde(transparent)]
pub struct Pointer(String);

impl Pointer {
    /// The whole body.
    pub fn root() -> Self {
        Self::default()
    }

    /// The member `name` of the value this points at.
    pub fn field(&self, name: &str) -> Self {
        let mut pointer = String::with_capacity(self.0.len() + 1 + name.len());
        pointer.push_str(&self.0);
        pointer.push('/');
        for c in name.chars() {
            match c {
                '~' => pointer.push_str("~0"),
                '/' => pointer.push_str("~1"),
                c => pointer.push(c),
            }
        }
        Self(pointer)
    }

    /// The element `index` of the array this points at.
    pub fn index(&self, index: usize) -> Self {
        Self(format!("{}/{index}", self.0))
    }

    /// This pointer, taken from inside the value at `prefix` (`/items/3/request` + `/cargo`).
    pub fn under(&self, prefix: &Pointer) -> Self {
        Self([prefix.0.as_str(), &self.0].concat())
    }

    /// Whether this is the whole body.
    pub fn is_root(&self) -> bool {
        self.0.is_empty()
    }

    /// The pointer's text.
    pub fn as_str(&self) -> &str {
        &self.0
    }
}

impl fmt::Display for Pointer {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(if self.0.is_empty() { "(the body)" } else { &self.0 })
    }
}

/// A pointer written out in full (`"/cargo/mass_kg"`), its segments already escaped.
impl From<&str> for Pointer {
    fn from(text: &str) -> Self {
        Self(text.to_owned())
    }
}

/// A pointer written out in full, its segments already escaped.
impl From<String> for Pointer {
    fn from(text: String) -> Self {
        Self(text)
    }
}

/// One invalid input field.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, ToSchema)]
pub struct FieldProblem {
    /// JSON pointer (RFC 6901) to the field in the request body, `""` for the whole body.
    #[schema(value_type = String, example = "/cargo/mass_kg")]
    pub pointer: Pointer,
    /// What is wrong with it.
    #[schema(example = "must be a finite number in [0.001, 100000], got -1")]
    pub detail: String,
}

impl FieldProblem {
    /// A problem with the field at `pointer`.
    pub fn new(pointer: impl Into<Pointer>, detail: impl Into<String>) -> Self {
        Self { pointer: pointer.into(), detail: detail.into() }
    }
}

/// An RFC 9457 problem document.
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
#[schema(example = json!({
    "type": "about:blank",
    "title": "Unprocessable Entity",
    "status": 422,
    "detail": "1 invalid field",
    "errors": [{"pointer": "/cargo/mass_kg", "detail": "must be a finite number in [0.001, 100000], got -1"}]
}))]
pub struct ProblemDocument {
    /// Problem type URI; `about:blank` means the HTTP status says it all.
    #[serde(rename = "type")]
    pub problem_type: String,
    /// The HTTP status phrase.
    pub title: String,
    /// The HTTP status code.
    pub status: u16,
    /// What went wrong, for a person.
    pub detail: String,
    /// Each invalid field, for 422 responses.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub errors: Vec<FieldProblem>,
}

/// An error response.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    status: StatusCode,
    detail: String,
    errors: Vec<FieldProblem>,
    /// Seconds the client should wait before retrying (`retry-after`).
    retry_after_s: Option<u64>,
}

impl Problem {
    /// A problem with `status` and a `detail` for a person.
    pub fn new(status: StatusCode, detail: impl Into<String>) -> Self {
        Self { status, detail: detail.into(), errors: Vec::new(), retry_after_s: None }
    }

    /// 422: the listed fields are invalid.
    pub fn invalid(errors: Vec<FieldProblem>) -> Self {
        let detail = match errors.as_slice() {
            [one] => format!("invalid field {}: {}", one.pointer, one.detail),
            many => format!("{} invalid fields", many.len()),
        };
        Self { errors, ..Self::new(StatusCode::UNPROCESSABLE_ENTITY, detail) }
    }

    /// The same problem with another `detail`.
    pub fn with_detail(self, detail: String) -> Self {
        Self { detail, ..self }
    }

    /// The same problem, telling the client to retry after `seconds`.
    pub fn with_retry_after(self, seconds: u64) -> Self {
        Self { retry_after_s: Some(seconds), ..self }
    }

    /// 500: our fault; the cause is logged, not shown.
    pub fn internal(cause: &str) -> Self {
        tracing::error!(cause, "internal error");
        Self::new(StatusCode::INTERNAL_SERVER_ERROR, "the service failed to compute a valid answer; this is our bug")
    }

    /// The same problem with every field pointer put under `prefix` (`/items/3/request`).
    pub fn within(mut self, prefix: &Pointer) -> Self {
        self.errors.iter_mut().for_each(|e| e.pointer = e.pointer.under(prefix));
        if let [one] = self.errors.as_slice() {
            self.detail = format!("invalid field {}: {}", one.pointer, one.detail);
        }
        self
    }

    /// The status.
    pub fn status(&self) -> StatusCode {
        self.status
    }

    /// The document this problem is sent as.
    pub fn document(&self) -> ProblemDocument {
        ProblemDocument {
            problem_type: "about:blank".into(),
            title: self.status.canonical_reason().unwrap_or("Error").into(),
            status: self.status.as_u16(),
            detail: self.detail.clone(),
            errors: self.errors.clone(),
        }
    }
}

impl From<SolveError> for Problem {
    fn from(error: SolveError) -> Self {
        let detail = error.to_string();
        match error {
            SolveError::Unsupported(_) => Problem::invalid(vec![FieldProblem::new("/model", detail)]),
            SolveError::TooManySamples { .. } => Problem::invalid(vec![FieldProblem::new("/sampling", detail)]),
            SolveError::Integration(
                IntegrationError::StepLimit { .. } | IntegrationError::StepSizeUnderflow { .. },
            ) => Problem::invalid(vec![FieldProblem::new("", detail)]),
            SolveError::Integration(IntegrationError::NonFinite { .. }) | SolveError::NotFinite(_) => {
                Problem::internal(&detail)
            }
            SolveError::Stopped(Stop::Cancelled | Stop::DeadlinePassed) => {
                Problem::new(StatusCode::REQUEST_TIMEOUT, detail)
            }
            SolveError::Stopped(Stop::OverBudget { .. }) => Problem::new(StatusCode::UNPROCESSABLE_ENTITY, detail),
            SolveError::OffTerrain(_) | SolveError::TooManyChecks { .. } => {
                Problem::invalid(vec![FieldProblem::new("/ground", detail)])
            }
        }
    }
}

impl IntoResponse for Problem {
    fn into_response(self) -> Response {
        let body = serde_json::to_vec(&self.document()).unwrap_or_default();
        let mut response = (self.status, body).into_response();
        response.headers_mut().insert(header::CONTENT_TYPE, HeaderValue::from_static(PROBLEM_JSON));
        if let Some(seconds) = self.retry_after_s {
            response.headers_mut().insert(header::RETRY_AFTER, HeaderValue::from(seconds));
        }
        response
    }
}

/// The error responses every JSON operation can give, for the OpenAPI document.
#[derive(IntoResponses)]
#[allow(dead_code)]
pub enum Problems {
    /// The body is not well-formed JSON.
    #[response(status = 400, content_type = "application/problem+json")]
    BadRequest(ProblemDocument),
    /// The server needs an access key and the request has none, or not a valid one.
    #[response(
        status = 401,
        content_type = "application/problem+json",
        headers(("www-authenticate" = String, description = "`Bearer`"))
    )]
    Unauthorized(ProblemDocument),
    /// The method is not allowed on this path.
    #[response(status = 405, content_type = "application/problem+json")]
    MethodNotAllowed(ProblemDocument),
    /// The request was not complete (its body not all received) within the server's time limit.
    #[response(status = 408, content_type = "application/problem+json")]
    RequestTimeout(ProblemDocument),
    /// The body is larger than the server accepts.
    #[response(status = 413, content_type = "application/problem+json")]
    PayloadTooLarge(ProblemDocument),
    /// The body is not `application/json`.
    #[response(status = 415, content_type = "application/problem+json")]
    UnsupportedMediaType(ProblemDocument),
    /// The request expects something of the server other than `Expect: 100-continue`.
    #[response(status = 417, content_type = "application/problem+json")]
    ExpectationFailed(ProblemDocument),
    /// The body is JSON but not a valid request: each offending field is listed by JSON pointer.
    #[response(status = 422, content_type = "application/problem+json")]
    UnprocessableEntity(ProblemDocument),
    /// The client is over its rate limit (a request weighs its estimated cost): retry after the
    /// `retry-after` seconds.
    #[response(
        status = 429,
        content_type = "application/problem+json",
        headers(("retry-after" = u32, description = "Seconds to wait before retrying"))
    )]
    TooManyRequests(ProblemDocument),
    /// The request's head (its request line and headers) is larger than 16 KiB: answered by the
    /// HTTP layer before anything else, without a body, and the connection closed.
    #[response(status = 431)]
    RequestHeaderFieldsTooLarge,
    /// The service failed (a bug of ours, never caused by the input).
    #[response(status = 500, content_type = "application/problem+json")]
    InternalServerError(ProblemDocument),
    /// The server is answering as many requests as it is configured to: retry after the
    /// `retry-after` seconds.
    #[response(
        status = 503,
        content_type = "application/problem+json",
        headers(("retry-after" = u32, description = "Seconds to wait before retrying"))
    )]
    ServiceUnavailable(ProblemDocument),
}
