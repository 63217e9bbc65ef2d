//! How big the landing area is when the inputs are uncertain: for one cargo or a stick of
//! bundles, and how likely they are to land inside a drop zone.

use nalgebra::Vector2;

use super::extras::{alternatives, alternatives_cost, fall};
use super::{Operation, Settings};
use crate::api::check::dispersion::{CheckedDispersion, DEFAULT_SAMPLES};
use crate::api::error::Problem;
use crate::api::jobs::{Cost, Halt};
use crate::api::view;
use crate::api::wire::DispersionResponse;
use crate::api::wire::{DispersionMethodName, DispersionRequest};
use crate::ballistics::stick::{MAX_BUNDLES, Stick};
use crate::ballistics::{Input, Model, Scenario, Work, releases, stick_dispersion};
use crate::ballistics::{LINEARIZED_DRAW_EVALUATIONS, LINEARIZED_DRAWS, MAX_SAMPLES, evaluations_per_test};
use crate::ballistics::{linearization_solves, linearized_solves};

/// A dispersion request checked and its nominal falls probed, with what the rest will cost.
pub struct Prepared {
    request: CheckedDispersion,
    ridge_clearance_m: Option<f64>,
    cost: Cost,
}

impl Operation for Prepared {
    type Request = DispersionRequest;
    type Answer = DispersionResponse;

    /// The samples of a Monte Carlo run (none when out of range: it is refused at once), the
    /// solves of a linearization, for each bundle of a stick.
    fn falls(request: &DispersionRequest) -> u64 {
        let per_bundle = match request.method.unwrap_or_default() {
            DispersionMethodName::MonteCarlo => match request.samples.unwrap_or(DEFAULT_SAMPLES) {
                samples if samples <= MAX_SAMPLES as u64 => samples,
                _ => 0,
            },
            DispersionMethodName::Linearized => 1 + linearization_solves(Input::all(0).count(), 0),
        };
        let bundles = request.stick.as_ref().map_or(1, |stick| {
            stick.bundles.as_ref().map_or(stick.count.unwrap_or(1), |list| list.len() as u64).min(MAX_BUNDLES as u64)
        });
        per_bundle * bundles
    }

    /// Checks `request` and solves the nominal fall of each bundle, whose evaluations every
    /// sample or sensitivity of that bundle is expected to take.
    fn prepare(request: &DispersionRequest, settings: &Settings, work: &Work) -> Result<Self, Halt> {
        let request = CheckedDispersion::new(request, &settings.terrain).map_err(Problem::invalid)?;
        let scenario = &request.checked.scenario;
        let (nominal, ridge_clearance_m) = fall(&request.checked, Model::Numerical, work)?;
        let each = u64::from(nominal.stats.evaluations);
        let mut cost = alternatives_cost(scenario, each).solves("", 1, each, "falls");
        cost = method_cost(cost, &request, scenario, each, "");
        let bundles = match &request.stick {
            Some(stick) => {
                let later = releases(scenario, stick)?.split_off(1);
                for release in &later {
                    let each = u64::from(work.simulate(release, Model::Numerical)?.stats.evaluations);
                    cost = cost.solves("/stick", 1, each, "the later bundles' falls");
                    cost = method_cost(cost, &request, release, each, "/stick");
                }
                1 + later.len() as u64
            }
            None => 1,
        };
        // Each bundle of each draw tested against the zone: a Monte Carlo run's samples, or the
        // linearized distribution's draws (which cost their drawing too).
        if let Some(zone) = &request.zone {
            let (draws, drawing) = match &request.options {
                Some(options) => (options.samples() as u64, 0),
                None => (LINEARIZED_DRAWS as u64, LINEARIZED_DRAW_EVALUATIONS),
            };
            let each = bundles.saturating_mul(drawing + evaluations_per_test(zone));
            cost = cost.solves("/drop_zone", draws, each, "draws tested against the drop zone");
        }
        Ok(Self { request, ridge_clearance_m, cost })
    }

    fn cost(&self) -> &Cost {
        &self.cost
    }

    /// The dispersion and the nominal impact (of a stick, its first bundle's), each bundle's,
    /// and the probability of landing inside the zone.
    fn answer(self, work: &Work) -> Result<DispersionResponse, Halt> {
        let CheckedDispersion { checked, uncertainty, target, options, zone, stick } = self.request;
        let scenario = &checked.scenario;
        let dropped = stick.clone().unwrap_or_else(|| Stick::single(scenario.cargo().clone()));
        let result = stick_dispersion(scenario, &uncertainty, &dropped, options.as_ref(), target, zone.as_ref(), work)?;
        let nominals: Vec<Vector2<f64>> =
            result.bundles.iter().map(|bundle| bundle.dispersion.nominal.at.position.xy()).collect();
        let mut first = result.bundles[0].dispersion.clone();
        let drop_zone = zone.as_ref().map(|zone| {
            view::zone::drop_zone(&checked.placement, zone, result.inside.as_ref(), &nominals, scenario.velocity().xy())
        });
        if let Some(zone) = &zone {
            first.notes.extend(view::zone::outside_notes(zone, target, &nominals, stick.is_some()));
        }
        let alternatives = alternatives(scenario, Model::Numerical, work)?;
        let mut nominal = view::impact::impact(&first.nominal, scenario, &checked.placement, &alternatives);
        nominal.terrain = view::terrain::fall(&checked, &first.nominal, self.ridge_clearance_m);
        Ok(DispersionResponse {
            nominal,
            dispersion: checked.placement.dispersion(&first, scenario),
            stick: stick.map(|_| view::stick::dispersed(&checked.placement, &result)),
            drop_zone,
        })
    }
}

/// `cost` and what the method costs for one bundle released as `scenario`, its falls of `each`
/// evaluations: a Monte Carlo run's samples and kept points, or a linearization's solves; under
/// `prefix` (`/stick` for the later bundles).
fn method_cost(cost: Cost, request: &CheckedDispersion, scenario: &Scenario, each: u64, prefix: &str) -> Cost {
    let pointer = |field: &str| if prefix.is_empty() { field.to_owned() } else { prefix.to_owned() };
    match &request.options {
        Some(options) => cost
            .solves(pointer("/samples"), options.samples() as u64, each, "Monte Carlo samples")
            .points(pointer("/keep_points"), options.keep_points().min(options.samples()) as u64, "kept impact points"),
        None => cost.solves(
            pointer("/uncertainty"),
            linearized_solves(scenario),
            each,
            "solves of the linearized dispersion",
        ),
    }
}
