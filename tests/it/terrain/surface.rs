//! The surface on models the tests write: exact on a tilted plane, no seam between adjacent
//! tiles, the finer or the later model winning, voids, and the edge half cell.

use std::path::PathBuf;

use geographiclib_rs::{Geodesic, InverseGeodesic};

use crate::support::dem::{self, GeoTiff, Samples};
use crate::support::{Lookup, Terrain, terrain};

fn load(paths: &[PathBuf]) -> Terrain {
    terrain::load(paths, 256 << 20).expect("the models load")
}

fn found(terrain: &Terrain, lat: f64, lon: f64) -> terrain::Elevation {
    match terrain.at(lat, lon) {
        Lookup::Found(elevation) => elevation,
        other => panic!("{other:?} at {lat}, {lon}"),
    }
}

/// Metres per degree east and north at a latitude, from geodesics on WGS84 (not the crate's
/// formula).
fn metres_per_degree(lat: f64) -> (f64, f64) {
    let wgs84 = Geodesic::wgs84();
    let d = 1e-4;
    let east: f64 = wgs84.inverse(lat, 0.0, lat, d);
    let north: f64 = wgs84.inverse(lat - d / 2.0, 0.0, lat + d / 2.0, 0.0);
    (east / d, north / d)
}

/// Slope and aspect, degrees, of a plane rising `per_lon` metres a degree east and `per_lat`
/// a degree north, at a latitude.
fn closed_form(lat: f64, per_lon: f64, per_lat: f64) -> (f64, f64) {
    let (east_m, north_m) = metres_per_degree(lat);
    let (east, north) = (per_lon / east_m, per_lat / north_m);
    let slope = east.hypot(north).atan().to_degrees();
    let aspect = (-east).atan2(-north).to_degrees().rem_euclid(360.0);
    (slope, aspect)
}

const POINTS: [(f64, f64); 5] = [(39.5, 40.5), (39.001, 40.999), (39.25, 40.123_456), (39.9999, 40.0001), (39.0, 41.0)];

#[test]
fn a_tilted_plane_tile_is_exact() {
    let dir = dem::directory("plane-hgt");
    // 2 m a sample east, 3 m a sample south: 2400 m a degree east, 3600 m a degree north.
    let tile = dem::hgt(&dir, "N39E040.hgt", 1201, |row, column| (1000 + 2 * column as i32 - 3 * row as i32) as i16);
    let terrain = load(&[tile]);
    assert_eq!(
        terrain.models()[0].bounds(),
        terrain::Bounds { west_deg: 40.0, south_deg: 39.0, east_deg: 41.0, north_deg: 40.0 }
    );
    for (lat, lon) in POINTS {
        let at = found(&terrain, lat, lon);
        let expected = 1000.0 + 2400.0 * (lon - 40.0) - 3600.0 * (40.0 - lat);
        assert!((at.height_msl_m - expected).abs() < 1e-6, "{at:?} against {expected} at {lat}, {lon}");
        let (slope, aspect) = closed_form(lat, 2400.0, 3600.0);
        assert!((at.slope_deg - slope).abs() < 1e-6, "{} against {slope}", at.slope_deg);
        assert!((at.aspect_deg.expect("a slope") - aspect).abs() < 1e-6, "{at:?} against {aspect}");
    }
    assert!((180.0..270.0).contains(&closed_form(39.5, 2400.0, 3600.0).1), "downhill is to the south-west");
    assert_eq!(terrain.at(38.999, 40.5), Lookup::Outside);
    assert_eq!(terrain.at(39.5, 41.001), Lookup::Outside);
}

#[test]
fn a_tilted_plane_geotiff_is_exact_both_ways_of_sampling() {
    let dir = dem::directory("plane-tif");
    let cell = 0.001;
    // Rising 5 m a cell north (rows go south) and 1 m a cell west.
    let plane = |row: u32, column: u32| 500.0 - 1.0 * column as f32 + 5.0 * (100 - row) as f32;
    let area = GeoTiff::area((60, 80), cell, (10.0, 47.0), plane).write(&dir, "area.tif");
    let mut point = GeoTiff::area((60, 80), cell, (10.0, 47.0), plane);
    point.keys = dem::epsg_4326(2);
    point.samples = Samples::I16((0..80).flat_map(|r| (0..60).map(move |c| plane(r, c) as i16)).collect());
    let point = point.write(&dir, "point.tif");
    for (path, offset) in [(area, 0.5), (point, 0.0)] {
        let terrain = load(&[path]);
        for (lat, lon) in [(46.97, 10.03), (46.95, 10.011), (46.93, 10.05)] {
            let column = (lon - 10.0) / cell - offset;
            let row = (47.0 - lat) / cell - offset;
            let at = found(&terrain, lat, lon);
            let expected = 500.0 - column + 5.0 * (100.0 - row);
            assert!((at.height_msl_m - expected).abs() < 1e-6, "{at:?} against {expected}");
            let (slope, aspect) = closed_form(lat, -1.0 / cell, 5.0 / cell);
            assert!((at.slope_deg - slope).abs() < 1e-6 && (at.aspect_deg.unwrap() - aspect).abs() < 1e-6, "{at:?}");
        }
    }
}

