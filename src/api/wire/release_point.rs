//! Where to release: the aircraft on its run-in, the target, and the plan with its window.

use serde::{Deserialize, Serialize};

use super::stick::{StickInput, StickOutput};
use super::window::WindowOutput;
use super::zone::{AcceptabilityRegionOutput, DropZoneInput, DropZoneOutput};
use utoipa::ToSchema;

use super::cargo::{CargoInput, StageOutput};
use super::impact::EnsembleImpactOutput;
use super::impact::TerrainOutput;
use super::keyed_forms::deserialize_forms;
use super::position::{FrameOutput, GroundPointInput, OriginInput, PositionOutput};
use super::scenario::{GroundName, ModelName};
use super::uncertainty::{DispersionOutput, UncertaintyInput};
use super::velocity::VelocityOutput;
use super::weather::{AirOutput, AtmosphereInput, SoundingInput, WindInput, WindOutput};

/// The aircraft's speed and direction on the run-in: ground speed and track, or airspeed and
/// heading. Leave the track or heading out to fly into the wind at release height.
#[derive(Debug, Clone, Serialize, ToSchema)]
#[serde(untagged)]
pub enum AircraftVelocityInput {
    /// Ground speed along a track.
    Track(AircraftTrack),
    /// Airspeed along a heading.
    Heading(AircraftHeading),
}

/// Ground speed along a ground track.
#[derive(Debug, Clone, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct AircraftTrack {
    /// Ground speed, m/s.
    #[schema(example = 25.0)]
    pub ground_speed_mps: f64,
    /// Ground track, degrees true, [0, 360); omitted: into the wind.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(example = 90.0)]
    pub track_deg: Option<f64>,
    /// Vertical speed, positive up, m/s (default 0).
    #[serde(default)]
    #[schema(example = 0.0)]
    pub vertical_speed_mps: f64,
}

/// Airspeed along a heading, true or indicated (exactly one).
#[derive(Debug, Clone, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct AircraftHeading {
    /// True airspeed, m/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(example = 30.0)]
    pub airspeed_mps: Option<f64>,
    /// Indicated airspeed, taken as equivalent airspeed (EAS), m/s: the true airspeed is
    /// EAS sqrt(1.225 / rho), rho the density at the release height; the answer's
    /// `airspeed_mps` is the true one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(example = 28.0)]
    pub indicated_airspeed_mps: Option<f64>,
    /// Heading, degrees true, [0, 360); omitted: into the wind.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(example = 250.0)]
    pub heading_deg: Option<f64>,
    /// Vertical speed, positive up, m/s (default 0).
    #[serde(default)]
    #[schema(example = 0.0)]
    pub vertical_speed_mps: f64,
}

deserialize_forms!(
    AircraftVelocityInput,
    "the aircraft velocity",
    [
        ("the track form", ["ground_speed_mps", "track_deg"], AircraftVelocityInput::Track),
        ("the heading form", ["airspeed_mps", "indicated_airspeed_mps", "heading_deg"], AircraftVelocityInput::Heading),
    ]
);

/// The aircraft at release.
#[derive(Debug, Clone, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct AircraftInput {
    /// Release height above the target's ground plane, m. Give this or `altitude_msl_m`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(example = 150.0)]
    pub up_m: Option<f64>,
    /// Release altitude above mean sea level, m. Give this or `up_m`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(example = 608.0)]
    pub altitude_msl_m: Option<f64>,
    /// Speed and direction.
    pub velocity: AircraftVelocityInput,
}

/// What a release plan optimizes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum OptimizeName {
    /// The landing dispersion: the heading with the smallest CEP90 around the target.
    Dispersion,
    /// The drop zone: the heading most likely to land every bundle inside it (ties: the longest
    /// release window along the run-in).
    DropZone,
}

/// A clockwise arc of headings, degrees true; it may wrap through north (300 to 60).
#[derive(Debug, Clone, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct HeadingRangeInput {
    /// First heading of the arc, [0, 360).
    #[schema(example = 300.0)]
    pub from_deg: f64,
    /// Last heading of the arc, [0, 360).
    #[schema(example = 60.0)]
    pub to_deg: f64,
}

