//! The cargo and its parachute stages: one drag form, one trigger and at most one filling per
//! stage, the height triggers below the release.

use super::canopy::{rated_drag_area_m2, resolve, unrated};
use super::fields::{FieldProblems, at, collect};

use crate::api::error::FieldProblem;
use crate::api::wire::{CargoInput, ParachuteInput};
use crate::ballistics::Cargo;
use crate::ballistics::parachute::{self, Filling, Stage, StageSpec, Trigger};

/// The cargo and its parachute stages.
pub fn cargo(input: &CargoInput) -> Result<Cargo, FieldProblems> {
    let (result, parachutes, mass_kg) = match input {
        CargoInput::Drag(c) => {
            (Cargo::new(c.mass_kg, c.drag_coefficient, c.reference_area_m2), c.parachutes.as_deref(), c.mass_kg)
        }
        CargoInput::Ballistic(c) => (
            Cargo::from_ballistic_coefficient(c.mass_kg, c.ballistic_coefficient_kg_m2),
            c.parachutes.as_deref(),
            c.mass_kg,
        ),
    };
    let mut problems = Vec::new();
    let cargo = collect(&mut problems, result.map_err(|errors| errors.into_iter().map(at("/cargo")).collect()));
    let stages = parachutes.map(|list| {
        if let Err(error) = parachute::check_count(list.len()) {
            problems.push(at("/cargo")(error));
        }
        let stages: Vec<Option<Stage>> =
            list.iter().enumerate().map(|(i, input)| collect(&mut problems, stage(i, input, mass_kg))).collect();
        stages
    });
    match (cargo, stages) {
        (Some(cargo), None) if problems.is_empty() => Ok(cargo),
        (Some(cargo), Some(stages)) if problems.is_empty() => {
            let stages = stages.into_iter().flatten().collect();
            cargo.with_stages(stages).map_err(|error| vec![at("/cargo")(error)])
        }
        _ => Err(problems),
    }
}

