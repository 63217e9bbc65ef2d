//! Benchmarks of landing dispersion: `cargo bench --bench dispersion`.
//!
//! Targets (issue 6, on 2 cores): Monte Carlo with 10,000 samples under 100 ms, linearized
//! under 1 ms, the optimal-heading search with linearized dispersion under 50 ms.

use std::hint::black_box;
use std::time::Duration;

use airdrop_planner::ballistics::{
    Aircraft, Approach, Atmosphere, Cargo, Environment, Model, MonteCarloOptions, PlanRequest, ReleaseVelocity,
    Scenario, Sigmas, Uncertainty, Wind, Work, linearized, monte_carlo, optimal_heading,
};
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{Vector2, Vector3};

/// 10 kg, Cd 1.05, 0.09 m^2, released at 200 m and 50 m/s east with a 5 m/s crosswind, ISA
/// (the scenario of the `ballistics` benchmark).
fn reference() -> Scenario {
    let velocity = ReleaseVelocity::Vector(Vector3::new(50.0, 0.0, 0.0));
    Scenario::new(Cargo::new(10.0, 1.05, 0.09).unwrap(), Vector3::new(0.0, 0.0, 200.0), velocity, environment())
        .unwrap()
}

fn environment() -> Environment {
    Environment::new(None, Atmosphere::isa(0.0, 0.0).unwrap(), Wind::constant_vector(0.0, 5.0).unwrap()).unwrap()
}

/// Every input uncertain.
fn uncertainty() -> Uncertainty {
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

fn benches(c: &mut Criterion) {
    let scenario = reference();
    let uncertainty = uncertainty();
    let mut group = c.benchmark_group("dispersion");
    group.sample_size(20).measurement_time(Duration::from_secs(10));
    let options = MonteCarloOptions::new(10_000, 42, 0).unwrap();
    group.bench_function("monte_carlo/10000", |b| {
        b.iter(|| monte_carlo(black_box(&scenario), &uncertainty, &options, None, &Work::unlimited()).unwrap())
    });
    group.bench_function("linearized", |b| {
        b.iter(|| linearized(black_box(&scenario), &uncertainty, None, &Work::unlimited()).unwrap())
    });
    let request = PlanRequest {
        target: Vector2::new(0.0, 0.0),
        aircraft: Aircraft {
            up_m: 200.0,
            approach: Approach::Heading { airspeed_mps: 40.0, heading_deg: None },
            vertical_speed_mps: 0.0,
        },
        cargo: Cargo::new(10.0, 1.05, 0.09).unwrap(),
        environment: environment(),
        model: Model::Numerical,
        current_position: None,
    };
    group.bench_function("optimal_heading", |b| {
        b.iter(|| optimal_heading(black_box(&request), &uncertainty, None, &Work::unlimited()).unwrap())
    });
    group.finish();
}

criterion_group!(dispersion, benches);
criterion_main!(dispersion);
