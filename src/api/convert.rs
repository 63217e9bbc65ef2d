//! Request types into core values: the one place where input is checked. Each core
//! constructor checks its own ranges; this adds the JSON pointer of every field it rejects.

use nalgebra::{Vector2, Vector3};

use super::problem::FieldProblem;
use super::requests::{
    AircraftInput, AircraftVelocityInput, AtmosphereInput, CargoInput, GroundPointInput, ModelName,
    ReleasePointRequest, ScenarioRequest, TrajectoryRequest, VelocityInput, WindInput,
};
use crate::ballistics::limits::{self, ParamError};
use crate::ballistics::{
    Aircraft, Approach, Atmosphere, Cargo, Environment, Layer, Model, PlanRequest, ReleaseVelocity, Scenario, ShearLaw,
    Wind,
};

/// Invalid fields found so far.
pub type FieldProblems = Vec<FieldProblem>;

/// Points `error` at `prefix` + its parameter.
fn at(prefix: &str) -> impl Fn(ParamError) -> FieldProblem + '_ {
    move |error| {
        let pointer = if error.param.is_empty() { prefix.to_owned() } else { format!("{prefix}/{}", error.param) };
        FieldProblem::new(pointer, error.message)
    }
}

/// Collects the errors of `result` into `problems`, keeping the value when there is one.
fn collect<T>(problems: &mut FieldProblems, result: Result<T, FieldProblems>) -> Option<T> {
    result.map_err(|errors| problems.extend(errors)).ok()
}

impl From<ModelName> for Model {
    fn from(name: ModelName) -> Self {
        match name {
            ModelName::Numerical => Model::Numerical,
            ModelName::Analytic => Model::Analytic,
            ModelName::Vacuum => Model::Vacuum,
        }
    }
}

impl From<Model> for ModelName {
    fn from(model: Model) -> Self {
        match model {
            Model::Numerical => ModelName::Numerical,
            Model::Analytic => ModelName::Analytic,
            Model::Vacuum => ModelName::Vacuum,
        }
    }
}

/// The cargo.
pub fn cargo(input: &CargoInput) -> Result<Cargo, FieldProblems> {
    let result = match input {
        CargoInput::Drag(c) => Cargo::new(c.mass_kg, c.drag_coefficient, c.reference_area_m2),
        CargoInput::Ballistic(c) => Cargo::from_ballistic_coefficient(c.mass_kg, c.ballistic_coefficient_kg_m2),
    };
    result.map_err(|errors| errors.into_iter().map(at("/cargo")).collect())
}

/// The wind; calm when absent.
pub fn wind(input: Option<&WindInput>) -> Result<Wind, FieldProblems> {
    let to_problems = |errors: Vec<ParamError>| errors.into_iter().map(at("/wind")).collect::<FieldProblems>();
    match input {
        None => Ok(Wind::Calm),
        Some(WindInput::Vector(w)) => Wind::constant_vector(w.east_mps, w.north_mps).map_err(to_problems),
        Some(WindInput::From(w)) => Wind::constant_from(w.speed_mps, w.from_deg).map_err(to_problems),
        Some(WindInput::Layers(w)) => {
            let mut problems = Vec::new();
            let layers: Vec<Layer> = w
                .layers
                .iter()
                .enumerate()
                .filter_map(|(i, layer)| {
                    let prefix = format!("/wind/layers/{i}");
                    Layer::new(layer.up_m, layer.speed_mps, layer.from_deg)
                        .map_err(|errors| problems.extend(errors.into_iter().map(at(&prefix))))
                        .ok()
                })
                .collect();
            if !problems.is_empty() {
                return Err(problems);
            }
            Wind::layers(layers).map_err(to_problems)
        }
        Some(WindInput::Shear(w)) => {
            let law = match (w.power_law_exponent, w.roughness_length_m) {
                (Some(exponent), None) => ShearLaw::Power { exponent },
                (None, Some(roughness_length_m)) => ShearLaw::Log { roughness_length_m },
                _ => {
                    return Err(vec![FieldProblem::new(
                        "/wind",
                        "a shear law needs exactly one of power_law_exponent and roughness_length_m",
                    )]);
                }
            };
            Wind::shear(w.reference_up_m, w.speed_mps, w.from_deg, law).map_err(to_problems)
        }
    }
}

