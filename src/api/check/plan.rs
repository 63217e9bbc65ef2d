//! A release-point request's planner inputs checked: the aircraft, the target and the current
//! position located in one frame.

use std::sync::Arc;

use super::cargo::{cargo, check_height_triggers};
use super::fields::{FieldProblems, collect};
use super::ground::{self, Asked, Reference};
use super::position::{Horizontal, frame, ground_point, height, locate};
use super::scenario::{aircraft, uncertainty};
use super::weather::{check_sounding_reach, environment};

use crate::api::geodesy::{GeoPoint, Placement};
use crate::api::wire::ReleasePointRequest;
use crate::ballistics::apex_up_m;
use crate::ballistics::ground::Ground;
use crate::ballistics::{PlanRequest, Uncertainty};
use crate::terrain::Terrain;

/// A checked release-point request and where its frame lies on the earth.
pub struct CheckedPlan {
    /// What the planner is asked.
    pub request: PlanRequest,
    /// How well the inputs are known, when the request said.
    pub uncertainty: Option<Uncertainty>,
    /// The frame's place on the earth.
    pub placement: Placement,
    /// The elevation models the fall lands on, with `"ground": "terrain"`.
    pub terrain: Option<Arc<Terrain>>,
}

/// The reference of `request` when it asks for `"ground": "terrain"` on `terrain`: the terrain
/// under the frame's origin (the `origin`, else a geodetic target).
fn reference(request: &ReleasePointRequest, terrain: &Arc<Terrain>) -> Result<Option<Reference>, FieldProblems> {
    let target = &request.target;
    let origin = match (&request.origin, target.lat_deg, target.lon_deg) {
        (Some(origin), _, _) => Some(("/origin", GeoPoint::new("/origin", origin.lat_deg, origin.lon_deg).ok())),
        (None, Some(lat), Some(lon)) => Some(("/target", GeoPoint::new("/target", lat, lon).ok())),
        (None, _, _) => None,
    };
    ground::reference_of(Asked {
        ground: request.ground,
        terrain: Some(terrain),
        ground_elevation_m: request.ground_elevation_m,
        origin,
        needs: "give the target's lat_deg and lon_deg, or an origin",
    })
}

impl CheckedPlan {
    /// Checks `request`, landing on `terrain` when it asks for it.
    pub fn new(request: &ReleasePointRequest, terrain: &Arc<Terrain>) -> Result<Self, FieldProblems> {
        let reference = reference(request, terrain)?;
        let mut problems = Vec::new();
        let cargo = collect(&mut problems, cargo(&request.cargo));
        let ground_elevation_m =
            reference.as_ref().map_or(request.ground_elevation_m.unwrap_or(0.0), |r| r.elevation_m);
        let environment = collect(
            &mut problems,
            environment(
                request.wind.as_ref(),
                request.atmosphere.as_ref(),
                request.sounding.as_ref(),
                reference.as_ref().map(|r| r.elevation_m).or(request.ground_elevation_m),
                request.gravity_mps2,
            ),
        );
        let aircraft = &request.aircraft;
        let up_m =
            collect(&mut problems, height("/aircraft", aircraft.up_m, aircraft.altitude_msl_m, ground_elevation_m));
        let target: Option<Horizontal> = collect(&mut problems, ground_point("/target", &request.target));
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
            collect(&mut problems, check_height_triggers(cargo, up_m, reference.is_none().then_some(up_m)));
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
                        ground: match (&reference, frame) {
                            (Some(reference), Some(frame)) => ground::surface(frame, reference),
                            _ => Ground::Plane,
                        },
                    },
                    uncertainty,
                    placement: Placement { frame, ground_elevation_m },
                    terrain: reference.map(|r| r.terrain),
                })
            }
            _ => Err(problems),
        }
    }
}
