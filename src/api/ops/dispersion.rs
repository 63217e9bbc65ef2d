//! How big the landing area is when the inputs are uncertain.

use super::extras::{alternatives, alternatives_cost, fall};
use super::{Operation, Settings};
use crate::api::check::dispersion::{CheckedDispersion, DEFAULT_SAMPLES};
use crate::api::error::Problem;
use crate::api::jobs::{Cost, Halt};
use crate::api::view;
use crate::api::wire::DispersionResponse;
use crate::api::wire::{DispersionMethodName, DispersionRequest};
use crate::ballistics::{Input, Model, Work, linearized, monte_carlo};
use crate::ballistics::{LINEARIZED_DRAW_EVALUATIONS, LINEARIZED_DRAWS, MAX_SAMPLES, evaluations_per_test};
use crate::ballistics::{linearization_solves, linearized_solves};

/// A dispersion request checked and its nominal fall probed, with what the rest will cost.
pub struct Prepared {
    request: CheckedDispersion,
    ridge_clearance_m: Option<f64>,
    cost: Cost,
}

impl Operation for Prepared {
    type Request = DispersionRequest;
    type Answer = DispersionResponse;

    /// The samples of a Monte Carlo run (none when out of range: it is refused at once), the
    /// solves of a linearization.
    fn falls(request: &DispersionRequest) -> u64 {
        match request.method.unwrap_or_default() {
            DispersionMethodName::MonteCarlo => match request.samples.unwrap_or(DEFAULT_SAMPLES) {
                samples if samples <= MAX_SAMPLES as u64 => samples,
                _ => 0,
            },
            DispersionMethodName::Linearized => 1 + linearization_solves(Input::all(0).count(), 0),
        }
    }

    /// Checks `request` and solves its nominal fall, whose evaluations every sample or
    /// sensitivity is expected to take.
    fn prepare(request: &DispersionRequest, settings: &Settings, work: &Work) -> Result<Self, Halt> {
        let request = CheckedDispersion::new(request, &settings.terrain).map_err(Problem::invalid)?;
        let scenario = &request.checked.scenario;
        let (nominal, ridge_clearance_m) = fall(&request.checked, Model::Numerical, work)?;
        let each = nominal.stats.evaluations as u64;
        let cost = alternatives_cost(scenario, each).solves("", 1, each, "falls");
        let cost = match &request.options {
            Some(options) => cost.solves("/samples", options.samples() as u64, each, "Monte Carlo samples").points(
                "/keep_points",
                options.keep_points().min(options.samples()) as u64,
                "kept impact points",
            ),
            None => {
                cost.solves("/uncertainty", linearized_solves(scenario), each, "solves of the linearized dispersion")
            }
        };
        // Each draw tested against the zone: a Monte Carlo run's samples, or the linearized
        // distribution's draws (which cost their drawing too).
        let cost = match (&request.zone, &request.options) {
            (Some(zone), Some(options)) => cost.solves(
                "/drop_zone",
                options.samples() as u64,
                evaluations_per_test(zone),
                "draws tested against the drop zone",
            ),
            (Some(zone), None) => cost.solves(
                "/drop_zone",
                LINEARIZED_DRAWS as u64,
                LINEARIZED_DRAW_EVALUATIONS + evaluations_per_test(zone),
                "draws tested against the drop zone",
            ),
            (None, _) => cost,
        };
        Ok(Self { request, ridge_clearance_m, cost })
    }

    fn cost(&self) -> &Cost {
        &self.cost
    }

    /// The dispersion and the nominal impact.
    fn answer(self, work: &Work) -> Result<DispersionResponse, Halt> {
        let CheckedDispersion { checked, uncertainty, target, options, zone } = self.request;
        let scenario = &checked.scenario;
        let mut dispersion = match options {
            Some(options) => monte_carlo(scenario, &uncertainty, &options, target, zone.as_ref(), work)?,
            None => linearized(scenario, &uncertainty, target, zone.as_ref(), work)?,
        };
        let drop_zone = zone.as_ref().zip(dispersion.inside.as_ref()).map(|(zone, inside)| {
            let nominal = dispersion.nominal.at.position.xy();
            view::zone::drop_zone(&checked.placement, zone, inside, nominal, scenario.velocity().xy())
        });
        if let Some(zone) = &zone
            && !zone.contains(dispersion.target)
        {
            let aimed = if target.is_some() { "the target" } else { "the nominal impact" };
            dispersion.notes.push(format!("{aimed} lies outside the drop zone"));
        }
        let alternatives = alternatives(&checked.scenario, Model::Numerical, work)?;
        let mut nominal =
            view::impact::impact(&dispersion.nominal, &checked.scenario, &checked.placement, &alternatives);
        nominal.terrain = view::terrain::fall(&checked, &dispersion.nominal, self.ridge_clearance_m);
        Ok(DispersionResponse {
            nominal,
            dispersion: checked.placement.dispersion(&dispersion, &checked.scenario),
            drop_zone,
        })
    }
}
