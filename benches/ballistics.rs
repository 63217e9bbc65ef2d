//! Benchmarks of the ballistics core: `cargo bench --bench ballistics`.

use std::hint::black_box;

mod common;

use airdrop_planner::ballistics::{Model, Sampling, Work, simulate, trajectory};
use common::{layered_12, reference, sounding_12, static_line};
use criterion::{Criterion, criterion_group, criterion_main};

fn benches(c: &mut Criterion) {
    let scenario = reference();
    c.bench_function("impact/numerical", |b| b.iter(|| simulate(black_box(&scenario), Model::Numerical)));
    c.bench_function("impact/analytic", |b| b.iter(|| simulate(black_box(&scenario), Model::Analytic)));
    c.bench_function("impact/vacuum", |b| b.iter(|| simulate(black_box(&scenario), Model::Vacuum)));
    let parachute = static_line();
    c.bench_function("impact/parachute", |b| b.iter(|| simulate(black_box(&parachute), Model::Numerical)));
    let (layered, sounding) = (layered_12(), sounding_12());
    c.bench_function("impact/layers_12_levels", |b| b.iter(|| simulate(black_box(&layered), Model::Numerical)));
    c.bench_function("impact/sounding_12_levels", |b| b.iter(|| simulate(black_box(&sounding), Model::Numerical)));
    let sampling = Sampling::points(100, 10_000).unwrap();
    c.bench_function("trajectory/100_points", |b| {
        b.iter(|| trajectory(black_box(&scenario), Model::Numerical, sampling, 10_000, &Work::unlimited()))
    });
}

criterion_group!(ballistics, benches);
criterion_main!(ballistics);
