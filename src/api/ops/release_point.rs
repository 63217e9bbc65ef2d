//! Where to release so that the cargo lands on the target, with the heading search, the
//! dispersion and the release window the request asks for.

use nalgebra::Vector2;

use super::extras::{alternatives, alternatives_cost, numerical_evaluations};
use super::{Operation, Settings};
use crate::api::check::plan::CheckedPlan;
use crate::api::check::release_point::{
    CheckedRelease, DEFAULT_PROBABILITY, Objective, Optimize, RegionAsked, WindowAsked,
};
use crate::api::error::Problem;
use crate::api::geodesy::Placement;
use crate::api::jobs::{Cost, Halt};
use crate::api::view;
use crate::api::wire::ReleasePointRequest;
use crate::api::wire::{AcceptabilityRegionOutput, OptimizationOutput, ReleasePointResponse, ReleaseWindowOutput};
use crate::ballistics::WINDOW_SOLVES;
use crate::ballistics::heading_evaluations;
use crate::ballistics::region::{
    Grid, MAX_SIDE, REGION_DRAWS, REGION_SEED, Region, TERRAIN_MAX_SIDE, along, along_simulated, pattern_center,
    reach_m,
};
use crate::ballistics::stick::Stick;
use crate::ballistics::zone::DropZone;
use crate::ballistics::{
    AIM_TOLERANCE_M, LINEARIZED_DRAW_EVALUATIONS, LINEARIZED_DRAWS, StickDispersion, evaluations_per_test, plan_stick,
    spend_tests, stick_dispersion,
};
use crate::ballistics::{Aim, ZoneSearch, zone_heading, zone_heading_evaluations};
use crate::ballistics::{ReleasePlan, StickPlan, Work, optimal_heading, plan, probable_release_window, release_window};
use crate::ballistics::{linearization_solves, linearized_solves};

/// A release-point request checked and its release planned, with what the rest will cost: the
/// heading search, the dispersion and the release window it asks for.
pub struct Prepared {
    request: CheckedRelease,
    planned: ReleasePlan,
    /// With a stick: its plan (`planned` is then its first bundle's).
    stick_plan: Option<StickPlan>,
    cost: Cost,
}

impl Operation for Prepared {
    type Request = ReleasePointRequest;
    type Answer = ReleasePointResponse;

