//! Helpers shared by the core's tests: the seed's reference cases, builders of scenarios,
//! parachute stages and plan requests, and a strategy of random valid scenarios.

use nalgebra::{Vector2, Vector3};
use proptest::prelude::*;

use super::model::ground::{Ground, OffSurface, Patch, Rectangle, Surface};
use super::model::parachute::{Stage, StageSpec, Trigger};
use super::*;

/// Standard gravity, m/s^2.
pub const G: f64 = STANDARD_GRAVITY;

/// The standard normal distribution function.
pub fn normal_cdf(x: f64) -> f64 {
    0.5 * libm::erfc(-x * std::f64::consts::FRAC_1_SQRT_2)
}

/// The drop zone of the rectangle between `west` and `east`, `south` and `north` (m).
pub fn rectangle(west: f64, south: f64, east: f64, north: f64) -> zone::DropZone {
    let corners = [(west, south), (east, south), (east, north), (west, north)];
    zone::DropZone::new(&corners.map(|(x, y)| Vector2::new(x, y))).unwrap()
}

/// |a - b| / |b|.
pub fn relative(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

/// Small errors in every input.
pub fn small() -> Uncertainty {
    Uncertainty::new(Sigmas {
        wind_mps: 0.4,
        wind_direction_deg: 3.0,
        release_timing_s: 0.1,
        release_horizontal_m: 2.0,
        release_vertical_m: 2.0,
        release_velocity_mps: 0.4,
        drag_coefficient_relative: 0.03,
        mass_relative: 0.02,
        ..Sigmas::default()
    })
    .unwrap()
}

/// Gravity, a constant `density` and `wind`.
pub fn environment(density: f64, wind: Wind) -> Environment {
    Environment::new(None, Atmosphere::constant(density).unwrap(), wind).unwrap()
}

/// A release of `cargo` at `up` above the origin with the ground `velocity`.
pub fn scenario(cargo: Cargo, up: f64, velocity: Vector3<f64>, environment: Environment) -> Scenario {
    Scenario::new(cargo, Vector3::new(0.0, 0.0, up), ReleaseVelocity::Vector(velocity), environment).unwrap()
}

/// The seed's reference case: 10 kg, Cd 1.05, 0.09 m^2, 200 m, 50 m/s east, wind (-3, +5).
pub fn reference_drop() -> Scenario {
    let wind = Wind::constant_vector(-3.0, 5.0).unwrap();
    scenario(Cargo::new(10.0, 1.05, 0.09).unwrap(), 200.0, Vector3::new(50.0, 0.0, 0.0), environment(1.225, wind))
}

/// Where the seed's reference case lands under `model`.
pub fn reference_impact(model: Model) -> Impact {
    simulate(&reference_drop(), model).unwrap()
}

/// A stage of `drag_area_m2` on `trigger`, every other setting its default.
pub fn stage(name: &str, drag_area_m2: f64, trigger: Trigger) -> StageSpec {
    StageSpec {
        name: name.into(),
        drag_area_m2,
        count: None,
        cluster_efficiency: None,
        provenance: None,
        trigger,
        line_stretch_s: None,
        filling: None,
        exponent: None,
        opening_force_coefficient: None,
    }
}

/// A cargo of `mass_kg` (Cd 1.05 on 0.09 m^2) under the stages `specs`.
pub fn cargo(mass_kg: f64, specs: Vec<StageSpec>) -> Cargo {
    let stages = specs.into_iter().map(|spec| Stage::new(spec).unwrap()).collect();
    Cargo::new(mass_kg, 1.05, 0.09).unwrap().with_stages(stages).unwrap()
}

/// A release of `cargo` at `up_m` above the origin with the ground `velocity`, through
/// `atmosphere` and `wind`.
pub fn drop(cargo: Cargo, up_m: f64, velocity: Vector3<f64>, atmosphere: Atmosphere, wind: Wind) -> Scenario {
    let environment = Environment::new(None, atmosphere, wind).unwrap();
    Scenario::new(cargo, Vector3::new(0.0, 0.0, up_m), ReleaseVelocity::Vector(velocity), environment).unwrap()
}

/// [`drop`] in calm air of sea-level density.
pub fn calm(cargo: Cargo, up_m: f64, velocity: Vector3<f64>) -> Scenario {
    drop(cargo, up_m, velocity, Atmosphere::constant(1.225).unwrap(), Wind::Calm)
}

/// Gravity, the ISA at sea level and `wind`.
pub fn isa_environment(wind: Wind) -> Environment {
    Environment::new(None, Atmosphere::isa(0.0, 0.0).unwrap(), wind).unwrap()
}

/// The seed's reference cargo: 10 kg, Cd 1.05, 0.09 m^2.
pub fn reference_cargo() -> Cargo {
    Cargo::new(10.0, 1.05, 0.09).unwrap()
}

/// The seed's reference cargo at 200 m and 50 m/s east, 5 m/s wind toward the north, ISA.
pub fn reference_scenario() -> Scenario {
    Scenario::new(
        reference_cargo(),
        Vector3::new(0.0, 0.0, 200.0),
        ReleaseVelocity::Vector(Vector3::new(50.0, 0.0, 0.0)),
        isa_environment(Wind::constant_vector(0.0, 5.0).unwrap()),
    )
    .unwrap()
}

/// The reference cargo to plan from 150 m onto (1000, -500) at `airspeed_mps` on a heading
/// into the wind, over the ISA.
pub fn heading_request(airspeed_mps: f64, wind: Wind) -> PlanRequest {
    PlanRequest {
        target: Vector2::new(1000.0, -500.0),
        aircraft: Aircraft {
            up_m: 150.0,
            approach: Approach::Heading { airspeed_mps, heading_deg: None },
            vertical_speed_mps: 0.0,
        },
        cargo: reference_cargo(),
        environment: isa_environment(wind),
        model: Model::Numerical,
        current_position: None,
        ground: Ground::Plane,
    }
}

/// The plan of `request`.
pub fn planned(request: &PlanRequest) -> ReleasePlan {
    plan(request, &Work::unlimited()).unwrap()
}

/// Random valid scenarios: any cargo, release and wind the ranges allow, over the ISA.
pub fn any_scenario() -> impl Strategy<Value = Scenario> {
    (
        (0.1..500.0_f64, 0.2..2.0_f64, 0.005..2.0_f64),
        (5.0..3000.0_f64, 0.0..80.0_f64, 0.0..360.0_f64, -20.0..20.0_f64),
        (0.0..30.0_f64, 0.0..360.0_f64, 0.0..4000.0_f64, -30.0..30.0_f64),
    )
        .prop_map(|((mass, cd, area), (up, speed, track, vz), (wind, from, elevation, dt))| {
            let environment = Environment::new(
                None,
                Atmosphere::isa(elevation, dt).unwrap(),
                Wind::constant_from(wind, from).unwrap(),
            )
            .unwrap();
            let velocity = ReleaseVelocity::Track { ground_speed_mps: speed, track_deg: track, vertical_speed_mps: vz };
            Scenario::new(Cargo::new(mass, cd, area).unwrap(), Vector3::new(0.0, 0.0, up), velocity, environment)
                .unwrap()
        })
}

/// The parts and the parameter a core error names, to compare in one assertion.
pub fn named(error: &ParamError) -> (Vec<Part>, Param) {
    (error.parts.clone(), error.param)
}

/// The plane `up = slope.0 east + slope.1 north + offset` as a terrain surface.
#[derive(Debug)]
pub struct TiltedPlane {
    /// The gradient, (d/d east, d/d north).
    pub slope: (f64, f64),
    /// The height at the origin, m.
    pub offset: f64,
}

impl Surface for TiltedPlane {
    fn height_m(&self, east_m: f64, north_m: f64) -> Result<f64, OffSurface> {
        Ok(self.slope.0 * east_m + self.slope.1 * north_m + self.offset)
    }

    fn patch(&self, rectangle: &Rectangle) -> Result<Patch, OffSurface> {
        let (east, north) = rectangle.centre();
        Ok(Patch::Smooth {
            height_m: self.height_m(east, north)?,
            slope: self.slope,
            remainder_m: 0.0,
            steepest: self.slope.0.hypot(self.slope.1),
        })
    }
}

/// Flat ground at 0 with a ridge running north along `east = at_east_m`: a tent `peak_m` high
/// and `half_width_m` wide each side, in three plane pieces.
#[derive(Debug)]
pub struct Ridge {
    /// East of the crest, m.
    pub at_east_m: f64,
    /// Height of the crest, m.
    pub peak_m: f64,
    /// Half the width of its foot, m.
    pub half_width_m: f64,
}

impl Ridge {
    /// The piece east `x` is in: -1 and 1 the flanks, 0 flat.
    fn piece(&self, x: f64) -> i32 {
        let offset = x - self.at_east_m;
        if offset.abs() >= self.half_width_m {
            0
        } else if offset < 0.0 {
            -1
        } else {
            1
        }
    }
}

impl Surface for Ridge {
    fn height_m(&self, east_m: f64, _: f64) -> Result<f64, OffSurface> {
        Ok((self.peak_m * (1.0 - (east_m - self.at_east_m).abs() / self.half_width_m)).max(0.0))
    }

    fn patch(&self, rectangle: &Rectangle) -> Result<Patch, OffSurface> {
        let (west, east) = rectangle.east;
        let (centre, _) = rectangle.centre();
        if self.piece(west) == self.piece(east) && !(west < self.at_east_m && self.at_east_m < east) {
            let gradient = -f64::from(self.piece(centre)) * self.peak_m / self.half_width_m;
            return Ok(Patch::Smooth {
                height_m: self.height_m(centre, 0.0)?,
                slope: (gradient, 0.0),
                remainder_m: 0.0,
                steepest: gradient.abs(),
            });
        }
        let crest = self.at_east_m.clamp(west, east);
        Ok(Patch::Highest(self.height_m(crest, 0.0)?))
    }
}
