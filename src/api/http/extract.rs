//! Extractors that answer bad requests with problem+json: the JSON body, the text body, and the
//! body of `POST /v1/soundings` (a table or a GRIB2 file).

use axum::body::Bytes;
use axum::extract::{FromRequest, Request};
use axum::http::{HeaderMap, StatusCode, header};
use serde::de::DeserializeOwned;

use crate::api::check::json::parse;
use crate::api::error::Problem;

/// A JSON request body, deserialized with the JSON pointer of any error.
pub struct JsonBody<T>(pub T);

impl<S: Send + Sync, T: DeserializeOwned> FromRequest<S> for JsonBody<T> {
    type Rejection = Problem;

    async fn from_request(request: Request, state: &S) -> Result<Self, Problem> {
        if !is_json(request.headers()) {
            return Err(Problem::new(
                StatusCode::UNSUPPORTED_MEDIA_TYPE,
                "the body must be JSON, sent with the header `Content-Type: application/json`",
            ));
        }
        let bytes = read(request, state).await?;
        parse(&bytes).map(JsonBody)
    }
}

/// A plain-text request body (`Content-Type: text/plain`, UTF-8).
pub struct TextBody(pub String);

impl<S: Send + Sync> FromRequest<S> for TextBody {
    type Rejection = Problem;

    async fn from_request(request: Request, state: &S) -> Result<Self, Problem> {
        if essence(request.headers()).as_deref() != Some("text/plain") {
            return Err(Problem::new(
                StatusCode::UNSUPPORTED_MEDIA_TYPE,
                "the body must be plain text, sent with the header `Content-Type: text/plain`",
            ));
        }
        let bytes = read(request, state).await?;
        String::from_utf8(bytes.to_vec())
            .map(TextBody)
            .map_err(|error| Problem::new(StatusCode::BAD_REQUEST, format!("the body is not UTF-8 text: {error}")))
    }
}

/// The media type of a GRIB file (WMO's registration).
pub const GRIB: &str = "application/x-grib";

/// The body of `POST /v1/soundings`: a Wyoming table (`text/plain`) or a GRIB2 file
/// (`application/x-grib`, or `application/octet-stream` starting with the `GRIB` magic).
pub enum SoundingBody {
    /// The table's text.
    Text(String),
    /// The file's bytes.
    Grib(Bytes),
}

impl<S: Send + Sync> FromRequest<S> for SoundingBody {
    type Rejection = Problem;

    async fn from_request(request: Request, state: &S) -> Result<Self, Problem> {
        let unsupported = || {
            Problem::new(
                StatusCode::UNSUPPORTED_MEDIA_TYPE,
                "the body must be a Wyoming table (`Content-Type: text/plain`) or a GRIB2 file \
                 (`Content-Type: application/x-grib`, or `application/octet-stream` starting with `GRIB`)",
            )
        };
        match essence(request.headers()).as_deref() {
            Some("text/plain") => TextBody::from_request(request, state).await.map(|TextBody(text)| Self::Text(text)),
            Some(GRIB) => read(request, state).await.map(Self::Grib),
            Some(OCTET_STREAM) => {
                let bytes = read(request, state).await?;
                if bytes.starts_with(b"GRIB") { Ok(Self::Grib(bytes)) } else { Err(unsupported()) }
            }
            _ => Err(unsupported()),
        }
    }
}

/// The media type of bytes of no stated kind.
pub const OCTET_STREAM: &str = "application/octet-stream";

/// Whether `headers` say the body may be a GRIB2 file (and so takes the GRIB body limit).
pub fn may_be_grib(headers: &HeaderMap) -> bool {
    matches!(essence(headers).as_deref(), Some(GRIB | OCTET_STREAM))
}

/// The body's bytes: 413 past the server's limit, 400 when it cannot be read.
async fn read<S: Send + Sync>(request: Request, state: &S) -> Result<Bytes, Problem> {
    Bytes::from_request(request, state).await.map_err(|rejection| {
        if rejection.status() == StatusCode::PAYLOAD_TOO_LARGE {
            Problem::new(StatusCode::PAYLOAD_TOO_LARGE, "the body is larger than the server accepts")
        } else {
            Problem::new(StatusCode::BAD_REQUEST, format!("the body could not be read: {rejection}"))
        }
    })
}

/// The media type of the `Content-Type` header without its parameters, in lower case.
fn essence(headers: &HeaderMap) -> Option<String> {
    let content_type = headers.get(header::CONTENT_TYPE)?.to_str().ok()?;
    Some(content_type.split(';').next().unwrap_or_default().trim().to_ascii_lowercase())
}

fn is_json(headers: &HeaderMap) -> bool {
    essence(headers).is_some_and(|essence| {
        essence == "application/json" || (essence.starts_with("application/") && essence.ends_with("+json"))
    })
}