    /// Checks `request` and plans its release (two solves).
    fn prepare(request: &ReleasePointRequest, settings: &Settings, work: &Work) -> Result<Self, Halt> {
        let request = CheckedRelease::new(request, &settings.terrain).map_err(Problem::invalid)?;
        let (checked, optimize, window) = (&request.plan, request.optimize, request.window);
        let uncertainty = checked.uncertainty.as_ref();
        let stick_plan = match &request.stick {
            Some((stick, aim)) => Some(plan_stick(&checked.request, stick, *aim, work)?),
            None => None,
        };
        let planned = match &stick_plan {
            Some(stick_plan) => stick_plan.plan.clone(),
            None => plan(&checked.request, work)?,
        };
        let each = numerical_evaluations(&planned.scenario, &planned.impact, work)?;
        let stages = planned.scenario.cargo().stages().len();
        let members = planned.scenario.environment().wind().ensemble_size();
        // One linearization over the uncertain inputs.
        let covariance = linearization_solves(uncertainty.map_or(0, |u| u.uncertain_inputs(stages)), members);
        let falls = u64::from(planned.impact.stats.evaluations);
        // A plan's simulations: the plane's first guess and the forward simulations from it (one
        // on the plane); over terrain one more for the ridge clearance.
        let plan_solves = 1 + planned.iterations as u64;
        let terrain_solves = u64::from(checked.terrain.is_some());
        let mut cost =
            alternatives_cost(&planned.scenario, falls).solves("", plan_solves + terrain_solves, falls, "falls");
        let bundles = stick_plan.as_ref().map_or(1, |stick_plan| stick_plan.releases.len() as u64);
        match (optimize, &request.zone) {
            (Some(Optimize { objective: Objective::DropZone, range }), Some(zone)) => {
                // Per heading: the stick's planning rounds, each bundle's linearization, and the
                // draws (each bundle's drawn, tested against the zone and crossed along the run-in).
                let headings = zone_heading_evaluations(range) as u64;
                let rounds = stick_plan.as_ref().map_or(1, |stick_plan| stick_plan.rounds as u64);
                let solves = rounds * (plan_solves + bundles) + bundles * linearized_solves(&planned.scenario);
                cost = cost.solves("/optimize", headings * solves, each, "solves of the heading search");
                let per_draw = bundles * (LINEARIZED_DRAW_EVALUATIONS + 2 * evaluations_per_test(zone));
                let draws = headings * REGION_DRAWS as u64;
                cost = cost.solves("/optimize", draws, per_draw, "draws of the heading search");
                if let (Some(_), Some(region)) = (&checked.terrain, request.region) {
                    // Over terrain each heading's window is sampled along its run-in, each
                    // sample's falls simulated and every draw tested there.
                    let center = planned_center(&planned, stick_plan.as_ref());
                    let samples = headings * RegionLayout::of(zone, region, true, center).samples.unwrap_or(0) as u64;
                    cost = cost.solves("/optimize", samples * bundles, falls, "falls of the heading search's windows");
                    let tests = samples * REGION_DRAWS as u64;
                    let test = bundles * evaluations_per_test(zone);
                    cost = cost.solves("/optimize", tests, test, "draws tested along the heading search's windows");
                }
            }
            (Some(Optimize { range, .. }), _) => {
                let headings = heading_evaluations(range) as u64;
                let solves = headings * (plan_solves + covariance);
                cost = cost.solves("/optimize", solves, each, "solves of the heading search");
            }
            (None, _) => {}
        }
        if let Some(stick_plan) = &stick_plan {
            // Each round planned the first bundle and simulated every bundle.
            let rounds = stick_plan.rounds as u64;
            cost = cost.solves("/stick", rounds * (plan_solves + bundles), falls, "falls of the stick's planning");
        }
        if uncertainty.is_some() {
            let solves = bundles * linearized_solves(&planned.scenario);
            cost = cost.solves("/uncertainty", solves, each, "solves of the linearized dispersion");
            if let Some(zone) = &request.zone {
                let per_draw = bundles * (LINEARIZED_DRAW_EVALUATIONS + evaluations_per_test(zone));
                cost =
                    cost.solves("/drop_zone", LINEARIZED_DRAWS as u64, per_draw, "draws tested against the drop zone");
                if optimize.is_some() {
                    let solves = bundles * linearized_solves(&planned.scenario);
                    cost = cost.solves("/drop_zone", solves, each, "solves of the best heading's dispersion");
                }
                if let Some(region) = request.region {
                    let draws = REGION_DRAWS as u64;
                    let drawn = bundles * LINEARIZED_DRAW_EVALUATIONS;
                    cost = cost.solves("/drop_zone", draws, drawn, "draws of the acceptability region");
                    let center = planned_center(&planned, stick_plan.as_ref());
                    let layout = RegionLayout::of(zone, region, checked.terrain.is_some(), center);
                    let test = bundles * evaluations_per_test(zone);
                    if let Some(samples) = layout.samples {
                        // Over terrain: each candidate's and each run-in sample's falls, and
                        // every draw tested there.
                        let candidates = (layout.grid.candidates() + samples) as u64;
                        cost = cost.solves(
                            "/region_spacing_m",
                            candidates * bundles,
                            falls,
                            "falls of the acceptability region's candidates",
                        );
                        cost = cost.solves(
                            "/region_spacing_m",
                            candidates * draws,
                            test,
                            "draws tested at the acceptability region's candidates",
                        );
                    } else {
                        // On the plane: per draw, row and bundle one crossing of the zone, and one
                        // more along the run-in.
                        let rows = layout.grid.rows as u64 + 1;
                        let what = "rows of the acceptability region and its window";
                        cost = cost.solves("/region_spacing_m", draws * rows, test, what);
                    }
                }
            }
        }
        if let Some(window) = window {
            let probable = if window.probability.is_some() { WINDOW_SOLVES + covariance } else { 0 };
            cost = cost.solves("/target_radius_m", WINDOW_SOLVES + probable, each, "solves of the release window");
        }
        Ok(Self { request, planned, stick_plan, cost })
    }

    fn cost(&self) -> &Cost {
        &self.cost
    }

