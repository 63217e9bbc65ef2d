//! A release-point request checked whole: the planner's request, and the heading search and
//! release window it asks for.

use std::sync::Arc;

use super::fields;
use super::plan::CheckedPlan;
use super::stick::{aim, stick};
use super::zone::ZoneRequest;

use crate::api::error::{FieldProblem, Pointer};
use crate::api::wire::{OptimizeName, ReleasePointRequest};
use crate::ballistics::stick::Stick;
use crate::ballistics::zone::DropZone;
use crate::ballistics::{Aim, HeadingRange, LandingRadius, Probability};
use crate::terrain::Terrain;

/// The probability of a release window when the request names none.
const DEFAULT_PROBABILITY: f64 = 0.9;

/// The release window a request asks for.
#[derive(Debug, Clone, Copy)]
pub struct WindowAsked {
    /// The landing radius around the target.
    pub radius: LandingRadius,
    /// The probability, when the request has an uncertainty.
    pub probability: Option<Probability>,
}

/// A checked release-point request.
pub struct CheckedRelease {
    /// The plan, its uncertainty and its frame.
    pub plan: CheckedPlan,
    /// The heading search asked for, over its range (`None` inside: every heading).
    pub optimize: Option<Option<HeadingRange>>,
    /// The release window asked for.
    pub window: Option<WindowAsked>,
    /// The drop zone, when the request gave one.
    pub zone: Option<DropZone>,
    /// The stick and the impact it aims, when the request gave one (the plan's cargo is then
    /// its first bundle's).
    pub stick: Option<(Stick, Aim)>,
}

impl CheckedRelease {
    /// Checks `request`, landing on `terrain` when it asks for it.
    pub fn new(request: &ReleasePointRequest, terrain: &Arc<Terrain>) -> Result<Self, Vec<FieldProblem>> {
        let plan = CheckedPlan::new(request, terrain)?;
        let uncertain = plan.uncertainty.is_some();
        let optimize = match (request.optimize, &request.heading_range) {
            (Some(OptimizeName::Dispersion), range) => {
                if !uncertain {
                    return Err(vec![FieldProblem::new(
                        "/uncertainty",
                        "optimizing the dispersion needs an uncertainty",
                    )]);
                }
                let range =
                    range.as_ref().map(|r| HeadingRange::new(r.from_deg, r.to_deg)).transpose().map_err(|errors| {
                        let prefix = Pointer::from("/heading_range");
                        let problems = fields::plan_problems(errors).into_iter();
                        problems.map(|p| FieldProblem { pointer: p.pointer.under(&prefix), ..p }).collect::<Vec<_>>()
                    })?;
                Some(range)
            }
            (None, Some(_)) => {
                return Err(vec![FieldProblem::new(
                    "/heading_range",
                    "a heading range only bounds an optimization: give \"optimize\": \"dispersion\" too",
                )]);
            }
            (None, None) => None,
        };
        let window = window_asked(request, uncertain)?;
        let zone = ZoneRequest::try_from(request.drop_zone.as_deref())?.locate(&plan.placement)?;
        let aircraft = &plan.request.aircraft;
        // Over terrain the release's height above the ground is known only once it is found.
        let above_ground_m = plan.terrain.is_none().then_some(aircraft.up_m);
        let stick = stick(request.stick.as_deref(), &plan.request.cargo, aircraft.up_m, above_ground_m)?;
        if stick.is_some() {
            let unbuilt =
                [("/optimize", request.optimize.is_some()), ("/target_radius_m", request.target_radius_m.is_some())];
            let problems: Vec<FieldProblem> = unbuilt
                .into_iter()
                .filter(|(_, given)| *given)
                .map(|(pointer, _)| {
                    FieldProblem::new(
                        pointer,
                        "not built for a stick yet: plan the stick without it, or drop one cargo",
                    )
                })
                .collect();
            if !problems.is_empty() {
                return Err(problems);
            }
        }
        let stick = stick.map(|stick| (stick, aim(request.stick.as_deref())));
        Ok(Self { plan, optimize, window, zone, stick })
    }
}

/// The release window `request` asks for with its landing radius, checked.
fn window_asked(request: &ReleasePointRequest, uncertain: bool) -> Result<Option<WindowAsked>, Vec<FieldProblem>> {
    let Some(radius_m) = request.target_radius_m else {
        if request.probability.is_some() {
            return Err(vec![FieldProblem::new("/probability", "a probability needs a target_radius_m")]);
        }
        return Ok(None);
    };
    let radius = LandingRadius::new(radius_m).map_err(|e| fields::plan_problems(vec![e]))?;
    let probability = match (uncertain, request.probability) {
        (true, probability) => Some(
            Probability::new(probability.unwrap_or(DEFAULT_PROBABILITY)).map_err(|e| fields::plan_problems(vec![e]))?,
        ),
        (false, Some(_)) => {
            return Err(vec![FieldProblem::new("/probability", "a probability needs an uncertainty")]);
        }
        (false, None) => None,
    };
    Ok(Some(WindowAsked { radius, probability }))
}