/// The atmosphere over a ground plane at `ground_elevation_m`; the ISA when absent.
pub fn atmosphere(
    input: Option<&AtmosphereInput>,
    ground_elevation_m: Option<f64>,
) -> Result<Atmosphere, FieldProblems> {
    let elevation = ground_elevation_m.unwrap_or(0.0);
    match input {
        Some(AtmosphereInput::Constant(a)) => {
            let mut problems = Vec::new();
            let density = Atmosphere::constant(a.density_kg_m3).map_err(|e| problems.push(at("/atmosphere")(e))).ok();
            if let Err(error) = limits::GROUND_ELEVATION_M.check(elevation) {
                problems.push(at("")(error));
            }
            density.filter(|_| problems.is_empty()).ok_or(problems)
        }
        isa => {
            let deviation = match isa {
                Some(AtmosphereInput::Isa(a)) => a.temperature_deviation_k,
                _ => 0.0,
            };
            Atmosphere::isa(elevation, deviation).map_err(|errors| {
                errors
                    .into_iter()
                    .map(|e| if e.param == "ground_elevation_m" { at("")(e) } else { at("/atmosphere")(e) })
                    .collect()
            })
        }
    }
}

/// Gravity, air and wind.
pub fn environment(
    wind_input: Option<&WindInput>,
    atmosphere_input: Option<&AtmosphereInput>,
    ground_elevation_m: Option<f64>,
    gravity_mps2: Option<f64>,
) -> Result<Environment, FieldProblems> {
    let mut problems = Vec::new();
    let wind = collect(&mut problems, wind(wind_input));
    let atmosphere = collect(&mut problems, atmosphere(atmosphere_input, ground_elevation_m));
    let gravity_checked = gravity_mps2.map(|g| limits::GRAVITY_MPS2.check(g).map_err(|e| vec![at("")(e)]));
    if let Some(Err(errors)) = gravity_checked {
        problems.extend(errors);
    }
    match (wind, atmosphere) {
        (Some(wind), Some(atmosphere)) if problems.is_empty() => {
            Environment::new(gravity_mps2, atmosphere, wind).map_err(|e| vec![at("")(e)])
        }
        _ => Err(problems),
    }
}

fn release_velocity(input: &VelocityInput) -> ReleaseVelocity {
    match input {
        VelocityInput::Vector(v) => ReleaseVelocity::Vector(Vector3::new(v.east_mps, v.north_mps, v.up_mps)),
        VelocityInput::Track(v) => ReleaseVelocity::Track {
            ground_speed_mps: v.ground_speed_mps,
            track_deg: v.track_deg,
            vertical_speed_mps: v.vertical_speed_mps,
        },
        VelocityInput::Heading(v) => ReleaseVelocity::Heading {
            airspeed_mps: v.airspeed_mps,
            heading_deg: v.heading_deg,
            vertical_speed_mps: v.vertical_speed_mps,
        },
    }
}

/// The scenario fields that the impact, time-to-target and trajectory requests share.
pub struct ScenarioFields<'a> {
    request_release: &'a super::requests::ReleaseInput,
    cargo: &'a CargoInput,
    wind: Option<&'a WindInput>,
    atmosphere: Option<&'a AtmosphereInput>,
    ground_elevation_m: Option<f64>,
    gravity_mps2: Option<f64>,
    model: Option<ModelName>,
}

impl<'a> From<&'a ScenarioRequest> for ScenarioFields<'a> {
    fn from(r: &'a ScenarioRequest) -> Self {
        Self {
            request_release: &r.release,
            cargo: &r.cargo,
            wind: r.wind.as_ref(),
            atmosphere: r.atmosphere.as_ref(),
            ground_elevation_m: r.ground_elevation_m,
            gravity_mps2: r.gravity_mps2,
            model: r.model,
        }
    }
}