#[test]
fn a_tiled_geotiff_reads_as_its_strips_would() {
    let dir = dem::directory("tiled");
    let plane = |row: u32, column: u32| (100 + 3 * column as i32 - 2 * row as i32) as i16;
    let path = dir.join("tiled.tif");
    // 40 x 37 samples in tiles of 16: the last column and row of tiles padded.
    std::fs::write(&path, dem::tiled((40, 37), 16, 0.01, (8.0, 46.0), plane)).unwrap();
    let tiled = load(&[path]);
    let mut striped = GeoTiff::area((40, 37), 0.01, (8.0, 46.0), |_, _| 0.0);
    striped.samples = Samples::I16((0..37).flat_map(|r| (0..40).map(move |c| plane(r, c))).collect());
    let striped = load(&[striped.write(&dir, "striped.tif")]);
    assert_eq!(tiled.models()[0].size(), (40, 37));
    assert_eq!(tiled.models()[0].height_range(), Some((100.0 - 72.0, 100.0 + 117.0)));
    for (lat, lon) in [(45.999, 8.001), (45.85, 8.17), (45.635, 8.395), (45.7, 8.2)] {
        assert_eq!(found(&tiled, lat, lon), found(&striped, lat, lon), "at {lat}, {lon}");
    }
}

#[test]
fn adjacent_tiles_on_one_grid_are_one_surface() {
    let dir = dem::directory("seams");
    // Two .hgt tiles side by side (they share the edge column), on one plane.
    let west = dem::hgt(&dir, "N39E040.hgt", 1201, |row, column| (1000 + 2 * column as i32 - 3 * row as i32) as i16);
    let east = dem::hgt(&dir, "N39E041.hgt", 1201, |row, column| (3400 + 2 * column as i32 - 3 * row as i32) as i16);
    let tiles = load(&[west, east]);
    for lon in [40.999, 40.999_9, 41.0, 41.000_1, 41.001] {
        let at = found(&tiles, 39.5, lon);
        let expected = 1000.0 + 2400.0 * (lon - 40.0) - 3600.0 * 0.5;
        assert!((at.height_msl_m - expected).abs() < 1e-6, "{at:?} at {lon}");
        assert!((at.slope_deg - closed_form(39.5, 2400.0, 3600.0).0).abs() < 1e-6, "{at:?} at {lon}");
    }
    // Two PixelIsArea GeoTIFFs, the second starting where the first's cells end: between the
    // last sample of one and the first of the other the surface is bilinear across both.
    let cell = 0.01;
    let plane = |row: u32, column: u32| 100.0 + 3.0 * column as f32 + 7.0 * row as f32;
    let whole = GeoTiff::area((20, 10), cell, (5.0, 45.0), plane).write(&dir, "whole.tif");
    let left = GeoTiff::area((10, 10), cell, (5.0, 45.0), plane).write(&dir, "left.tif");
    let right = GeoTiff::area((10, 10), cell, (5.1, 45.0), |r, c| plane(r, c + 10)).write(&dir, "right.tif");
    let (whole, halves) = (load(&[whole]), load(&[left, right]));
    for lon in [5.094, 5.0951, 5.098, 5.1, 5.102, 5.104, 5.106] {
        for lat in [44.951, 44.955, 44.9575] {
            let (a, b) = (found(&whole, lat, lon), found(&halves, lat, lon));
            assert!((a.height_msl_m - b.height_msl_m).abs() < 1e-9, "{a:?} {b:?} at {lat}, {lon}");
            assert!((a.slope_deg - b.slope_deg).abs() < 1e-9 && a.slope_deg > 0.0, "{a:?} {b:?} at {lat}, {lon}");
        }
    }
}

