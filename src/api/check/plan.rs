//! A release-point request's planner inputs checked: the aircraft, the target and the current
//! position located in one frame.

use super::cargo::{cargo, check_height_triggers};
use super::fields::{FieldProblems, collect};
use super::position::{frame, ground_point, height, locate};
use super::scenario::{aircraft, uncertainty};
use super::weather::{check_sounding_reach, environment};

use crate::api::geodesy::Placement;
use crate::api::wire::ReleasePointRequest;
use crate::ballistics::apex_up_m;
use crate::ballistics::{PlanRequest, Uncertainty};

/// A checked release-point request and where its frame lies on the earth.
pub struct CheckedPlan {
    /// What the planner is asked.
    pub request: PlanRequest,
    /// How well the inputs are known, when the request said.
    pub uncertainty: Option<Uncertainty>,
    /// The frame's place on the earth.
    pub placement: Placement,
}

impl TryFrom<&ReleasePointRequest> for CheckedPlan {
    type Error = FieldProblems;

    fn try_from(request: &ReleasePointRequest) -> Result<Self, FieldProblems> {
        let mut problems = Vec::new();
        let cargo = collect(&mut problems, cargo(&request.cargo));
        let environment = collect(
            &mut problems,
            environment(
                request.wind.as_ref(),
                request.atmosphere.as_ref(),
                request.sounding.as_ref(),
                request.ground_elevation_m,
                request.gravity_mps2,
            ),
        );
        let ground_elevation_m = request.ground_elevation_m.unwrap_or(0.0);
        let aircraft = &request.aircraft;
        let up_m =
            collect(&mut problems, height("/aircraft", aircraft.up_m, aircraft.altitude_msl_m, ground_elevation_m));
        let target = collect(&mut problems, ground_point("/target", &request.target));
        let current = request
            .current_position
            .as_ref()
            .and_then(|current| collect(&mut problems, ground_point("/current_position", current)));
        let frame =
            collect(&mut problems, frame(request.origin.as_ref(), target.as_ref(), ground_elevation_m)).flatten();
        let target = target.and_then(|target| collect(&mut problems, locate("/target", &target, frame.as_ref())));
        let uncertainty = collect(&mut problems, uncertainty(request.uncertainty.as_ref()));
        let current =
            current.and_then(|current| collect(&mut problems, locate("/current_position", &current, frame.as_ref())));
        if let (Some(cargo), Some(up_m)) = (&cargo, up_m) {
            collect(&mut problems, check_height_triggers(cargo, up_m));
        }
        let plane = match (&environment, up_m) {
            (Some(environment), Some(up_m)) => {
                let density_kg_m3 = environment.atmosphere().density(up_m);
                collect(&mut problems, self::aircraft(aircraft, up_m, density_kg_m3)).inspect(|plane| {
                    let top_up_m = apex_up_m(up_m, plane.vertical_speed_mps, environment.gravity_mps2());
                    collect(&mut problems, check_sounding_reach(environment, top_up_m));
                })
            }
            _ => None,
        };
        match (cargo, environment, plane, target, uncertainty) {
            (Some(cargo), Some(environment), Some(aircraft), Some(target), Some(uncertainty))
                if problems.is_empty() =>
            {
                Ok(Self {
                    request: PlanRequest {
                        target,
                        aircraft,
                        cargo,
                        environment,
                        model: request.model.unwrap_or_default().into(),
                        current_position: current,
                    },
                    uncertainty,
                    placement: Placement { frame, ground_elevation_m },
                })
            }
            _ => Err(problems),
        }
    }
}
