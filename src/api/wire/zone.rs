//! Drop zones: the polygon of usable ground a request gives, and what an answer says of it.

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use super::keyed_forms::deserialize_forms;
use super::position::GroundPointInput;
use super::terrain::PolygonType;
use super::uncertainty::PointOutput;
use super::window::WindowOutput;

/// A drop zone: a simple polygon (its ring does not cross itself) of 3 to 200 distinct vertices,
/// at most 50 km across, in either turning sense. Vertices closer than a millimetre count as one,
/// so a ring may end by repeating its first vertex.
#[derive(Debug, Clone, Serialize, ToSchema)]
#[serde(untagged)]
pub enum DropZoneInput {
    /// Its vertices in order, each local (`east_m`, `north_m`) or geodetic (`lat_deg`,
    /// `lon_deg`), or both agreeing to a millimetre.
    Points(ZonePointsInput),
    /// A GeoJSON Polygon geometry (RFC 7946).
    Polygon(ZonePolygonInput),
}

deserialize_forms!(
    DropZoneInput,
    "the drop zone",
    [
        ("the points form", ["points"], DropZoneInput::Points),
        ("the GeoJSON form", ["type", "coordinates"], DropZoneInput::Polygon)
    ]
);

/// A drop zone as its vertices.
#[derive(Debug, Clone, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ZonePointsInput {
    /// The vertices in order around the zone (a last one repeating the first is allowed).
    #[schema(min_items = 3, max_items = 201)]
    pub points: Vec<GroundPointInput>,
}

/// A drop zone as a GeoJSON Polygon geometry: its outer ring only (a polygon with holes is
/// refused), positions `[lon_deg, lat_deg]` (an altitude after them is ignored), the ring closed
/// by repeating its first position, which is not counted as a vertex. Needs a frame on the earth.
#[derive(Debug, Clone, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ZonePolygonInput {
    /// `Polygon`.
    #[serde(rename = "type")]
    pub kind: PolygonType,
    /// The rings: exactly one, the outer ring.
    #[schema(value_type = Vec<Vec<Vec<f64>>>, min_items = 1, max_items = 1, example = json!([[[8.5417, 47.3769], [8.5430, 47.3769], [8.5430, 47.3778], [8.5417, 47.3769]]]))]
    pub coordinates: Vec<Vec<Vec<f64>>>,
}

/// A probability estimated from draws, with its standard error.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, ToSchema)]
pub struct ProbabilityOutput {
    /// The share of the draws, [0, 1].
    #[schema(example = 0.93)]
    pub probability: f64,
    /// Its standard error (binomial, `sqrt(p (1 - p) / draws)`).
    #[schema(example = 0.0026)]
    pub standard_error: f64,
}

/// How far the zone's edge is from the nominal impacts, along and across the aircraft's ground
/// track (north when the aircraft has no ground speed): for a stick, the least over its bundles.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, ToSchema)]
pub struct EdgeDistancesOutput {
    /// Ahead, along the track, m.
    #[schema(example = 120.0)]
    pub ahead_m: f64,
    /// Behind, against the track, m.
    #[schema(example = 80.0)]
    pub behind_m: f64,
    /// To the left of the track, m.
    #[schema(example = 40.0)]
    pub left_m: f64,
    /// To the right of the track, m.
    #[schema(example = 45.0)]
    pub right_m: f64,
}

/// The drop zone as read, and the probability that the cargo (each bundle of a stick, and all of
/// them) lands inside it.
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
pub struct DropZoneOutput {
    /// Its distinct vertices, counter-clockwise (seen from above), the ring not closed.
    pub vertices: Vec<PointOutput>,
    /// Its area, m^2.
    #[schema(example = 20000.0)]
    pub area_m2: f64,
    /// Whether the nominal impact (exact inputs) of every bundle is inside or on the edge.
    #[schema(example = true)]
    pub nominal_inside: bool,
    /// The probability that the cargo lands inside (or on the edge), one per bundle in exit
    /// order: a single cargo is one. Absent without an uncertainty (the release point's).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub probability_inside: Vec<ProbabilityOutput>,
    /// The probability that every bundle of a pass lands inside (at most the least of
    /// `probability_inside`: the same draws). Absent without an uncertainty.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub probability_all_inside: Option<ProbabilityOutput>,
    /// The draws (passes) the probabilities were counted over: the Monte Carlo samples, or
    /// 100,000 draws (seeded) of the linearized joint distribution of the bundles' impacts (the
    /// errors common to a pass shared; with a forecast ensemble, a mixture over its members).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = 100000)]
    pub draws: Option<usize>,
    /// The distances from the nominal impacts to the edge; absent when one lies outside.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub edge_distances: Option<EdgeDistancesOutput>,
}

/// The acceptability region: the green-light points, at the planned heading and speed, from which
/// every bundle lands inside the drop zone with at least `probability`. Candidates lie on a square
/// grid over the zone's extent (each moves the nominal pattern's centre to a grid point), their
/// probabilities counted over one set of draws of the linearized joint distribution (on the
/// plane the impacts move rigidly with the release).
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
pub struct AcceptabilityRegionOutput {
    /// The probability asked for (the request's `probability`).
    #[schema(example = 0.9)]
    pub probability: f64,
    /// Between neighbouring candidates, m: the request's `region_spacing_m`, widened when the
    /// zone would need more than 250 candidates a side.
    #[schema(example = 2.0)]
    pub spacing_m: f64,
    /// Candidates west to east.
    #[schema(example = 120)]
    pub columns: usize,
    /// Candidates south to north.
    #[schema(example = 60)]
    pub rows: usize,
    /// Draws of the bundles' impacts each candidate is counted over.
    #[schema(example = 10000)]
    pub draws: usize,
    /// The region's parts (none: no candidate reaches the probability), each the union of the
    /// squares of the spacing around its candidates.
    pub parts: Vec<RegionPartOutput>,
    /// The region's area, m^2.
    #[schema(example = 5400.0)]
    pub area_m2: f64,
    /// The best probability any candidate reaches.
    #[schema(example = 0.97)]
    pub best_probability: f64,
    /// The green light with that probability nearest to the planned one.
    pub best_release_point: PointOutput,
    /// Along the run-in through the release point: the earliest and the latest green light
    /// reaching the probability, exactly (not on the grid; absent: none does, or hovering).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub window: Option<WindowOutput>,
    /// How far the region reaches to either side of the run-in line (absent: no region, or
    /// hovering).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub across_track: Option<AcrossTrackOutput>,
}

/// One part of an acceptability region: rings of green-light points, none closed (the last
/// vertex does not repeat the first).
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
pub struct RegionPartOutput {
    /// The outer ring, counter-clockwise.
    pub outer: Vec<PointOutput>,
    /// Its holes, clockwise.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub holes: Vec<Vec<PointOutput>>,
}

/// A region's reach across the track: the farthest candidate to each side of the run-in line, m
/// (negative when the whole region lies on the other side).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, ToSchema)]
pub struct AcrossTrackOutput {
    /// To the left of the track.
    #[schema(example = 30.0)]
    pub left_m: f64,
    /// To the right.
    #[schema(example = 28.0)]
    pub right_m: f64,
}
