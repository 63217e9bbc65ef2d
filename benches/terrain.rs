//! Benchmarks of the elevation models: a lookup on the real SRTM model, loading a 1 arc-second
//! `.hgt` tile (3601 x 3601 samples, 25.9 MB), and the seed's reference fall onto the SRTM
//! model's terrain against the same fall onto the plane, once and as a Monte Carlo of 10,000
//! draws, in one run: `cargo bench --bench terrain`.

use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Duration;

mod common;

use std::sync::Arc;

use airdrop_planner::api::geodesy::{GeoPoint, LocalFrame};
use airdrop_planner::api::surface::FrameSurface;
use airdrop_planner::ballistics::ground::Ground;
use airdrop_planner::ballistics::{
    Atmosphere, Cargo, Environment, Model, MonteCarloOptions, ReleaseVelocity, Scenario, Wind, Work, monte_carlo,
    simulate,
};
use airdrop_planner::terrain::{self, Lookup};
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;

/// The seed's reference fall (10 kg, 200 m, 50 m/s east, wind (-3, +5)) released over the SRTM
/// model at (39.5, 40.4): on the plane at the terrain's height there, and onto the terrain.
fn falls(models: terrain::Terrain) -> (Scenario, Scenario) {
    let (lat_deg, lon_deg) = (39.5, 40.4);
    let Lookup::Found(found) = models.at(lat_deg, lon_deg) else { panic!("the model covers the release") };
    let frame = LocalFrame::new(GeoPoint { lat_deg, lon_deg }, found.height_msl_m);
    let environment = Environment::new(
        None,
        Atmosphere::constant(1.225).expect("a density"),
        Wind::constant_vector(-3.0, 5.0).expect("a wind"),
    )
    .expect("an environment");
    let plane = Scenario::new(
        Cargo::new(10.0, 1.05, 0.09).expect("a cargo"),
        Vector3::new(0.0, 0.0, 200.0),
        ReleaseVelocity::Vector(Vector3::new(50.0, 0.0, 0.0)),
        environment,
    )
    .expect("a scenario");
    let surface = FrameSurface::new(Arc::new(models), frame, found.height_msl_m);
    let terrain = plane.clone().on_ground(Ground::Terrain(Arc::new(surface))).expect("above the terrain");
    (plane, terrain)
}

/// A 1 arc-second tile of gentle hills, written once into the target's temporary directory.
fn tile() -> PathBuf {
    let path = Path::new(env!("CARGO_TARGET_TMPDIR")).join("N39E040.hgt");
    let side = 3601;
    let mut bytes = Vec::with_capacity(side * side * 2);
    for row in 0..side {
        for column in 0..side {
            let height = 1500.0 + 300.0 * ((row as f64) / 200.0).sin() * ((column as f64) / 170.0).cos();
            bytes.extend_from_slice(&(height as i16).to_be_bytes());
        }
    }
    std::fs::write(&path, bytes).expect("the tile is written");
    path
}

fn benches(c: &mut Criterion) {
    let srtm = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/terrain/srtm_ref.tif");
    let models = terrain::load(&[srtm], 256 << 20).expect("the model loads");
    // A walk over the model's cells, 1,000 points a different cell each.
    let points: Vec<(f64, f64)> = (0..1000)
        .map(|i| (39.2 + 0.79 * ((i * 37) % 1000) as f64 / 1000.0, 40.02 + 0.79 * i as f64 / 1000.0))
        .collect();
    c.bench_function("terrain/elevation_1000_points", |b| {
        b.iter(|| {
            for &(lat, lon) in &points {
                black_box(models.at(black_box(lat), lon));
            }
        })
    });
    let srtm = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/terrain/srtm_ref.tif");
    let (plane, on_terrain) = falls(terrain::load(&[srtm], 256 << 20).expect("the model loads"));
    let mut group = c.benchmark_group("terrain/impact");
    group.bench_function("on_plane", |b| b.iter(|| simulate(black_box(&plane), Model::Numerical).expect("lands")));
    group.bench_function("on_terrain", |b| {
        b.iter(|| simulate(black_box(&on_terrain), Model::Numerical).expect("lands"))
    });
    group.finish();
    let uncertainty = common::uncertainty();
    let options = MonteCarloOptions::new(10_000, 42, 0).expect("options");
    let mut group = c.benchmark_group("terrain/monte_carlo_10000");
    group.sample_size(10).measurement_time(Duration::from_secs(10));
    for (name, scenario) in [("on_plane", &plane), ("on_terrain", &on_terrain)] {
        group.bench_function(name, |b| {
            b.iter(|| {
                monte_carlo(black_box(scenario), &uncertainty, &options, None, &Work::unlimited()).expect("lands")
            })
        });
    }
    group.finish();
    let tile = tile();
    let mut group = c.benchmark_group("terrain/load");
    group.sample_size(10);
    group.bench_function("hgt_1_arc_second", |b| {
        b.iter(|| terrain::load(black_box(std::slice::from_ref(&tile)), 256 << 20).expect("the tile loads"))
    });
    group.finish();
}

criterion_group!(terrain_benches, benches);
criterion_main!(terrain_benches);