/// A target to hit and the aircraft that will drop on it.
#[derive(Debug, Clone, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!(crate::api::openapi::examples::release_point_local()))]
pub struct ReleasePointRequest {
    /// The point on the ground the cargo must hit.
    pub target: GroundPointInput,
    /// The aircraft at release.
    pub aircraft: AircraftInput,
    /// Where the aircraft is now, for the distance and time until release.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub current_position: Option<GroundPointInput>,
    /// The cargo.
    pub cargo: CargoInput,
    /// Wind; omitted means calm (and then the track or heading must be given).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wind: Option<WindInput>,
    /// Atmosphere; omitted means the ISA (or the sounding's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub atmosphere: Option<AtmosphereInput>,
    /// A measured sounding: the atmosphere and the wind together (not with `wind` or `atmosphere`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sounding: Option<SoundingInput>,
    /// Elevation of the ground plane above mean sea level, m (default 0); used by the ISA.
    /// Not with `"ground": "terrain"` (the terrain at the frame's origin gives it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(example = 0.0)]
    pub ground_elevation_m: Option<f64>,
    /// What the cargo lands on (default `plane`). With `terrain` the target's height is the
    /// terrain's there, and the release point is found by forward simulations until the miss is
    /// under 1 mm (at most 20).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ground: Option<GroundName>,
    /// Gravitational acceleration, m/s^2 (default 9.80665).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(example = 9.80665)]
    pub gravity_mps2: Option<f64>,
    /// Model used to plan and to verify (default `numerical`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<ModelName>,
    /// How well the inputs are known; with it the response holds the landing dispersion around
    /// the target.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub uncertainty: Option<UncertaintyInput>,
    /// With an airspeed (heading ignored) and an uncertainty, search the headings for the
    /// release that minimises CEP90 around the target (`dispersion`), or that is most likely to
    /// land every bundle inside the drop zone (`drop_zone`, ties: the longest release window).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub optimize: Option<OptimizeName>,
    /// The headings the optimization may choose from (default: all).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub heading_range: Option<HeadingRangeInput>,
    /// Required landing radius around the target, m: the response then holds the release window.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(example = 25.0)]
    pub target_radius_m: Option<f64>,
    /// Probability the release window must give of landing within the radius, and with a drop
    /// zone the acceptability region of every bundle landing inside it, (0, 1) (default 0.9;
    /// needs an uncertainty, and a `target_radius_m` or a `drop_zone`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(example = 0.9)]
    pub probability: Option<f64>,
    /// The geodetic point of the local frame's origin (on the ground plane). Local positions
    /// are relative to it, and every position in the response is then also given as latitude
    /// and longitude. Without it, the frame's origin is the target when that is given geodetically.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub origin: Option<OriginInput>,
    /// A drop zone: the answer says whether the nominal impacts are inside it, how far its edge
    /// is, and with an uncertainty how likely each bundle and every bundle is to land inside.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub drop_zone: Option<Box<DropZoneInput>>,
    /// The spacing of the acceptability region's candidates, m, in [0.1, 1000] (default 2;
    /// widened when the zone would need more than 250 a side). Needs a drop zone and an
    /// uncertainty.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(example = 2.0, minimum = 0.1, maximum = 1000.0)]
    pub region_spacing_m: Option<f64>,
    /// A stick of bundles dropped in one pass: the release point is then the first exit (the
    /// green light), placed so that the impact `aim` names lands on the target. Not with
    /// `"optimize": "dispersion"` or `target_radius_m` (not built for a stick yet).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stick: Option<Box<StickInput>>,
}

