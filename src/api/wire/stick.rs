//! Sticks: several bundles dropped in one pass, as a request gives them and an answer describes
//! them.

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use super::cargo::CargoInput;
use super::position::PositionOutput;
use super::uncertainty::DispersionOutput;

/// A stick: bundles that exit in order, `interval_s` apart, the first at the release point (the
/// green light), the others where the aircraft is by then (it keeps its velocity).
#[derive(Debug, Clone, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct StickInput {
    /// How many bundles, [1, 40], each the request's `cargo`; with `bundles`, their number (give
    /// one or the other, or both agreeing).
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "crate::api::wire::keyed_forms::whole_option"
    )]
    #[schema(example = 4)]
    pub count: Option<u64>,
    /// The time between two exits, s, [0, 10].
    #[schema(example = 1.0)]
    pub interval_s: f64,
    /// How early or late each exit after the first may be (a standard deviation, drawn per exit
    /// and not accumulated along the stick), s, [0, 10] (default 0). An uncertainty of its own:
    /// a dispersion with it needs no `uncertainty`.
    #[serde(default)]
    #[schema(example = 0.2)]
    pub exit_jitter_s: f64,
    /// A cargo per bundle, in exit order (parachutes allowed), instead of the request's `cargo`
    /// for every bundle.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(min_items = 1, max_items = 40)]
    pub bundles: Option<Vec<CargoInput>>,
    /// Release point only: which nominal impact the release puts on the target (default
    /// `center`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub aim: Option<StickAimName>,
}

/// Which nominal impact of a stick the release point puts on the target.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum StickAimName {
    /// The midpoint of the first and last bundles' nominal impacts.
    Center,
    /// The first bundle's.
    First,
    /// The last bundle's.
    Last,
}

/// One bundle of a stick: when and where it exits, where it lands, and its dispersion.
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
pub struct BundleOutput {
    /// Its exit after the green light (the first exit), s.
    #[schema(example = 1.0)]
    pub exit_s: f64,
    /// Where it leaves the aircraft.
    pub release: PositionOutput,
    /// Where it lands with exact inputs.
    pub impact: PositionOutput,
    /// Its time of fall with exact inputs, s.
    #[schema(example = 8.19)]
    pub time_of_fall_s: f64,
    /// Its landing dispersion (on the dispersion endpoint, and on the release point with an
    /// uncertainty: around the target).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dispersion: Option<DispersionOutput>,
}

/// A stick's bundles and the pattern of their nominal impacts.
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
pub struct StickOutput {
    /// The bundles in exit order.
    pub bundles: Vec<BundleOutput>,
    /// The pattern's length: from the first bundle's nominal impact to the last's, m.
    #[schema(example = 150.0)]
    pub pattern_length_m: f64,
    /// The pattern's direction, from the first nominal impact toward the last, degrees true;
    /// absent when they coincide.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = 90.0)]
    pub pattern_direction_deg: Option<f64>,
    /// The impact the release point aimed at the target, and how far from it it lands (release
    /// point only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub aimed: Option<AimedOutput>,
}

/// The impact a stick's release aims at the target.
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
pub struct AimedOutput {
    /// Which impact.
    pub aim: StickAimName,
    /// Where it lands.
    pub impact: PositionOutput,
    /// Its distance from the target, m (under 1 mm once planned).
    #[schema(example = 0.0)]
    pub miss_distance_m: f64,
    /// The rounds of planning the first bundle onto a moved target it took.
    #[schema(example = 2)]
    pub rounds: usize,
}