#[test]
fn the_finer_model_wins_then_the_one_named_last() {
    let dir = dem::directory("precedence");
    let flat = |cells: u32, cell: f64, value: f32| GeoTiff::area((cells, cells), cell, (0.0, 1.0), move |_, _| value);
    let coarse = flat(10, 0.1, 100.0).write(&dir, "coarse.tif");
    let fine = flat(10, 0.05, 200.0).write(&dir, "fine.tif");
    let a = flat(10, 0.1, 1.0).write(&dir, "a.tif");
    let b = flat(10, 0.1, 2.0).write(&dir, "b.tif");
    for order in [[coarse.clone(), fine.clone()], [fine.clone(), coarse.clone()]] {
        let terrain = load(&order);
        assert_eq!(found(&terrain, 0.8, 0.2).height_msl_m, 200.0, "the finer inside it");
        assert_eq!(found(&terrain, 0.2, 0.8).height_msl_m, 100.0, "the coarser beyond it");
    }
    let height = |paths: &[PathBuf]| {
        let terrain = load(paths);
        let at = found(&terrain, 0.5, 0.5);
        (at.height_msl_m, terrain.models()[at.model].name().to_owned())
    };
    assert_eq!(height(&[a.clone(), b.clone()]), (2.0, "b.tif".into()));
    assert_eq!(height(&[b.clone(), a.clone()]), (1.0, "a.tif".into()));
    // In a directory, the later file name; a file named again counts where it is named last.
    let only = dem::directory("precedence-dir");
    flat(10, 0.1, 1.0).write(&only, "a.tif");
    flat(10, 0.1, 2.0).write(&only, "b.tif");
    assert_eq!(height(std::slice::from_ref(&only)), (2.0, "b.tif".into()));
    assert_eq!(height(&[only.clone(), only.join("a.tif")]), (1.0, "a.tif".into()));
    assert_eq!(load(&[only.clone(), only.join("a.tif")]).models().len(), 2);
}

#[test]
fn a_void_among_the_four_samples_makes_the_point_void() {
    let dir = dem::directory("voids");
    let mut model = GeoTiff::area((10, 10), 0.1, (0.0, 1.0), |_, _| 0.0);
    model.samples = Samples::U16((0..100).map(|i| if i == 44 { 65535 } else { 500 }).collect());
    model.nodata = Some("65535".into());
    let terrain = load(&[model.write(&dir, "void.tif")]);
    // Sample (row 4, column 4) stands at lon 0.45, lat 0.55.
    assert_eq!(terrain.at(0.55, 0.45), Lookup::Void { model: 0 });
    assert_eq!(terrain.at(0.5, 0.4), Lookup::Void { model: 0 });
    assert_eq!(terrain.at(0.6, 0.5), Lookup::Void { model: 0 });
    assert_eq!(found(&terrain, 0.55, 0.3).height_msl_m, 500.0);
    assert_eq!(terrain.models()[0].height_range(), Some((500.0, 500.0)));
    let tile = dem::hgt(&dir, "S01W001.hgt", 1201, |row, column| if (row, column) == (600, 600) { -32768 } else { -5 });
    let terrain = load(&[tile]);
    assert_eq!(terrain.at(-0.5, -0.5), Lookup::Void { model: 0 });
    assert_eq!(terrain.at(-0.5 + 0.9 / 1200.0, -0.5 + 0.9 / 1200.0), Lookup::Void { model: 0 });
    assert_eq!(found(&terrain, -0.5 + 1.5 / 1200.0, -0.5).height_msl_m, -5.0);
    assert_eq!(found(&terrain, -0.5 + 1.5 / 1200.0, -0.5).aspect_deg, None, "level ground has no aspect");
}

#[test]
fn within_half_a_cell_of_a_pixel_is_area_edge_the_edge_values_hold() {
    let dir = dem::directory("edges");
    let plane = |row: u32, column: u32| 10.0 * column as f32 + 100.0 * row as f32;
    let terrain = load(&[GeoTiff::area((4, 3), 1.0, (0.0, 3.0), plane).write(&dir, "edges.tif")]);
    // Samples at lon 0.5 .. 3.5, lat 2.5 .. 0.5; the cells reach lon 0 to 4, lat 0 to 3.
    let at = |lat: f64, lon: f64| found(&terrain, lat, lon).height_msl_m;
    assert!((at(2.0, 0.2) - 50.0).abs() < 1e-9, "the west edge holds column 0: {}", at(2.0, 0.2));
    assert!((at(2.0, 0.0) - 50.0).abs() < 1e-9);
    assert!((at(2.0, 3.9) - 80.0).abs() < 1e-9, "the east edge holds column 3");
    assert!((at(2.9, 1.0) - 5.0).abs() < 1e-9, "the north edge holds row 0");
    assert!((at(0.1, 1.0) - 205.0).abs() < 1e-9, "the south edge holds row 2");
    assert!((at(0.0, 4.0) - 230.0).abs() < 1e-9, "the corner holds the corner sample");
    let edge = found(&terrain, 2.0, 0.2);
    assert!(edge.aspect_deg.is_some_and(|a| (a - 0.0).abs() < 1e-9), "level east-west, falling north: {edge:?}");
    assert_eq!(terrain.at(2.0, -0.01), Lookup::Outside);
    assert_eq!(terrain.at(3.01, 1.0), Lookup::Outside);
    let flat = load(&[GeoTiff::area((3, 3), 1.0, (0.0, 3.0), |_, _| 7.0).write(&dir, "flat.tif")]);
    let level = found(&flat, 1.5, 1.5);
    assert_eq!((level.height_msl_m, level.slope_deg, level.aspect_deg), (7.0, 0.0, None));
}
