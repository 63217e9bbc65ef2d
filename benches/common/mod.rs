//! Scenarios shared by the benchmarks.

#![allow(dead_code)]

use airdrop_planner::ballistics::constants::SEA_LEVEL_DENSITY;
use airdrop_planner::ballistics::parachute::{Filling, Stage, StageSpec, Trigger, drag_area_for_rated_descent_m2};
use std::sync::Arc;

use airdrop_planner::ballistics::air::geometric_m;
use airdrop_planner::ballistics::constants::ZERO_CELSIUS_K;
use airdrop_planner::ballistics::sounding::{Humidity, LevelSpec, Sounding};
use airdrop_planner::ballistics::{
    Atmosphere, Cargo, Environment, Layer, ReleaseVelocity, Scenario, Sigmas, Uncertainty, Wind,
};
use nalgebra::Vector3;

/// The lowest 12 levels of the Perth Airport sounding of 00Z 22 March 2010 (University of
/// Wyoming): pressure hPa, geopotential height m, temperature and dewpoint C, wind from deg, knots.
const PERTH: [(f64, f64, f64, f64, f64, f64); 12] = [
    (1014.0, 20.0, 22.0, 18.2, 115.0, 7.0),
    (1000.0, 136.0, 20.6, 18.1, 100.0, 10.0),
    (949.0, 587.0, 17.4, 17.2, 70.0, 16.0),
    (925.0, 806.0, 16.4, 16.3, 55.0, 19.0),
    (896.0, 1077.0, 15.0, 15.0, 53.0, 20.0),
    (884.0, 1192.0, 15.4, 14.6, 52.0, 21.0),
    (850.0, 1524.0, 12.8, 11.8, 50.0, 22.0),
    (845.0, 1574.0, 12.4, 11.6, 50.0, 22.0),
    (830.0, 1725.0, 13.6, 10.3, 52.0, 20.0),
    (766.0, 2398.0, 10.2, 5.2, 58.0, 15.0),
    (700.0, 3142.0, 5.0, -2.0, 65.0, 8.0),
    (651.0, 3731.0, 1.0, -8.0, 53.0, 13.0),
];

/// The 12 Perth levels' winds as layers over a ground plane at 20 m.
fn perth_layers() -> Wind {
    let layers = PERTH
        .iter()
        .map(|&(_, h, _, _, from, knots)| Layer::new(geometric_m(h) - 20.0, knots * 1852.0 / 3600.0, from).unwrap())
        .collect();
    Wind::layers(layers).unwrap()
}

/// A 10 kg box released at 2000 m and 50 m/s east over Perth Airport (20 m), the ISA with the 12
/// Perth levels' winds as a layered wind.
pub fn layered_12() -> Scenario {
    let atmosphere = Atmosphere::isa(20.0, 0.0).unwrap();
    drop_at_2000_m(Environment::new(None, atmosphere, perth_layers()).unwrap())
}

/// [`layered_12`] through the 12 Perth levels as a sounding: the same winds, the measured air.
pub fn sounding_12() -> Scenario {
    let specs: Vec<LevelSpec> = PERTH
        .iter()
        .map(|&(p, h, t, td, from, knots)| LevelSpec {
            altitude_msl_m: Some(geometric_m(h)),
            pressure_pa: Some(p * 100.0),
            temperature_k: t + ZERO_CELSIUS_K,
            humidity: Humidity::Dewpoint(td + ZERO_CELSIUS_K),
            wind: Some((knots * 1852.0 / 3600.0, from)),
        })
        .collect();
    let sounding = Sounding::new(&specs, 20.0, 11_000.0).unwrap();
    drop_at_2000_m(Environment::new(None, Atmosphere::Sounding(Arc::new(sounding)), perth_layers()).unwrap())
}

/// [`layered_12`]'s drop through 100 layers, one every 20 m from the ground to the release
/// height (the most a request may give), the speed and direction changing from one to the next.
pub fn layered_100() -> Scenario {
    let layers = (0..100)
        .map(|i| Layer::new(f64::from(i) * 20.0, 3.0 + f64::from(i % 7), f64::from(i * 37 % 360)).unwrap())
        .collect();
    let atmosphere = Atmosphere::isa(20.0, 0.0).unwrap();
    drop_at_2000_m(Environment::new(None, atmosphere, Wind::layers(layers).unwrap()).unwrap())
}

fn drop_at_2000_m(environment: Environment) -> Scenario {
    let velocity = ReleaseVelocity::Vector(Vector3::new(50.0, 0.0, 0.0));
    Scenario::new(Cargo::new(10.0, 1.05, 0.09).unwrap(), Vector3::new(0.0, 0.0, 2000.0), velocity, environment).unwrap()
}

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
        drag_area_m2: drag_area_for_rated_descent_m2(7.0, 100.0, SEA_LEVEL_DENSITY),
        count: None,
        cluster_efficiency: None,
        provenance: None,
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

/// Every input of a free fall uncertain: the dispersion benchmarks' uncertainty.
pub fn uncertainty() -> Uncertainty {
    Uncertainty::new(Sigmas {
        wind_mps: 1.0,
        wind_direction_deg: 5.0,
        release_timing_s: 0.3,
        release_horizontal_m: 5.0,
        release_vertical_m: 3.0,
        release_velocity_mps: 1.0,
        drag_coefficient_relative: 0.05,
        mass_relative: 0.02,
        ..Sigmas::default()
    })
    .unwrap()
}
