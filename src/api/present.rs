//! Core results into response bodies, with the notes that say what a model assumed.

use nalgebra::{Vector2, Vector3};

use super::convert::Placement;
use super::problem::{FieldProblem, Problem};
use super::responses::{
    DisplacementOutput, FrameOutput, ImpactResponse, PositionOutput, ReleasePointResponse, SampleOutput, SolverOutput,
    VelocityOutput, WindOutput,
};
use crate::ballistics::integrator::IntegrationError;
use crate::ballistics::{Impact, Model, PlanRequest, ReleasePlan, Sample, Scenario, SolveError, wind};

impl From<SolveError> for Problem {
    fn from(error: SolveError) -> Self {
        let detail = error.to_string();
        match error {
            SolveError::Unsupported(_) => Problem::invalid(vec![FieldProblem::new("/model", detail)]),
            SolveError::TooManySamples { .. } => Problem::invalid(vec![FieldProblem::new("/sampling", detail)]),
            SolveError::Integration(
                IntegrationError::StepLimit { .. } | IntegrationError::StepSizeUnderflow { .. },
            ) => Problem::invalid(vec![FieldProblem::new("", detail)]),
            SolveError::Integration(IntegrationError::NonFinite { .. }) | SolveError::NotFinite(_) => {
                Problem::internal(&detail)
            }
        }
    }
}

impl Placement {
    /// A local position in both forms.
    pub fn position(&self, p: Vector3<f64>) -> PositionOutput {
        let geodetic = self.frame.map(|frame| frame.to_geodetic(p.x, p.y));
        PositionOutput {
            east_m: p.x,
            north_m: p.y,
            up_m: p.z,
            altitude_msl_m: self.ground_elevation_m + p.z,
            lat_deg: geodetic.map(|g| g.lat_deg),
            lon_deg: geodetic.map(|g| g.lon_deg),
        }
    }

    /// The frame's geodetic origin, when it has one.
    pub fn frame_output(&self) -> Option<FrameOutput> {
        self.frame.map(|frame| FrameOutput {
            lat_deg: frame.origin().lat_deg,
            lon_deg: frame.origin().lon_deg,
            ground_elevation_m: self.ground_elevation_m,
        })
    }

    /// One trajectory sample.
    pub fn sample(&self, s: &Sample) -> SampleOutput {
        let position = self.position(s.position);
        SampleOutput {
            t_s: s.t,
            east_m: s.position.x,
            north_m: s.position.y,
            up_m: s.position.z,
            altitude_msl_m: position.altitude_msl_m,
            east_mps: s.velocity.x,
            north_mps: s.velocity.y,
            up_mps: s.velocity.z,
            speed_mps: s.velocity.norm(),
            lat_deg: position.lat_deg,
            lon_deg: position.lon_deg,
        }
    }
}

/// A velocity output.
pub fn velocity(v: Vector3<f64>) -> VelocityOutput {
    VelocityOutput { east_mps: v.x, north_mps: v.y, up_mps: v.z, speed_mps: v.norm() }
}

fn displacement(d: Vector2<f64>) -> DisplacementOutput {
    DisplacementOutput { east_m: d.x, north_m: d.y }
}

/// A wind output.
pub fn wind_output(w: Vector2<f64>) -> WindOutput {
    WindOutput { east_mps: w.x, north_mps: w.y, speed_mps: w.norm(), from_deg: wind::from_direction_deg(w) }
}

/// What `model` assumed for `scenario`, in words.
pub fn notes(scenario: &Scenario, model: Model) -> Vec<String> {
    let environment = scenario.environment();
    let mut notes = Vec::new();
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
    notes
}

/// The impact response of `impact`, released as in `scenario`.
pub fn impact(impact: &Impact, scenario: &Scenario, placement: &Placement) -> ImpactResponse {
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
        solver: SolverOutput {
            steps: impact.stats.steps,
            rejected_steps: impact.stats.rejected,
            evaluations: impact.stats.evaluations,
        },
        frame: placement.frame_output(),
        notes: notes(scenario, impact.model),
    }
}

/// The release-point response of `plan` for `request`.
pub fn release_point(
    plan: &ReleasePlan,
    request: &PlanRequest,
    placement: &Placement,
) -> Result<ReleasePointResponse, Problem> {
    let run_in = plan.run_in;
    let response = ReleasePointResponse {
        model: plan.impact.model.into(),
        release_point: placement.position(plan.release_point),
        track_deg: plan.track_deg,
        ground_speed_mps: plan.ground_speed_mps,
        heading_deg: plan.heading_deg,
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
        target: placement.position(Vector3::new(request.target.x, request.target.y, 0.0)),
        current_position: request
            .current_position
            .map(|c| placement.position(Vector3::new(c.x, c.y, request.aircraft.up_m))),
        frame: placement.frame_output(),
        distance_to_release_m: run_in.map(|r| r.distance_to_release_m),
        time_to_release_s: run_in.and_then(|r| r.time_to_release_s),
        cross_track_error_m: run_in.map(|r| r.cross_track_error_m),
        time_to_impact_s: run_in.and_then(|r| r.time_to_impact_s),
        notes: notes(&plan.scenario, plan.impact.model),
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
