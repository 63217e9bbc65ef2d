//! The release-point answer.

use nalgebra::Vector3;

use super::impact::{Alternatives, air, ensemble_impacts, stages};
use super::notes::{notes, stage_notes};
use super::values::{ballistic_wind, bearing, velocity, wind_output};
use crate::api::error::Problem;
use crate::api::geodesy::Placement;
use crate::api::wire::ReleasePointResponse;
use crate::ballistics::{PlanRequest, ReleasePlan};

/// The release-point response of `plan` for `request`, with its parachute stages, the
/// [`Alternatives`] falls and, under parachutes, the figures of a computed air release point.
pub fn release_point(
    plan: &ReleasePlan,
    request: &PlanRequest,
    placement: &Placement,
    alternatives: &Alternatives,
) -> Result<ReleasePointResponse, Problem> {
    let run_in = plan.run_in;
    let last_open = plan.impact.stages.last().and_then(|outcome| {
        let inflation = outcome.opening.as_ref()?.inflation.as_ref()?;
        Some((inflation.full_open?, inflation.drift_at_full_open))
    });
    let response = ReleasePointResponse {
        model: plan.impact.model.into(),
        release_point: placement.position(plan.release_point),
        track_deg: bearing(plan.track_deg),
        ground_speed_mps: plan.ground_speed_mps,
        heading_deg: bearing(plan.heading_deg),
        airspeed_mps: plan.airspeed_mps,
        release_velocity: velocity(plan.velocity),
        wind_at_release: wind_output(plan.release_wind),
        time_of_fall_s: plan.impact.time_of_fall_s(),
        predicted_impact: placement.position(plan.impact.at.position),
        miss_distance_m: plan.miss_distance_m,
        impact_velocity: velocity(plan.impact.at.velocity),
        impact_energy_j: plan.impact.energy_j(),
        drift_m: plan.impact.drift.norm(),
        forward_throw_m: plan.impact.forward_throw.norm(),
        ballistic_wind: ballistic_wind(&plan.impact),
        air: air(&plan.scenario, plan.impact.at.position.z),
        ensemble_impacts: ensemble_impacts(&alternatives.members, &plan.scenario, placement, request.target),
        target: placement.position(Vector3::new(request.target.x, request.target.y, 0.0)),
        current_position: request
            .current_position
            .map(|c| placement.position(Vector3::new(c.x, c.y, request.aircraft.up_m))),
        frame: placement.frame_output(),
        distance_to_release_m: run_in.map(|r| r.distance_to_release_m),
        time_to_release_s: run_in.and_then(|r| r.time_to_release_s),
        cross_track_error_m: run_in.map(|r| r.cross_track_error_m),
        time_to_impact_s: run_in.and_then(|r| r.time_to_impact_s),
        dispersion: None,
        stick: None,
        drop_zone: None,
        acceptability_region: None,
        optimization: None,
        release_window: None,
        terrain: None,
        iterations: None,
        height_lost_m: last_open.map(|(open, _)| plan.release_point.z - open.position.z),
        forward_travel_m: last_open.map(|(open, drift)| ((open.position - plan.release_point).xy() - drift).norm()),
        time_under_canopy_s: last_open.map(|(open, _)| plan.impact.time_of_fall_s() - open.t),
        stages: stages(&plan.impact, &plan.scenario, placement, &alternatives.failures),
        notes: notes(&plan.scenario, plan.impact.model)
            .into_iter()
            .chain(stage_notes(&plan.impact, &plan.scenario))
            .collect(),
    };
    let numbers = [
        response.track_deg,
        response.heading_deg,
        response.airspeed_mps,
        response.miss_distance_m,
        response.distance_to_release_m.unwrap_or(0.0),
        response.time_to_release_s.unwrap_or(0.0),
        response.cross_track_error_m.unwrap_or(0.0),
    ];
    if numbers.iter().all(|v| v.is_finite()) {
        Ok(response)
    } else {
        Err(Problem::internal("the release plan holds a non-finite number"))
    }
}
