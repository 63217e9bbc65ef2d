//! Where, when and how hard the cargo lands, and how long it falls under each model.

use serde::Serialize;
use utoipa::ToSchema;

use super::cargo::StageOutput;
use super::position::{DisplacementOutput, FrameOutput, PositionOutput};
use super::scenario::ModelName;
use super::uncertainty::DispersionOutput;
use super::velocity::VelocityOutput;
use super::weather::{AirOutput, WindOutput};

/// Where the cargo lands in the wind of one forecast ensemble member (the ground velocity at
/// release held).
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
pub struct EnsembleImpactOutput {
    /// The member's index in `wind.ensemble`.
    #[schema(example = 0)]
    pub member: usize,
    /// The member's normalized weight.
    #[schema(example = 0.5)]
    pub weight: f64,
    /// Its impact point.
    pub impact: PositionOutput,
    /// Its time of fall, s.
    #[schema(example = 16.4)]
    pub time_of_fall_s: f64,
    /// Horizontal distance from the answer's impact (that of the ensemble's mean wind), m.
    #[schema(example = 21.7)]
    pub offset_m: f64,
    /// Its ballistic wind.
    pub ballistic_wind: WindOutput,
}

/// Work done by the integrator (zero for the closed-form models).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, ToSchema)]
pub struct SolverOutput {
    /// Accepted steps.
    #[schema(example = 25)]
    pub steps: usize,
    /// Rejected steps.
    #[schema(example = 0)]
    pub rejected_steps: usize,
    /// Evaluations of the equations of motion.
    #[schema(example = 159)]
    pub evaluations: usize,
}

/// Where, when and how hard the cargo lands.
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
pub struct ImpactResponse {
    /// The model that produced this answer.
    pub model: ModelName,
    /// Time from release to impact, s.
    #[schema(example = 8.19)]
    pub time_of_fall_s: f64,
    /// Impact point on the ground plane.
    pub impact: PositionOutput,
    /// Ground velocity at impact.
    pub impact_velocity: VelocityOutput,
    /// Kinetic energy at impact, J.
    #[schema(example = 6550.0)]
    pub impact_energy_j: f64,
    /// Angle of the impact velocity below the horizontal, degrees.
    #[schema(example = 82.0)]
    pub impact_angle_deg: f64,
    /// Horizontal distance from the release point to the impact, m.
    #[schema(example = 173.8)]
    pub ground_distance_m: f64,
    /// Straight-line distance from the release point to the impact (the paper's S), m.
    #[schema(example = 264.5)]
    pub total_distance_m: f64,
    /// Length of the wind drift: the wind integrated along the fall, m.
    #[schema(example = 47.5)]
    pub drift_m: f64,
    /// The wind drift as a displacement.
    pub drift: DisplacementOutput,
    /// Length of the forward throw: the displacement through the air, due to the release
    /// velocity relative to the air, m.
    #[schema(example = 196.9)]
    pub forward_throw_m: f64,
    /// The forward throw as a displacement.
    pub forward_throw: DisplacementOutput,
    /// The ballistic wind: the drift over the time of fall, the time-weighted mean wind along the
    /// fall (CARP's figure, times the time of fall, gives the drift; it does not give the impact
    /// by itself, since the forward throw depends on the wind at release).
    pub ballistic_wind: WindOutput,
    /// The atmosphere used, at release and at the ground.
    pub air: AirOutput,
    /// The horizontal speed through the air at release, m/s: the true airspeed used (an
    /// `indicated_airspeed_mps` made true at the release's density; for a ground velocity, its
    /// difference from the wind at release).
    #[schema(example = 46.4)]
    pub release_true_airspeed_mps: f64,
    /// With a forecast ensemble, each member's impact from the same release (the answer is that
    /// of the members' mean wind).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub ensemble_impacts: Vec<EnsembleImpactOutput>,
    /// Integrator statistics.
    pub solver: SolverOutput,
    /// The geodetic origin of the local frame, when the request gave one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub frame: Option<FrameOutput>,
    /// The landing dispersion (linearized), when the request gave an uncertainty.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dispersion: Option<DispersionOutput>,
    /// The terrain under the release and the impact, with `"ground": "terrain"`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub terrain: Option<TerrainOutput>,
    /// What each parachute stage did, in the cargo's order (absent without parachutes).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub stages: Vec<StageOutput>,
    /// Assumptions the model made for this request, in words.
    pub notes: Vec<String>,
}

