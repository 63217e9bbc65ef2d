//! Counts and times every request under its matched route (the registry is [`Metrics`]).

use std::time::Instant;

use axum::extract::{MatchedPath, Request};
use axum::http::Method;
use axum::response::Response;
use prometheus_client::metrics::gauge::Gauge;

use crate::api::metrics::{Metrics, UNMATCHED_ROUTE};
use crate::shares::Client;

/// Middleware: counts and times every request under its matched route.
pub async fn record(metrics: &Metrics, request: Request, next: impl AsyncFnOnce(Request) -> Response) -> Response {
    let started = Instant::now();
    let method = method_label(request.method());
    let route = request.extensions().get::<MatchedPath>().map_or(UNMATCHED_ROUTE, MatchedPath::as_str).to_owned();
    let in_flight = InFlight::enter(metrics.in_flight());
    let response = next(request).await;
    drop(in_flight);
    let key = match response.extensions().get::<Client>() {
        Some(Client::Key(key)) => Some(key.as_str()),
        _ => None,
    };
    metrics.answered(method, route, response.status().as_u16(), started.elapsed().as_secs_f64(), key);
    response
}

/// One request in the in-flight gauge, until dropped: also when the client goes away and the
/// request's future is dropped before it completes.
struct InFlight<'a>(&'a Gauge);

impl<'a> InFlight<'a> {
    fn enter(gauge: &'a Gauge) -> Self {
        gauge.inc();
        Self(gauge)
    }
}

impl Drop for InFlight<'_> {
    fn drop(&mut self) {
        self.0.dec();
    }
}

/// The method as a label value from a fixed set.
fn method_label(method: &Method) -> &'static str {
    match *method {
        Method::GET => "GET",
        Method::POST => "POST",
        Method::HEAD => "HEAD",
        Method::OPTIONS => "OPTIONS",
        Method::PUT => "PUT",
        Method::DELETE => "DELETE",
        Method::PATCH => "PATCH",
        Method::TRACE => "TRACE",
        Method::CONNECT => "CONNECT",
        _ => "other",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn methods_map_to_a_fixed_set() {
        assert_eq!(method_label(&Method::POST), "POST");
        assert_eq!(method_label(&Method::from_bytes(b"BREW").unwrap()), "other");
    }
}
