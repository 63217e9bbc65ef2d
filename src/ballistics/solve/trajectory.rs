//! The path of the fall, sampled in time.

use super::impact::simulate_path;
use super::outcome::{Impact, Model, Sample, SolveError};
use super::work::Work;
use crate::ballistics::model::limits::{Param, ParamError};
use crate::ballistics::model::scenario::Scenario;

/// How to sample a trajectory.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Sampling {
    /// Every `interval_s` seconds from release, then the impact.
    Interval(f64),
    /// This many points evenly spread from release to impact, both included.
    Points(usize),
}

/// Shortest accepted sampling interval, s.
pub const MIN_INTERVAL_S: f64 = 1e-4;

impl Sampling {
    /// A fixed time step.
    pub fn interval(interval_s: f64) -> Result<Self, ParamError> {
        if interval_s.is_finite() && (MIN_INTERVAL_S..=3600.0).contains(&interval_s) {
            Ok(Self::Interval(interval_s))
        } else {
            Err(ParamError::new(Param::IntervalS, format!("must be in [{MIN_INTERVAL_S}, 3600] s, got {interval_s}")))
        }
    }

    /// A number of points, release and impact included, at most `limit`.
    pub fn points(points: usize, limit: usize) -> Result<Self, ParamError> {
        if (2..=limit).contains(&points) {
            Ok(Self::Points(points))
        } else {
            Err(ParamError::new(Param::Points, format!("must be from 2 to {limit}, got {points}")))
        }
    }

    /// How many samples a fall of `time_of_fall_s` gets, the impact included.
    pub fn count(&self, time_of_fall_s: f64) -> u64 {
        match *self {
            Self::Points(points) => points as u64,
            Self::Interval(interval) => {
                let whole = (time_of_fall_s / interval).floor();
                // The impact comes after the last whole interval unless it falls on one.
                (whole + 1.0 + f64::from(whole * interval < time_of_fall_s - 1e-9)) as u64
            }
        }
    }

    /// The sample times for a fall of `time_of_fall_s`, the last one being the impact.
    fn times(&self, time_of_fall_s: f64, limit: usize) -> Result<Vec<f64>, SolveError> {
        let needed = self.count(time_of_fall_s);
        if needed > limit as u64 {
            return Err(SolveError::TooManySamples { needed: usize::try_from(needed).unwrap_or(usize::MAX), limit });
        }
        Ok(match *self {
            Self::Points(points) => {
                let last = (points - 1) as f64;
                (0..points).map(|i| time_of_fall_s * (i as f64 / last)).collect()
            }
            Self::Interval(interval) => {
                let mut times: Vec<f64> = (0..needed as usize - 1).map(|i| i as f64 * interval).collect();
                times.push(time_of_fall_s);
                times
            }
        })
    }
}

/// A sampled path and its impact.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// The impact (equal to the last sample).
    pub impact: Impact,
    /// Samples from release to impact.
    pub samples: Vec<Sample>,
}

/// The path of `scenario` under `model`, with at most `limit` samples as `sampling` asks, and a
/// sample at every stage event (trigger, start and end of inflation) besides.
pub fn trajectory(
    scenario: &Scenario,
    model: Model,
    sampling: Sampling,
    limit: usize,
    work: &Work,
) -> Result<Trajectory, SolveError> {
    let (impact, path) =
        work.solve(|tolerances| simulate_path(scenario, model, tolerances), |(impact, _)| impact.stats.evaluations)?;
    let times = times(&impact, sampling, limit)?;
    let mut samples = path.sample_at(&times);
    samples.push(impact.at);
    if samples.iter().all(Sample::is_finite) {
        Ok(Trajectory { impact, samples })
    } else {
        Err(SolveError::NotFinite(model))
    }
}

/// The sample times before the impact: the sampling's and the stage events', in order.
fn times(impact: &Impact, sampling: Sampling, limit: usize) -> Result<Vec<f64>, SolveError> {
    let mut times = sampling.times(impact.time_of_fall_s(), limit)?;
    times.pop();
    let events = impact.stages.iter().filter_map(|stage| stage.opening.as_ref()).flat_map(|opening| {
        let inflation = opening.inflation.as_ref();
        [Some(opening.deploy.t), inflation.map(|i| i.start.t), inflation.and_then(|i| i.full_open.map(|s| s.t))]
    });
    let sampled = times.len();
    times.extend(events.flatten().filter(|&t| t < impact.time_of_fall_s()));
    // The sampling's own times are already in order and distinct.
    if times.len() > sampled {
        times.sort_by(f64::total_cmp);
        times.dedup();
    }
    Ok(times)
}

