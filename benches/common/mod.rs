//! Scenarios shared by the benchmarks.

#![allow(dead_code)]

use airdrop_planner::ballistics::model::parachute::{
    Filling, Stage, StageSpec, Trigger, drag_area_for_rate_of_descent_m2,
};
use airdrop_planner::ballistics::{Atmosphere, Cargo, Environment, ReleaseVelocity, Scenario, Wind};
use nalgebra::Vector3;

/// The ISA with a 5 m/s wind toward the north.
pub fn environment() -> Environment {
    Environment::new(None, Atmosphere::isa(0.0, 0.0).unwrap(), Wind::constant_vector(0.0, 5.0).unwrap()).unwrap()
}

/// 10 kg, Cd 1.05, 0.09 m^2, released at 200 m and 50 m/s east with a 5 m/s crosswind, ISA.
pub fn reference() -> Scenario {
    let velocity = ReleaseVelocity::Vector(Vector3::new(50.0, 0.0, 0.0));
    Scenario::new(Cargo::new(10.0, 1.05, 0.09).unwrap(), Vector3::new(0.0, 0.0, 200.0), velocity, environment())
        .unwrap()
}

/// A static-line drop from 300 m: a 100 kg bundle at 60 m/s east, its cargo canopy (7 m/s at
/// sea level) triggered 1 s after release, 0.5 s of line stretch, 1.5 s of filling (exponent 2),
/// in the ISA with a 5 m/s crosswind.
pub fn static_line() -> Scenario {
    let stage = Stage::new(StageSpec {
        name: "cargo canopy".into(),
        drag_area_m2: drag_area_for_rate_of_descent_m2(100.0, 7.0),
        trigger: Trigger::AfterRelease(1.0),
        line_stretch_s: Some(0.5),
        filling: Some(Filling::Time(1.5)),
        exponent: Some(2.0),
        opening_force_coefficient: None,
    })
    .unwrap();
    let cargo = Cargo::new(100.0, 1.0, 0.5).unwrap().with_stages(vec![stage]).unwrap();
    let velocity = ReleaseVelocity::Vector(Vector3::new(60.0, 0.0, 0.0));
    Scenario::new(cargo, Vector3::new(0.0, 0.0, 300.0), velocity, environment()).unwrap()
}
