//! The full model, integrated: impact and dense-output trajectory.

use super::dynamics::{self, Dynamics, STATE_LEN, UP};
use super::impact::{Impact, Model, Sample, SolveError};
use super::integrator::{self, Crossing, DenseStep, Tolerances};
use crate::ballistics::model::scenario::Scenario;

/// Where `scenario` lands under the full model.
pub fn impact(scenario: &Scenario, tolerances: &Tolerances) -> Result<Impact, SolveError> {
    let crossing = integrate(scenario, tolerances, None)?;
    Ok(to_impact(scenario, &crossing))
}

/// The impact and the dense output of every step, to sample the path at any time.
pub fn impact_with_steps(
    scenario: &Scenario,
    tolerances: &Tolerances,
) -> Result<(Impact, Vec<DenseStep<STATE_LEN>>), SolveError> {
    let mut steps = Vec::with_capacity(64);
    let crossing = integrate(scenario, tolerances, Some(&mut |step: &DenseStep<STATE_LEN>| steps.push(*step)))?;
    Ok((to_impact(scenario, &crossing), steps))
}

fn integrate(
    scenario: &Scenario,
    tolerances: &Tolerances,
    observer: Option<&mut dyn FnMut(&DenseStep<STATE_LEN>)>,
) -> Result<Crossing<STATE_LEN>, SolveError> {
    let system = Dynamics::new(scenario);
    Ok(integrator::integrate_to_zero(&system, 0.0, system.initial_state(), UP, tolerances, observer)?)
}

fn to_impact(scenario: &Scenario, crossing: &Crossing<STATE_LEN>) -> Impact {
    let (position, velocity, drift) = dynamics::split(&crossing.state);
    let displacement = (position - scenario.position()).xy();
    Impact {
        model: Model::Numerical,
        at: Sample { t: crossing.t, position, velocity },
        drift,
        forward_throw: displacement - drift,
        mass_kg: scenario.cargo().mass_kg(),
        stats: crossing.stats,
    }
}

/// Samples of the path at increasing `times` (inside the flight) from the dense output.
pub fn sample(steps: &[DenseStep<STATE_LEN>], times: &[f64]) -> Vec<Sample> {
    let mut index = 0;
    times
        .iter()
        .map(|&t| {
            while index + 1 < steps.len() && steps[index].end() < t {
                index += 1;
            }
            let (position, velocity, _) = dynamics::split(&steps[index].state_at(t));
            Sample { t, position, velocity }
        })
        .collect()
}
