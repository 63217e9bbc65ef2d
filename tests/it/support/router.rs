//! Helpers shared by the integration tests: requests through the real router.

use super::{Config, Reply, app, examples};
use axum::body::Body;
use axum::http::{Request, StatusCode, header};
use http_body_util::BodyExt;
use serde_json::Value;
use tower::ServiceExt;

/// Sends a request through the router of a default configuration.
pub async fn send(request: Request<Body>) -> Reply {
    send_with(&Config::default(), request).await
}

/// Sends a request through the router of `config`.
pub async fn send_with(config: &Config, request: Request<Body>) -> Reply {
    let (head, body) = app(config).oneshot(request).await.expect("the router is infallible").into_parts();
    Reply::new(head, &body.collect().await.expect("body").to_bytes())
}

/// POSTs `body` as JSON to `uri`.
pub async fn post(uri: &str, body: &Value) -> Reply {
    send(
        Request::post(uri)
            .header(header::CONTENT_TYPE, "application/json")
            .body(Body::from(body.to_string()))
            .expect("request"),
    )
    .await
}

/// POSTs `body` and asserts a 200 JSON answer.
pub async fn ok(uri: &str, body: &Value) -> Value {
    let reply = post(uri, body).await;
    assert_eq!(reply.status, StatusCode::OK, "{}", reply.text);
    assert!(reply.content_type().starts_with("application/json"), "{}", reply.content_type());
    reply.json()
}

/// The seed reference scenario: 10 kg, Cd 1.05, 0.09 m^2, 200 m, 50 m/s east, wind (-3, +5),
/// the same as the OpenAPI document's example.
pub fn reference() -> Value {
    examples::scenario_local()
}

/// README's humanitarian bundle, the document's parachute example: 100 kg, a static line 1 s
/// after release at 60 m/s from 150 m, a cargo canopy quoted at 7 m/s, j = 2, 1.5 s filling.
pub fn bundle() -> Value {
    examples::scenario_parachute()
}

/// `value` with `pointer` replaced by `new`.
pub fn with(mut value: Value, pointer: &str, new: Value) -> Value {
    *value.pointer_mut(pointer).unwrap_or_else(|| panic!("no {pointer}")) = new;
    value
}

/// The number at `pointer`.
pub fn num(value: &Value, pointer: &str) -> f64 {
    value.pointer(pointer).and_then(Value::as_f64).unwrap_or_else(|| panic!("no number at {pointer} in {value}"))
}

/// Distance between the impact points of two impact responses.
pub fn impact_gap(a: &Value, b: &Value) -> f64 {
    ((num(a, "/impact/east_m") - num(b, "/impact/east_m")).powi(2)
        + (num(a, "/impact/north_m") - num(b, "/impact/north_m")).powi(2))
    .sqrt()
}