/// The time of fall of one model.
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
pub struct ModelTime {
    /// The model.
    pub model: ModelName,
    /// Time of fall, s; absent when the model cannot describe this release.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = 8.19)]
    pub time_of_fall_s: Option<f64>,
    /// The paper's T_t = t_fall / t0 for this model; absent with the time.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = 1.28)]
    pub dimensionless_time: Option<f64>,
    /// Why the model gave no answer, when it did not.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = "the closed form cannot describe a climbing release")]
    pub unavailable: Option<String>,
}

/// Time to target, with the seed paper's non-dimensional analysis.
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
pub struct TimeToTargetResponse {
    /// The requested model.
    pub model: ModelName,
    /// Time of fall under the requested model, s.
    #[schema(example = 8.19)]
    pub time_of_fall_s: f64,
    /// Vacuum fall time from rest, t0 = sqrt(2 h / g), s.
    #[schema(example = 6.386)]
    pub t0_s: f64,
    /// The paper's B0 = Cd S rho h / (2 m), with the density at release height.
    #[schema(example = 1.157625)]
    pub b0: f64,
    /// The paper's quality parameter Gr = 1 / (2 B0); absent without drag.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = 0.4319)]
    pub gr: Option<f64>,
    /// T_t = t_fall / t0 under the requested model.
    #[schema(example = 1.2825)]
    pub dimensionless_time: f64,
    /// Terminal speed at release density, sqrt(m g / k), m/s; absent without drag.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = 41.16)]
    pub terminal_speed_mps: Option<f64>,
    /// Time of fall of every model.
    pub models: Vec<ModelTime>,
    /// (analytic - numerical) / numerical time of fall; absent when the analytic model cannot
    /// describe this release.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = -0.0646)]
    pub analytic_relative_error: Option<f64>,
    /// Distance between the analytic and the numerical impact points, m: how far off the closed
    /// form lands.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = 84.4)]
    pub analytic_impact_offset_m: Option<f64>,
    /// The landing dispersion (linearized), when the request gave an uncertainty.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dispersion: Option<DispersionOutput>,
    /// The terrain under the release and the requested model's impact, with `"ground": "terrain"`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub terrain: Option<TerrainOutput>,
    /// Assumptions the requested model made, in words.
    pub notes: Vec<String>,
}

/// The terrain a fall with `"ground": "terrain"` met.
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
pub struct TerrainOutput {
    /// The elevation model under the impact (its file name).
    #[schema(example = "rocky_mountain_np.tif")]
    pub model: String,
    /// Its cell size east and north (at its middle latitude), m.
    #[schema(example = 234.0)]
    pub cell_east_m: f64,
    /// See `cell_east_m`.
    #[schema(example = 233.0)]
    pub cell_north_m: f64,
    /// The release's height above the terrain under it, m.
    #[schema(example = 300.0)]
    pub release_height_above_terrain_m: f64,
    /// The terrain's height at the impact above mean sea level, m (a geoid height).
    #[schema(example = 2450.5)]
    pub impact_terrain_msl_m: f64,
    /// The terrain's slope at the impact, degrees from horizontal.
    #[schema(example = 12.5)]
    pub impact_slope_deg: f64,
    /// The downhill direction at the impact, degrees true; absent where the terrain is level.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = 225.0)]
    pub impact_aspect_deg: Option<f64>,
    /// The smallest height above the terrain at a local minimum of that height before the
    /// impact, m: how close the path passed a ridge; absent when the height only decreases.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = 42.0)]
    pub ridge_clearance_m: Option<f64>,
}
