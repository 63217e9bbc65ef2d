//! A scenario request checked whole: cargo, environment, release and uncertainty into a core
//! [`Scenario`], with every problem found at once.

use std::sync::Arc;

use nalgebra::Vector3;

use super::cargo::{cargo, check_height_triggers};
use super::fields::{FieldProblems, at, collect};
use super::ground;
use super::position::release_position;
use super::weather::{check_sounding_reach, environment};

use crate::api::error::FieldProblem;
use crate::api::geodesy::Placement;
use crate::api::wire::ScenarioFields;
use crate::api::wire::{AircraftInput, AircraftVelocityInput, ModelName, UncertaintyInput, VelocityInput};
use crate::ballistics::{Aircraft, Approach, Model, ReleaseVelocity, Scenario, Sigmas, Uncertainty, true_airspeed_mps};
use crate::terrain::Terrain;

impl From<ModelName> for Model {
    fn from(name: ModelName) -> Self {
        match name {
            ModelName::Numerical => Model::Numerical,
            ModelName::Analytic => Model::Analytic,
            ModelName::Vacuum => Model::Vacuum,
        }
    }
}

/// The release velocity of `input`, an indicated airspeed made true in air of `density_kg_m3`
/// (the density at the release height).
fn release_velocity(input: &VelocityInput, density_kg_m3: f64) -> Result<ReleaseVelocity, FieldProblems> {
    const POINTER: &str = "/release/velocity";
    Ok(match input {
        VelocityInput::Vector(v) => ReleaseVelocity::Vector(Vector3::new(v.east_mps, v.north_mps, v.up_mps)),
        VelocityInput::Track(v) => ReleaseVelocity::Track {
            ground_speed_mps: v.ground_speed_mps,
            track_deg: v.track_deg,
            vertical_speed_mps: v.vertical_speed_mps,
        },
        VelocityInput::Heading(v) => {
            let airspeed_mps = airspeed(POINTER, v.airspeed_mps, v.indicated_airspeed_mps, density_kg_m3)?;
            ReleaseVelocity::Heading {
                airspeed_mps,
                heading_deg: v.heading_deg,
                vertical_speed_mps: v.vertical_speed_mps,
            }
        }
    })
}

/// A checked scenario, its model, its uncertainty and where its frame lies on the earth.
pub struct CheckedScenario {
    /// The scenario.
    pub scenario: Scenario,
    /// The requested model.
    pub model: Model,
    /// How well the inputs are known, when the request said.
    pub uncertainty: Option<Uncertainty>,
    /// The frame's place on the earth.
    pub placement: Placement,
    /// The elevation models the fall lands on, with `"ground": "terrain"`.
    pub terrain: Option<Arc<Terrain>>,
}

/// The uncertainty, when given.
pub fn uncertainty(input: Option<&UncertaintyInput>) -> Result<Option<Uncertainty>, FieldProblems> {
    let Some(u) = input else {
        return Ok(None);
    };
    let sigmas = Sigmas {
        wind_mps: u.wind_mps,
        wind_direction_deg: u.wind_direction_deg,
        release_timing_s: u.release_timing_s,
        release_horizontal_m: u.release_horizontal_m,
        release_vertical_m: u.release_vertical_m,
        release_velocity_mps: u.release_velocity_mps,
        drag_coefficient_relative: u.drag_coefficient_relative,
        mass_relative: u.mass_relative,
        deployment_delay_s: u.deployment_delay_s,
        drag_area_relative: u.drag_area_relative,
    };
    Uncertainty::new(sigmas).map(Some).map_err(|errors| errors.into_iter().map(at("/uncertainty")).collect())
}

impl TryFrom<ScenarioFields<'_>> for CheckedScenario {
    type Error = FieldProblems;

    fn try_from(fields: ScenarioFields<'_>) -> Result<Self, FieldProblems> {
        let reference = ground::reference(&fields)?;
        let mut problems = Vec::new();
        let cargo = collect(&mut problems, cargo(fields.cargo));
        let environment = collect(
            &mut problems,
            environment(
                fields.wind,
                fields.atmosphere,
                fields.sounding,
                reference.as_ref().map(|r| r.elevation_m).or(fields.ground_elevation_m),
                fields.gravity_mps2,
            ),
        );
        let ground_elevation_m = reference.as_ref().map_or(fields.ground_elevation_m.unwrap_or(0.0), |r| r.elevation_m);
        let position =
            collect(&mut problems, release_position(&fields.release.position, fields.origin, ground_elevation_m));
        let uncertainty = collect(&mut problems, uncertainty(fields.uncertainty));
        let (Some(cargo), Some(environment), Some((position, frame)), Some(uncertainty)) =
            (cargo, environment, position, uncertainty)
        else {
            return Err(problems);
        };

        let density_kg_m3 = environment.atmosphere().density(position.z);
        let velocity = release_velocity(&fields.release.velocity, density_kg_m3)?;
        let scenario = Scenario::new(cargo, position, velocity, environment)
            .map_err(|errors| errors.into_iter().map(at("/release")).collect::<FieldProblems>())?;
        check_sounding_reach(scenario.environment(), scenario.apex_up_m())?;
        let (scenario, terrain) = match (reference, frame) {
            (Some(reference), Some(frame)) => {
                (ground::onto_terrain(scenario, frame, &reference)?, Some(reference.terrain))
            }
            _ => (scenario, None),
        };
        check_height_triggers(scenario.cargo(), position.z, Some(position.z - scenario.ground_under_release_m()))?;
        Ok(Self {
            scenario,
            model: fields.model.unwrap_or_default().into(),
            uncertainty,
            placement: Placement { frame, ground_elevation_m },
            terrain,
        })
    }
}

/// The true airspeed of a heading form at `pointer`: `airspeed_mps` (true), or
/// `indicated_airspeed_mps` made true in air of `density_kg_m3`; exactly one of the two.
fn airspeed(
    pointer: &str,
    true_airspeed: Option<f64>,
    indicated: Option<f64>,
    density_kg_m3: f64,
) -> Result<f64, FieldProblems> {
    match (true_airspeed, indicated) {
        (Some(true_airspeed), None) => Ok(true_airspeed),
        (None, Some(indicated)) => {
            true_airspeed_mps(indicated, density_kg_m3).map_err(|error| vec![at(pointer)(error)])
        }
        (Some(_), Some(_)) => Err(vec![FieldProblem::new(
            pointer,
            "gives two airspeeds, airspeed_mps (true) and indicated_airspeed_mps: give one",
        )]),
        (None, None) => {
            Err(vec![FieldProblem::new(pointer, "needs an airspeed: airspeed_mps (true) or indicated_airspeed_mps")])
        }
    }
}

/// The aircraft of a release-point request at `up_m`, an indicated airspeed made true in air of
/// `density_kg_m3` (the density at that height).
pub(super) fn aircraft(input: &AircraftInput, up_m: f64, density_kg_m3: f64) -> Result<Aircraft, FieldProblems> {
    let (approach, vertical_speed_mps) = match &input.velocity {
        AircraftVelocityInput::Track(v) => {
            (Approach::Track { ground_speed_mps: v.ground_speed_mps, track_deg: v.track_deg }, v.vertical_speed_mps)
        }
        AircraftVelocityInput::Heading(v) => {
            let airspeed_mps = airspeed("/aircraft/velocity", v.airspeed_mps, v.indicated_airspeed_mps, density_kg_m3)?;
            (Approach::Heading { airspeed_mps, heading_deg: v.heading_deg }, v.vertical_speed_mps)
        }
    };
    Ok(Aircraft { up_m, approach, vertical_speed_mps })
}
