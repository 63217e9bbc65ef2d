//! A stick's bundles and the pattern of their nominal impacts, as an answer gives them.

use crate::api::geodesy::Placement;
use crate::api::wire::{BundleOutput, StickOutput};
use crate::ballistics::StickDispersion;

/// Each bundle of `stick` placed like every other position, and its pattern.
pub fn stick(placement: &Placement, stick: &StickDispersion) -> StickOutput {
    let bundles: Vec<BundleOutput> = stick
        .bundles
        .iter()
        .map(|bundle| {
            let nominal = &bundle.dispersion.nominal;
            BundleOutput {
                exit_s: bundle.exit_s,
                release: placement.position(bundle.scenario.position()),
                impact: placement.position(nominal.at.position),
                time_of_fall_s: nominal.at.t,
                dispersion: placement.dispersion(&bundle.dispersion, &bundle.scenario),
            }
        })
        .collect();
    let at = |k: usize| stick.bundles[k].dispersion.nominal.at.position.xy();
    let span = at(stick.bundles.len() - 1) - at(0);
    let length = span.norm();
    StickOutput {
        bundles,
        pattern_length_m: length,
        pattern_direction_deg: (length > 0.0).then(|| span.x.atan2(span.y).to_degrees().rem_euclid(360.0)),
    }
}
