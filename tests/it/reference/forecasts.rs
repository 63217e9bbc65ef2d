//! The GRIB2 profiles of `POST /v1/soundings` against an independent reading with ECMWF's
//! eccodes (tests/reference/forecasts.py, its figures in forecasts.json): the NAM analysis at
//! Denver (between grid points of its Lambert grid, winds turned from the grid's axes), the GFS
//! forecast over the Alps (between grid points) and across the 0 meridian (between the last
//! and the first column). Level by level: height to 1 cm, temperature to 1e-3 K, relative
//! humidity to 1e-3 %, wind speed to 1e-3 m/s, direction to 0.01 degree, pressure exactly.

use serde_json::Value;

use crate::forecast::{GFS, NAM, profile};

fn reference() -> Value {
    serde_json::from_str(include_str!("../../reference/forecasts.json")).expect("the reference figures")
}

/// Asserts |ours - theirs| <= tolerance.
fn close(what: &str, ours: Option<f64>, theirs: Option<f64>, tolerance: f64) {
    match (ours, theirs) {
        (Some(ours), Some(theirs)) => {
            assert!((ours - theirs).abs() <= tolerance, "{what}: {ours} against {theirs} (tolerance {tolerance})");
        }
        (None, None) => {}
        _ => panic!("{what}: {ours:?} against {theirs:?}"),
    }
}

async fn agrees(case: &str, file: &[u8]) {
    let reference = reference();
    let theirs = &reference["cases"][case];
    let query = format!("lat_deg={}&lon_deg={}", theirs["lat_deg"], theirs["lon_deg"]);
    let answer = profile(file, &query).await;
    let ours = answer["levels"].as_array().unwrap();
    let their_levels = theirs["levels"].as_array().unwrap();
    assert_eq!(ours.len(), their_levels.len(), "{case}: levels");
    let skipped: Vec<&Value> =
        answer["skipped_levels"].as_array().unwrap().iter().map(|s| &s["pressure_hpa"]).collect();
    assert_eq!(skipped, theirs["skipped_levels_hpa"].as_array().unwrap().iter().collect::<Vec<_>>(), "{case}");
    let index = &answer["source"]["grid"]["index"];
    close("column", index[0].as_f64(), theirs["index"][0].as_f64(), 1e-9);
    close("row", index[1].as_f64(), theirs["index"][1].as_f64(), 1e-9);
    close(
        "rotation",
        answer["source"]["grid"]["wind_rotation_deg"].as_f64(),
        theirs["wind_rotation_deg"].as_f64(),
        1e-9,
    );
    for (k, (ours, theirs)) in ours.iter().zip(their_levels).enumerate() {
        let what = |field: &str| format!("{case} level {k}: {field}");
        let get = |level: &Value, field: &str| level[field].as_f64();
        close(&what("height"), get(ours, "altitude_msl_m"), get(theirs, "altitude_msl_m"), 0.01);
        let kelvin = get(ours, "temperature_c").map(|c| c + 273.15);
        close(&what("temperature"), kelvin, get(theirs, "temperature_k"), 1e-3);
        close(
            &what("humidity"),
            get(ours, "relative_humidity_percent"),
            get(theirs, "relative_humidity_percent"),
            1e-3,
        );
        close(&what("wind speed"), get(ours, "wind_speed_mps"), get(theirs, "wind_speed_mps"), 1e-3);
        close(&what("wind direction"), get(ours, "wind_from_deg"), get(theirs, "wind_from_deg"), 0.01);
        if k == 0 {
            // The surface pressure is a field's value, interpolated: to 1e-3 hPa (0.1 Pa; the decoder works in single precision).
            close(&what("pressure"), get(ours, "pressure_hpa"), get(theirs, "pressure_hpa"), 1e-3);
        } else {
            assert_eq!(get(ours, "pressure_hpa"), get(theirs, "pressure_hpa"), "{}", what("pressure"));
        }
    }
}

#[tokio::test]
async fn the_nam_profile_at_denver_agrees_with_eccodes() {
    agrees("nam_denver", NAM).await;
}

#[tokio::test]
async fn the_gfs_profile_over_the_alps_agrees_with_eccodes() {
    agrees("gfs_alps", GFS).await;
}

#[tokio::test]
async fn the_gfs_profile_across_the_0_meridian_agrees_with_eccodes() {
    agrees("gfs_prime_meridian", GFS).await;
}
