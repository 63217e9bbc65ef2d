//! The release heading that minimises the landing dispersion.
//!
//! The aircraft can fly any heading at a given airspeed. For each heading, [`plan`] computes
//! the release point onto the target, and the objective is the CEP90 around the target of the
//! linearized dispersion of that release (see [`crate::ballistics::uncertainty::dispersion`]). The search scans the
//! allowed headings every [`COARSE_STEP_DEG`] at most (in parallel), then refines around the
//! best by golden-section search to [`TOLERANCE_DEG`]. Headings the planner refuses (a ground
//! speed beyond the model's range, say) are skipped; if every heading is refused, the first
//! heading's error is returned.
//!
//! The timing error moves the impact by the ground velocity times the delay, so when it
//! dominates, the best heading is the one with the lowest ground speed: into the wind.

use rayon::prelude::*;

use super::planner::{Approach, PlanRequest, ReleasePlan, plan};
use crate::ballistics::model::limits::{self, Param, ParamError, Part};
use crate::ballistics::model::wind;
use crate::ballistics::solve::minimum::golden_section;
use crate::ballistics::solve::outcome::{Impact, Model};
use crate::ballistics::solve::work::Work;
use crate::ballistics::uncertainty::dispersion::{self, Dispersion, DispersionError};
use crate::ballistics::uncertainty::inputs::Uncertainty;

/// Largest spacing of the coarse scan, degrees.
pub const COARSE_STEP_DEG: f64 = 10.0;
/// Width of the final bracket of the refinement, degrees.
pub const TOLERANCE_DEG: f64 = 0.01;
/// Below this wind speed at release height there is no into-the-wind heading, m/s.
const CALM_MPS: f64 = 1e-6;

/// A clockwise arc of headings, from `from_deg` to `to_deg` inclusive (it may wrap through
/// north; equal ends allow that heading alone).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeadingRange {
    from_deg: f64,
    to_deg: f64,
}

impl HeadingRange {
    /// The arc from `from_deg` clockwise to `to_deg`, both bearings in `[0, 360)`. Errors name
    /// [`Param::FromDeg`] and [`Param::ToDeg`].
    pub fn new(from_deg: f64, to_deg: f64) -> Result<Self, Vec<ParamError>> {
        let errors: Vec<ParamError> =
            [limits::check_bearing(Param::FromDeg, from_deg), limits::check_bearing(Param::ToDeg, to_deg)]
                .into_iter()
                .filter_map(Result::err)
                .collect();
        if errors.is_empty() { Ok(Self { from_deg, to_deg }) } else { Err(errors) }
    }

    /// Start of the arc, degrees true.
    pub fn from_deg(&self) -> f64 {
        self.from_deg
    }

    /// End of the arc, degrees true.
    pub fn to_deg(&self) -> f64 {
        self.to_deg
    }

    /// Width of the arc, degrees in `[0, 360)`.
    pub fn width_deg(&self) -> f64 {
        (self.to_deg - self.from_deg).rem_euclid(360.0)
    }

    /// Whether `heading_deg` lies on the arc.
    pub fn contains(&self, heading_deg: f64) -> bool {
        (heading_deg - self.from_deg).rem_euclid(360.0) <= self.width_deg()
    }
}

/// The CEP90 of one heading.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeadingCep {
    /// Heading, degrees true.
    pub heading_deg: f64,
    /// CEP90 around the target of the linearized dispersion, m.
    pub cep90_m: f64,
}

/// The heading with the smallest dispersion, its plan, and the into-the-wind heading's figure.
#[derive(Debug, Clone, PartialEq)]
pub struct OptimalRelease {
    /// The best heading, degrees true.
    pub heading_deg: f64,
    /// The release plan flown on that heading.
    pub plan: ReleasePlan,
    /// Its linearized dispersion around the target, with the full error budget.
    pub dispersion: Dispersion,
    /// The into-the-wind heading (from the wind at release height) and its CEP90, for
    /// comparison, whether or not it is in the allowed range; `None` in calm air or when the
    /// planner refuses that heading.
    pub into_wind: Option<HeadingCep>,
    /// How many headings were evaluated.
    pub headings_evaluated: usize,
}

