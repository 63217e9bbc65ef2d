//! A drop zone and the probability of landing inside it, as an answer gives them.

use nalgebra::Vector2;

use crate::api::geodesy::Placement;
use crate::api::wire::{DropZoneOutput, EdgeDistancesOutput, ProbabilityOutput};
use crate::ballistics::Inside;
use crate::ballistics::zone::{DropZone, Share};

/// `zone` in both forms, the share `inside` it, and the edge's distances from the `nominal`
/// impact along and across the aircraft's ground `track`.
pub fn drop_zone(
    placement: &Placement,
    zone: &DropZone,
    inside: &Inside,
    nominal: Vector2<f64>,
    track: Vector2<f64>,
) -> DropZoneOutput {
    let probability = probability(&inside.share);
    DropZoneOutput {
        vertices: zone.vertices().iter().map(|&p| placement.point(p)).collect(),
        area_m2: zone.area_m2(),
        nominal_inside: zone.contains(nominal),
        probability_inside: vec![probability],
        probability_all_inside: probability,
        draws: inside.draws,
        edge_distances: zone.edge_distances(nominal, track).map(|d| EdgeDistancesOutput {
            ahead_m: d.ahead_m,
            behind_m: d.behind_m,
            left_m: d.left_m,
            right_m: d.right_m,
        }),
    }
}

fn probability(share: &Share) -> ProbabilityOutput {
    ProbabilityOutput { probability: share.fraction, standard_error: share.standard_error }
}
