//! Benchmarks of landing dispersion: `cargo bench --bench dispersion`.
//!
//! Targets (issue 6, on 2 cores): Monte Carlo with 10,000 samples under 100 ms, linearized
//! under 1 ms, the optimal-heading search with linearized dispersion under 50 ms. Issue 22: a
//! stick of 4 over a 20-vertex zone, Monte Carlo of 10,000 passes and linearized, and its
//! acceptability region on 250 x 250 candidates, well under a second each.

use std::hint::black_box;
use std::time::Duration;

mod common;

use airdrop_planner::ballistics::ground::Ground;
use airdrop_planner::ballistics::region::{Grid, MAX_SIDE, REGION_DRAWS, REGION_SEED, Region, along};
use airdrop_planner::ballistics::stick::Stick;
use airdrop_planner::ballistics::zone::DropZone;
use airdrop_planner::ballistics::{
    Aircraft, Approach, Cargo, Model, MonteCarloOptions, PlanRequest, Sigmas, Uncertainty, Work, linearized,
    monte_carlo, optimal_heading, stick_dispersion,
};
use common::{environment, layered_100, reference, static_line, uncertainty};
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector2;

fn benches(c: &mut Criterion) {
    let scenario = reference();
    let uncertainty = uncertainty();
    let mut group = c.benchmark_group("dispersion");
    group.sample_size(20).measurement_time(Duration::from_secs(10));
    let options = MonteCarloOptions::new(10_000, 42, 0).unwrap();
    group.bench_function("monte_carlo/10000", |b| {
        b.iter(|| monte_carlo(black_box(&scenario), &uncertainty, &options, None, &Work::unlimited()).unwrap())
    });
    // A fall through 100 wind layers: its cost is in the layers' kinks and the wind's lookup.
    let layered = layered_100();
    let fewer = MonteCarloOptions::new(1_000, 42, 0).unwrap();
    group.bench_function("monte_carlo_layers_100/1000", |b| {
        b.iter(|| monte_carlo(black_box(&layered), &uncertainty, &fewer, None, &Work::unlimited()).unwrap())
    });
    let parachute = static_line();
    let stages =
        Uncertainty::new(Sigmas { deployment_delay_s: 0.2, drag_area_relative: 0.05, ..*uncertainty.sigmas() })
            .unwrap();
    group.bench_function("monte_carlo_parachute/10000", |b| {
        b.iter(|| monte_carlo(black_box(&parachute), &stages, &options, None, &Work::unlimited()).unwrap())
    });
    group.bench_function("linearized", |b| {
        b.iter(|| linearized(black_box(&scenario), &uncertainty, None, &Work::unlimited()).unwrap())
    });
    // A stick of 4 bundles 1 s apart over a 20-vertex zone: an ellipse of 180 by 60 m around
    // the pattern (the seed's impact, then 50 m on per bundle).
    let stick = Stick::new(vec![Cargo::new(10.0, 1.05, 0.09).unwrap(); 4], 1.0, 0.2).unwrap();
    let zone = ellipse_zone(180.0, 60.0);
    group.bench_function("stick_4_zone_20/monte_carlo_10000", |b| {
        b.iter(|| {
            stick_dispersion(
                black_box(&scenario),
                &uncertainty,
                &stick,
                Some(&options),
                None,
                Some(&zone),
                &Work::unlimited(),
            )
            .unwrap()
        })
    });
    group.bench_function("stick_4_zone_20/linearized", |b| {
        b.iter(|| {
            stick_dispersion(black_box(&scenario), &uncertainty, &stick, None, None, Some(&zone), &Work::unlimited())
                .unwrap()
        })
    });
    // Its acceptability region over a 20-vertex zone 500 m across: 250 x 250 candidates 2 m
    // apart, 10,000 draws of the four impacts, and the window along the track.
    let wide = ellipse_zone(250.0, 250.0);
    let linear = stick_dispersion(&scenario, &uncertainty, &stick, None, None, Some(&wide), &Work::unlimited())
        .unwrap()
        .linear
        .unwrap();
    let grid = Grid::over(&wide, 2.0, MAX_SIDE);
    assert_eq!((grid.columns, grid.rows), (250, 250));
    let center = Vector2::new(325.0, 5.0);
    group.bench_function("stick_4_zone_20/region_250x250", |b| {
        b.iter(|| {
            let draws = black_box(&linear).sample(REGION_DRAWS, REGION_SEED);
            let region = Region::count(&wide, &draws, center, grid);
            (region.polygons(0.9), along(&wide, &draws, Vector2::new(1.0, 0.0), 0.9))
        })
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
        ground: Ground::Plane,
    };
    group.bench_function("optimal_heading", |b| {
        b.iter(|| optimal_heading(black_box(&request), &uncertainty, None, &Work::unlimited()).unwrap())
    });
    group.finish();
}

/// A 20-vertex zone around (250, 5) m inscribed in the ellipse of semi-axes `east_m` and `north_m`.
fn ellipse_zone(east_m: f64, north_m: f64) -> DropZone {
    let ring: Vec<Vector2<f64>> = (0..20)
        .map(|i| {
            let angle = std::f64::consts::TAU * f64::from(i) / 20.0;
            Vector2::new(250.0 + east_m * angle.cos(), 5.0 + north_m * angle.sin())
        })
        .collect();
    DropZone::new(&ring).unwrap()
}

criterion_group!(dispersion, benches);
criterion_main!(dispersion);