    /// The answer: the plan (on the best heading when optimizing; of a stick, its first
    /// bundle's), its dispersion, window, stick and zone.
    fn answer(self, work: &Work) -> Result<ReleasePointResponse, Halt> {
        let Self {
            request: CheckedRelease { plan: checked, optimize, window, zone, region, stick },
            planned,
            stick_plan,
            ..
        } = self;
        let target = checked.request.target;
        // The stick dropped (the cargo alone without one).
        let dropped = stick.as_ref().map_or_else(|| Stick::single(checked.request.cargo.clone()), |(s, _)| s.clone());
        let (plan, stick_plan, optimization, best) = match (optimize, &checked.uncertainty, &zone) {
            (Some(Optimize { objective: Objective::DropZone, range }), Some(uncertainty), Some(zone)) => {
                let aim = stick.as_ref().map_or(Aim::First, |(_, aim)| *aim);
                let level = region.map_or(DEFAULT_PROBABILITY, |asked| asked.probability.value());
                let terrain_spacing_m = match (&checked.terrain, region) {
                    (Some(_), Some(asked)) => Some(Grid::over(zone, asked.spacing_m, TERRAIN_MAX_SIDE).spacing_m),
                    _ => None,
                };
                let search = ZoneSearch { stick: &dropped, aim, uncertainty, zone, level, terrain_spacing_m };
                let best = zone_heading(&checked.request, search, range, work)?;
                let optimization = OptimizationOutput {
                    heading_deg: view::values::bearing(best.best.heading_deg),
                    cep90_m: None,
                    probability_all_inside: Some(best.best.probability),
                    release_window_m: Some(best.best.window_m),
                    into_wind_heading_deg: best.into_wind.map(|h| view::values::bearing(h.heading_deg)),
                    into_wind_cep90_m: None,
                    into_wind_probability_all_inside: best.into_wind.map(|h| h.probability),
                    into_wind_release_window_m: best.into_wind.map(|h| h.window_m),
                    headings_evaluated: best.headings_evaluated,
                };
                let stick_plan = stick.is_some().then(|| best.plan.clone());
                (best.plan.plan, stick_plan, Some(optimization), None)
            }
            (Some(Optimize { range, .. }), Some(uncertainty), _) => {
                let best = optimal_heading(&checked.request, uncertainty, range, work)?;
                let optimization = OptimizationOutput {
                    heading_deg: view::values::bearing(best.heading_deg),
                    cep90_m: Some(best.dispersion.cep_around_target.cep90_m),
                    probability_all_inside: None,
                    release_window_m: None,
                    into_wind_heading_deg: best.into_wind.map(|h| view::values::bearing(h.heading_deg)),
                    into_wind_cep90_m: best.into_wind.map(|h| h.cep90_m),
                    into_wind_probability_all_inside: None,
                    into_wind_release_window_m: None,
                    headings_evaluated: best.headings_evaluated,
                };
                (best.plan, stick_plan, Some(optimization), Some(best.dispersion))
            }
            _ => (planned, stick_plan, None, None),
        };
        // The stick's dispersion around the target and the probabilities inside the zone; the
        // dispersion heading search's dispersion is its best's.
        let dispersed = match &checked.uncertainty {
            Some(u) if best.is_none() || zone.is_some() => {
                Some(stick_dispersion(&plan.scenario, u, &dropped, None, Some(target), zone.as_ref(), work)?)
            }
            _ => None,
        };
        let alternatives = alternatives(&plan.scenario, plan.impact.model, work)?;
        let mut response =
            view::release_point::release_point(&plan, &checked.request, &checked.placement, &alternatives)?;
        let dispersion = best.or_else(|| dispersed.as_ref().map(|d| d.bundles[0].dispersion.clone()));
        response.dispersion = dispersion.map(|d| checked.placement.dispersion(&d, &plan.scenario));
        response.optimization = optimization;
        let nominals: Vec<Vector2<f64>> = match &stick_plan {
            Some(stick_plan) => stick_plan.impacts.iter().map(|impact| impact.at.position.xy()).collect(),
            None => vec![plan.impact.at.position.xy()],
        };
        if let (Some(stick_plan), Some((stick, aim))) = (&stick_plan, &stick) {
            let exits: Vec<f64> = (0..stick.bundles().len()).map(|k| stick.exit_s(k)).collect();
            response.stick =
                Some(view::stick::planned(&checked.placement, stick_plan, &exits, *aim, dispersed.as_ref()));
            response.miss_distance_m = stick_plan.miss_m;
            if stick_plan.miss_m >= AIM_TOLERANCE_M {
                response.notes.push(format!(
                    "the stick's aimed impact lands {:.3} m from the target after {} rounds of planning",
                    stick_plan.miss_m, stick_plan.rounds
                ));
            }
        }
        response.drop_zone = zone.as_ref().map(|zone| {
            let inside = dispersed.as_ref().and_then(|d| d.inside.as_ref());
            view::zone::drop_zone(&checked.placement, zone, inside, &nominals, plan.velocity.xy())
        });
        if let Some(zone) = &zone {
            response.notes.extend(view::zone::outside_notes(zone, Some(target), &nominals, stick.is_some()));
        }
        if let (Some(zone), Some(asked), Some(dispersed)) = (&zone, region, &dispersed) {
            let over_terrain = checked.terrain.is_some();
            let (output, notes) =
                acceptability_region(&checked.placement, zone, dispersed, asked, &plan, over_terrain, work)?;
            response.acceptability_region = output;
            response.notes.extend(notes);
        }
        response.release_window = match window {
            Some(window) => Some(release_window_output(window, &checked, &plan, work)?),
            None => None,
        };
        if let Some(terrain) = &checked.terrain {
            let (impact, ridge_clearance_m) = work.ridge_clearance(&plan.scenario, plan.impact.model)?;
            response.terrain =
                view::terrain::met(Some(terrain), &checked.placement, &plan.scenario, &impact, ridge_clearance_m);
            response.iterations = Some(plan.iterations);
        }
        Ok(response)
    }
}

