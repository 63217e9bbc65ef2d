//! The impact answer: where, when and how hard, each parachute stage, the falls beside it.

use nalgebra::Vector2;

use super::notes::{notes, stage_notes};
use super::values::{ballistic_wind, displacement, velocity};
use crate::api::geodesy::Placement;
use crate::api::wire::{
    AirOutput, AirStateOutput, CanopyUsed, EnsembleImpactOutput, FailureOutput, FigureSource, ImpactResponse,
    SolverOutput, StageOutput,
};
use crate::ballistics::constants::ZERO_CELSIUS_K;
use crate::ballistics::opening::OpeningLoad;
use crate::ballistics::parachute::Provenance;
use crate::ballistics::{Impact, STANDARD_GRAVITY, Scenario};

/// The falls an answer reports beside its own: with each parachute stage left out in turn, and
/// in each forecast ensemble member's wind.
pub struct Alternatives {
    /// One impact per parachute stage, that stage left out (empty without parachutes).
    pub failures: Vec<Impact>,
    /// One impact per ensemble member (empty without an ensemble).
    pub members: Vec<Impact>,
}

/// Each ensemble member's impact (`members`) with its offset from `reference` (east, north).
pub(super) fn ensemble_impacts(
    members: &[Impact],
    scenario: &Scenario,
    placement: &Placement,
    reference: Vector2<f64>,
) -> Vec<EnsembleImpactOutput> {
    let weights = scenario.environment().wind().as_ensemble().map_or(&[][..], |ensemble| ensemble.weights());
    members
        .iter()
        .zip(weights)
        .enumerate()
        .map(|(member, (impact, weight))| EnsembleImpactOutput {
            member,
            weight: *weight,
            impact: placement.position(impact.at.position),
            time_of_fall_s: impact.time_of_fall_s(),
            offset_m: (impact.at.position.xy() - reference).norm(),
            ballistic_wind: ballistic_wind(impact),
        })
        .collect()
}

/// The air of `scenario` at release and at the ground (at `ground_up_m`: the impact's height).
pub(super) fn air(scenario: &Scenario, ground_up_m: f64) -> AirOutput {
    let state = |up_m: f64| {
        let air = scenario.environment().atmosphere().state(up_m);
        AirStateOutput {
            up_m,
            density_kg_m3: air.density_kg_m3,
            temperature_c: air.temperature_k.map(|k| k - ZERO_CELSIUS_K),
            pressure_hpa: air.pressure_pa.map(|pa| pa / 100.0),
        }
    };
    AirOutput { release: state(scenario.height_m()), ground: state(ground_up_m) }
}

/// What each parachute stage of `scenario` did in `impact`, with where the cargo lands if it
/// fails (`failures`, one impact per stage, from [`alternatives`](crate::api::ops::extras::alternatives)).
pub fn stages(impact: &Impact, scenario: &Scenario, placement: &Placement, failures: &[Impact]) -> Vec<StageOutput> {
    let release_up = scenario.height_m();
    let mass_kg = scenario.cargo().mass_kg();
    let weight = mass_kg * STANDARD_GRAVITY;
    scenario
        .cargo()
        .stages()
        .iter()
        .zip(&impact.stages)
        .zip(failures)
        .map(|((stage, outcome), failure)| {
            let opening = outcome.opening.as_ref();
            let inflation = opening.and_then(|o| o.inflation.as_ref());
            let full_open = inflation.and_then(|i| i.full_open);
            let load = inflation
                .map(|i| OpeningLoad::of(stage, mass_kg, i.density_kg_m3, i.airspeed_mps, i.peak_drag_force_n));
            StageOutput {
                name: stage.name().to_owned(),
                canopy: stage.provenance().map(canopy_used),
                drag_area_m2: stage.drag_area_m2(),
                deployed: opening.is_some(),
                deploy_time_s: opening.map(|o| o.deploy.t),
                deploy_position: opening.map(|o| placement.position(o.deploy.position)),
                deploy_speed_mps: opening.map(|o| o.deploy_airspeed_mps),
                inflation_start_time_s: inflation.map(|i| i.start.t),
                full_open_time_s: full_open.map(|s| s.t),
                full_open_position: full_open.map(|s| placement.position(s.position)),
                height_lost_m: full_open.map(|s| release_up - s.position.z),
                peak_drag_force_n: inflation.map(|i| i.peak_drag_force_n),
                peak_deceleration_g: inflation.map(|i| i.peak_drag_force_n / weight),
                ballistic_parameter: load.map(|l| l.ballistic_parameter).filter(|a| a.is_finite()),
                force_reduction_factor: load.map(|l| l.force_reduction_factor),
                simulated_force_reduction_factor: load.and_then(|l| l.simulated_force_reduction_factor),
                opening_force_estimate_n: load.map(|l| l.estimate_n),
                if_fails: FailureOutput {
                    impact: placement.position(failure.at.position),
                    time_of_fall_s: failure.time_of_fall_s(),
                    impact_velocity: velocity(failure.at.velocity),
                    impact_energy_j: failure.energy_j(),
                },
            }
        })
        .collect()
}

/// The catalogue entry a stage took figures from, and their sources.
fn canopy_used(provenance: &Provenance) -> CanopyUsed {
    let sources = provenance
        .figures
        .iter()
        .map(|(field, as_published, source)| {
            (field.clone(), FigureSource { as_published: as_published.clone(), source: source.clone() })
        })
        .collect();
    CanopyUsed { id: provenance.id.clone(), name: provenance.name.clone(), sources }
}

/// The impact response of `impact`, released as in `scenario`, with its parachute stages and the
/// [`Alternatives`] falls.
pub fn impact(
    impact: &Impact,
    scenario: &Scenario,
    placement: &Placement,
    alternatives: &Alternatives,
) -> ImpactResponse {
    let offset = impact.at.position - scenario.position();
    let v = impact.at.velocity;
    ImpactResponse {
        model: impact.model.into(),
        time_of_fall_s: impact.time_of_fall_s(),
        impact: placement.position(impact.at.position),
        impact_velocity: velocity(v),
        impact_energy_j: impact.energy_j(),
        impact_angle_deg: (-v.z).atan2(v.xy().norm()).to_degrees(),
        ground_distance_m: offset.xy().norm(),
        total_distance_m: offset.norm(),
        drift_m: impact.drift.norm(),
        drift: displacement(impact.drift),
        forward_throw_m: impact.forward_throw.norm(),
        forward_throw: displacement(impact.forward_throw),
        ballistic_wind: ballistic_wind(impact),
        air: air(scenario, impact.at.position.z),
        release_true_airspeed_mps: (scenario.velocity().xy() - scenario.release_wind()).norm(),
        ensemble_impacts: ensemble_impacts(&alternatives.members, scenario, placement, impact.at.position.xy()),
        solver: SolverOutput {
            steps: impact.stats.steps as usize,
            rejected_steps: impact.stats.rejected as usize,
            evaluations: impact.stats.evaluations as usize,
        },
        frame: placement.frame_output(),
        dispersion: None,
        terrain: None,
        stages: stages(impact, scenario, placement, &alternatives.failures),
        notes: notes(scenario, impact.model).into_iter().chain(stage_notes(impact, scenario)).collect(),
    }
}
