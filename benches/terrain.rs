//! Benchmarks of the elevation models: a lookup on the real SRTM model, and loading a 1
//! arc-second `.hgt` tile (3601 x 3601 samples, 25.9 MB): `cargo bench --bench terrain`.

use std::hint::black_box;
use std::path::{Path, PathBuf};

use airdrop_planner::terrain;
use criterion::{Criterion, criterion_group, criterion_main};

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