/// The candidates of an acceptability region: the grid, and over terrain the samples along the
/// run-in (on the plane the window is exact).
struct RegionLayout {
    grid: Grid,
    /// Over terrain: how many samples the run-in has.
    samples: Option<usize>,
}

impl RegionLayout {
    /// The layout for `zone` as `asked`, around the pattern's `center`.
    fn of(zone: &DropZone, asked: RegionAsked, over_terrain: bool, center: Vector2<f64>) -> Self {
        let max_side = if over_terrain { TERRAIN_MAX_SIDE } else { MAX_SIDE };
        let grid = Grid::over(zone, asked.spacing_m, max_side);
        let samples = over_terrain.then(|| 2 * (reach_m(zone, center) / grid.spacing_m).ceil() as usize + 1);
        Self { grid, samples }
    }
}

/// The planned pattern's centre (see [`pattern_center`]): of a stick's nominal impacts, else the
/// plan's impact.
fn planned_center(plan: &ReleasePlan, stick_plan: Option<&StickPlan>) -> Vector2<f64> {
    let impacts: Vec<Vector2<f64>> = match stick_plan {
        Some(stick_plan) => stick_plan.impacts.iter().map(|impact| impact.at.position.xy()).collect(),
        None => vec![plan.impact.at.position.xy()],
    };
    pattern_center(&impacts).unwrap_or_else(|| plan.impact.at.position.xy())
}

