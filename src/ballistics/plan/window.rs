//! The release window: how early or late a release may happen and still land near the target.
//!
//! Along the run-in, a release at an along-track offset `s` from the planned release point
//! (negative: before it, i.e. earlier) happens `s / ground_speed` seconds off the planned time,
//! at the planned release point plus `s` metres along the ground track and, for a climbing or
//! descending aircraft, `vertical_speed * s / ground_speed` metres higher, with the planned
//! velocity. (A hovering aircraft has no time offset; its window is along the track direction
//! at the planned height.) A release that would leave the model's range (below the ground, say)
//! counts as landing outside.
//!
//! - [`release_window`] (exact inputs): the offsets where the simulated impact lies within the
//!   radius of the target. In level flight the fall's displacement does not depend on where the
//!   release happens, so the impact moves exactly with the offset; in general each candidate
//!   offset is simulated.
//! - [`probable_release_window`] (under an [`Uncertainty`]): the offsets where the probability
//!   of landing within the radius is at least the requested probability, the impact point being
//!   normally distributed around the simulated impact of that offset with the linearized
//!   covariance of the planned release (the same for every offset in level flight; for a
//!   climbing or descending release the change of the covariance across the window is
//!   neglected).
//!
//! Both windows are searched outward from the offset that brings the impact closest to the
//! target (in level flight), expanding until a release lands outside, then bisecting to 1e-9 m.
//! The window is taken as one interval around that offset: the probability falls off
//! monotonically on both sides of it for a normal distribution (Anderson's theorem).

use nalgebra::{Matrix2, Vector2, Vector3};

use super::planner::ReleasePlan;
use crate::ballistics::model::limits::{Limit, Param, ParamError};
use crate::ballistics::model::scenario::ReleaseVelocity;
use crate::ballistics::model::wind;
use crate::ballistics::solve::work::Work;
use crate::ballistics::uncertainty::dispersion::{self, DispersionError};
use crate::ballistics::uncertainty::inputs::Uncertainty;
use crate::ballistics::uncertainty::normal2d;

/// The required landing radius around the target.
pub const TARGET_RADIUS_M: Limit =
    Limit { param: Param::TargetRadiusM, min: 0.0, min_inclusive: false, max: 100_000.0 };

/// Solves a window search takes, as a planning figure: two probes of the start, then for each
/// edge a few doublings of the step and about 40 bisections down to 1e-9 m. (A probable window
/// adds the linearized covariance: two solves per uncertain input.)
pub const WINDOW_SOLVES: u64 = 100;

/// A checked required landing radius.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LandingRadius(f64);

impl LandingRadius {
    /// A radius in (0, 100 km]; the error names `target_radius_m`.
    pub fn new(radius_m: f64) -> Result<Self, ParamError> {
        TARGET_RADIUS_M.check(radius_m).map(Self)
    }

    /// The radius, m.
    pub fn m(&self) -> f64 {
        self.0
    }
}

/// A checked probability strictly between 0 and 1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Probability(f64);

impl Probability {
    /// `p` in (0, 1); the error names `probability`.
    pub fn new(p: f64) -> Result<Self, ParamError> {
        if p.is_finite() && p > 0.0 && p < 1.0 {
            Ok(Self(p))
        } else {
            Err(ParamError::new(Param::Probability, format!("must be a finite number in (0, 1), got {p}")))
        }
    }

    /// The probability.
    pub fn value(&self) -> f64 {
        self.0
    }
}

/// An interval of along-track release offsets from the planned release point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Window {
    /// Earliest release, as an along-track offset from the planned release point, m
    /// (negative: before it).
    pub start_m: f64,
    /// Latest release, as an along-track offset, m.
    pub end_m: f64,
    /// Earliest release, as a time offset from the planned release, s (`None` while hovering).
    pub start_s: Option<f64>,
    /// Latest release, as a time offset, s (`None` while hovering).
    pub end_s: Option<f64>,
}

impl Window {
    /// Length of the window along the track, m.
    pub fn length_m(&self) -> f64 {
        self.end_m - self.start_m
    }

