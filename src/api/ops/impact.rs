//! Where, when and how hard the cargo lands.

use super::extras::{alternatives, extra_cost, fall, linearized_dispersion};
use super::{Operation, Settings};
use crate::api::check::scenario::CheckedScenario;
use crate::api::error::Problem;
use crate::api::jobs::{Cost, Halt};
use crate::api::view;
use crate::api::wire::ImpactResponse;
use crate::api::wire::ScenarioFields;
use crate::api::wire::ScenarioRequest;
use crate::ballistics::{Impact, Work};

/// An impact request checked and its fall solved, with what the rest of it will cost.
pub struct Prepared {
    checked: CheckedScenario,
    impact: Impact,
    ridge_clearance_m: Option<f64>,
    cost: Cost,
}

impl Operation for Prepared {
    type Request = ScenarioRequest;
    type Answer = ImpactResponse;

    /// Checks `request` and solves its fall.
    fn prepare(request: &ScenarioRequest, settings: &Settings, work: &Work) -> Result<Self, Halt> {
        let fields = ScenarioFields::from(request).on(&settings.terrain);
        let checked = CheckedScenario::try_from(fields).map_err(Problem::invalid)?;
        let (impact, ridge_clearance_m) = fall(&checked, checked.model, work)?;
        let cost = extra_cost(&checked, &impact, work)?.solves("", 1, u64::from(impact.stats.evaluations), "falls");
        Ok(Self { checked, impact, ridge_clearance_m, cost })
    }

    fn cost(&self) -> &Cost {
        &self.cost
    }

    /// The answer, with the parachute stages' failure cases and the linearized dispersion when
    /// the request gave an uncertainty.
    fn answer(self, work: &Work) -> Result<ImpactResponse, Halt> {
        let scenario = &self.checked.scenario;
        let alternatives = alternatives(scenario, self.checked.model, work)?;
        let mut response = view::impact::impact(&self.impact, scenario, &self.checked.placement, &alternatives);
        response.dispersion = linearized_dispersion(&self.checked, work)?;
        response.terrain = view::terrain::fall(&self.checked, &self.impact, self.ridge_clearance_m);
        Ok(response)
    }
}
