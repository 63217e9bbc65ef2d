//! Errors the layers make, as problem+json: the bodiless error responses of the layers below
//! (the timeout's), and panics, caught and answered 500.

use std::any::Any;
use std::time::Duration;

use axum::body::Body;
use axum::extract::Request;
use axum::http::{StatusCode, header};
use axum::response::{IntoResponse, Response};

use crate::api::error::Problem;

/// Turns an error response without a body (from a layer, such as the timeout's) into problem+json.
pub async fn problem_for_bare_errors(
    timeout: Duration,
    request: Request,
    next: impl AsyncFnOnce(Request) -> Response,
) -> Response {
    let response = next(request).await;
    let status = response.status();
    if !(status.is_client_error() || status.is_server_error()) || response.headers().contains_key(header::CONTENT_TYPE)
    {
        return response;
    }
    let detail = if status == StatusCode::REQUEST_TIMEOUT {
        format!("the request was not completed within the server's limit of {}", humane(timeout))
    } else {
        format!("the request failed: {}", status.canonical_reason().unwrap_or("error"))
    };
    let (parts, _) = response.into_parts();
    let mut problem = Problem::new(status, detail).into_response();
    for (name, value) in &parts.headers {
        if name != header::CONTENT_LENGTH {
            problem.headers_mut().append(name, value.clone());
        }
    }
    problem
}

/// A duration for a person: `10 s`, `250 ms`.
pub fn humane(duration: Duration) -> String {
    if duration.subsec_millis() == 0 && duration.as_secs() > 0 {
        format!("{} s", duration.as_secs())
    } else {
        format!("{} ms", duration.as_millis())
    }
}

/// Answers a panic with a problem+json 500 and logs it (inside the request's span, so with its id).
pub fn answer_panic(panic: Box<dyn Any + Send + 'static>) -> Response<Body> {
    let message = panic
        .downcast_ref::<&str>()
        .map(|s| (*s).to_owned())
        .or_else(|| panic.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "(no message)".to_owned());
    tracing::error!(panic = %message, "a handler panicked");
    Problem::new(StatusCode::INTERNAL_SERVER_ERROR, "the service failed while answering; this is our bug")
        .into_response()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn durations_read_well() {
        assert_eq!(humane(Duration::from_secs(10)), "10 s");
        assert_eq!(humane(Duration::from_millis(250)), "250 ms");
        assert_eq!(humane(Duration::from_millis(1500)), "1500 ms");
    }
}