/// Searches the headings of `request` (its approach must be [`Approach::Heading`]; the heading
/// there is ignored) within `range` (`None`: all) for the release that minimises CEP90 around
/// `request.target` under `uncertainty`. The plans use `request.model`; the dispersion always
/// uses the numerical model.
pub fn optimal_heading(
    request: &PlanRequest,
    uncertainty: &Uncertainty,
    range: Option<HeadingRange>,
    work: &Work,
) -> Result<OptimalRelease, DispersionError> {
    let Approach::Heading { airspeed_mps, .. } = request.aircraft.approach else {
        return Err(aircraft_velocity(
            "optimizing the heading needs an airspeed and heading, not a ground speed and track",
        )
        .into());
    };
    let Scan { start, width, step, count, full_circle } = Scan::of(range);
    let heading_at = |offset: f64| (start + offset).rem_euclid(360.0);
    let objective = |heading_deg: f64| evaluate(request, airspeed_mps, heading_deg, uncertainty, work);

    // Coarse scan: offsets from the start of the arc.
    let offsets: Vec<f64> = (0..count).map(|i| i as f64 * step).collect();
    let scan: Vec<Result<f64, DispersionError>> = offsets.par_iter().map(|&o| objective(heading_at(o))).collect();
    let mut evaluated = scan.len();
    let mut best: Option<(f64, f64)> = None;
    let mut first_error = None;
    for (offset, result) in offsets.iter().zip(scan) {
        match result {
            Ok(cep) if best.is_none_or(|(_, b)| cep < b) => best = Some((*offset, cep)),
            Ok(_) => {}
            Err(error @ DispersionError::Invalid(_)) => {
                first_error.get_or_insert(error);
            }
            Err(error) => return Err(error),
        }
    }
    let Some((best_offset, best_cep)) = best else {
        return Err(first_error.unwrap_or_else(|| aircraft_velocity("no heading to search").into()));
    };

    // Golden-section refinement inside the neighbouring scan points (clipped to the arc).
    let (lo, hi) = if full_circle {
        (best_offset - step, best_offset + step)
    } else {
        ((best_offset - step).max(0.0), (best_offset + step).min(width))
    };
    let mut best = (best_offset, best_cep);
    let mut f = |offset: f64| -> Result<f64, DispersionError> {
        evaluated += 1;
        match objective(heading_at(offset)) {
            Ok(cep) => {
                if cep < best.1 {
                    best = (offset, cep);
                }
                Ok(cep)
            }
            Err(DispersionError::Invalid(_)) => Ok(f64::INFINITY),
            Err(error) => Err(error),
        }
    };
    if hi - lo > TOLERANCE_DEG {
        golden_section(&mut f, (lo, hi), |lo, hi| hi - lo > TOLERANCE_DEG)?;
    }
    let heading_deg = heading_at(best.0);

    let release = plan(&with_heading(request, airspeed_mps, heading_deg), work)?;
    let dispersion = dispersion::linearized(&release.scenario, uncertainty, Some(request.target), work)?;
    let into_wind = match into_wind_heading(request) {
        Some(heading) => {
            evaluated += 1;
            match evaluate(request, airspeed_mps, heading, uncertainty, work) {
                Ok(cep90_m) => Some(HeadingCep { heading_deg: heading, cep90_m }),
                Err(DispersionError::Invalid(_)) => None,
                Err(error) => return Err(error),
            }
        }
        None => None,
    };
    Ok(OptimalRelease { heading_deg, plan: release, dispersion, into_wind, headings_evaluated: evaluated })
}

/// The into-the-wind heading of `request`: where the wind at release height comes from
/// (`None` in calm air).
pub(super) fn into_wind_heading(request: &PlanRequest) -> Option<f64> {
    let release_wind = request.environment.wind().at(request.aircraft.up_m);
    (release_wind.norm() > CALM_MPS).then(|| wind::from_direction_deg(release_wind))
}

/// The coarse scan of a heading range: the arc's start and width, the scan's spacing and count.
pub(super) struct Scan {
    pub(super) start: f64,
    pub(super) width: f64,
    pub(super) step: f64,
    pub(super) count: usize,
    pub(super) full_circle: bool,
}

