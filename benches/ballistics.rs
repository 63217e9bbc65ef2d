//! Benchmarks of the ballistics core: `cargo bench --bench ballistics`.

use std::hint::black_box;

use airdrop_planner::ballistics::{
    Atmosphere, Cargo, Environment, Model, ReleaseVelocity, Sampling, Scenario, Wind, Work, simulate, trajectory,
};
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;

/// 10 kg, Cd 1.05, 0.09 m^2, released at 200 m and 50 m/s east with a 5 m/s crosswind, ISA.
fn reference() -> Scenario {
    let environment =
        Environment::new(None, Atmosphere::isa(0.0, 0.0).unwrap(), Wind::constant_vector(0.0, 5.0).unwrap()).unwrap();
    let velocity = ReleaseVelocity::Vector(Vector3::new(50.0, 0.0, 0.0));
    Scenario::new(Cargo::new(10.0, 1.05, 0.09).unwrap(), Vector3::new(0.0, 0.0, 200.0), velocity, environment).unwrap()
}

fn benches(c: &mut Criterion) {
    let scenario = reference();
    c.bench_function("impact/numerical", |b| b.iter(|| simulate(black_box(&scenario), Model::Numerical)));
    c.bench_function("impact/analytic", |b| b.iter(|| simulate(black_box(&scenario), Model::Analytic)));
    c.bench_function("impact/vacuum", |b| b.iter(|| simulate(black_box(&scenario), Model::Vacuum)));
    let sampling = Sampling::points(100, 10_000).unwrap();
    c.bench_function("trajectory/100_points", |b| {
        b.iter(|| trajectory(black_box(&scenario), Model::Numerical, sampling, 10_000, &Work::unlimited()))
    });
}

criterion_group!(ballistics, benches);
criterion_main!(ballistics);
