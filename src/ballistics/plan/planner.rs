//! The computed air release point: where to let go so that the cargo lands on the target.
//!
//! With wind and atmosphere uniform horizontally and a flat ground, the displacement of a fall
//! does not depend on where the release happens. The release point is therefore the target
//! minus one fall's displacement; a forward simulation from it proves the answer (miss distance).
//!
//! Over terrain the displacement depends on where the fall lands (a release toward a rising
//! slope lands sooner), so the release point is iterated: from the plane's answer, each forward
//! simulation's miss moves the release by the inverse of a secant (Broyden) estimate of the
//! impact's derivative with respect to the release, until the miss is under
//! [`TERRAIN_MISS_M`], in at most [`MAX_TERRAIN_ITERATIONS`] simulations.

use nalgebra::{Matrix2, Vector2, Vector3};

use crate::ballistics::model::cargo::Cargo;
use crate::ballistics::model::ground::Ground;
use crate::ballistics::model::limits::{self, Param, ParamError, Part};
use crate::ballistics::model::scenario::{Environment, ReleaseVelocity, Scenario};
use crate::ballistics::model::wind;
use crate::ballistics::solve::outcome::{Impact, Model, SolveError};
use crate::ballistics::solve::work::Work;
use crate::ballistics::uncertainty::dispersion::DispersionError;

/// Below this wind speed the air counts as calm, and "into the wind" has no direction, m/s.
const CALM_MPS: f64 = 1e-6;
/// Over terrain, the miss under which the release point counts as found, m.
pub const TERRAIN_MISS_M: f64 = 1e-3;
/// Over terrain, the most forward simulations the release point may take.
pub const MAX_TERRAIN_ITERATIONS: usize = 20;

/// How the aircraft flies its run-in; a missing direction means into the wind at release height.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Approach {
    /// Ground speed along a ground track.
    Track { ground_speed_mps: f64, track_deg: Option<f64> },
    /// Airspeed along a heading; the wind at release height is added.
    Heading { airspeed_mps: f64, heading_deg: Option<f64> },
}

/// The aircraft at the moment of release.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aircraft {
    /// Height above the target's ground plane, m.
    pub up_m: f64,
    /// Speed and direction.
    pub approach: Approach,
    /// Vertical speed, positive up, m/s.
    pub vertical_speed_mps: f64,
}

/// What a plan was asked for.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanRequest {
    /// The point on the ground the cargo must hit (east, north), m.
    pub target: Vector2<f64>,
    /// The aircraft.
    pub aircraft: Aircraft,
    /// The cargo.
    pub cargo: Cargo,
    /// Gravity, air and wind.
    pub environment: Environment,
    /// Model used to plan and to verify.
    pub model: Model,
    /// Where the aircraft is now (east, north), m, for the run-in figures.
    pub current_position: Option<Vector2<f64>>,
    /// What the cargo lands on; heights are above the plane through the frame's origin.
    pub ground: Ground,
}

/// Why no plan came out.
#[derive(Debug, Clone, PartialEq)]
pub enum PlanError {
    /// Inputs outside the model's range, within [`Part::Target`], [`Part::Aircraft`] or
    /// [`Part::CurrentPosition`].
    Invalid(Vec<ParamError>),
    /// The model could not solve the fall.
    Solve(SolveError),
}

impl From<PlanError> for DispersionError {
    fn from(error: PlanError) -> Self {
        match error {
            PlanError::Invalid(errors) => Self::Invalid(errors),
            PlanError::Solve(error) => Self::Solve(error),
        }
    }
}

impl From<SolveError> for PlanError {
    fn from(error: SolveError) -> Self {
        Self::Solve(error)
    }
}

/// From the aircraft's current position to the release.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunIn {
    /// Along-track distance from the current position to the release point; negative when the
    /// release point is behind the aircraft, m.
    pub distance_to_release_m: f64,
    /// Time until release at the current ground speed, s (`None` while hovering).
    pub time_to_release_s: Option<f64>,
    /// Distance of the aircraft from the run-in line through the release point, positive to
    /// the right of the track, m.
    pub cross_track_error_m: f64,
    /// Time until impact: time to release plus time of fall, s (`None` while hovering).
    pub time_to_impact_s: Option<f64>,
}

