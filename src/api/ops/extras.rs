//! What a scenario operation solves beside its own fall, and what that costs: each parachute
//! stage's failure case, each ensemble member's fall, and the linearized dispersion of an
//! uncertainty.

use crate::api::check::fields;
use crate::api::check::scenario::CheckedScenario;
use crate::api::error::{FieldProblem, Problem};
use crate::api::jobs::{Cost, Halt};
use crate::api::view::impact::Alternatives;
use crate::api::wire::DispersionOutput;
use crate::ballistics::linearized_solves;
use crate::ballistics::{Impact, Model, Scenario, Work, linearized, with_member};

/// Where `checked` lands under `model`, and over terrain how close it passed a ridge (a fall on
/// the plane is solved as without terrain).
pub fn fall(checked: &CheckedScenario, model: Model, work: &Work) -> Result<(Impact, Option<f64>), Halt> {
    if checked.terrain.is_some() {
        Ok(work.ridge_clearance(&checked.scenario, model)?)
    } else {
        Ok((work.simulate(&checked.scenario, model)?, None))
    }
}

/// The linearized landing dispersion of a checked scenario around its nominal impact, when the
/// request gave an uncertainty.
pub fn linearized_dispersion(checked: &CheckedScenario, work: &Work) -> Result<Option<DispersionOutput>, Halt> {
    let Some(uncertainty) = &checked.uncertainty else {
        return Ok(None);
    };
    let dispersion = linearized(&checked.scenario, uncertainty, None, work)?;
    Ok(Some(checked.placement.dispersion(&dispersion, &checked.scenario)))
}

/// The evaluations of one numerical fall of `scenario`, from `impact` when that was numerical
/// (otherwise solved now): what each solve of a dispersion is expected to cost.
pub fn numerical_evaluations(scenario: &Scenario, impact: &Impact, work: &Work) -> Result<u64, Halt> {
    let impact = match impact.model {
        Model::Numerical => impact.stats.evaluations,
        _ => work.simulate(scenario, Model::Numerical)?.stats.evaluations,
    };
    Ok(u64::from(impact))
}

/// The cost of what a scenario request asks for beside its fall: the linearized dispersion of
/// its uncertainty, and the failure case of each parachute stage; `impact` is its fall under its
/// model.
pub fn extra_cost(checked: &CheckedScenario, impact: &Impact, work: &Work) -> Result<Cost, Halt> {
    let scenario = &checked.scenario;
    let cost = alternatives_cost(scenario, u64::from(impact.stats.evaluations));
    if checked.uncertainty.is_none() {
        return Ok(cost);
    }
    let each = numerical_evaluations(scenario, impact, work)?;
    Ok(cost.solves("/uncertainty", linearized_solves(scenario), each, "solves of the linearized dispersion"))
}

/// The cost of the [`Alternatives`] of `scenario`, falls of `each` evaluations.
pub fn alternatives_cost(scenario: &Scenario, each: u64) -> Cost {
    let stages = scenario.cargo().stages().len() as u64;
    let members = scenario.environment().wind().ensemble_size() as u64;
    Cost::new().solves("/cargo/parachutes", stages, each, "falls of the failure cases (if_fails)").solves(
        "/wind/ensemble",
        members,
        each,
        "falls of the ensemble members (ensemble_impacts)",
    )
}

/// The [`Alternatives`] of `scenario` under `model`.
pub fn alternatives(scenario: &Scenario, model: Model, work: &Work) -> Result<Alternatives, Halt> {
    let cargo = scenario.cargo();
    let failures = (0..cargo.stages().len())
        .map(|i| work.simulate(&scenario.with_cargo(cargo.without_stage(i)), model).map_err(Halt::from))
        .collect::<Result<_, _>>()?;
    let members = (0..scenario.environment().wind().ensemble_size())
        .map(|i| {
            let member = with_member(scenario, i).map_err(|errors| {
                let problems = errors.into_iter().map(|e| {
                    FieldProblem::new(format!("/wind/ensemble/{i}"), format!("{}: {}", fields::field(&e), e.message))
                });
                Problem::invalid(problems.collect())
            })?;
            work.simulate(&member, model).map_err(Halt::from)
        })
        .collect::<Result<_, _>>()?;
    Ok(Alternatives { failures, members })
}
