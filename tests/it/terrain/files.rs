//! Files that do not load: each error names the file and what is wrong.

use std::path::PathBuf;

use tiff::encoder::Compression;

use crate::support::dem::{self, GeoTiff};
use crate::support::terrain;

fn error(paths: &[PathBuf], max_bytes: usize) -> String {
    match terrain::load(paths, max_bytes) {
        Ok(terrain) => panic!("{} models loaded", terrain.models().len()),
        Err(error) => error.to_string(),
    }
}

fn model() -> GeoTiff {
    GeoTiff::area((4, 4), 0.1, (0.0, 1.0), |r, c| (r + c) as f32)
}

#[test]
fn a_file_that_is_not_an_epsg_4326_geotiff_is_named_with_what_is_wrong() {
    let dir = dem::directory("bad-files");
    let cases: Vec<(&str, GeoTiff, &str)> = vec![
        (
            "utm.tif",
            GeoTiff { keys: vec![(1024, 1), (1025, 1), (3072, 32633)], ..model() },
            "projected (ProjectedCSTypeGeoKey 32633)",
        ),
        (
            "nad83.tif",
            GeoTiff { keys: vec![(1024, 2), (1025, 1), (2048, 4269)], ..model() },
            "EPSG:4269, not EPSG:4326",
        ),
        ("nocrs.tif", GeoTiff { keys: vec![(1024, 2), (1025, 1)], ..model() }, "name no geographic CRS"),
        (
            "grads.tif",
            GeoTiff { keys: vec![(1024, 2), (2048, 4326), (2054, 9105)], ..model() },
            "angular unit is EPSG:9105",
        ),
        ("raster.tif", GeoTiff { keys: vec![(1024, 2), (1025, 7), (2048, 4326)], ..model() }, "raster type is 7"),
        (
            "packbits.tif",
            GeoTiff { compression: Compression::Packbits, ..model() },
            "compression 32773 is not supported",
        ),
        ("nodata.tif", GeoTiff { nodata: Some("none".into()), ..model() }, "nodata tag \"none\" is not a number"),
        (
            "far.tif",
            GeoTiff { tiepoint: (0.0, 0.0, 500_000.0, 4_000_000.0), ..model() },
            "beyond the earth's latitudes",
        ),
        ("tiny.tif", GeoTiff::area((1, 5), 0.1, (0.0, 1.0), |_, _| 1.0), "at least 2 x 2"),
    ];
    for (name, tiff, what) in cases {
        let path = tiff.write(&dir, name);
        let message = error(std::slice::from_ref(&path), 1 << 20);
        assert!(message.contains(&path.display().to_string()) && message.contains(what), "{name}: {message}");
    }
    let text = dir.join("notes.tif");
    std::fs::write(&text, "not a tiff").unwrap();
    let message = error(std::slice::from_ref(&text), 1 << 20);
    assert!(message.contains("notes.tif: not a readable TIFF"), "{message}");
    let message = error(&[dir.join("missing.tif")], 1 << 20);
    assert!(message.contains("missing.tif: cannot read"), "{message}");
}

#[test]
fn a_tile_of_the_wrong_size_or_name_is_refused() {
    let dir = dem::directory("bad-tiles");
    let short = dir.join("N10E010.hgt");
    std::fs::write(&short, vec![0_u8; 1000]).unwrap();
    let message = error(&[short], 1 << 30);
    assert!(message.contains("N10E010.hgt: 1000 bytes: an SRTM tile has 2,884,802"), "{message}");
    let unnamed = dem::hgt(&dir, "tile.hgt", 1201, |_, _| 0);
    let message = error(&[unnamed], 1 << 30);
    assert!(message.contains("tile.hgt: its name does not give the tile's south-west corner"), "{message}");
    let north_pole = dem::hgt(&dir, "N90E000.hgt", 1201, |_, _| 0);
    assert!(error(&[north_pole], 1 << 30).contains("off the earth's tiles"));
}

#[test]
fn the_budget_and_the_count_of_files_are_kept() {
    let dir = dem::directory("budget");
    let tile = dem::hgt(&dir, "N10E010.hgt", 1201, |_, _| 0);
    let message = error(std::slice::from_ref(&tile), 5_000_000);
    assert!(message.contains("--terrain-max-bytes (5000000 bytes)") && message.contains("N10E010.hgt"), "{message}");
    assert!(terrain::load(&[tile], 1201 * 1201 * 4).is_ok(), "exactly the budget fits");
    let tiff = model().write(&dir, "small.tif");
    let message = error(&[tiff.clone(), tiff.clone(), dir.join("N10E010.hgt")], 1201 * 1201 * 4);
    assert!(message.contains("--terrain-max-bytes (5769604 bytes)"), "{message}");
    let message = error(&[tiff], 60);
    assert!(message.contains("small.tif") && message.contains("--terrain-max-bytes"), "{message}");
    let many = dem::directory("many");
    for i in 0..=terrain::MAX_FILES {
        std::fs::write(many.join(format!("{i:04}.tif")), "").unwrap();
    }
    std::fs::write(many.join("README.md"), "not a model").unwrap();
    let message = error(&[many], 1 << 30);
    assert!(message.contains("more than 1000 model files"), "{message}");
}
