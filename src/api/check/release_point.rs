//! A release-point request checked whole: the planner's request, and the heading search and
//! release window it asks for.

use std::sync::Arc;

use super::fields;
use super::plan::CheckedPlan;

use crate::api::error::{FieldProblem, Pointer};
use crate::api::wire::{OptimizeName, ReleasePointRequest};
use crate::ballistics::{HeadingRange, LandingRadius, Probability};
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
        Ok(Self { plan, optimize, window })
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
