//! The sampled path of a fall.

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use super::impact::ImpactResponse;
use super::keyed_forms::deserialize_forms;
use super::scenario::{ModelName, scenario_request};

/// Samples every `interval_s` seconds from release, then the impact.
#[derive(Debug, Clone, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct SamplingInterval {
    /// Time between samples, s, [0.0001, 3600].
    #[schema(example = 0.5)]
    pub interval_s: f64,
}

/// This many samples evenly spread from release to impact, both included.
#[derive(Debug, Clone, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct SamplingPoints {
    /// Number of samples, from 2 to the server's limit (10,000 by default).
    #[serde(deserialize_with = "crate::api::wire::keyed_forms::whole")]
    #[schema(example = 50)]
    pub points: u64,
}

/// How to sample the trajectory (default 100 points).
#[derive(Debug, Clone, Serialize, ToSchema)]
#[serde(untagged)]
pub enum SamplingInput {
    /// A fixed time step.
    Interval(SamplingInterval),
    /// A number of points.
    Points(SamplingPoints),
}

deserialize_forms!(
    SamplingInput,
    "the sampling",
    [
        ("the interval form", ["interval_s"], SamplingInput::Interval),
        ("the points form", ["points"], SamplingInput::Points),
    ]
);

scenario_request! {
    /// A drop scenario and how to sample its path.
    #[schema(example = json!(crate::api::openapi::examples::trajectory_local()))]
    TrajectoryRequest {
        /// Sampling (default 100 points).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        sampling: Option<SamplingInput>,
    }
}

/// One sample of a trajectory.
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
pub struct SampleOutput {
    /// Time since release, s.
    #[schema(example = 0.0)]
    pub t_s: f64,
    /// Metres east.
    #[schema(example = 0.0)]
    pub east_m: f64,
    /// Metres north.
    #[schema(example = 0.0)]
    pub north_m: f64,
    /// Height above the ground plane (with terrain, the reference plane), m.
    #[schema(example = 200.0)]
    pub up_m: f64,
    /// Altitude above mean sea level (ground elevation + height), m.
    #[schema(example = 200.0)]
    pub altitude_msl_m: f64,
    /// The terrain's height above mean sea level under the sample (at its east and north), m;
    /// present with `"ground": "terrain"`.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = 2710.5)]
    pub terrain_msl_m: Option<f64>,
    /// Height above the terrain under the sample (`altitude_msl_m - terrain_msl_m`), m; present
    /// with `"ground": "terrain"`, zero at the impact.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = 189.5)]
    pub height_above_terrain_m: Option<f64>,
    /// East ground velocity, m/s.
    #[schema(example = 50.0)]
    pub east_mps: f64,
    /// North ground velocity, m/s.
    #[schema(example = 0.0)]
    pub north_mps: f64,
    /// Vertical velocity, positive up, m/s.
    #[schema(example = 0.0)]
    pub up_mps: f64,
    /// Speed, m/s.
    #[schema(example = 50.0)]
    pub speed_mps: f64,
    /// Latitude on WGS84, degrees north; present when the frame has a geodetic origin.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = 47.3769)]
    pub lat_deg: Option<f64>,
    /// Longitude on WGS84, degrees east; present when the frame has a geodetic origin.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = 8.5417)]
    pub lon_deg: Option<f64>,
    /// The parachute stage last deployed at this time (its lines stretching, filling or open);
    /// absent in free fall.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = "main")]
    pub stage: Option<String>,
}

/// A sampled trajectory and its impact.
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
pub struct TrajectoryResponse {
    /// The model that produced it.
    pub model: ModelName,
    /// The impact (the same as the last sample).
    pub impact: ImpactResponse,
    /// Samples from release to impact, both included.
    pub samples: Vec<SampleOutput>,
}