/// A computed air release point, verified by a forward simulation.
#[derive(Debug, Clone, PartialEq)]
pub struct ReleasePlan {
    /// Where to release (east, north, up), m.
    pub release_point: Vector3<f64>,
    /// Ground track, degrees true.
    pub track_deg: f64,
    /// Ground speed, m/s.
    pub ground_speed_mps: f64,
    /// Heading the aircraft points (its velocity through the air), degrees true.
    pub heading_deg: f64,
    /// Airspeed, m/s.
    pub airspeed_mps: f64,
    /// Ground velocity at release (east, north, up), m/s.
    pub velocity: Vector3<f64>,
    /// Wind at release height, m/s.
    pub release_wind: Vector2<f64>,
    /// The simulated impact of a release at `release_point`.
    pub impact: Impact,
    /// Distance from that impact to the target, m.
    pub miss_distance_m: f64,
    /// Run-in figures from the current position, when one was given.
    pub run_in: Option<RunIn>,
    /// The scenario of the planned release.
    pub scenario: Scenario,
    /// The forward simulations from candidate release points it took (1 on the plane).
    pub iterations: usize,
}

/// Plans the release of `request.cargo` onto `request.target`.
pub fn plan(request: &PlanRequest, work: &Work) -> Result<ReleasePlan, PlanError> {
    let mut errors = Vec::new();
    errors.extend(check_point(request.target, Part::Target));
    if let Some(current) = request.current_position {
        errors.extend(check_point(current, Part::CurrentPosition));
    }
    let aircraft = &request.aircraft;
    let release_wind = request.environment.wind().at(aircraft.up_m);
    let velocity = resolve(aircraft, release_wind).map_err(|e| e.within(Part::Velocity).within(Part::Aircraft));
    let scenario = velocity.map_err(|e| vec![e]).and_then(|velocity| {
        Scenario::new(
            request.cargo.clone(),
            Vector3::new(0.0, 0.0, aircraft.up_m),
            velocity,
            request.environment.clone(),
        )
        .map_err(|errors| errors.into_iter().map(rename_scenario_param).collect())
    });
    let scenario = match scenario {
        Ok(scenario) if errors.is_empty() => scenario,
        Ok(_) => return Err(PlanError::Invalid(errors)),
        Err(more) => {
            errors.extend(more);
            return Err(PlanError::Invalid(errors));
        }
    };
    let displacement = work.simulate(&scenario, request.model)?.at.position.xy();
    let release = request.target - displacement;
    let (scenario, impact, iterations) = match &request.ground {
        Ground::Plane => {
            let scenario = scenario.moved_to(release.x, release.y);
            let impact = work.simulate(&scenario, request.model)?;
            (scenario, impact, 1)
        }
        ground => onto_terrain(&scenario, ground, release, request, work)?,
    };
    let release = scenario.position().xy();
    let ground = scenario.velocity();
    let track_deg = match aircraft.approach {
        Approach::Track { track_deg: Some(track), .. } => track,
        _ => wind::bearing_deg(ground.xy()),
    };
    let air = ground.xy() - release_wind;
    let run_in = request
        .current_position
        .map(|current| run_in(current, release, track_deg, ground.xy().norm(), impact.time_of_fall_s()));
    Ok(ReleasePlan {
        release_point: scenario.position(),
        track_deg,
        ground_speed_mps: ground.xy().norm(),
        heading_deg: if air.norm() > 0.0 { wind::bearing_deg(air) } else { track_deg },
        airspeed_mps: air.norm(),
        velocity: ground,
        release_wind,
        miss_distance_m: (impact.at.position.xy() - request.target).norm(),
        impact,
        run_in,
        scenario,
        iterations,
    })
}

