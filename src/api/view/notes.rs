//! What a model assumed and what the parachute stages did, in words.

use crate::ballistics::wind;
use crate::ballistics::{Atmosphere, Impact, Model, Scenario};

/// What `model` assumed for `scenario`, in words.
pub fn notes(scenario: &Scenario, model: Model) -> Vec<String> {
    let environment = scenario.environment();
    let mut notes = weather_notes(scenario);
    match model {
        Model::Numerical => {}
        Model::Analytic => {
            notes.push(
                "closed-form approximation: exact for a vertical drop from rest, increasingly off as the release speed \
                 through the air grows against the terminal speed; compare with the numerical model"
                    .to_owned(),
            );
            if !environment.wind().is_uniform() {
                let w = scenario.release_wind();
                notes.push(format!(
                    "wind held at its release-height value ({:.2} m/s from {:.0} deg) for the whole fall",
                    w.norm(),
                    wind::from_direction_deg(w)
                ));
            }
            if environment.atmosphere().varies_with_height() {
                notes.push(format!(
                    "air density held at its release-height value ({:.4} kg/m^3) for the whole fall",
                    scenario.release_density_kg_m3()
                ));
            }
        }
        Model::Vacuum => notes.push("no air: drag and wind play no part".to_owned()),
    }
    if scenario.ground().surface().is_some() {
        notes.push(
            "ground: the terrain of the elevation models; up_m, wind layers, shear laws (calm at and below the \
             reference plane, so a valley below it is calm) and deploy_at_up_m stay relative to the reference plane at \
             the terrain under the frame's origin; deploy_at_height_above_terrain_m reads the terrain under the cargo"
                .to_owned(),
        );
        if model == Model::Analytic {
            notes.push(
                "the closed form assumes level ground: over terrain it falls to the height of the numerical model's \
                 impact"
                    .to_owned(),
            );
        }
    }
    notes
}

/// Where the weather of `scenario` came from, when a planner should know: a fall leaving its
/// sounding's levels, an ensemble's mean wind.
fn weather_notes(scenario: &Scenario) -> Vec<String> {
    let environment = scenario.environment();
    let mut notes = Vec::new();
    if let Atmosphere::Sounding(sounding) = environment.atmosphere() {
        let (lowest, highest) = sounding.span_msl_m();
        let ground = sounding.ground_elevation_m();
        let top = ground + scenario.apex_up_m();
        if ground < lowest || top > highest {
            notes.push(format!(
                "the fall ({ground:.0} to {top:.0} m above mean sea level) leaves the sounding's levels ({lowest:.0} to \
                 {highest:.0} m): beyond them the air follows the standard lapse rate from the end level's temperature, \
                 with its dewpoint depression and wind held"
            ));
        }
    }
    if let Some(ensemble) = environment.wind().as_ensemble() {
        notes.push(format!(
            "the wind is the weighted mean profile of the {} forecast ensemble members; ensemble_impacts lists each \
             member's impact",
            ensemble.members().len()
        ));
    }
    notes
}

/// What the parachute stages of `scenario` did that a planner should know, in words.
pub(super) fn stage_notes(impact: &Impact, scenario: &Scenario) -> Vec<String> {
    let mut notes = Vec::new();
    for (stage, outcome) in scenario.cargo().stages().iter().zip(&impact.stages) {
        let name = stage.name();
        if let Some(provenance) = stage.provenance() {
            notes.extend(provenance.notes.iter().map(|note| format!("stage \"{name}\": {note}")));
        }
        match outcome.opening.as_ref().map(|o| (o, o.inflation.as_ref().and_then(|i| i.full_open.as_ref()))) {
            None => notes.push(format!(
                "stage \"{name}\" did not deploy: its trigger, or the stage before it opening fully, came after the \
                 impact at {:.2} s",
                impact.time_of_fall_s()
            )),
            Some((opening, None)) => notes.push(format!(
                "stage \"{name}\" deployed at {:.2} s but was not fully open at the impact",
                opening.deploy.t
            )),
            Some((_, Some(_))) => {}
        }
    }
    if impact.model == Model::Analytic && !impact.stages.is_empty() {
        notes
            .push("the analytic model opens each stage in full at the end of its line stretch (no filling)".to_owned());
    }
    notes
}
