//! The two real models of `tests/data/terrain/`: their bounds, height ranges and known samples.

use crate::support::dem::real;
use crate::support::{Lookup, terrain};

fn load(names: &[&str]) -> terrain::Terrain {
    let paths: Vec<_> = names.iter().map(|name| real(name)).collect();
    terrain::load(&paths, 256 << 20).expect("the real models load")
}

fn close(a: f64, b: f64, tolerance: f64) -> bool {
    (a - b).abs() <= tolerance
}

#[test]
fn the_rocky_mountain_model_is_placed_by_its_tags() {
    let terrain = load(&["rmnp-dem.tif"]);
    let model = &terrain.models()[0];
    assert_eq!(model.name(), "rmnp-dem.tif");
    assert_eq!(model.size(), (152, 187));
    assert_eq!(model.sampling(), terrain::Sampling::Area);
    let b = model.bounds();
    // The README's bounds: lon -105.9125 to -105.4945, lat 40.15911 to 40.55368.
    assert!(close(b.west_deg, -105.9125, 1e-9) && close(b.east_deg, -105.4945, 1e-9), "{b:?}");
    assert!(close(b.north_deg, 40.55368, 1e-5) && close(b.south_deg, 40.15911, 1e-5), "{b:?}");
    assert_eq!(model.height_range(), Some((2281.0, 4261.0)));
    let (east_m, north_m) = model.cell_m();
    assert!(close(east_m, 233.6, 1.0) && close(north_m, 234.3, 1.0), "{east_m} x {north_m}");
    assert_eq!(terrain.bytes(), 152 * 187 * 4);
}

#[test]
fn the_srtm_model_reads_its_samples_where_they_are() {
    let terrain = load(&["srtm_ref.tif"]);
    let model = &terrain.models()[0];
    let b = model.bounds();
    assert!(close(b.west_deg, 40.0, 1e-12) && close(b.north_deg, 40.0, 1e-12), "{b:?}");
    assert!(close(b.east_deg, 40.0 + 1000.0 / 1200.0, 1e-9) && close(b.south_deg, 40.0 - 1000.0 / 1200.0, 1e-9));
    assert_eq!(model.height_range(), Some((1111.0, 3270.0)));
    // Read independently from the uncompressed strips (Python, struct): rows 500 and 501,
    // columns 300 and 301 hold 2202, 2214 / 2152, 2174; sample (r, c) stands at the centre
    // of its cell, lon 40 + (c + 0.5) / 1200, lat 40 - (r + 0.5) / 1200.
    let centre = |r: f64, c: f64| (40.0 - (r + 0.5) / 1200.0, 40.0 + (c + 0.5) / 1200.0);
    for (r, c, height) in
        [(500.0, 300.0, 2202.0), (500.0, 301.0, 2214.0), (501.0, 300.0, 2152.0), (501.0, 301.0, 2174.0)]
    {
        let (lat, lon) = centre(r, c);
        let Lookup::Found(found) = terrain.at(lat, lon) else { panic!("no terrain at {lat}, {lon}") };
        assert!(close(found.height_msl_m, height, 1e-6), "{found:?} against {height}");
    }
    let (lat, lon) = centre(500.5, 300.5);
    let Lookup::Found(middle) = terrain.at(lat, lon) else { panic!("no terrain") };
    assert!(close(middle.height_msl_m, (2202.0 + 2214.0 + 2152.0 + 2174.0) / 4.0, 1e-6), "{middle:?}");
    // The ground rises to the east (12 and 22 m a cell of 71.5 m) and falls to the south (50
    // and 40 m a cell of 92.6 m): downhill is toward south-south-west, atan2(-0.238, -0.486).
    let aspect = middle.aspect_deg.expect("a slope");
    assert!((aspect - 206.1).abs() < 0.5, "{aspect}");
    assert!(terrain.at(39.0, 40.5) == Lookup::Outside && terrain.at(39.5, 41.0) == Lookup::Outside);
}

#[test]
fn both_real_models_load_together() {
    let terrain = load(&["rmnp-dem.tif", "srtm_ref.tif"]);
    assert_eq!(terrain.models().len(), 2);
    let Lookup::Found(colorado) = terrain.at(40.3, -105.7) else { panic!("no terrain in Colorado") };
    let Lookup::Found(anatolia) = terrain.at(39.5, 40.4) else { panic!("no terrain in Anatolia") };
    assert_eq!((colorado.model, anatolia.model), (0, 1));
    assert!((2281.0..=4261.0).contains(&colorado.height_msl_m) && (1111.0..=3270.0).contains(&anatolia.height_msl_m));
    assert!(colorado.slope_deg >= 0.0 && colorado.slope_deg < 90.0);
}