impl Scan {
    /// The scan of `range` (`None`: the full circle).
    pub(super) fn of(range: Option<HeadingRange>) -> Self {
        let (start, width) = match range {
            Some(range) => (range.from_deg, range.width_deg()),
            None => (0.0, 360.0),
        };
        let full_circle = range.is_none();
        let intervals = (width / COARSE_STEP_DEG).ceil().max(if width > 0.0 { 2.0 } else { 0.0 }) as usize;
        let step = if intervals > 0 { width / intervals as f64 } else { 0.0 };
        let count = if full_circle { intervals } else { intervals + 1 };
        Self { start, width, step, count, full_circle }
    }
}

/// At most how many headings [`optimal_heading`] evaluates over `range`: the coarse scan, the
/// golden-section refinement over a bracket of two scan spacings, and the into-the-wind heading.
/// Each evaluation plans a release (two solves) and differentiates it (two solves per uncertain
/// input); the final heading is planned and its dispersion linearized once more.
pub fn heading_evaluations(range: Option<HeadingRange>) -> usize {
    let scan = Scan::of(range);
    let ratio = 0.5 * (5f64.sqrt() - 1.0);
    let mut bracket = 2.0 * scan.step;
    let mut golden = 0;
    if bracket > TOLERANCE_DEG {
        golden = 2;
        while bracket > TOLERANCE_DEG {
            bracket *= ratio;
            golden += 1;
        }
    }
    scan.count + golden + 1
}

/// CEP90 around the target of the release planned on `heading_deg`.
fn evaluate(
    request: &PlanRequest,
    airspeed_mps: f64,
    heading_deg: f64,
    uncertainty: &Uncertainty,
    work: &Work,
) -> Result<f64, DispersionError> {
    let release = plan(&with_heading(request, airspeed_mps, heading_deg), work)?;
    let nominal = numerical_impact(&release, work)?;
    dispersion::linearized_cep90(&release.scenario, &nominal, uncertainty, request.target, work)
}

/// `request` flown at `airspeed_mps` on `heading_deg`.
pub(super) fn with_heading(request: &PlanRequest, airspeed_mps: f64, heading_deg: f64) -> PlanRequest {
    let mut request = request.clone();
    request.aircraft.approach = Approach::Heading { airspeed_mps, heading_deg: Some(heading_deg) };
    request
}

/// The plan's impact under the numerical model (simulated again if it was planned otherwise).
fn numerical_impact(release: &ReleasePlan, work: &Work) -> Result<Impact, DispersionError> {
    if release.impact.model == Model::Numerical {
        Ok(release.impact.clone())
    } else {
        Ok(work.simulate(&release.scenario, Model::Numerical)?)
    }
}

