//! Velocities: a vector, a ground speed and track, or an airspeed and heading.

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use super::keyed_forms::deserialize_forms;

/// Ground velocity as a vector, m/s.
#[derive(Debug, Clone, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct VelocityVector {
    /// East component, m/s.
    #[serde(default)]
    #[schema(example = 50.0)]
    pub east_mps: f64,
    /// North component, m/s.
    #[serde(default)]
    #[schema(example = 0.0)]
    pub north_mps: f64,
    /// Vertical component, positive up, m/s (default 0).
    #[serde(default)]
    #[schema(example = 0.0)]
    pub up_mps: f64,
}

/// Ground speed along a ground track.
#[derive(Debug, Clone, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct VelocityTrack {
    /// Ground speed, m/s.
    #[schema(example = 40.0)]
    pub ground_speed_mps: f64,
    /// Ground track, degrees true clockwise from north, [0, 360).
    #[schema(example = 90.0)]
    pub track_deg: f64,
    /// Vertical speed, positive up, m/s (default 0).
    #[serde(default)]
    #[schema(example = 0.0)]
    pub vertical_speed_mps: f64,
}

/// Airspeed along a heading, true or indicated (exactly one); the ground velocity adds the wind
/// at release height.
#[derive(Debug, Clone, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct VelocityHeading {
    /// True airspeed, m/s, [0, 100].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(example = 40.0)]
    pub airspeed_mps: Option<f64>,
    /// Indicated airspeed, taken as equivalent airspeed (EAS), m/s, [0, 100]: the true airspeed
    /// is EAS sqrt(1.225 / rho), rho the density at the release height (also at most 100 m/s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(example = 38.0)]
    pub indicated_airspeed_mps: Option<f64>,
    /// Heading, degrees true clockwise from north, [0, 360).
    #[schema(example = 90.0)]
    pub heading_deg: f64,
    /// Vertical speed, positive up, m/s (default 0).
    #[serde(default)]
    #[schema(example = 0.0)]
    pub vertical_speed_mps: f64,
}

/// The aircraft's velocity at release, in one of three forms.
#[derive(Debug, Clone, Serialize, ToSchema)]
#[serde(untagged)]
pub enum VelocityInput {
    /// Ground velocity components.
    Vector(VelocityVector),
    /// Ground speed and track.
    Track(VelocityTrack),
    /// Airspeed and heading.
    Heading(VelocityHeading),
}

deserialize_forms!(
    VelocityInput,
    "the velocity",
    [
        ("the vector form", ["east_mps", "north_mps", "up_mps"], VelocityInput::Vector),
        ("the track form", ["ground_speed_mps", "track_deg"], VelocityInput::Track),
        ("the heading form", ["airspeed_mps", "indicated_airspeed_mps", "heading_deg"], VelocityInput::Heading),
    ]
);

/// A ground velocity, m/s.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, ToSchema)]
pub struct VelocityOutput {
    /// East component, m/s.
    #[schema(example = 0.2)]
    pub east_mps: f64,
    /// North component, m/s.
    #[schema(example = 4.9)]
    pub north_mps: f64,
    /// Vertical component, positive up, m/s.
    #[schema(example = -35.8)]
    pub up_mps: f64,
    /// Speed, m/s.
    #[schema(example = 36.2)]
    pub speed_mps: f64,
}
