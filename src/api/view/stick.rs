//! A stick's bundles and the pattern of their nominal impacts, as an answer gives them.

use crate::api::geodesy::Placement;
use crate::api::wire::{AimedOutput, BundleOutput, StickAimName, StickOutput};
use crate::ballistics::{Aim, Impact, Scenario, StickDispersion, StickPlan};

/// Each bundle of a stick's dispersion placed like every other position, with its dispersion,
/// and the pattern.
pub fn dispersed(placement: &Placement, stick: &StickDispersion) -> StickOutput {
    let bundles = stick
        .bundles
        .iter()
        .map(|bundle| {
            let mut output = bundle_output(placement, bundle.exit_s, &bundle.scenario, &bundle.dispersion.nominal);
            output.dispersion = Some(placement.dispersion(&bundle.dispersion, &bundle.scenario));
            output
        })
        .collect();
    pattern(bundles, None)
}

/// Each bundle of a stick's release plan, `exits` its exit times, with its dispersion when
/// `dispersed` (the plan's) is given, and the impact it aimed.
pub fn planned(
    placement: &Placement,
    plan: &StickPlan,
    exits: &[f64],
    aim: Aim,
    dispersed: Option<&StickDispersion>,
) -> StickOutput {
    let bundles = plan
        .releases
        .iter()
        .zip(&plan.impacts)
        .zip(exits)
        .enumerate()
        .map(|(k, ((release, impact), &exit_s))| {
            let mut output = bundle_output(placement, exit_s, release, impact);
            let bundle = dispersed.and_then(|dispersed| dispersed.bundles.get(k));
            output.dispersion = bundle.map(|bundle| placement.dispersion(&bundle.dispersion, &bundle.scenario));
            output
        })
        .collect();
    let aimed = AimedOutput {
        aim: match aim {
            Aim::Center => StickAimName::Center,
            Aim::First => StickAimName::First,
            Aim::Last => StickAimName::Last,
        },
        impact: placement.point_on(plan.aimed),
        miss_distance_m: plan.miss_m,
        rounds: plan.rounds,
    };
    pattern(bundles, Some(aimed))
}

fn bundle_output(placement: &Placement, exit_s: f64, release: &Scenario, impact: &Impact) -> BundleOutput {
    BundleOutput {
        exit_s,
        release: placement.position(release.position()),
        impact: placement.position(impact.at.position),
        time_of_fall_s: impact.at.t,
        dispersion: None,
    }
}

/// `bundles` and the pattern of their impacts: from the first to the last.
fn pattern(bundles: Vec<BundleOutput>, aimed: Option<AimedOutput>) -> StickOutput {
    let (east, north) = match (bundles.first(), bundles.last()) {
        (Some(first), Some(last)) => {
            (last.impact.east_m - first.impact.east_m, last.impact.north_m - first.impact.north_m)
        }
        _ => (0.0, 0.0),
    };
    let length = east.hypot(north);
    StickOutput {
        bundles,
        pattern_length_m: length,
        pattern_direction_deg: (length > 0.0).then(|| east.atan2(north).to_degrees().rem_euclid(360.0)),
        aimed,
    }
}