    /// Duration of the window, s (`None` while hovering).
    pub fn duration_s(&self) -> Option<f64> {
        self.start_s.zip(self.end_s).map(|(start, end)| end - start)
    }
}

/// The release window at a probability.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProbableWindow {
    /// The requested probability of landing within the radius.
    pub probability: f64,
    /// The along-track offset the window is searched from (closest approach to the target), m.
    pub best_offset_m: f64,
    /// The probability of landing within the radius when released at that offset: the best
    /// the run-in can do.
    pub best_probability: f64,
    /// The offsets with at least the requested probability; `None` when even the best offset
    /// falls short of it.
    pub window: Option<Window>,
}

/// The window of along-track offsets around `plan`'s release point from which a release with
/// exact inputs lands within `radius` of `target`; `None` when no offset does. Impacts use the
/// plan's model.
pub fn release_window(
    plan: &ReleasePlan,
    target: Vector2<f64>,
    radius: LandingRadius,
    work: &Work,
) -> Result<Option<Window>, DispersionError> {
    let run_in = RunIn::new(plan, target, work)?;
    let inside = |s: f64| -> Result<bool, DispersionError> {
        Ok(run_in.impact(s)?.is_some_and(|impact| (impact - target).norm() <= radius.0))
    };
    let start = if inside(run_in.best_offset)? {
        run_in.best_offset
    } else if inside(0.0)? {
        0.0
    } else {
        return Ok(None);
    };
    run_in.window(start, radius.0, inside).map(Some)
}

/// The window of along-track offsets around `plan`'s release point from which a release lands
/// within `radius` of `target` with at least `probability` under `uncertainty` (see the module
/// documentation for the model). Impacts use the plan's model, the covariance the numerical one.
pub fn probable_release_window(
    plan: &ReleasePlan,
    target: Vector2<f64>,
    radius: LandingRadius,
    uncertainty: &Uncertainty,
    probability: Probability,
    work: &Work,
) -> Result<ProbableWindow, DispersionError> {
    let run_in = RunIn::new(plan, target, work)?;
    let covariance: Matrix2<f64> = dispersion::linearized_covariance(&plan.scenario, uncertainty, work)?;
    let chance = |s: f64| -> Result<f64, DispersionError> {
        Ok(run_in
            .impact(s)?
            .map_or(0.0, |impact| normal2d::probability_in_circle(impact, &covariance, target, radius.0)))
    };
    let best_offset_m = run_in.best_offset;
    let best_probability = chance(best_offset_m)?;
    let p = probability.0;
    let window = if best_probability >= p {
        Some(run_in.window(best_offset_m, radius.0, |s| Ok(chance(s)? >= p))?)
    } else {
        None
    };
    Ok(ProbableWindow { probability: p, best_offset_m, best_probability, window })
}

/// The geometry of the run-in through a planned release.
struct RunIn<'a> {
    plan: &'a ReleasePlan,
    work: &'a Work,
    along: Vector2<f64>,
    /// Height gained per metre along the track.
    climb_per_m: f64,
    /// Offset that brings the impact closest to the target in level flight, m.
    best_offset: f64,
}

impl<'a> RunIn<'a> {
    fn new(plan: &'a ReleasePlan, target: Vector2<f64>, work: &'a Work) -> Result<Self, DispersionError> {
        dispersion::checked_target(Some(target), &plan.impact)?;
        let along = wind::unit_toward(plan.track_deg);
        let speed = plan.ground_speed_mps;
        let climb_per_m = if speed > 0.0 { plan.velocity.z / speed } else { 0.0 };
        let miss = plan.impact.at.position.xy() - target;
        Ok(Self { plan, work, along, climb_per_m, best_offset: -miss.dot(&along) })
    }