/// Parachute stage `index` of a cargo of `mass_kg`: one drag form, one trigger, at most one
/// filling; every problem found at once, pointed into `/cargo/parachutes/{index}`.
fn stage(index: usize, input: &ParachuteInput, mass_kg: f64) -> Result<Stage, FieldProblems> {
    let pointer = format!("/cargo/parachutes/{index}");
    let (input, provenance) = resolve(&pointer, input, mass_kg)?;
    let input = &input;
    let mut problems = Vec::new();
    if input.rate_of_descent_mps.is_none() {
        problems.extend(unrated(&pointer, input));
    }
    let forms = [input.drag_area_m2.is_some(), input.drag_coefficient.is_some(), input.rate_of_descent_mps.is_some()];
    let drag_area_m2 = match (forms.iter().filter(|&&given| given).count(), input) {
        (0, _) => Err(vec![FieldProblem::new(
            pointer.clone(),
            "needs its full drag area in one form: drag_area_m2, drag_coefficient with nominal_diameter_m, or \
             rate_of_descent_mps (or a canopy of the catalogue that has one)",
        )]),
        (1, ParachuteInput { drag_area_m2: Some(area), .. }) => Ok(*area),
        (1, ParachuteInput { drag_coefficient: Some(cd), nominal_diameter_m, .. }) => {
            let cd = parachute::check_canopy_drag_coefficient(*cd).map_err(|e| vec![at(&pointer)(e)]);
            let d0 = match nominal_diameter_m {
                Some(d0) => parachute::NOMINAL_DIAMETER_M.check(*d0).map_err(|e| vec![at(&pointer)(e)]),
                None => Err(vec![FieldProblem::new(
                    format!("{pointer}/drag_coefficient"),
                    "a drag coefficient needs the canopy's nominal_diameter_m",
                )]),
            };
            match (cd, d0) {
                (Ok(cd), Ok(d0)) => Ok(parachute::canopy_drag_area_m2(cd, d0)),
                (cd, d0) => Err([cd.err(), d0.err()].into_iter().flatten().flatten().collect()),
            }
        }
        (1, ParachuteInput { rate_of_descent_mps: Some(rate), .. }) => {
            rated_drag_area_m2(&pointer, input, *rate, mass_kg)
        }
        _ => Err(vec![FieldProblem::new(
            pointer.clone(),
            "gives its drag area in more than one form (drag_area_m2, drag_coefficient, rate_of_descent_mps): give one",
        )]),
    };
    let drag_area_m2 = collect(&mut problems, drag_area_m2);
    const TRIGGERS: &str = "deploy_after_s, deploy_at_up_m or deploy_at_height_above_terrain_m";
    let triggers = [
        input.deploy_after_s.map(Trigger::AfterRelease),
        input.deploy_at_up_m.map(Trigger::AtHeight),
        input.deploy_at_height_above_terrain_m.map(Trigger::AboveGround),
    ];
    let trigger = match triggers.into_iter().flatten().collect::<Vec<_>>()[..] {
        [one] => Some(one),
        [] => {
            problems.push(FieldProblem::new(pointer.clone(), format!("needs a trigger: {TRIGGERS}")));
            None
        }
        _ => {
            problems.push(FieldProblem::new(
                pointer.clone(),
                format!("gives more than one trigger of {TRIGGERS}: give one"),
            ));
            None
        }
    };
    let filling = match (input.inflation_time_s, input.fill_constant, input.nominal_diameter_m) {
        (Some(_), Some(_), _) => {
            problems.push(FieldProblem::new(
                pointer.clone(),
                "gives two fillings, inflation_time_s and fill_constant: give at most one",
            ));
            None
        }
        (Some(seconds), None, _) => Some(Filling::Time(seconds)),
        (None, Some(n), Some(nominal_diameter_m)) => Some(Filling::FillConstant { n, nominal_diameter_m }),
        (None, Some(_), None) => {
            problems.push(FieldProblem::new(
                format!("{pointer}/fill_constant"),
                "a fill constant needs the canopy's nominal_diameter_m (the filling time is n D0 / V)",
            ));
            None
        }
        (None, None, _) => None,
    };
    let (Some(drag_area_m2), Some(trigger)) = (drag_area_m2, trigger) else {
        return Err(problems);
    };
    let spec = StageSpec {
        name: input.name.clone(),
        drag_area_m2,
        count: input.count.map(|count| u32::try_from(count).unwrap_or(u32::MAX)),
        cluster_efficiency: input.cluster_efficiency,
        provenance,
        trigger,
        line_stretch_s: input.line_stretch_s,
        filling,
        exponent: input.inflation_exponent,
        opening_force_coefficient: input.opening_force_coefficient,
    };
    match Stage::new(spec) {
        Ok(stage) if problems.is_empty() => Ok(stage),
        Ok(_) => Err(problems),
        Err(errors) => {
            problems.extend(errors.into_iter().map(at(&pointer)));
            Err(problems)
        }
    }
}

/// The height triggers of `cargo` must be below its release: `up_m` above the reference plane,
/// and `above_ground_m` above the ground under it (when known: the release point over terrain
/// does not know it before it is found).
pub(super) fn check_height_triggers(
    cargo: &Cargo,
    up_m: f64,
    above_ground_m: Option<f64>,
) -> Result<(), FieldProblems> {
    let problems: FieldProblems = cargo
        .stages()
        .iter()
        .enumerate()
        .filter_map(|(i, stage)| match stage.trigger() {
            Trigger::AtHeight(height) if height >= up_m => Some(FieldProblem::new(
                format!("/cargo/parachutes/{i}/deploy_at_up_m"),
                format!("must be below the release height of {up_m} m, got {height}"),
            )),
            Trigger::AboveGround(height) => above_ground_m.filter(|&above| height >= above).map(|above| {
                FieldProblem::new(
                    format!("/cargo/parachutes/{i}/deploy_at_height_above_terrain_m"),
                    format!("must be below the release height above the ground under it, {above:.2} m, got {height}"),
                )
            }),
            _ => None,
        })
        .collect();
    if problems.is_empty() { Ok(()) } else { Err(problems) }
}
