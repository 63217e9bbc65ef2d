//! How long the cargo falls, under every model, with the seed paper's analysis.

use super::extras::{extra_cost, fall, linearized_dispersion};
use super::{Operation, Settings};
use crate::api::check::scenario::CheckedScenario;
use crate::api::error::Problem;
use crate::api::jobs::{Cost, Halt};
use crate::api::view;
use crate::api::wire::ScenarioFields;
use crate::api::wire::ScenarioRequest;
use crate::api::wire::{ModelTime, TimeToTargetResponse};
use crate::ballistics::{Impact, Model, SolveError, Work, paper_analysis};

/// A time-to-target request checked and its numerical fall solved, with what the rest will cost.
pub struct Prepared {
    checked: CheckedScenario,
    numerical: Impact,
    cost: Cost,
}

impl Operation for Prepared {
    type Request = ScenarioRequest;
    type Answer = TimeToTargetResponse;

    /// Checks `request` and solves its numerical fall (the reference every model is compared with).
    fn prepare(request: &ScenarioRequest, settings: &Settings, work: &Work) -> Result<Self, Halt> {
        let fields = ScenarioFields::from(request).on(&settings.terrain);
        let checked = CheckedScenario::try_from(fields).map_err(Problem::invalid)?;
        let numerical = work.simulate(&checked.scenario, Model::Numerical)?;
        let cost =
            extra_cost(&checked, &numerical, work)?.solves("", 1, u64::from(numerical.stats.evaluations), "falls");
        Ok(Self { checked, numerical, cost })
    }

    fn cost(&self) -> &Cost {
        &self.cost
    }

    /// The answer: every model's time, the paper's analysis and the dispersion when asked for.
    fn answer(self, work: &Work) -> Result<TimeToTargetResponse, Halt> {
        let Self { checked, numerical, .. } = self;
        let scenario = &checked.scenario;
        let (requested, ridge_clearance_m) = if checked.model == Model::Numerical && checked.terrain.is_none() {
            (numerical.clone(), None)
        } else {
            fall(&checked, checked.model, work)?
        };
        let analysis = paper_analysis(scenario, requested.time_of_fall_s());
        // A model that cannot describe this drop (the closed form and a climb, the vacuum and a
        // parachute) is listed with its reason.
        let unless_unsupported = |model: Model| match work.simulate(scenario, model) {
            Ok(impact) => Ok(Ok(impact)),
            Err(SolveError::Unsupported(reason)) => Ok(Err(reason)),
            Err(error) => Err(Halt::from(error)),
        };
        let analytic = unless_unsupported(Model::Analytic)?;
        let vacuum = unless_unsupported(Model::Vacuum)?;
        let time = |model: Model, result: Result<f64, String>| match result {
            Ok(t) => ModelTime {
                model: model.into(),
                time_of_fall_s: Some(t),
                dimensionless_time: Some(t / analysis.t0_s),
                unavailable: None,
            },
            Err(reason) => ModelTime {
                model: model.into(),
                time_of_fall_s: None,
                dimensionless_time: None,
                unavailable: Some(reason),
            },
        };
        // Under parachutes, the paper's figures are those of the last stage's full drag area.
        let cargo = scenario.cargo();
        let drag = cargo.final_drag_per_mass(scenario.release_density_kg_m3());
        let mut notes = view::notes::notes(scenario, checked.model);
        if let Some(last) = cargo.stages().last() {
            notes.push(format!(
                "t0_s, b0, gr and terminal_speed_mps are those of the last stage's full drag area (\"{}\", {} m^2); the \
                 time of fall is the staged one",
                last.name(),
                last.drag_area_m2()
            ));
        }
        Ok(TimeToTargetResponse {
            model: checked.model.into(),
            time_of_fall_s: requested.time_of_fall_s(),
            t0_s: analysis.t0_s,
            b0: analysis.b0,
            gr: analysis.gr,
            dimensionless_time: analysis.dimensionless_time,
            // Absent without drag, and when the drag is so small that the speed overflows.
            terminal_speed_mps: Some((scenario.environment().gravity_mps2() / drag).sqrt()).filter(|v| v.is_finite()),
            models: vec![
                time(Model::Numerical, Ok(numerical.time_of_fall_s())),
                time(Model::Analytic, analytic.as_ref().map(|a| a.time_of_fall_s()).map_err(Clone::clone)),
                time(Model::Vacuum, vacuum.as_ref().map(|v| v.time_of_fall_s()).map_err(Clone::clone)),
            ],
            analytic_relative_error: analytic
                .as_ref()
                .ok()
                .map(|a| (a.time_of_fall_s() - numerical.time_of_fall_s()) / numerical.time_of_fall_s()),
            analytic_impact_offset_m: analytic.as_ref().ok().map(|a| (a.at.position - numerical.at.position).norm()),
            dispersion: linearized_dispersion(&checked, work)?,
            terrain: view::terrain::fall(&checked, &requested, ridge_clearance_m),
            notes,
        })
    }
}