/// An error about the aircraft's velocity as a whole.
fn aircraft_velocity(message: &str) -> ParamError {
    ParamError::new(Param::Whole, message).within(Part::Velocity).within(Part::Aircraft)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ballistics::testing::*;
    use crate::ballistics::*;

    #[test]
    fn ranges_wrap_through_north() {
        let range = HeadingRange::new(350.0, 20.0).unwrap();
        assert_eq!(range.width_deg(), 30.0);
        assert!(range.contains(355.0) && range.contains(0.0) && range.contains(20.0));
        assert!(!range.contains(21.0) && !range.contains(349.0));
        let errors = HeadingRange::new(360.0, -1.0).unwrap_err();
        assert_eq!(errors.len(), 2);
        assert_eq!(HeadingRange::new(90.0, 90.0).unwrap().width_deg(), 0.0);
    }

    fn bearing_difference(a: f64, b: f64) -> f64 {
        let d = (a - b).rem_euclid(360.0);
        d.min(360.0 - d)
    }

    #[test]
    fn with_timing_dominant_the_best_heading_is_into_the_wind() {
        // Wind 8 m/s from 240 degrees at every height; 1 s of timing error against a little wind.
        let wind = Wind::constant_from(8.0, 240.0).unwrap();
        let request = heading_request(30.0, wind);
        let uncertainty =
            Uncertainty::new(Sigmas { release_timing_s: 1.0, wind_mps: 0.2, ..Sigmas::default() }).unwrap();
        let best = optimal_heading(&request, &uncertainty, None, &Work::unlimited()).unwrap();
        assert!(bearing_difference(best.heading_deg, 240.0) < 1.0, "heading {}", best.heading_deg);
        let into_wind = best.into_wind.unwrap();
        assert!((into_wind.heading_deg - 240.0).abs() < 1e-9);
        assert!(best.dispersion.cep_around_target.cep90_m <= into_wind.cep90_m + 1e-9);
        assert!(relative(best.dispersion.cep_around_target.cep90_m, into_wind.cep90_m) < 1e-3);
        // The lowest ground speed: airspeed minus wind.
        assert!((best.plan.ground_speed_mps - 22.0).abs() < 0.01, "{}", best.plan.ground_speed_mps);
        assert!(best.plan.miss_distance_m < 1e-6);
        assert_eq!(best.dispersion.target, request.target);
        // The full circle: 36 coarse headings, 18 of the golden-section refinement, into the wind.
        assert_eq!(best.headings_evaluated, 55);
        assert_eq!(heading_evaluations(None), best.headings_evaluated);
        // Downwind is much worse: 38 m/s against 22 m/s of ground speed.
        let mut downwind = request.clone();
        downwind.aircraft.approach = Approach::Heading { airspeed_mps: 30.0, heading_deg: Some(60.0) };
        let downwind = plan(&downwind, &Work::unlimited()).unwrap();
        let downwind = linearized(&downwind.scenario, &uncertainty, Some(request.target), &Work::unlimited()).unwrap();
        assert!(downwind.cep_around_target.cep90_m > 1.5 * into_wind.cep90_m);
    }

    #[test]
    fn a_heading_range_bounds_the_search() {
        let wind = Wind::constant_from(8.0, 240.0).unwrap();
        let request = heading_request(30.0, wind);
        let uncertainty = Uncertainty::new(Sigmas { release_timing_s: 1.0, ..Sigmas::default() }).unwrap();
        // Into the wind is excluded: the best allowed heading is the end nearer to it.
        let range = HeadingRange::new(300.0, 30.0).unwrap();
        let best = optimal_heading(&request, &uncertainty, Some(range), &Work::unlimited()).unwrap();
        assert!(range.contains(best.heading_deg));
        assert!(bearing_difference(best.heading_deg, 300.0) < 0.05, "heading {}", best.heading_deg);
        // The refinement's bracket is clipped at the arc's end, so the count is an upper bound here.
        assert!(best.headings_evaluated <= heading_evaluations(Some(range)));
        assert!(best.into_wind.unwrap().cep90_m < best.dispersion.cep_around_target.cep90_m);
        // A single allowed heading.
        let only =
            optimal_heading(&request, &uncertainty, Some(HeadingRange::new(90.0, 90.0).unwrap()), &Work::unlimited())
                .unwrap();
        assert_eq!(only.heading_deg, 90.0);
        // A track approach cannot be optimized.
        let mut track = request;
        track.aircraft.approach = Approach::Track { ground_speed_mps: 20.0, track_deg: None };
        assert!(matches!(
            optimal_heading(&track, &uncertainty, None, &Work::unlimited()),
            Err(DispersionError::Invalid(_))
        ));
    }

    #[test]
    fn with_an_ensemble_the_heading_search_weighs_the_cep90_it_reports() {
        let members = vec![
            Wind::constant_from(4.0, 240.0).unwrap(),
            Wind::constant_from(9.0, 260.0).unwrap(),
            Wind::constant_from(6.0, 200.0).unwrap(),
        ];
        let request = heading_request(30.0, Wind::ensemble(members, None).unwrap());
        let uncertainty = Uncertainty::new(Sigmas { release_timing_s: 0.5, ..Sigmas::default() }).unwrap();
        let best = optimal_heading(&request, &uncertainty, None, &Work::unlimited()).unwrap();
        // The objective at the heading into the wind, against the dispersion answered for it.
        let into_wind = best.into_wind.unwrap();
        let mut heading = request.clone();
        heading.aircraft.approach = Approach::Heading { airspeed_mps: 30.0, heading_deg: Some(into_wind.heading_deg) };
        let release = planned(&heading);
        let reported = linearized(&release.scenario, &uncertainty, Some(request.target), &Work::unlimited()).unwrap();
        assert!(
            relative(into_wind.cep90_m, reported.cep_around_target.cep90_m) < 1e-9,
            "{} searched, {} reported",
            into_wind.cep90_m,
            reported.cep_around_target.cep90_m
        );
    }
}
