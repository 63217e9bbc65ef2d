//! A request's stick: its count, interval and jitter, and each bundle's cargo.

use super::cargo::{cargo, check_height_triggers};
use super::fields::{FieldProblems, at};

use crate::api::error::FieldProblem;
use crate::api::wire::StickAimName;
use crate::api::wire::{CargoInput, StickInput};
use crate::ballistics::stick::{MAX_BUNDLES, Stick};
use crate::ballistics::{Aim, Cargo};

/// Where the stick's problems are reported.
const POINTER: &str = "/stick";

/// The stick of `input` for a request of `cargo` released `up_m` above the reference plane and
/// `above_ground_m` above the ground under it (when known): its bundles the listed cargos, else
/// `count` times the request's; none without a stick.
pub fn stick(
    input: Option<&StickInput>,
    cargo: &Cargo,
    up_m: f64,
    above_ground_m: Option<f64>,
) -> Result<Option<Stick>, FieldProblems> {
    let Some(input) = input else {
        return Ok(None);
    };
    let count = input.count.map(|count| usize::try_from(count).unwrap_or(usize::MAX));
    let bundles = match (&input.bundles, count) {
        (None, None) => {
            return Err(vec![FieldProblem::new(POINTER, "needs count, or bundles: a cargo for each bundle")]);
        }
        (None, Some(count)) if count > MAX_BUNDLES => {
            return Err(vec![FieldProblem::new(
                format!("{POINTER}/count"),
                format!("must be in [1, {MAX_BUNDLES}], got {count}"),
            )]);
        }
        (None, Some(count)) => vec![cargo.clone(); count],
        (Some(list), count) => {
            if list.len() > MAX_BUNDLES {
                return Err(vec![FieldProblem::new(
                    format!("{POINTER}/bundles"),
                    format!("lists at most {MAX_BUNDLES} bundles, got {}", list.len()),
                )]);
            }
            if let Some(count) = count.filter(|&count| count != list.len()) {
                return Err(vec![FieldProblem::new(
                    format!("{POINTER}/count"),
                    format!("must be the number of bundles listed, {}, got {count}", list.len()),
                )]);
            }
            bundles(list, up_m, above_ground_m)?
        }
    };
    Stick::new(bundles, input.interval_s, input.exit_jitter_s)
        .map(Some)
        .map_err(|errors| errors.into_iter().map(at(POINTER)).collect())
}

/// Each listed bundle's cargo, its problems at its place in the list.
fn bundles(list: &[CargoInput], up_m: f64, above_ground_m: Option<f64>) -> Result<Vec<Cargo>, FieldProblems> {
    let mut problems = Vec::new();
    let mut cargos = Vec::with_capacity(list.len());
    for (k, input) in list.iter().enumerate() {
        let checked =
            cargo(input).and_then(|cargo| check_height_triggers(&cargo, up_m, above_ground_m).map(|()| cargo));
        match checked {
            Ok(cargo) => cargos.push(cargo),
            Err(found) => problems.extend(found.into_iter().map(|problem| {
                let pointer = problem.pointer.as_str().replacen("/cargo", &format!("{POINTER}/bundles/{k}"), 1);
                FieldProblem::new(pointer, problem.detail)
            })),
        }
    }
    if problems.is_empty() { Ok(cargos) } else { Err(problems) }
}

/// The impact a stick's release aims at the target (default: the center of the pattern).
pub fn aim(input: Option<&StickInput>) -> Aim {
    match input.and_then(|stick| stick.aim) {
        None | Some(StickAimName::Center) => Aim::Center,
        Some(StickAimName::First) => Aim::First,
        Some(StickAimName::Last) => Aim::Last,
    }
}
