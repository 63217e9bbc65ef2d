//! A trajectory request checked whole: its scenario and its sampling.

use std::sync::Arc;

use super::scenario::CheckedScenario;

use crate::api::error::{FieldProblem, Pointer};
use crate::api::wire::ScenarioFields;
use crate::api::wire::{SamplingInput, TrajectoryRequest};
use crate::ballistics::Sampling;
use crate::terrain::Terrain;

/// Points when the request gives no sampling.
const DEFAULT_POINTS: usize = 100;

/// A checked trajectory request.
pub struct CheckedTrajectory {
    /// The scenario.
    pub checked: CheckedScenario,
    /// How to sample the path.
    pub sampling: Sampling,
    /// The field that sets the number of samples, for the cost.
    pub sampling_pointer: Pointer,
}

impl CheckedTrajectory {
    /// Checks `request`, whose sampling may ask for at most `limit` points, landing on `terrain`
    /// when it asks for it.
    pub fn new(request: &TrajectoryRequest, limit: usize, terrain: &Arc<Terrain>) -> Result<Self, Vec<FieldProblem>> {
        let checked = CheckedScenario::try_from(ScenarioFields::from(request).on(terrain));
        let (sampling, sampling_pointer) = match &request.sampling {
            None => (Ok(Sampling::Points(DEFAULT_POINTS.min(limit))), "/sampling"),
            Some(SamplingInput::Interval(s)) => (
                Sampling::interval(s.interval_s).map_err(|e| FieldProblem::new("/sampling/interval_s", e.message)),
                "/sampling/interval_s",
            ),
            Some(SamplingInput::Points(s)) => (
                Sampling::points(usize::try_from(s.points).unwrap_or(usize::MAX), limit)
                    .map_err(|e| FieldProblem::new("/sampling/points", e.message)),
                "/sampling/points",
            ),
        };
        match (checked, sampling) {
            (Ok(checked), Ok(sampling)) => Ok(Self { checked, sampling, sampling_pointer: sampling_pointer.into() }),
            (checked, sampling) => {
                let mut problems: Vec<FieldProblem> = checked.err().unwrap_or_default();
                problems.extend(sampling.err());
                Err(problems)
            }
        }
    }
}
