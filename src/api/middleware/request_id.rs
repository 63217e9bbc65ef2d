//! The request id: an acceptable incoming `x-request-id` is kept, otherwise one is made.

use axum::extract::Request;
use axum::http::HeaderName;

/// The request id header.
pub const REQUEST_ID: HeaderName = HeaderName::from_static("x-request-id");

/// Longest incoming request id kept; a longer or odd one is replaced by a fresh UUID.
const MAX_REQUEST_ID_LEN: usize = 128;

/// Removes an `x-request-id` that is too long or not printable ASCII, so that one is made.
pub fn drop_unusable_request_id(mut request: Request) -> Request {
    let usable = request.headers().get(&REQUEST_ID).is_some_and(|id| {
        let bytes = id.as_bytes();
        !bytes.is_empty() && bytes.len() <= MAX_REQUEST_ID_LEN && bytes.iter().all(|b| b.is_ascii_graphic())
    });
    if !usable {
        request.headers_mut().remove(&REQUEST_ID);
    }
    request
}