/// The release of `scenario` (moved horizontally) whose fall onto `ground` lands within
/// [`TERRAIN_MISS_M`] of the request's target, searched from `first`: the scenario, its impact
/// and the simulations it took. A release not above the terrain is an error of the aircraft's
/// height; a search that does not converge (a fall that clips a ridge on one side of the
/// target and not on the other, say) is an error of the target.
fn onto_terrain(
    scenario: &Scenario,
    ground: &Ground,
    first: Vector2<f64>,
    request: &PlanRequest,
    work: &Work,
) -> Result<(Scenario, Impact, usize), PlanError> {
    let target = request.target;
    // The impact's derivative with respect to the release: the identity on a level ground.
    let mut derivative = Matrix2::identity();
    let mut release = first;
    let mut last: Option<(Vector2<f64>, Vector2<f64>)> = None;
    let mut miss_m = f64::INFINITY;
    for iteration in 1..=MAX_TERRAIN_ITERATIONS {
        if let Some(error) = check_point(release, Part::Aircraft).into_iter().next() {
            return Err(PlanError::Invalid(vec![error]));
        }
        let moved = scenario
            .moved_to(release.x, release.y)
            .on_ground(ground.clone())
            .map_err(|error| PlanError::Invalid(vec![rename_scenario_param(error.param_error())]))?;
        let impact = work.simulate(&moved, request.model)?;
        let landed = impact.at.position.xy();
        miss_m = (landed - target).norm();
        if miss_m < TERRAIN_MISS_M {
            return Ok((moved, impact, iteration));
        }
        if let Some((release_before, landed_before)) = last {
            let step = release - release_before;
            let moved_by = landed - landed_before;
            let norm = step.norm_squared();
            if norm > 0.0 {
                derivative += (moved_by - derivative * step) * step.transpose() / norm;
            }
        }
        last = Some((release, landed));
        let correction = target - landed;
        release += derivative.try_inverse().map_or(correction, |inverse| inverse * correction);
    }
    Err(PlanError::Invalid(vec![
        ParamError::new(
            Param::Whole,
            format!(
                "no release point over the terrain lands on the target: after {MAX_TERRAIN_ITERATIONS} forward \
                 simulations the impact still misses it by {miss_m:.3} m (a fall that clips the terrain on one side \
                 of the target and not on the other cannot be aimed at it)"
            ),
        )
        .within(Part::Target),
    ]))
}

/// The release velocity for `aircraft`, with a missing direction turned into the wind.
fn resolve(aircraft: &Aircraft, release_wind: Vector2<f64>) -> Result<ReleaseVelocity, ParamError> {
    let into_wind = || (release_wind.norm() > CALM_MPS).then(|| wind::from_direction_deg(release_wind));
    let vertical_speed_mps = aircraft.vertical_speed_mps;
    match aircraft.approach {
        Approach::Track { ground_speed_mps, track_deg } => {
            let track_deg = track_deg.or_else(into_wind).ok_or_else(|| {
                ParamError::new(Param::TrackDeg, "is required in calm air: there is no wind to fly into")
            })?;
            Ok(ReleaseVelocity::Track { ground_speed_mps, track_deg, vertical_speed_mps })
        }
        Approach::Heading { airspeed_mps, heading_deg } => {
            let heading_deg = match heading_deg {
                Some(heading) => heading,
                None => {
                    let heading = into_wind().ok_or_else(|| {
                        ParamError::new(Param::HeadingDeg, "is required in calm air: there is no wind to fly into")
                    })?;
                    if airspeed_mps <= release_wind.norm() {
                        return Err(ParamError::new(
                            Param::AirspeedMps,
                            format!(
                                "{airspeed_mps} m/s does not exceed the {:.2} m/s wind at release height: the aircraft \
                                 cannot advance into the wind",
                                release_wind.norm()
                            ),
                        ));
                    }
                    heading
                }
            };
            Ok(ReleaseVelocity::Heading { airspeed_mps, heading_deg, vertical_speed_mps })
        }
    }
}

/// A scenario's error as the aircraft's: its release height is the aircraft's height.
fn rename_scenario_param(mut error: ParamError) -> ParamError {
    if error.parts == [Part::Position] && error.param == Param::UpM {
        error.parts.clear();
    }
    error.within(Part::Aircraft)
}

fn check_point(point: Vector2<f64>, part: Part) -> Vec<ParamError> {
    limits::check_horizontal(point.x, point.y).into_iter().map(|e| e.within(part)).collect()
}

fn run_in(
    current: Vector2<f64>,
    release: Vector2<f64>,
    track_deg: f64,
    ground_speed_mps: f64,
    time_of_fall_s: f64,
) -> RunIn {
    let along = wind::unit_toward(track_deg);
    let offset = current - release;
    let distance_to_release_m = -offset.dot(&along);
    let time_to_release_s = (ground_speed_mps > 0.0).then(|| distance_to_release_m / ground_speed_mps);
    RunIn {
        distance_to_release_m,
        time_to_release_s,
        cross_track_error_m: along.y * offset.x - along.x * offset.y,
        time_to_impact_s: time_to_release_s.map(|t| t + time_of_fall_s),
    }
}

#[cfg(test)]
mod tests {
    use proptest::prelude::*;

    use super::*;
    use crate::ballistics::testing::*;
    use crate::ballistics::*;