impl<'a> From<&'a TrajectoryRequest> for ScenarioFields<'a> {
    fn from(r: &'a TrajectoryRequest) -> Self {
        Self {
            request_release: &r.release,
            cargo: &r.cargo,
            wind: r.wind.as_ref(),
            atmosphere: r.atmosphere.as_ref(),
            ground_elevation_m: r.ground_elevation_m,
            gravity_mps2: r.gravity_mps2,
            model: r.model,
        }
    }
}

/// A checked scenario, its model and the ground elevation it was given.
pub struct CheckedScenario {
    /// The scenario.
    pub scenario: Scenario,
    /// The requested model.
    pub model: Model,
    /// Elevation of the ground plane above mean sea level, m.
    pub ground_elevation_m: f64,
}

impl TryFrom<ScenarioFields<'_>> for CheckedScenario {
    type Error = FieldProblems;

    fn try_from(fields: ScenarioFields<'_>) -> Result<Self, FieldProblems> {
        let mut problems = Vec::new();
        let cargo = collect(&mut problems, cargo(fields.cargo));
        let environment = collect(
            &mut problems,
            environment(fields.wind, fields.atmosphere, fields.ground_elevation_m, fields.gravity_mps2),
        );
        let (Some(cargo), Some(environment)) = (cargo, environment) else {
            return Err(problems);
        };
        let position = &fields.request_release.position;
        let scenario = Scenario::new(
            cargo,
            Vector3::new(position.east_m, position.north_m, position.up_m),
            release_velocity(&fields.request_release.velocity),
            environment,
        )
        .map_err(|errors| errors.into_iter().map(at("/release")).collect::<FieldProblems>())?;
        Ok(Self {
            scenario,
            model: fields.model.unwrap_or_default().into(),
            ground_elevation_m: fields.ground_elevation_m.unwrap_or(0.0),
        })
    }
}

fn point(input: &GroundPointInput) -> Vector2<f64> {
    Vector2::new(input.east_m, input.north_m)
}

fn aircraft(input: &AircraftInput) -> Aircraft {
    let (approach, vertical_speed_mps) = match &input.velocity {
        AircraftVelocityInput::Track(v) => {
            (Approach::Track { ground_speed_mps: v.ground_speed_mps, track_deg: v.track_deg }, v.vertical_speed_mps)
        }
        AircraftVelocityInput::Heading(v) => {
            (Approach::Heading { airspeed_mps: v.airspeed_mps, heading_deg: v.heading_deg }, v.vertical_speed_mps)
        }
    };
    Aircraft { up_m: input.up_m, approach, vertical_speed_mps }
}

impl TryFrom<&ReleasePointRequest> for PlanRequest {
    type Error = FieldProblems;

    fn try_from(request: &ReleasePointRequest) -> Result<Self, FieldProblems> {
        let mut problems = Vec::new();
        let cargo = collect(&mut problems, cargo(&request.cargo));
        let environment = collect(
            &mut problems,
            environment(
                request.wind.as_ref(),
                request.atmosphere.as_ref(),
                request.ground_elevation_m,
                request.gravity_mps2,
            ),
        );
        match (cargo, environment) {
            (Some(cargo), Some(environment)) if problems.is_empty() => Ok(PlanRequest {
                target: point(&request.target),
                aircraft: aircraft(&request.aircraft),
                cargo,
                environment,
                model: request.model.unwrap_or_default().into(),
                current_position: request.current_position.as_ref().map(point),
            }),
            _ => Err(problems),
        }
    }
}

/// Points the planner's own parameter errors (`target/east_m`, `aircraft/up_m`, ...) into the body.
pub fn plan_problems(errors: Vec<ParamError>) -> FieldProblems {
    errors.into_iter().map(at("")).collect()
}
