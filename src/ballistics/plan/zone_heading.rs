//! The release heading that gives a stick the best chance of landing inside a drop zone.
//!
//! For each heading, [`plan_stick`] puts the stick's aimed impact on the target, the bundles'
//! linearized joint impacts are drawn ([`REGION_DRAWS`], seeded), and the heading scores the share
//! of draws in which every bundle lands inside the zone from the planned green light; ties (often
//! at 1 for a roomy zone) go to the longer release window along the run-in at the level asked for
//! (exact on the plane; over terrain sampled, each sample's falls simulated).
//! The score is a step function of the heading (a share of fixed draws), so the search scans:
//! every [`COARSE_STEP_DEG`](super::optimal::COARSE_STEP_DEG) at most over the range, then every [`FINE_STEP_DEG`] within one coarse
//! step either side of the best.

use rayon::prelude::*;

use super::optimal::{HeadingRange, Scan, into_wind_heading, with_heading};
use super::planner::{Approach, PlanRequest};
use super::stick::{Aim, StickPlan, plan_stick};
use crate::ballistics::model::limits::{Param, ParamError, Part};
use crate::ballistics::model::stick::Stick;
use crate::ballistics::model::zone::DropZone;
use crate::ballistics::solve::work::Work;
use crate::ballistics::uncertainty::dispersion::DispersionError;
use crate::ballistics::uncertainty::inputs::Uncertainty;
use crate::ballistics::uncertainty::inside::spend_tests;
use crate::ballistics::uncertainty::region::{REGION_DRAWS, REGION_SEED, along, along_simulated};
use crate::ballistics::uncertainty::stick::stick_dispersion;

/// Spacing of the fine scan around the coarse scan's best, degrees.
pub const FINE_STEP_DEG: f64 = 1.0;

/// How one heading does.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ZoneScore {
    /// Heading, degrees true.
    pub heading_deg: f64,
    /// The share of the draws in which every bundle lands inside the zone.
    pub probability: f64,
    /// The release window's length along the run-in at the level asked for, m (0: none).
    pub window_m: f64,
}

impl ZoneScore {
    /// Whether it does better than `other`: more likely inside, or as likely with a longer window.
    fn beats(&self, other: &Self) -> bool {
        self.probability > other.probability
            || (self.probability == other.probability && self.window_m > other.window_m)
    }
}

/// The best heading for a zone, its stick's plan, and the into-the-wind heading's score.
#[derive(Debug, Clone, PartialEq)]
pub struct ZoneRelease {
    /// The stick planned on the best heading.
    pub plan: StickPlan,
    /// The best heading's score.
    pub best: ZoneScore,
    /// The into-the-wind heading's (from the wind at release height), whether or not it is in
    /// the range; `None` in calm air or when the planner refuses it.
    pub into_wind: Option<ZoneScore>,
    /// How many headings were evaluated.
    pub headings_evaluated: usize,
}

/// What the search asks of each heading.
#[derive(Debug, Clone, Copy)]
pub struct ZoneSearch<'a> {
    /// The stick dropped.
    pub stick: &'a Stick,
    /// Which impact of the stick goes on the target.
    pub aim: Aim,
    /// The uncertainty of the inputs.
    pub uncertainty: &'a Uncertainty,
    /// The zone.
    pub zone: &'a DropZone,
    /// The level of the release window, in (0, 1).
    pub level: f64,
    /// Over terrain, the spacing of the release window's samples along the run-in, m (each
    /// simulated; on the plane the window is exact).
    pub terrain_spacing_m: Option<f64>,
}