/// A computed air release point.
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
pub struct ReleasePointResponse {
    /// The model used to plan and to verify.
    pub model: ModelName,
    /// Where to release the cargo.
    pub release_point: PositionOutput,
    /// Ground track of the run-in, degrees true.
    #[schema(example = 300.0)]
    pub track_deg: f64,
    /// Ground speed at release, m/s.
    #[schema(example = 24.0)]
    pub ground_speed_mps: f64,
    /// Heading (direction of the velocity through the air) at release, degrees true.
    #[schema(example = 300.0)]
    pub heading_deg: f64,
    /// Airspeed at release, m/s.
    #[schema(example = 30.0)]
    pub airspeed_mps: f64,
    /// Ground velocity at release.
    pub release_velocity: VelocityOutput,
    /// Wind at release height.
    pub wind_at_release: WindOutput,
    /// Time from release to impact, s.
    #[schema(example = 6.4)]
    pub time_of_fall_s: f64,
    /// Impact point of a forward simulation from the release point.
    pub predicted_impact: PositionOutput,
    /// Distance from the predicted impact to the target, m.
    #[schema(example = 0.0)]
    pub miss_distance_m: f64,
    /// Ground velocity at impact.
    pub impact_velocity: VelocityOutput,
    /// Kinetic energy at impact, J.
    #[schema(example = 3200.0)]
    pub impact_energy_j: f64,
    /// Length of the wind drift, m.
    #[schema(example = 38.0)]
    pub drift_m: f64,
    /// Length of the forward throw, m.
    #[schema(example = 120.0)]
    pub forward_throw_m: f64,
    /// The ballistic wind: the drift over the time of fall (see `ImpactResponse`).
    pub ballistic_wind: WindOutput,
    /// The atmosphere used, at release and at the ground.
    pub air: AirOutput,
    /// With a forecast ensemble, each member's impact from the planned release point (planned
    /// for the members' mean wind); `offset_m` is then the miss from the target.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub ensemble_impacts: Vec<EnsembleImpactOutput>,
    /// The target.
    pub target: PositionOutput,
    /// The aircraft's current position, when the request gave it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub current_position: Option<PositionOutput>,
    /// The geodetic origin of the local frame, when the request gave one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub frame: Option<FrameOutput>,
    /// Along-track distance from the current position to the release point, m; negative when
    /// the release point is behind. Present with `current_position`.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = 950.0)]
    pub distance_to_release_m: Option<f64>,
    /// Time until release at the current ground speed, s; negative when the release point is
    /// behind. Present with `current_position` and a non-zero ground speed.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = 39.6)]
    pub time_to_release_s: Option<f64>,
    /// Distance of the aircraft from the run-in line through the release point, positive to the
    /// right of the track, m. Present with `current_position`.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = -12.0)]
    pub cross_track_error_m: Option<f64>,
    /// Time until impact (time to release plus time of fall), s. Present with
    /// `time_to_release_s`.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = 46.0)]
    pub time_to_impact_s: Option<f64>,
    /// The landing dispersion around the target (linearized), when the request gave an
    /// uncertainty.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dispersion: Option<DispersionOutput>,
    /// With a stick: each bundle (with an uncertainty, its own dispersion) and the pattern; the
    /// response's other figures are the first bundle's, except `miss_distance_m` (the aimed
    /// impact's).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stick: Option<StickOutput>,
    /// With a drop zone: the zone and the nominal impacts in it, and with an uncertainty the
    /// probabilities (from the linearized joint distribution).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub drop_zone: Option<DropZoneOutput>,
    /// With a drop zone and an uncertainty over the plane: the green-light points from which
    /// every bundle lands inside the zone with at least `probability`, and the release window
    /// along the run-in.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub acceptability_region: Option<AcceptabilityRegionOutput>,
    /// The heading search, with `optimize`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub optimization: Option<OptimizationOutput>,
    /// The release window, with `target_radius_m`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub release_window: Option<ReleaseWindowOutput>,
    /// With `"ground": "terrain"`: the terrain under the release and at the impact (the target).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub terrain: Option<TerrainOutput>,
    /// With `"ground": "terrain"`: the forward simulations from candidate release points the
    /// search took (the last one is `predicted_impact`).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = 3)]
    pub iterations: Option<usize>,
    /// Under parachutes: release height minus the height when the last stage is fully open, m.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = 34.0)]
    pub height_lost_m: Option<f64>,
    /// Under parachutes: the horizontal distance travelled through the air from release until
    /// the last stage is fully open, m (the forward travel of a computed air release point).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = 95.0)]
    pub forward_travel_m: Option<f64>,
    /// Under parachutes: from the last stage fully open to the impact, s.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = 16.5)]
    pub time_under_canopy_s: Option<f64>,
    /// What each parachute stage did, in the cargo's order (absent without parachutes).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub stages: Vec<StageOutput>,
    /// Assumptions the model made, in words.
    pub notes: Vec<String>,
}

/// The release window for a required landing radius.
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
pub struct ReleaseWindowOutput {
    /// The required landing radius, m.
    #[schema(example = 25.0)]
    pub target_radius_m: f64,
    /// With exact inputs: the releases that land within the radius (absent: none does).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub exact: Option<WindowOutput>,
    /// The probability asked for (with an uncertainty).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = 0.9)]
    pub probability: Option<f64>,
    /// Under the uncertainty: the releases that land within the radius with at least that
    /// probability (absent: none does, or no uncertainty was given).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub probable: Option<WindowOutput>,
    /// The best probability any release along the track reaches (with an uncertainty).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = 0.97)]
    pub best_probability: Option<f64>,
}

/// The heading search of an optimized release.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, ToSchema)]
pub struct OptimizationOutput {
    /// The best heading, degrees true.
    #[schema(example = 300.0)]
    pub heading_deg: f64,
    /// `dispersion`: its CEP90 around the target, m.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = 14.1)]
    pub cep90_m: Option<f64>,
    /// `drop_zone`: the share of the search's 10,000 draws in which every bundle lands inside
    /// the zone from its green light.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = 0.97)]
    pub probability_all_inside: Option<f64>,
    /// `drop_zone`: the length of its release window along the run-in at `probability`, m.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = 23.0)]
    pub release_window_m: Option<f64>,
    /// The into-the-wind heading, for comparison (absent in calm air or when it cannot be
    /// planned; it may lie outside the range).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = 300.0)]
    pub into_wind_heading_deg: Option<f64>,
    /// `dispersion`: its CEP90 around the target, m.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = 14.1)]
    pub into_wind_cep90_m: Option<f64>,
    /// `drop_zone`: its share of the draws with every bundle inside.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = 0.95)]
    pub into_wind_probability_all_inside: Option<f64>,
    /// `drop_zone`: its release window's length, m.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = 20.0)]
    pub into_wind_release_window_m: Option<f64>,
    /// Headings evaluated.
    #[schema(example = 48)]
    pub headings_evaluated: usize,
}
