//! The path of the fall, sampled in time.

use super::extras::{alternatives, extra_cost, fall, linearized_dispersion};
use super::{Operation, Settings};
use crate::api::check::trajectory::CheckedTrajectory;
use crate::api::error::Problem;
use crate::api::formats::relief::Relief;
use crate::api::formats::svg::WindBand;
use crate::api::jobs::{Cost, Halt};
use crate::api::view;
use crate::api::wire::TrajectoryRequest;
use crate::api::wire::TrajectoryResponse;
use crate::ballistics::ground::Ground;
use crate::ballistics::{Sample, Work, trajectory as sample_path};

/// Height bands of a plot's wind arrows.
const WIND_BANDS: usize = 4;

/// A trajectory request checked and its fall probed for the number of samples, with its cost.
pub struct Prepared {
    request: CheckedTrajectory,
    limit: usize,
    ridge_clearance_m: Option<f64>,
    cost: Cost,
}

/// The answer: the sampled path, whether its samples have latitudes and longitudes, and the
/// wind in height bands for a plot.
pub struct Answer {
    /// The JSON answer.
    pub response: TrajectoryResponse,
    /// Whether the samples are on the earth.
    pub geodetic: bool,
    /// The wind at the middle of each of `WIND_BANDS` bands from the ground to the release.
    pub bands: Vec<WindBand>,
    /// The terrain the path fell over, for a plot; none on the plane.
    pub relief: Option<Relief>,
}

impl Operation for Prepared {
    type Request = TrajectoryRequest;
    type Answer = Answer;

    /// Checks `request` and solves its fall once, for the time of fall its sampling needs to
    /// count the samples.
    fn prepare(request: &TrajectoryRequest, settings: &Settings, work: &Work) -> Result<Self, Halt> {
        let limit = settings.max_trajectory_points;
        let request = CheckedTrajectory::new(request, limit, &settings.terrain).map_err(Problem::invalid)?;
        let checked = &request.checked;
        let (probe, ridge_clearance_m) = fall(checked, checked.model, work)?;
        let cost =
            extra_cost(checked, &probe, work)?.solves("", 2, u64::from(probe.stats.evaluations), "falls").points(
                request.sampling_pointer.clone(),
                request.sampling.count(probe.time_of_fall_s()),
                "trajectory samples",
            );
        Ok(Self { request, limit, ridge_clearance_m, cost })
    }

    fn cost(&self) -> &Cost {
        &self.cost
    }

    /// The sampled trajectory.
    fn answer(self, work: &Work) -> Result<Answer, Halt> {
        let Self { request: CheckedTrajectory { checked, sampling, .. }, limit, ridge_clearance_m, .. } = self;
        let scenario = &checked.scenario;
        let top = scenario.height_m();
        let bands = (0..WIND_BANDS)
            .map(|band| {
                let up_m = top * (band as f64 + 0.5) / WIND_BANDS as f64;
                WindBand { up_m, wind: view::values::wind_output(scenario.environment().wind().at(up_m)) }
            })
            .collect();
        let path = sample_path(scenario, checked.model, sampling, limit, work)?;
        let placement = checked.placement;
        let alternatives = alternatives(scenario, checked.model, work)?;
        let mut impact = view::impact::impact(&path.impact, scenario, &placement, &alternatives);
        impact.dispersion = linearized_dispersion(&checked, work)?;
        impact.terrain = view::terrain::fall(&checked, &path.impact, ridge_clearance_m);
        // The stage last deployed at each sample's time.
        let deployed: Vec<(f64, &str)> = scenario
            .cargo()
            .stages()
            .iter()
            .zip(&path.impact.stages)
            .filter_map(|(stage, outcome)| outcome.opening.as_ref().map(|o| (o.deploy.t, stage.name())))
            .collect();
        let stage_at = |t: f64| deployed.iter().rev().find(|(deploy_t, _)| *deploy_t <= t).map(|(_, name)| *name);
        // The terrain under each sample; a sample where it has no height (which the fall's
        // contact check refuses before) gets none rather than failing the answer.
        let ground = scenario.ground();
        let terrain_at =
            |s: &Sample| ground.surface().and_then(|surface| surface.height_m(s.position.x, s.position.y).ok());
        let response = TrajectoryResponse {
            model: checked.model.into(),
            impact,
            samples: path.samples.iter().map(|s| placement.sample(s, stage_at(s.t), terrain_at(s))).collect(),
        };
        let relief = match ground {
            Ground::Plane => None,
            Ground::Terrain(surface) => {
                let surface = surface.clone();
                Some(Relief {
                    height_m: Box::new(move |east_m, north_m| surface.height_m(east_m, north_m).ok()),
                    reference_msl_m: placement.ground_elevation_m,
                })
            }
        };
        Ok(Answer { response, geodetic: placement.frame.is_some(), bands, relief })
    }
}
