//! An along-track release window, as the release window and the acceptability region give it.

use serde::Serialize;
use utoipa::ToSchema;

/// An along-track release window.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, ToSchema)]
pub struct WindowOutput {
    /// Earliest release, as an along-track offset from the release point (negative: before it), m.
    #[schema(example = -24.0)]
    pub start_m: f64,
    /// Latest release, as an along-track offset, m.
    #[schema(example = 24.0)]
    pub end_m: f64,
    /// Window length, m.
    #[schema(example = 48.0)]
    pub length_m: f64,
    /// Earliest release relative to the planned time, s (absent while hovering).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = -1.0)]
    pub start_s: Option<f64>,
    /// Latest release relative to the planned time, s (absent while hovering).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = 1.0)]
    pub end_s: Option<f64>,
    /// Window duration, s (absent while hovering).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = 2.0)]
    pub duration_s: Option<f64>,
}
