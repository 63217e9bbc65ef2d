//! A drop zone and the probability of landing inside it, as an answer gives them.

use nalgebra::Vector2;

use crate::api::geodesy::Placement;
use crate::api::view::values;
use crate::api::wire::{AcceptabilityRegionOutput, AcrossTrackOutput, RegionPartOutput};
use crate::api::wire::{DropZoneOutput, EdgeDistancesOutput, ProbabilityOutput};
use crate::ballistics::region::Region;
use crate::ballistics::zone::{DropZone, EdgeDistances, Share};
use crate::ballistics::{StickInside, Window};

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

/// `region` at `level` as its green-light points, `release` being the planned one (east, north)
/// and `ground_velocity` the aircraft's (east, north); `window` the intervals of shifts along the
/// run-in reaching the level. With the notes it calls for: no candidate reaching the level, a
/// window in several parts, a spacing widened from `spacing_m`.
pub fn acceptability_region(
    placement: &Placement,
    region: &Region,
    level: f64,
    spacing_m: f64,
    release: Vector2<f64>,
    ground_velocity: Vector2<f64>,
    window: &[(f64, f64)],
) -> (AcceptabilityRegionOutput, Vec<String>) {
    let green_light = |candidate: Vector2<f64>| release + (candidate - region.center);
    let ring = |ring: &[Vector2<f64>]| ring.iter().map(|&c| placement.point(green_light(c))).collect();
    let parts: Vec<RegionPartOutput> = region
        .polygons(level)
        .iter()
        .map(|polygon| RegionPartOutput {
            outer: ring(&polygon.outer),
            holes: polygon.holes.iter().map(|hole| ring(hole)).collect(),
        })
        .collect();
    let spacing = region.grid.spacing_m;
    let reached: Vec<Vector2<f64>> =
        region.reaching(level).map(|(column, row)| region.grid.at(column, row) - region.center).collect();
    let (best, best_at) = region.best();
    let speed = ground_velocity.norm();
    let across = (speed > 0.0 && !reached.is_empty()).then(|| {
        let left = Vector2::new(-ground_velocity.y, ground_velocity.x) / speed;
        let farthest =
            |side: Vector2<f64>| reached.iter().map(|shift| shift.dot(&side)).fold(f64::NEG_INFINITY, f64::max);
        AcrossTrackOutput { left_m: farthest(left), right_m: farthest(-left) }
    });
    let window_output = match (window.first(), window.last()) {
        (Some(&(start_m, _)), Some(&(_, end_m))) if speed > 0.0 => {
            Some(values::window(&Window { start_m, end_m, start_s: Some(start_m / speed), end_s: Some(end_m / speed) }))
        }
        _ => None,
    };
    let mut notes = Vec::new();
    if reached.is_empty() {
        notes.push(format!(
            "no green light gives every bundle a probability of {level} of landing inside the drop zone: the \
             best, {best:.3}, is {:.0} m from the release point",
            (best_at - region.center).norm()
        ));
    }
    if window.len() > 1 && speed > 0.0 {
        notes.push(format!(
            "the release window along the run-in has {} separate parts: its start and end are the first's \
             start and the last's end",
            window.len()
        ));
    }
    if spacing > spacing_m {
        notes.push(format!(
            "the acceptability region's candidates are {spacing:.2} m apart, not {spacing_m} m: {} x {} of them \
             cover the zone",
            region.grid.columns, region.grid.rows
        ));
    }
    let output = AcceptabilityRegionOutput {
        probability: level,
        spacing_m: spacing,
        columns: region.grid.columns,
        rows: region.grid.rows,
        draws: region.draws,
        parts,
        area_m2: reached.len() as f64 * spacing * spacing,
        best_probability: best,
        best_release_point: placement.point(green_light(best_at)),
        window: window_output,
        across_track: across,
    };
    (output, notes)
}
