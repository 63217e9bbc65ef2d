//! A dispersion request checked whole: its scenario with the uncertainty it needs, its target,
//! and the method's options.

use std::sync::Arc;

use nalgebra::Vector2;

use super::fields;
use super::position::GroundTarget;
use super::scenario::CheckedScenario;
use super::stick::stick;
use super::zone::ZoneRequest;

use crate::api::error::FieldProblem;
use crate::api::wire::ScenarioFields;
use crate::api::wire::{DispersionMethodName, DispersionRequest};
use crate::ballistics::stick::Stick;
use crate::ballistics::zone::DropZone;
use crate::ballistics::{MonteCarloOptions, Uncertainty};
use crate::terrain::Terrain;

/// Monte Carlo samples when the request names none.
pub const DEFAULT_SAMPLES: u64 = 10_000;

/// A checked dispersion request.
pub struct CheckedDispersion {
    /// The scenario (its own uncertainty taken out into [`CheckedDispersion::uncertainty`]).
    pub checked: CheckedScenario,
    /// How well the inputs are known.
    pub uncertainty: Uncertainty,
    /// The intended landing point, when the request gave one.
    pub target: Option<Vector2<f64>>,
    /// The Monte Carlo options; `None` for the linearized method.
    pub options: Option<MonteCarloOptions>,
    /// The drop zone, when the request gave one.
    pub zone: Option<DropZone>,
    /// The stick, when the request gave one (the scenario's cargo is then its first bundle's).
    pub stick: Option<Stick>,
}

impl CheckedDispersion {
    /// Checks `request`, landing on `terrain` when it asks for it.
    pub fn new(request: &DispersionRequest, terrain: &Arc<Terrain>) -> Result<Self, Vec<FieldProblem>> {
        let checked = CheckedScenario::try_from(ScenarioFields::from(request).on(terrain));
        let target = GroundTarget::try_from(request.target.as_ref());
        let zone = ZoneRequest::try_from(request.drop_zone.as_ref());
        let options = match request.method.unwrap_or_default() {
            DispersionMethodName::MonteCarlo => {
                let count =
                    |value: Option<u64>, default: u64| usize::try_from(value.unwrap_or(default)).unwrap_or(usize::MAX);
                MonteCarloOptions::new(
                    count(request.samples, DEFAULT_SAMPLES),
                    request.seed.unwrap_or(0),
                    count(request.keep_points, 0),
                )
                .map(Some)
                .map_err(|errors| {
                    errors
                        .into_iter()
                        .map(|e| FieldProblem::new(format!("/{}", fields::field(&e)), e.message))
                        .collect()
                })
            }
            DispersionMethodName::Linearized => {
                let stray: Vec<FieldProblem> =
                    [("samples", request.samples), ("seed", request.seed), ("keep_points", request.keep_points)]
                        .into_iter()
                        .filter(|(_, value)| value.is_some())
                        .map(|(name, _)| FieldProblem::new(format!("/{name}"), "only the monte_carlo method takes it"))
                        .collect();
                if stray.is_empty() { Ok(None) } else { Err(stray) }
            }
        };
        let (mut checked, target, options, zone) = match (checked, target, options, zone) {
            (Ok(checked), Ok(target), Ok(options), Ok(zone)) => (checked, target, options, zone),
            (checked, target, options, zone) => {
                return Err([checked.err(), target.err(), options.err(), zone.err()]
                    .into_iter()
                    .flatten()
                    .flatten()
                    .collect());
            }
        };
        if request.stick.as_ref().is_some_and(|stick| stick.aim.is_some()) {
            return Err(vec![FieldProblem::new(
                "/stick/aim",
                "the dispersion's release is given: only the release point aims a stick",
            )]);
        }
        let release = &checked.scenario;
        let above_ground_m = release.height_m() - release.ground_under_release_m();
        let stick = stick(request.stick.as_ref(), release.cargo(), release.height_m(), Some(above_ground_m))?;
        if let Some(first) = stick.as_ref().and_then(|stick| stick.bundles().first()) {
            checked.scenario = checked.scenario.with_cargo(first.clone());
        }
        // A forecast ensemble and a stick's exit jitter are uncertainties of their own.
        let jitter = stick.as_ref().is_some_and(|stick| stick.exit_jitter_s() > 0.0 && stick.bundles().len() > 1);
        let uncertainty = match checked.uncertainty.take() {
            Some(uncertainty) => uncertainty,
            None if jitter || checked.scenario.environment().wind().as_ensemble().is_some() => Uncertainty::exact(),
            None => {
                return Err(vec![FieldProblem::new(
                    "/uncertainty",
                    "a dispersion needs an uncertainty (or a forecast ensemble as the wind, or a stick's exit jitter)",
                )]);
            }
        };
        let target = target.locate(&checked.placement)?;
        let zone = zone.locate(&checked.placement)?;
        Ok(Self { checked, uncertainty, target, options, zone, stick })
    }
}
