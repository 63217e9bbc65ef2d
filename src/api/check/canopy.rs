//! A stage's named canopy and its rating: the catalogue entry's figures for what the stage does
//! not give itself, and a rate of descent at the mass and density it is rated at.

use std::sync::Arc;

use super::fields::{FieldProblems, at};
use crate::api::catalogue;
use crate::api::error::FieldProblem;
use crate::api::wire::{CanopyEntry, ParachuteInput};
use crate::ballistics::constants::SEA_LEVEL_DENSITY;
use crate::ballistics::parachute::{self, Provenance};

/// `input` with the figures of the catalogue entry it names filled in where it gives none: the
/// entry's rate of descent (and rated mass) when the stage gives no drag form of its own, its
/// nominal diameter when the stage's drag coefficient or fill constant needs one. Also the
/// provenance of what was taken, with a note when the cargo's share of one canopy is above the
/// entry's published weight limit. An unknown name, or an entry that cannot give a drag form the
/// stage lacks, is a problem at `{pointer}/canopy`.
pub fn resolve(
    pointer: &str,
    input: &ParachuteInput,
    mass_kg: f64,
) -> Result<(ParachuteInput, Option<Arc<Provenance>>), FieldProblems> {
    let Some(id) = &input.canopy else {
        return Ok((input.clone(), None));
    };
    let here = format!("{pointer}/canopy");
    let Some(entry) = catalogue::find(id) else {
        return Err(vec![FieldProblem::new(
            here,
            format!("{id:?} is not in the catalogue (GET /v1/parachutes): give one of {}", catalogue::ids().join(", ")),
        )]);
    };
    let mut resolved = input.clone();
    let mut taken = Vec::new();
    let mut notes = Vec::new();
    let own_form =
        input.drag_area_m2.is_some() || input.drag_coefficient.is_some() || input.rate_of_descent_mps.is_some();
    if !own_form {
        let Some(rate) = entry.rate_of_descent_mps else {
            return Err(vec![FieldProblem::new(here, no_drag_form(entry))]);
        };
        resolved.rate_of_descent_mps = Some(rate);
        taken.push("rate_of_descent_mps");
        if input.rated_mass_kg.is_none() {
            let Some(mass) = entry.rated_mass_kg else {
                return Err(vec![FieldProblem::new(
                    here,
                    format!(
                        "the {}'s source gives its rate of descent ({}) but not the weight it is rated at: give \
                         rated_mass_kg (the weight your figure is for) or the stage's own drag form (drag_area_m2, \
                         drag_coefficient, rate_of_descent_mps)",
                        entry.id,
                        published(entry, "rate_of_descent_mps")
                    ),
                )]);
            };
            resolved.rated_mass_kg = Some(mass);
            taken.push("rated_mass_kg");
        }
        if input.rated_density_kg_m3.is_none() && input.rated_altitude_msl_m.is_none() {
            notes.push(format!(
                "the {}'s source does not say what air its rate of descent is rated in: taken at {SEA_LEVEL_DENSITY} \
                 kg/m^3 (give rated_density_kg_m3 or rated_altitude_msl_m if you know it)",
                entry.id
            ));
        }
    }
    if let Some(max_mass_kg) = entry.max_mass_kg {
        let count = input.count.unwrap_or(1).max(1) as f64;
        if mass_kg / count > max_mass_kg {
            notes.push(format!(
                "the cargo's {mass_kg} kg is above the {}'s published limit of {max_mass_kg:.1} kg ({}) per canopy",
                entry.id,
                published(entry, "max_mass_kg")
            ));
        }
    }
    let needs_diameter = resolved.drag_coefficient.is_some() || resolved.fill_constant.is_some();
    if needs_diameter && input.nominal_diameter_m.is_none() && entry.nominal_diameter_m.is_some() {
        resolved.nominal_diameter_m = entry.nominal_diameter_m;
        taken.push("nominal_diameter_m");
    }
    let figures = taken
        .into_iter()
        .filter_map(|field| {
            let source = entry.sources.get(field)?;
            Some((field.to_owned(), source.as_published.clone(), source.source.clone()))
        })
        .collect();
    let provenance = Provenance { id: entry.id.clone(), name: entry.name.clone(), figures, notes };
    Ok((resolved, Some(Arc::new(provenance))))
}

/// Why `entry` alone gives no drag area, and what the stage may give.
fn no_drag_form(entry: &CanopyEntry) -> String {
    let diameter = entry
        .nominal_diameter_m
        .map(|d0| {
            format!(
                " (its sources give a nominal diameter, {}, and no drag coefficient)",
                published_or(entry, "nominal_diameter_m", d0)
            )
        })
        .unwrap_or_default();
    format!(
        "the catalogue has no drag form for the {}{diameter}: give drag_coefficient (on the catalogue's nominal \
         diameter, when it has one), drag_area_m2 or rate_of_descent_mps",
        entry.id
    )
}

/// A figure of `entry` as published ("22 ft/s").
fn published(entry: &CanopyEntry, field: &str) -> String {
    entry.sources.get(field).map_or_else(String::new, |source| source.as_published.clone())
}

fn published_or(entry: &CanopyEntry, field: &str, value: f64) -> String {
    entry.sources.get(field).map_or_else(|| format!("{value} m"), |source| source.as_published.clone())
}

/// The full drag area of one canopy of the stage at `pointer` that descends at `rate_mps`: at its
/// `rated_mass_kg` (default: the cargo's `mass_kg`) in air of its `rated_density_kg_m3` or the
/// ISA's at its `rated_altitude_msl_m` (default: 1.225 kg/m^3).
pub fn rated_drag_area_m2(
    pointer: &str,
    input: &ParachuteInput,
    rate_mps: f64,
    mass_kg: f64,
) -> Result<f64, FieldProblems> {
    let rate = parachute::RATE_OF_DESCENT_MPS.check(rate_mps).map_err(at(pointer));
    let mass = input.rated_mass_kg.map_or(Ok(mass_kg), |m| parachute::RATED_MASS_KG.check(m)).map_err(at(pointer));
    let density = match (input.rated_density_kg_m3, input.rated_altitude_msl_m) {
        (Some(_), Some(_)) => Err(FieldProblem::new(
            pointer,
            "gives two ratings of its air, rated_density_kg_m3 and rated_altitude_msl_m: give at most one",
        )),
        (Some(density), None) => parachute::RATED_DENSITY_KG_M3.check(density).map_err(at(pointer)),
        (None, Some(altitude)) => parachute::rated_density_at_altitude(altitude).map_err(at(pointer)),
        (None, None) => Ok(SEA_LEVEL_DENSITY),
    };
    match (rate, mass, density) {
        (Ok(rate), Ok(mass), Ok(density)) => Ok(parachute::drag_area_for_rated_descent_m2(rate, mass, density)),
        (rate, mass, density) => Err([rate.err(), mass.err(), density.err()].into_iter().flatten().collect()),
    }
}

/// The rating fields of a stage whose drag form is not a rate of descent: each is a problem.
pub fn unrated(pointer: &str, input: &ParachuteInput) -> FieldProblems {
    [
        ("rated_mass_kg", input.rated_mass_kg),
        ("rated_density_kg_m3", input.rated_density_kg_m3),
        ("rated_altitude_msl_m", input.rated_altitude_msl_m),
    ]
    .into_iter()
    .filter(|(_, value)| value.is_some())
    .map(|(field, _)| {
        FieldProblem::new(
            format!("{pointer}/{field}"),
            "rates a rate of descent: give rate_of_descent_mps (or a canopy whose catalogue entry has one), or leave it out",
        )
    })
    .collect()
}
