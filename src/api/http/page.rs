//! `GET /`: the planner page, its script and its style, embedded in the binary (no build step,
//! no CDN), under a Content-Security-Policy that allows only this origin; and the same security
//! headers on Swagger UI's pages at `/docs`, under a policy that allows what Swagger UI needs.

use axum::http::header::{self, HeaderName, HeaderValue};
use axum::response::{IntoResponse, Response};

/// Only this origin: the page's own script, style and API calls, the plots it shows as images
/// of `blob:` URLs, and its empty `data:` icon.
const POLICY: &str = "default-src 'self'; script-src 'self'; style-src 'self'; img-src 'self' blob: data:; \
                      connect-src 'self'; object-src 'none'; base-uri 'none'; frame-ancestors 'none'; \
                      form-action 'self'";

/// Swagger UI's: this origin only, as the planner's, but for the inline styles its components
/// set and the `data:` images of its style sheet.
const DOCS_POLICY: &str = "default-src 'self'; script-src 'self'; style-src 'self' 'unsafe-inline'; \
                           img-src 'self' data:; connect-src 'self'; object-src 'none'; base-uri 'none'; \
                           frame-ancestors 'none'; form-action 'self'";

/// The security headers of a page and its assets under `policy`.
fn security_headers(policy: &'static str) -> [(HeaderName, &'static str); 3] {
    [
        (header::CONTENT_SECURITY_POLICY, policy),
        (header::X_CONTENT_TYPE_OPTIONS, "nosniff"),
        (header::REFERRER_POLICY, "no-referrer"),
    ]
}

/// One embedded file with its media type, under the page's security headers.
fn asset(media_type: &'static str, body: &'static str) -> Response {
    let typed = [(header::CONTENT_TYPE, media_type), (header::CACHE_CONTROL, "no-cache")];
    (security_headers(POLICY), typed, body).into_response()
}

/// Swagger UI's pages and files (`/docs`) under the same headers, with their own policy.
pub async fn docs_headers(mut response: Response) -> Response {
    for (name, value) in security_headers(DOCS_POLICY) {
        response.headers_mut().insert(name, HeaderValue::from_static(value));
    }
    response
}

/// The planner page.
pub async fn index() -> Response {
    asset("text/html; charset=utf-8", include_str!("../../../assets/planner/index.html"))
}

/// The page's script.
pub async fn script() -> Response {
    asset("text/javascript; charset=utf-8", include_str!("../../../assets/planner/app.js"))
}

/// The page's style.
pub async fn style() -> Response {
    asset("text/css; charset=utf-8", include_str!("../../../assets/planner/style.css"))
}
