//! A drop zone and the probability of landing inside it, as an answer gives them.

use nalgebra::Vector2;

use crate::api::geodesy::Placement;
use crate::api::wire::{DropZoneOutput, EdgeDistancesOutput, ProbabilityOutput};
use crate::ballistics::StickInside;
use crate::ballistics::zone::{DropZone, EdgeDistances, Share};

/// `zone` in both forms, the shares `inside` it (when counted), and the edge's distances from the `nominals`
/// (each bundle's nominal impact) along and across the aircraft's ground `track`: the least
/// over the bundles, none when one lies outside.
pub fn drop_zone(
    placement: &Placement,
    zone: &DropZone,
    inside: Option<&StickInside>,
    nominals: &[Vector2<f64>],
    track: Vector2<f64>,
) -> DropZoneOutput {
    let edges: Option<Vec<EdgeDistances>> = nominals.iter().map(|&at| zone.edge_distances(at, track)).collect();
    let least =
        |pick: fn(&EdgeDistances) -> f64, all: &[EdgeDistances]| all.iter().map(pick).fold(f64::INFINITY, f64::min);
    DropZoneOutput {
        vertices: zone.vertices().iter().map(|&p| placement.point(p)).collect(),
        area_m2: zone.area_m2(),
        nominal_inside: nominals.iter().all(|&at| zone.contains(at)),
        probability_inside: inside.map_or_else(Vec::new, |inside| inside.each.iter().map(probability).collect()),
        probability_all_inside: inside.map(|inside| probability(&inside.all)),
        draws: inside.map(|inside| inside.draws),
        edge_distances: edges.filter(|all| !all.is_empty()).map(|all| EdgeDistancesOutput {
            ahead_m: least(|d| d.ahead_m, &all),
            behind_m: least(|d| d.behind_m, &all),
            left_m: least(|d| d.left_m, &all),
            right_m: least(|d| d.right_m, &all),
        }),
    }
}

/// The notes of a dispersion whose target (or, without one, a nominal impact) lies outside
/// `zone`: the `target` given, else each bundle's nominal impact (`stick`: named by bundle).
pub fn outside_notes(
    zone: &DropZone,
    target: Option<Vector2<f64>>,
    nominals: &[Vector2<f64>],
    stick: bool,
) -> Vec<String> {
    if let Some(target) = target {
        return if zone.contains(target) {
            Vec::new()
        } else {
            vec!["the target lies outside the drop zone".to_owned()]
        };
    }
    nominals
        .iter()
        .enumerate()
        .filter(|&(_, &at)| !zone.contains(at))
        .map(|(k, _)| {
            if stick {
                format!("the nominal impact of bundle {k} lies outside the drop zone")
            } else {
                "the nominal impact lies outside the drop zone".to_owned()
            }
        })
        .collect()
}

fn probability(share: &Share) -> ProbabilityOutput {
    ProbabilityOutput { probability: share.fraction, standard_error: share.standard_error }
}
