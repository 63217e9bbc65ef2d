//! The scenario every drop operation shares: the release, the cargo, what it falls through, the model.

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use super::cargo::CargoInput;
use super::position::{OriginInput, PositionInput};
use super::uncertainty::UncertaintyInput;
use super::velocity::VelocityInput;
use super::weather::{AtmosphereInput, SoundingInput, WindInput};

/// Which equations answer.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, Serialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum ModelName {
    /// The full model: gravity and quadratic drag on the air-relative velocity, integrated
    /// numerically (Verner 7(6) Runge-Kutta). The reference, and the default.
    #[default]
    Numerical,
    /// The seed paper's closed-form approximation (corrected, air-relative). Fast; exact for a
    /// vertical drop from rest, off by tens of metres for fast releases. Level or descending
    /// releases only; wind and density are held at their release-height values.
    Analytic,
    /// No air: the exact parabola, the wind plays no part.
    Vacuum,
}

/// What the fall ends on.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, Serialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum GroundName {
    /// The ground plane at `ground_elevation_m` (the default).
    #[default]
    Plane,
    /// The elevation models the server loaded: the reference plane is at the terrain's height
    /// under the frame's origin (the release's ground point, or a release point's target), and
    /// the fall ends where it first meets the terrain. Needs a position on the earth (a
    /// geodetic release or target, or an `origin`), and no `ground_elevation_m`. Every drop of
    /// a dispersion lands on the terrain too.
    Terrain,
}

/// Where and how fast the cargo leaves the aircraft.
#[derive(Debug, Clone, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ReleaseInput {
    /// Release position.
    pub position: PositionInput,
    /// Release velocity.
    pub velocity: VelocityInput,
}

/// Declares a request body made of the scenario fields that every scenario endpoint shares,
/// then the endpoint's own fields, and how the conversion reads its scenario part.
macro_rules! scenario_request {
    ($(#[$meta:meta])* $name:ident { $($(#[$field_meta:meta])* $field:ident: $type:ty),* $(,)? }) => {
        #[derive(Debug, Clone, Deserialize, Serialize, ToSchema)]
        #[serde(deny_unknown_fields)]
        $(#[$meta])*
        pub struct $name {
            /// Release position and velocity.
            pub release: $crate::api::wire::ReleaseInput,
            /// The cargo.
            pub cargo: $crate::api::wire::CargoInput,
            /// Wind; omitted means calm (or the sounding's).
            #[serde(default, skip_serializing_if = "Option::is_none")]
            pub wind: Option<$crate::api::wire::WindInput>,
            /// Atmosphere; omitted means the ISA (or the sounding's).
            #[serde(default, skip_serializing_if = "Option::is_none")]
            pub atmosphere: Option<$crate::api::wire::AtmosphereInput>,
            /// A measured sounding: the atmosphere and the wind together (not with `wind` or
            /// `atmosphere`).
            #[serde(default, skip_serializing_if = "Option::is_none")]
            pub sounding: Option<$crate::api::wire::SoundingInput>,
            /// Elevation of the ground plane above mean sea level, m (default 0); used by the ISA.
            /// Not with `"ground": "terrain"` (the terrain gives it).
            #[serde(default, skip_serializing_if = "Option::is_none")]
            #[schema(example = 0.0)]
            pub ground_elevation_m: Option<f64>,
            /// What the fall ends on (default `plane`).
            #[serde(default, skip_serializing_if = "Option::is_none")]
            pub ground: Option<$crate::api::wire::GroundName>,
            /// Gravitational acceleration, m/s^2 (default 9.80665).
            #[serde(default, skip_serializing_if = "Option::is_none")]
            #[schema(example = 9.80665)]
            pub gravity_mps2: Option<f64>,
            /// Model (default `numerical`).
            #[serde(default, skip_serializing_if = "Option::is_none")]
            pub model: Option<$crate::api::wire::ModelName>,
            /// The geodetic point of the local frame's origin (on the ground plane). Local
            /// positions are relative to it, and every position in the response is then also
            /// given as latitude and longitude. Without it, the frame's origin is the release
            /// point's ground projection when that is given geodetically.
            #[serde(default, skip_serializing_if = "Option::is_none")]
            pub origin: Option<$crate::api::wire::OriginInput>,
            /// How well the inputs are known; with it the response holds the landing dispersion.
            #[serde(default, skip_serializing_if = "Option::is_none")]
            pub uncertainty: Option<$crate::api::wire::UncertaintyInput>,
            $($(#[$field_meta])* pub $field: $type,)*
        }

        impl<'a> From<&'a $name> for $crate::api::wire::ScenarioFields<'a> {
            fn from(r: &'a $name) -> Self {
                Self {
                    release: &r.release,
                    origin: r.origin.as_ref(),
                    cargo: &r.cargo,
                    wind: r.wind.as_ref(),
                    atmosphere: r.atmosphere.as_ref(),
                    sounding: r.sounding.as_ref(),
                    ground_elevation_m: r.ground_elevation_m,
                    ground: r.ground,
                    terrain: None,
                    gravity_mps2: r.gravity_mps2,
                    model: r.model,
                    uncertainty: r.uncertainty.as_ref(),
                }
            }
        }
    };
}

pub(crate) use scenario_request;

scenario_request! {
    /// A drop scenario: the release, the cargo and what it falls through.
    #[schema(example = json!(crate::api::openapi::examples::scenario_local()))]
    ScenarioRequest {}
}

/// The scenario fields that every scenario request shares (see `scenario_request!`).
#[derive(Clone, Copy)]
pub struct ScenarioFields<'a> {
    /// Release position and velocity.
    pub release: &'a ReleaseInput,
    /// The geodetic origin of the local frame.
    pub origin: Option<&'a OriginInput>,
    /// The cargo.
    pub cargo: &'a CargoInput,
    /// Wind.
    pub wind: Option<&'a WindInput>,
    /// Atmosphere.
    pub atmosphere: Option<&'a AtmosphereInput>,
    /// A measured sounding.
    pub sounding: Option<&'a SoundingInput>,
    /// Elevation of the ground plane above mean sea level, m.
    pub ground_elevation_m: Option<f64>,
    /// What the fall ends on.
    pub ground: Option<GroundName>,
    /// The elevation models an operation lands on; `None` where it does not land on terrain yet.
    pub terrain: Option<&'a std::sync::Arc<crate::terrain::Terrain>>,
    /// Gravitational acceleration, m/s^2.
    pub gravity_mps2: Option<f64>,
    /// Model.
    pub model: Option<ModelName>,
    /// How well the inputs are known.
    pub uncertainty: Option<&'a UncertaintyInput>,
}

impl<'a> ScenarioFields<'a> {
    /// The same fields, landing on `terrain` when they ask for it.
    pub fn on(self, terrain: &'a std::sync::Arc<crate::terrain::Terrain>) -> Self {
        Self { terrain: Some(terrain), ..self }
    }
}