    /// The impact point of a release at offset `s`; `None` when that release is out of range.
    fn impact(&self, s: f64) -> Result<Option<Vector2<f64>>, DispersionError> {
        let planned = &self.plan.scenario;
        let position = planned.position() + Vector3::new(self.along.x * s, self.along.y * s, self.climb_per_m * s);
        let moved = planned.on_same_ground(
            planned.cargo().clone(),
            position,
            ReleaseVelocity::Vector(planned.velocity()),
            planned.environment().clone(),
        );
        match moved {
            Ok(scenario) => Ok(Some(self.work.simulate(&scenario, self.plan.impact.model)?.at.position.xy())),
            Err(_) => Ok(None),
        }
    }

    /// The interval around `start` (where `inside` holds) on which `inside` holds.
    fn window(
        &self,
        start: f64,
        scale_m: f64,
        mut inside: impl FnMut(f64) -> Result<bool, DispersionError>,
    ) -> Result<Window, DispersionError> {
        let mut edge = |direction: f64| -> Result<f64, DispersionError> {
            let (mut inner, mut outer) = (start, start);
            let mut step = scale_m.max(1.0);
            // Expand until a release lands outside; the horizontal range limit ends this.
            for _ in 0..64 {
                outer = start + direction * step;
                if !inside(outer)? {
                    break;
                }
                inner = outer;
                step *= 2.0;
            }
            while (outer - inner).abs() > 1e-9 * inner.abs().max(1.0) {
                let middle = 0.5 * (inner + outer);
                if inside(middle)? {
                    inner = middle;
                } else {
                    outer = middle;
                }
            }
            Ok(0.5 * (inner + outer))
        };
        let (start_m, end_m) = (edge(-1.0)?, edge(1.0)?);
        let speed = self.plan.ground_speed_mps;
        let time = |s: f64| (speed > 0.0).then(|| s / speed);
        Ok(Window { start_m, end_m, start_s: time(start_m), end_s: time(end_m) })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ballistics::testing::*;
    use crate::ballistics::*;

    #[test]
    fn radius_and_probability_are_checked() {
        assert_eq!(named(&LandingRadius::new(0.0).unwrap_err()), (vec![], Param::TargetRadiusM));
        assert!(LandingRadius::new(f64::INFINITY).is_err());
        assert_eq!(LandingRadius::new(25.0).unwrap().m(), 25.0);
        assert_eq!(named(&Probability::new(1.0).unwrap_err()), (vec![], Param::Probability));
        assert!(Probability::new(0.0).is_err() && Probability::new(f64::NAN).is_err());
        assert_eq!(Probability::new(0.9).unwrap().value(), 0.9);
    }

    #[test]
    fn window_lengths_and_durations() {
        let window = Window { start_m: -30.0, end_m: 50.0, start_s: Some(-1.5), end_s: Some(2.5) };
        assert_eq!(window.length_m(), 80.0);
        assert_eq!(window.duration_s(), Some(4.0));
        assert_eq!(Window { start_s: None, ..window }.duration_s(), None);
    }

    #[test]
    fn the_exact_window_of_a_level_release_is_the_radius_either_side() {
        let mut request = heading_request(25.0, Wind::constant_from(5.0, 300.0).unwrap());
        request.aircraft.approach = Approach::Heading { airspeed_mps: 25.0, heading_deg: Some(100.0) };
        let release = planned(&request);
        let radius = LandingRadius::new(40.0).unwrap();
        let window = release_window(&release, request.target, radius, &Work::unlimited()).unwrap().unwrap();
        assert!((window.start_m + 40.0).abs() < 1e-6 && (window.end_m - 40.0).abs() < 1e-6, "{window:?}");
        let speed = release.ground_speed_mps;
        assert!((window.duration_s().unwrap() - 80.0 / speed).abs() < 1e-6);
        assert!((window.start_s.unwrap() + 40.0 / speed).abs() < 1e-6);
        // A target 30 m across the track: the window shrinks to sqrt(40^2 - 30^2) = sqrt(700) either side.
        let across = Vector2::new(-release.velocity.y, release.velocity.x).normalize() * 30.0;
        let off = release_window(&release, request.target + across, radius, &Work::unlimited()).unwrap().unwrap();
        assert!((off.length_m() - 2.0 * 700f64.sqrt()).abs() < 1e-6, "{off:?}");
        // Too far across: no window.
        assert_eq!(release_window(&release, request.target + across * 2.0, radius, &Work::unlimited()).unwrap(), None);
    }

    #[test]
    fn the_exact_window_of_a_descending_release_is_verified_by_simulation() {
        let mut request = heading_request(30.0, Wind::constant_from(6.0, 200.0).unwrap());
        request.aircraft.vertical_speed_mps = -3.0;
        let release = planned(&request);
        let radius = LandingRadius::new(25.0).unwrap();
        let window = release_window(&release, request.target, radius, &Work::unlimited()).unwrap().unwrap();
        let along = model::wind::unit_toward(release.track_deg);
        let climb = release.velocity.z / release.ground_speed_mps;
        for s in [window.start_m, window.end_m] {
            let position = release.release_point + Vector3::new(along.x * s, along.y * s, climb * s);
            let scenario = Scenario::new(
                reference_cargo(),
                position,
                ReleaseVelocity::Vector(release.velocity),
                request.environment.clone(),
            )
            .unwrap();
            let miss = (simulate(&scenario, Model::Numerical).unwrap().at.position.xy() - request.target).norm();
            assert!((miss - 25.0).abs() < 1e-6, "miss {miss} at {s}");
        }
        // Releasing lower shortens the fall: the window is no longer symmetric.
        assert!((window.start_m + window.end_m).abs() > 1e-3, "{window:?}");
    }

    #[test]
    fn the_probable_window_narrows_by_the_timing_spread() {
        // Timing alone spreads the impact along the track by v sigma_t; with the radius far above
        // that, a release at offset s lands within the radius with probability Phi((R - |s|) / (v sigma_t)).
        let mut request = heading_request(25.0, Wind::Calm);
        request.aircraft.approach = Approach::Heading { airspeed_mps: 25.0, heading_deg: Some(45.0) };
        let release = planned(&request);
        let sigma_t = 0.2;
        let uncertainty = Uncertainty::new(Sigmas { release_timing_s: sigma_t, ..Sigmas::default() }).unwrap();
        let radius = LandingRadius::new(50.0).unwrap();
        let p = Probability::new(0.9).unwrap();
        let probable =
            probable_release_window(&release, request.target, radius, &uncertainty, p, &Work::unlimited()).unwrap();
        let spread = 25.0 * sigma_t;
        let half = 50.0 - spread * 1.281_551_565_544_6;
        let window = probable.window.unwrap();
        assert!((window.end_m - half).abs() < 1e-5 && (window.start_m + half).abs() < 1e-5, "{window:?} vs {half}");
        assert!((window.duration_s().unwrap() - 2.0 * half / 25.0).abs() < 1e-6);
        assert!(probable.best_offset_m.abs() < 1e-6);
        assert!(probable.best_probability > 0.999_999);
        // Wider spread than the radius allows at 90 %: no window, and the best probability says so.
        let loose = Uncertainty::new(Sigmas { release_timing_s: 3.0, ..Sigmas::default() }).unwrap();
        let none = probable_release_window(&release, request.target, radius, &loose, p, &Work::unlimited()).unwrap();
        assert_eq!(none.window, None);
        let best = uncertainty::normal2d::normal_interval(-50.0 / 75.0, 50.0 / 75.0);
        assert!((none.best_probability - best).abs() < 1e-9, "{} vs {best}", none.best_probability);
    }

    #[test]
    fn a_hovering_release_has_a_window_in_metres_only() {
        let mut request = heading_request(0.0, Wind::Calm);
        request.aircraft.approach = Approach::Track { ground_speed_mps: 0.0, track_deg: Some(90.0) };
        let release = planned(&request);
        let window = release_window(&release, request.target, LandingRadius::new(10.0).unwrap(), &Work::unlimited())
            .unwrap()
            .unwrap();
        assert!((window.length_m() - 20.0).abs() < 1e-6);
        assert_eq!((window.start_s, window.duration_s()), (None, None));
    }
}