    #[test]
    fn release_point_lands_on_the_target() {
        let wind = Wind::constant_from(6.0, 300.0).unwrap();
        let request = PlanRequest {
            target: Vector2::new(1000.0, -500.0),
            aircraft: Aircraft {
                up_m: 150.0,
                approach: Approach::Heading { airspeed_mps: 30.0, heading_deg: None },
                vertical_speed_mps: 0.0,
            },
            cargo: Cargo::new(10.0, 1.05, 0.09).unwrap(),
            environment: Environment::new(None, Atmosphere::isa(500.0, 10.0).unwrap(), wind).unwrap(),
            model: Model::Numerical,
            current_position: Some(Vector2::new(0.0, 0.0)),
            ground: Ground::Plane,
        };
        let plan = plan(&request, &Work::unlimited()).unwrap();
        assert!(plan.miss_distance_m < 1e-3);
        assert!((plan.heading_deg - 300.0).abs() < 1e-9, "into the wind");
        assert!((plan.ground_speed_mps - 24.0).abs() < 1e-9);
        // The release lies upwind and short of the target along the track.
        let along = model::wind::unit_toward(plan.track_deg);
        assert!((request.target - plan.release_point.xy()).dot(&along) > 0.0);
        let run_in = plan.run_in.unwrap();
        let to_release = plan.release_point.xy() - Vector2::new(0.0, 0.0);
        assert!(
            (run_in.distance_to_release_m.powi(2) + run_in.cross_track_error_m.powi(2) - to_release.norm_squared())
                .abs()
                < 1e-6
        );
        assert!((run_in.time_to_release_s.unwrap() - run_in.distance_to_release_m / 24.0).abs() < 1e-9);
    }

    #[test]
    fn calm_air_needs_a_track() {
        let request = PlanRequest {
            target: Vector2::zeros(),
            aircraft: Aircraft {
                up_m: 150.0,
                approach: Approach::Track { ground_speed_mps: 20.0, track_deg: None },
                vertical_speed_mps: 0.0,
            },
            cargo: Cargo::new(10.0, 1.05, 0.09).unwrap(),
            environment: environment(1.225, Wind::Calm),
            model: Model::Numerical,
            current_position: None,
            ground: Ground::Plane,
        };
        match plan(&request, &Work::unlimited()) {
            Err(PlanError::Invalid(errors)) => {
                assert_eq!(named(&errors[0]), (vec![Part::Aircraft, Part::Velocity], Param::TrackDeg))
            }
            other => panic!("expected an invalid-input error, got {other:?}"),
        }
    }

    #[test]
    fn cross_track_error_is_positive_to_the_right_of_the_track() {
        let request = PlanRequest {
            target: Vector2::new(0.0, 1000.0),
            aircraft: Aircraft {
                up_m: 100.0,
                approach: Approach::Track { ground_speed_mps: 20.0, track_deg: Some(0.0) },
                vertical_speed_mps: 0.0,
            },
            cargo: Cargo::new(10.0, 1.05, 0.09).unwrap(),
            environment: environment(1.225, Wind::Calm),
            model: Model::Numerical,
            current_position: Some(Vector2::new(30.0, 0.0)),
            ground: Ground::Plane,
        };
        let plan = plan(&request, &Work::unlimited()).unwrap();
        let run_in = plan.run_in.unwrap();
        assert!((run_in.cross_track_error_m - 30.0).abs() < 1e-9);
        assert!((run_in.distance_to_release_m - plan.release_point.y).abs() < 1e-9);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200))]

        #[test]
        fn the_release_point_round_trips_to_the_target(
            s in any_scenario(),
            target in (-5000.0..5000.0_f64, -5000.0..5000.0_f64),
        ) {
            let v = s.velocity();
            let request = PlanRequest {
                target: Vector2::new(target.0, target.1),
                aircraft: Aircraft {
                    up_m: s.height_m(),
                    approach: Approach::Track { ground_speed_mps: v.xy().norm(), track_deg: Some(model::wind::bearing_deg(v.xy())) },
                    vertical_speed_mps: v.z,
                },
                cargo: s.cargo().clone(),
                environment: s.environment().clone(),
                model: Model::Numerical,
                current_position: None,
                ground: Ground::Plane,
            };
            let plan = plan(&request, &Work::unlimited()).unwrap();
            prop_assert!(plan.miss_distance_m < 1e-3, "miss {}", plan.miss_distance_m);
        }
    }
}