/// The acceptability region of `dispersed` (a stick's linearized dispersion, released as `plan`
/// is) into `zone`: one set of draws counted over the grid of candidates and along the run-in,
/// rigidly on the plane, from each candidate's own falls over terrain; none without a
/// linearized distribution.
fn acceptability_region(
    placement: &Placement,
    zone: &DropZone,
    dispersed: &StickDispersion,
    asked: RegionAsked,
    plan: &ReleasePlan,
    over_terrain: bool,
    work: &Work,
) -> Result<(Option<AcceptabilityRegionOutput>, Vec<String>), Halt> {
    let Some(linear) = &dispersed.linear else { return Ok((None, Vec::new())) };
    let draws = linear.sample(REGION_DRAWS, REGION_SEED);
    spend_tests(work, zone, 0, draws.impacts.len() as u64)?;
    let nominals: Vec<Vector2<f64>> =
        dispersed.bundles.iter().map(|bundle| bundle.dispersion.nominal.at.position.xy()).collect();
    let center = pattern_center(&nominals).unwrap_or_else(|| plan.impact.at.position.xy());
    let level = asked.probability.value();
    let layout = RegionLayout::of(zone, asked, over_terrain, center);
    let track = plan.velocity.xy();
    let direction = (track.norm() > 0.0).then(|| track.normalize());
    let mut notes = Vec::new();
    let (region, window) = if over_terrain {
        let bundles = &dispersed.bundles;
        let region = Region::simulated(zone, &draws, bundles, center, layout.grid, work)?;
        let window = match direction {
            Some(direction) => along_simulated(zone, &draws, bundles, direction, level, layout.grid.spacing_m, work)?,
            None => Vec::new(),
        };
        notes.push(format!(
            "over terrain each of the acceptability region's candidates is simulated (every bundle's nominal fall \
             from it, with the errors linearized at the planned release), on at most {TERRAIN_MAX_SIDE} candidates \
             a side, and its window is sampled every {:.2} m along the run-in",
            layout.grid.spacing_m
        ));
        (region, window)
    } else {
        let region = Region::count(zone, &draws, center, layout.grid);
        let window = direction.map_or_else(Vec::new, |direction| along(zone, &draws, direction, level));
        // Per draw, row and bundle one crossing of the zone; the window's crossings once more.
        let crossings = draws.impacts.len() as u64 * (layout.grid.rows as u64 + 1);
        spend_tests(work, zone, crossings, 0)?;
        (region, window)
    };
    let release = plan.scenario.position().xy();
    let (output, more) =
        view::zone::acceptability_region(placement, &region, level, asked.spacing_m, release, track, &window);
    notes.extend(more);
    Ok((Some(output), notes))
}

/// The release window around `plan`.
fn release_window_output(
    window: WindowAsked,
    checked: &CheckedPlan,
    plan: &ReleasePlan,
    work: &Work,
) -> Result<ReleaseWindowOutput, Halt> {
    let target = checked.request.target;
    let exact = release_window(plan, target, window.radius, work)?;
    let probable = match (&checked.uncertainty, window.probability) {
        (Some(uncertainty), Some(probability)) => {
            Some(probable_release_window(plan, target, window.radius, uncertainty, probability, work)?)
        }
        _ => None,
    };
    Ok(ReleaseWindowOutput {
        target_radius_m: window.radius.m(),
        exact: exact.as_ref().map(view::values::window),
        probability: probable.as_ref().map(|p| p.probability),
        probable: probable.as_ref().and_then(|p| p.window.as_ref()).map(view::values::window),
        best_probability: probable.as_ref().map(|p| p.best_probability),
    })
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use serde_json::json;

    use super::*;
    use crate::api::openapi::examples;

    /// The work a request counts as it runs against what its cost charged: the heavy pool times
    /// jobs by what they count, so a job counting far less than its charge would make the pool
    /// believe itself slower than it is (and refuse large requests on an idle server).
    fn counted_and_charged(body: serde_json::Value) -> (u64, u64) {
        let request: ReleasePointRequest = serde_json::from_value(body).expect("a request");
        let settings = Settings { max_trajectory_points: 10_000, terrain: Arc::default() };
        let Ok(prepared) = Prepared::prepare(&request, &settings, &Work::unlimited()) else { panic!("not prepared") };
        let charged = prepared.cost().evaluations();
        let work = Work::unlimited();
        assert!(prepared.answer(&work).is_ok(), "not answered");
        (work.spent(), charged)
    }

    #[test]
    fn a_zones_and_a_regions_work_is_counted_as_it_was_charged() {
        let mut body = examples::release_point_local();
        body["uncertainty"] = json!({"wind_mps": 1.0, "release_timing_s": 0.3});
        body["stick"] = json!({"count": 3, "interval_s": 1});
        body["drop_zone"] = json!({"points": [
            {"east_m": 900, "north_m": 400}, {"east_m": 1100, "north_m": 400},
            {"east_m": 1100, "north_m": 600}, {"east_m": 900, "north_m": 600}
        ]});
        let (counted, charged) = counted_and_charged(body.clone());
        // The zone's draws and the region's rows are most of it: millions, not the falls' few
        // hundred thousand.
        assert!(charged > 4_000_000, "{charged}");
        assert!(counted * 10 >= charged * 9 && counted <= charged, "{counted} counted against {charged} charged");
        body["optimize"] = json!("drop_zone");
        let (counted, charged) = counted_and_charged(body);
        assert!(counted * 2 >= charged && counted <= charged, "{counted} counted against {charged} charged");
    }
}
