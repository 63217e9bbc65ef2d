//! Helpers shared by the test modules, and the crate's items the tests use: they are imported
//! here only, so that when the crate moves one, the line to change is here.
//!
//! Through the router: [`router`]. The real binary: [`server::Server`] starts it, [`client::Client`]
//! talks to it, and [`raw::RawConnection`] writes bytes to it for the tests about the socket itself.
//! Every one answers a [`Reply`].

pub mod client;
pub mod dem;
pub mod raw;
pub mod router;
pub mod server;

use axum::http::header::{self, AsHeaderName};
use axum::http::response::Parts;
use axum::http::{HeaderMap, StatusCode, Version};
use serde_json::Value;

pub use airdrop_planner::api::http::metrics::metrics as metrics_handler;
pub use airdrop_planner::api::metrics::Metrics;
pub use airdrop_planner::api::openapi::examples;
pub use airdrop_planner::api::ops::{Operation, Settings, dispersion, release_point, trajectory};
pub use airdrop_planner::api::wire::{DispersionRequest, ReleasePointRequest, TrajectoryRequest};
pub use airdrop_planner::api::{middleware, openapi};
pub use airdrop_planner::ballistics::Work;
pub use airdrop_planner::config::{AllowedOrigins, Readiness};
pub use airdrop_planner::keys::KeyFile;
pub use airdrop_planner::terrain::{self, Lookup, Terrain};
pub use airdrop_planner::tls::pinned_client;
pub use airdrop_planner::{Config, app};

/// A response, from the router or from the real binary: its head and its body as text.
pub struct Reply {
    pub version: Version,
    pub status: StatusCode,
    pub headers: HeaderMap,
    pub text: String,
}

impl Reply {
    /// A response's head and its whole body, which must be UTF-8.
    pub fn new(head: Parts, body: &[u8]) -> Self {
        let text = String::from_utf8(body.to_vec()).unwrap_or_else(|e| panic!("a body that is not UTF-8: {e}"));
        Self { version: head.version, status: head.status, headers: head.headers, text }
    }

    /// A header's value, when it has one and it is text.
    pub fn header(&self, name: impl AsHeaderName) -> Option<&str> {
        self.headers.get(name).and_then(|v| v.to_str().ok())
    }

    /// The body as JSON.
    pub fn json(&self) -> Value {
        serde_json::from_str(&self.text).unwrap_or_else(|e| panic!("not JSON ({e}): {}", self.text))
    }

    /// The content type.
    pub fn content_type(&self) -> &str {
        self.header(header::CONTENT_TYPE).unwrap_or_default()
    }

    /// Asserts a problem+json answer with `status` and returns it.
    pub fn problem(&self, status: u16) -> Value {
        assert_eq!(self.status.as_u16(), status, "{}", self.text);
        assert_eq!(self.content_type(), "application/problem+json");
        let problem = self.json();
        assert_eq!(problem["status"], status);
        assert!(problem["title"].is_string() && problem["detail"].as_str().is_some_and(|d| !d.is_empty()));
        problem
    }

    /// The pointers of a 422 problem's invalid fields.
    pub fn pointers(&self) -> Vec<String> {
        self.problem(422)["errors"]
            .as_array()
            .expect("errors")
            .iter()
            .map(|e| e["pointer"].as_str().expect("pointer").to_owned())
            .collect()
    }
}
