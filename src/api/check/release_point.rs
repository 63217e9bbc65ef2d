//! A release-point request checked whole: the planner's request, and the heading search and
//! release window it asks for.

use std::sync::Arc;

use super::fields;
use super::plan::CheckedPlan;
use super::stick::{aim, stick};
use super::zone::ZoneRequest;

use crate::api::error::{FieldProblem, Pointer};
use crate::api::wire::{OptimizeName, ReleasePointRequest};
use crate::ballistics::region::DEFAULT_SPACING_M;
use crate::ballistics::stick::Stick;
use crate::ballistics::zone::DropZone;
use crate::ballistics::{Aim, HeadingRange, LandingRadius, Probability};
use crate::terrain::Terrain;

/// The probability of a release window or a region when the request names none.
pub const DEFAULT_PROBABILITY: f64 = 0.9;
/// The finest spacing of a region's candidates a request may ask for, m.
const MIN_SPACING_M: f64 = 0.1;
/// The coarsest, m.
const MAX_SPACING_M: f64 = 1000.0;

/// The release window a request asks for.
#[derive(Debug, Clone, Copy)]
pub struct WindowAsked {
    /// The landing radius around the target.
    pub radius: LandingRadius,
    /// The probability, when the request has an uncertainty.
    pub probability: Option<Probability>,
}

/// The acceptability region a request asks for (with a drop zone and an uncertainty).
#[derive(Debug, Clone, Copy)]
pub struct RegionAsked {
    /// The probability every bundle must reach inside the zone.
    pub probability: Probability,
    /// The candidates' spacing asked for, m.
    pub spacing_m: f64,
}

/// What a heading search optimizes, over which headings.
#[derive(Debug, Clone, Copy)]
pub struct Optimize {
    /// What it optimizes.
    pub objective: Objective,
    /// Its range (`None`: every heading).
    pub range: Option<HeadingRange>,
}

/// What a heading search optimizes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Objective {
    /// The smallest CEP90 around the target.
    Dispersion,
    /// The greatest probability of every bundle landing inside the drop zone.
    DropZone,
}

/// A checked release-point request.
pub struct CheckedRelease {
    /// The plan, its uncertainty and its frame.
    pub plan: CheckedPlan,
    /// The heading search asked for.
    pub optimize: Option<Optimize>,
    /// The release window asked for.
    pub window: Option<WindowAsked>,
    /// The drop zone, when the request gave one.
    pub zone: Option<DropZone>,
    /// The acceptability region, with a drop zone and an uncertainty.
    pub region: Option<RegionAsked>,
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
            (Some(name), range) => {
                let (objective, what) = match name {
                    OptimizeName::Dispersion => (Objective::Dispersion, "the dispersion"),
                    OptimizeName::DropZone => (Objective::DropZone, "for a drop zone"),
                };
                if !uncertain {
                    return Err(vec![FieldProblem::new(
                        "/uncertainty",
                        format!("optimizing {what} needs an uncertainty"),
                    )]);
                }
                if objective == Objective::DropZone && request.drop_zone.is_none() {
                    return Err(vec![FieldProblem::new("/drop_zone", "optimizing for a drop zone needs a drop_zone")]);
                }
                let range =
                    range.as_ref().map(|r| HeadingRange::new(r.from_deg, r.to_deg)).transpose().map_err(|errors| {
                        let prefix = Pointer::from("/heading_range");
                        let problems = fields::plan_problems(errors).into_iter();
                        problems.map(|p| FieldProblem { pointer: p.pointer.under(&prefix), ..p }).collect::<Vec<_>>()
                    })?;
                Some(Optimize { objective, range })
            }
            (None, Some(_)) => {
                return Err(vec![FieldProblem::new(
                    "/heading_range",
                    "a heading range only bounds an optimization: give \"optimize\" too",
                )]);
            }
            (None, None) => None,
        };
        let zone = ZoneRequest::try_from(request.drop_zone.as_deref())?.locate(&plan.placement)?;
        let window = window_asked(request, uncertain, zone.is_some())?;
        let region = region_asked(request, uncertain, zone.is_some())?;
        let aircraft = &plan.request.aircraft;
        // Over terrain the release's height above the ground is known only once it is found.
        let above_ground_m = plan.terrain.is_none().then_some(aircraft.up_m);
        let stick = stick(request.stick.as_deref(), &plan.request.cargo, aircraft.up_m, above_ground_m)?;
        if stick.is_some() {
            let dispersion = request.optimize == Some(OptimizeName::Dispersion);
            let unbuilt = [("/optimize", dispersion), ("/target_radius_m", request.target_radius_m.is_some())];
            let problems: Vec<FieldProblem> = unbuilt
                .into_iter()
                .filter(|(_, given)| *given)
                .map(|(pointer, _)| {
                    FieldProblem::new(
                        pointer,
                        "not built for a stick yet: plan the stick without it (\"optimize\": \"drop_zone\" takes \
                         one), or drop one cargo",
                    )
                })
                .collect();
            if !problems.is_empty() {
                return Err(problems);
            }
        }
        let stick = stick.map(|stick| (stick, aim(request.stick.as_deref())));
        Ok(Self { plan, optimize, window, zone, region, stick })
    }
}

/// The release window `request` asks for with its landing radius, checked (`zoned`: it has a
/// drop zone, whose region takes a probability too).
fn window_asked(
    request: &ReleasePointRequest,
    uncertain: bool,
    zoned: bool,
) -> Result<Option<WindowAsked>, Vec<FieldProblem>> {
    let Some(radius_m) = request.target_radius_m else {
        if request.probability.is_some() && !zoned {
            return Err(vec![FieldProblem::new(
                "/probability",
                "a probability needs a target_radius_m or a drop_zone",
            )]);
        }
        if request.probability.is_some() && !uncertain {
            return Err(vec![FieldProblem::new("/probability", "a probability needs an uncertainty")]);
        }
        return Ok(None);
    };
    let radius = LandingRadius::new(radius_m).map_err(|e| fields::plan_problems(vec![e]))?;
    let probability = match (uncertain, request.probability) {
        (true, _) => Some(probability(request)?),
        (false, Some(_)) => {
            return Err(vec![FieldProblem::new("/probability", "a probability needs an uncertainty")]);
        }
        (false, None) => None,
    };
    Ok(Some(WindowAsked { radius, probability }))
}

/// The acceptability region `request` asks for: with a drop zone and an uncertainty.
fn region_asked(
    request: &ReleasePointRequest,
    uncertain: bool,
    zoned: bool,
) -> Result<Option<RegionAsked>, Vec<FieldProblem>> {
    if !(uncertain && zoned) {
        return match request.region_spacing_m {
            Some(_) => Err(vec![FieldProblem::new(
                "/region_spacing_m",
                "the acceptability region's spacing needs a drop_zone and an uncertainty",
            )]),
            None => Ok(None),
        };
    }
    let spacing_m = request.region_spacing_m.unwrap_or(DEFAULT_SPACING_M);
    if !(MIN_SPACING_M..=MAX_SPACING_M).contains(&spacing_m) {
        return Err(vec![FieldProblem::new(
            "/region_spacing_m",
            format!("must be a number in [{MIN_SPACING_M}, {MAX_SPACING_M}] m, got {spacing_m}"),
        )]);
    }
    Ok(Some(RegionAsked { probability: probability(request)?, spacing_m }))
}

/// The request's probability, or the default.
fn probability(request: &ReleasePointRequest) -> Result<Probability, Vec<FieldProblem>> {
    Probability::new(request.probability.unwrap_or(DEFAULT_PROBABILITY)).map_err(|e| fields::plan_problems(vec![e]))
}