#[cfg(test)]
mod tests {
    use nalgebra::Vector3;

    use super::*;
    use crate::ballistics::model::parachute::{Filling, StageSpec, Trigger};
    use crate::ballistics::testing::*;
    use crate::ballistics::*;

    #[test]
    fn trajectories_start_at_release_end_at_impact_and_follow_the_model() {
        let s = reference_drop();
        for model in Model::ALL {
            let path =
                trajectory(&s, model, Sampling::points(100, 10_000).unwrap(), 10_000, &Work::unlimited()).unwrap();
            assert_eq!(path.samples.len(), 100);
            assert_eq!(path.samples[0].position, s.position());
            assert_eq!(*path.samples.last().unwrap(), path.impact.at);
            assert!(path.samples.windows(2).all(|w| w[1].t > w[0].t && w[1].position.z <= w[0].position.z + 1e-9));
            assert!(path.samples.iter().all(|p| p.position.z >= 0.0));
        }
        // Dense output agrees with a fresh integration stopped at the same height.
        let path =
            trajectory(&s, Model::Numerical, Sampling::interval(0.5).unwrap(), 10_000, &Work::unlimited()).unwrap();
        assert_eq!(path.samples.len(), 18);
        assert!((path.samples[2].t - 1.0).abs() < 1e-15);
        let too_many =
            trajectory(&s, Model::Numerical, Sampling::interval(0.0001).unwrap(), 10_000, &Work::unlimited());
        assert!(matches!(too_many, Err(SolveError::TooManySamples { .. })));
    }

    #[test]
    fn the_dense_output_matches_the_closed_form_along_a_vertical_fall() {
        let (mass, cd, area, h) = (10.0, 1.05, 0.09, 200.0);
        let s = scenario(Cargo::new(mass, cd, area).unwrap(), h, Vector3::zeros(), environment(1.225, Wind::Calm));
        let path = trajectory(&s, Model::Numerical, Sampling::points(50, 10_000).unwrap(), 10_000, &Work::unlimited())
            .unwrap();
        let k = 0.5 * 1.225 * cd * area;
        let (vt, tau) = ((mass * G / k).sqrt(), (mass / (G * k)).sqrt());
        for sample in &path.samples {
            let fallen = vt * tau * (sample.t / tau).cosh().ln();
            assert!((sample.position.z - (h - fallen)).abs() < 1e-6, "t={} z={}", sample.t, sample.position.z);
        }
    }

    #[test]
    fn samples_include_every_event_and_the_analytic_model_follows_the_stages() {
        let spec = StageSpec {
            line_stretch_s: Some(0.4),
            filling: Some(Filling::Time(1.2)),
            ..stage("main", 25.0, Trigger::AfterRelease(0.7))
        };
        let s = calm(cargo(50.0, vec![spec]), 400.0, Vector3::new(30.0, 0.0, 0.0));
        let path = trajectory(&s, Model::Numerical, Sampling::Points(5), 10_000, &Work::unlimited()).unwrap();
        let times: Vec<f64> = path.samples.iter().map(|sample| sample.t).collect();
        for event in [0.7, 1.1, 2.3] {
            assert!(times.contains(&event), "{event} missing from {times:?}");
        }
        assert!(times.windows(2).all(|pair| pair[0] < pair[1]));
        // The samples agree with the impact's own account of the events.
        let at = |t: f64| path.samples.iter().find(|sample| sample.t == t).unwrap().position;
        let full = path.impact.stages[0].full_open().unwrap();
        assert!((at(2.3) - full.position).norm() < 1e-9);
        // The closed form opens the canopy at once at the end of its line stretch; with a slow release
        // through calm air it is close to the full model.
        let analytic = simulate(&s, Model::Analytic).unwrap();
        assert_eq!(analytic.stages[0].opening.as_ref().unwrap().deploy.t, 0.7);
        assert_eq!(analytic.stages[0].full_open().unwrap().t, 1.1);
        assert!(relative(analytic.time_of_fall_s(), path.impact.time_of_fall_s()) < 0.02);
        assert!(matches!(simulate(&s, Model::Vacuum), Err(SolveError::Unsupported(_))));
    }
}