/// Searches the headings of `request` (its approach must be [`Approach::Heading`]; the heading
/// there is ignored) within `range` (`None`: all) for the release of `search.stick` most likely to
/// land every bundle inside `search.zone`. Headings the planner refuses are skipped; if every one
/// is, the first one's error is returned.
pub fn zone_heading(
    request: &PlanRequest,
    search: ZoneSearch<'_>,
    range: Option<HeadingRange>,
    work: &Work,
) -> Result<ZoneRelease, DispersionError> {
    let Approach::Heading { airspeed_mps, .. } = request.aircraft.approach else {
        return Err(ParamError::new(
            Param::Whole,
            "optimizing the heading needs an airspeed and heading, not a ground speed and track",
        )
        .within(Part::Velocity)
        .within(Part::Aircraft)
        .into());
    };
    let Scan { start, width, step, count, full_circle } = Scan::of(range);
    let evaluate = |offset: f64| {
        let heading_deg = (start + offset).rem_euclid(360.0);
        evaluate(&with_heading(request, airspeed_mps, heading_deg), heading_deg, search, work)
    };
    let coarse: Vec<f64> = (0..count).map(|i| i as f64 * step).collect();
    let (best, mut evaluated, first_error) = best_of(&coarse, &evaluate)?;
    let Some(mut best) = best else {
        return Err(first_error.unwrap_or_else(|| ParamError::new(Param::Whole, "no heading to search").into()));
    };
    let fine: Vec<f64> = (1..=(step / FINE_STEP_DEG).floor() as usize)
        .flat_map(|i| [best.0 - i as f64 * FINE_STEP_DEG, best.0 + i as f64 * FINE_STEP_DEG])
        .filter(|offset| full_circle || (0.0..=width).contains(offset))
        .collect();
    let (finer, more, _) = best_of(&fine, &evaluate)?;
    evaluated += more;
    if let Some(finer) = finer
        && finer.1.beats(&best.1)
    {
        best = finer;
    }
    let (_, best, plan) = best;
    let into_wind = match into_wind_heading(request) {
        Some(heading) => {
            evaluated += 1;
            match evaluate((heading - start).rem_euclid(360.0)) {
                Ok((score, _)) => Some(score),
                Err(DispersionError::Invalid(_)) => None,
                Err(error) => return Err(error),
            }
        }
        None => None,
    };
    Ok(ZoneRelease { plan, best, into_wind, headings_evaluated: evaluated })
}

/// A heading of the scan: its offset from the range's start, its score and its plan.
type Scored = (f64, ZoneScore, StickPlan);

/// The best of the headings at `offsets` (in parallel; ties to the first), how many were
/// evaluated and the first refusal.
fn best_of(
    offsets: &[f64],
    evaluate: &(impl Fn(f64) -> Result<(ZoneScore, StickPlan), DispersionError> + Sync),
) -> Result<(Option<Scored>, usize, Option<DispersionError>), DispersionError> {
    let results: Vec<_> = offsets.par_iter().map(|&offset| evaluate(offset)).collect();
    let mut best: Option<Scored> = None;
    let mut first_error = None;
    for (&offset, result) in offsets.iter().zip(results) {
        match result {
            Ok((score, plan)) if best.as_ref().is_none_or(|(_, b, _)| score.beats(b)) => {
                best = Some((offset, score, plan));
            }
            Ok(_) => {}
            Err(error @ DispersionError::Invalid(_)) => {
                first_error.get_or_insert(error);
            }
            Err(error) => return Err(error),
        }
    }
    Ok((best, offsets.len(), first_error))
}

/// The score of the stick planned for `request` (on `heading_deg`), and its plan.
fn evaluate(
    request: &PlanRequest,
    heading_deg: f64,
    search: ZoneSearch<'_>,
    work: &Work,
) -> Result<(ZoneScore, StickPlan), DispersionError> {
    let plan = plan_stick(request, search.stick, search.aim, work)?;
    let scenario = &plan.plan.scenario;
    let dispersed = stick_dispersion(scenario, search.uncertainty, search.stick, None, None, None, work)?;
    let linear = dispersed.linear.as_ref().ok_or_else(|| ParamError::new(Param::Whole, "no linearized dispersion"))?;
    let draws = linear.sample(REGION_DRAWS, REGION_SEED);
    // The draws, each tested at the green light and crossed along the run-in on the plane.
    let tests = draws.impacts.len() as u64;
    let crossed = if search.terrain_spacing_m.is_none() { tests } else { 0 };
    spend_tests(work, search.zone, tests + crossed, tests)?;
    let inside = draws
        .impacts
        .chunks_exact(draws.bundles.max(1))
        .filter(|pattern| pattern.iter().all(|&at| search.zone.contains(at)))
        .count();
    let track = plan.plan.velocity.xy();
    let intervals = match (track.norm() > 0.0, search.terrain_spacing_m) {
        (false, _) => Vec::new(),
        (true, None) => along(search.zone, &draws, track.normalize(), search.level),
        (true, Some(spacing_m)) => {
            let bundles = &dispersed.bundles;
            along_simulated(search.zone, &draws, bundles, track.normalize(), search.level, spacing_m, work)?
        }
    };
    let window_m = intervals.first().zip(intervals.last()).map_or(0.0, |(first, last)| last.1 - first.0);
    let probability = if draws.is_empty() { 0.0 } else { inside as f64 / draws.len() as f64 };
    Ok((ZoneScore { heading_deg, probability, window_m }, plan))
}

/// At most how many headings [`zone_heading`] evaluates over `range`: the coarse scan, the fine
/// scan around its best and the into-the-wind heading.
pub fn zone_heading_evaluations(range: Option<HeadingRange>) -> usize {
    let scan = Scan::of(range);
    scan.count + 2 * (scan.step / FINE_STEP_DEG).floor() as usize + 1
}
