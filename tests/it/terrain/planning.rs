//! `"ground": "terrain"` on the release point and the dispersion through the router: the
//! release point iterated onto a target on a slope against the vacuum closed form, checked by a
//! forward simulation, refused in a ridge's shadow; dispersions whose draws land on a slope, and a
//! spread beyond the terrain.

use std::path::PathBuf;

use serde_json::{Value, json};

use super::drops::{CELL, LAT, LON, NORTH, WEST, config, metres_per_degree_east, ok, post, set, tilted};
use crate::support::dem::{self, GeoTiff};
use crate::support::router::{num, with};

/// The model's height at the centre of `column` (a PixelIsArea raster rising `per_column`).
fn column_height(per_column: f64, column: f64) -> f64 {
    1000.0 + per_column * column
}

/// The column (fractional, centres at integers) of longitude `lon`.
fn column_of(lon: f64) -> f64 {
    (lon - WEST) / CELL - 0.5
}

/// A release-point request: the target `target_east_m` east of an origin at (LAT, LON), an
/// aircraft 300 m above the origin's terrain flying east at 40 m/s.
fn release_point(target_east_m: f64, model: &str) -> Value {
    json!({
        "origin": {"lat_deg": LAT, "lon_deg": LON},
        "target": {"east_m": target_east_m, "north_m": 0},
        "aircraft": {"up_m": 300, "velocity": {"ground_speed_mps": 40, "track_deg": 90}},
        "cargo": {"mass_kg": 10, "drag_coefficient": 1.05, "reference_area_m2": 0.09},
        "atmosphere": {"density_kg_m3": 1.225},
        "model": model,
        "ground": "terrain"
    })
}

#[tokio::test]
async fn a_release_point_onto_a_slope_is_iterated_to_the_closed_form() {
    let per_column = 2.0;
    let config = config(&[tilted("plan-slope", per_column as f32)]);
    let reference = column_height(per_column, column_of(LON));
    let a = per_column / (CELL * metres_per_degree_east(LAT, reference));
    // The target 500 m east stands a * 500 m above the reference plane: the fall is shorter.
    let g = 9.80665;
    let height = 300.0 - a * 500.0;
    let t = (2.0 * height / g).sqrt();
    let answer = ok(&config, "/v1/release-point", &release_point(500.0, "vacuum")).await;
    assert!(num(&answer, "/miss_distance_m") < 1e-3, "{answer}");
    let iterations = num(&answer, "/iterations");
    assert!((2.0..=20.0).contains(&iterations), "the plane's guess misses the raised target: {iterations}");
    assert!((num(&answer, "/time_of_fall_s") - t).abs() < 1e-6, "{} vs {t}", num(&answer, "/time_of_fall_s"));
    let release_east = num(&answer, "/release_point/east_m");
    assert!((release_east - (500.0 - 40.0 * t)).abs() < 1e-3, "{release_east} vs {}", 500.0 - 40.0 * t);
    assert!((num(&answer, "/predicted_impact/up_m") - a * 500.0).abs() < 1e-3, "{answer}");
    let above = num(&answer, "/terrain/release_height_above_terrain_m");
    assert!((above - (300.0 - a * release_east)).abs() < 1e-3, "{above}");
    assert!((num(&answer, "/terrain/impact_terrain_msl_m") - (reference + a * 500.0)).abs() < 1e-3);
    assert!((num(&answer, "/frame/ground_elevation_m") - reference).abs() < 1e-6);
    // On the plane through the origin the same request falls 300 m, from farther back.
    let mut plane = release_point(500.0, "vacuum");
    plane.as_object_mut().expect("an object").remove("ground");
    let plane = ok(&config, "/v1/release-point", &set(plane, "ground_elevation_m", json!(reference))).await;
    let plane_east = num(&plane, "/release_point/east_m");
    assert!((plane_east - (500.0 - 40.0 * (600.0 / g).sqrt())).abs() < 1e-6, "{plane_east}");
    assert!(plane.get("iterations").is_none() && plane.get("terrain").is_none(), "{plane}");
}

#[tokio::test]
async fn a_numerical_release_point_lands_on_the_target_with_its_window_and_dispersion() {
    let config = config(&[tilted("plan-numerical", 6.0)]);
    let body = set(release_point(800.0, "numerical"), "uncertainty", json!({"wind_mps": 1.0, "mass_relative": 0.02}));
    let body = set(body, "target_radius_m", json!(10.0));
    let answer = ok(&config, "/v1/release-point", &body).await;
    assert!(num(&answer, "/miss_distance_m") < 1e-3, "{answer}");
    assert!(num(&answer, "/dispersion/cep_around_target/cep90_m") > 0.0, "{answer}");
    // The window is simulated offset by offset; the planned release (offset 0) is inside it.
    let window = &answer["release_window"]["exact"];
    assert!(num(window, "/start_m") < 0.0 && num(window, "/end_m") > 0.0, "{window}");
    // A forward simulation from the planned release, in the same frame, lands on the target.
    let release = &answer["release_point"];
    let impact = json!({
        "origin": {"lat_deg": LAT, "lon_deg": LON},
        "release": {
            "position": {"east_m": num(release, "/east_m"), "north_m": num(release, "/north_m"), "up_m": 300},
            "velocity": {"east_mps": 40, "north_mps": 0, "up_mps": 0}
        },
        "cargo": {"mass_kg": 10, "drag_coefficient": 1.05, "reference_area_m2": 0.09},
        "atmosphere": {"density_kg_m3": 1.225},
        "ground": "terrain"
    });
    let landed = ok(&config, "/v1/impact", &impact).await;
    assert!((num(&landed, "/impact/east_m") - 800.0).abs() < 2e-3, "{landed}");
    assert!(num(&landed, "/impact/north_m").abs() < 2e-3, "{landed}");
    assert!((num(&landed, "/time_of_fall_s") - num(&answer, "/time_of_fall_s")).abs() < 1e-6);
}

/// A level model at 1000 m with a ridge 150 m high one column west of `target_column`.
fn ridge(name: &str, target_column: u32) -> PathBuf {
    GeoTiff::area(
        (200, 200),
        CELL,
        (WEST, NORTH),
        |_, column| {
            if column + 1 == target_column { 1150.0 } else { 1000.0 }
        },
    )
    .write(&dem::directory(name), "ridge.tif")
}

#[tokio::test]
async fn a_target_in_a_ridges_shadow_has_no_release_point_and_says_so() {
    // The target at the centre of column 130, 43 m behind the ridge's crest (a slope of 3.5): a
    // fall from 300 m at 40 m/s descends 1.9 m a metre there, so it meets the ridge before it
    // reaches the target or clears the crest and lands beyond it.
    let target_column = 130;
    let config = config(&[ridge("plan-ridge", target_column)]);
    let target_lon = WEST + (f64::from(target_column) + 0.5) * CELL;
    let body = json!({
        "target": {"lat_deg": LAT, "lon_deg": target_lon},
        "aircraft": {"up_m": 300, "velocity": {"ground_speed_mps": 40, "track_deg": 90}},
        "cargo": {"mass_kg": 10, "drag_coefficient": 1.05, "reference_area_m2": 0.09},
        "atmosphere": {"density_kg_m3": 1.225},
        "model": "vacuum",
        "ground": "terrain"
    });
    let reply = post(&config, "/v1/release-point", &body).await;
    let problem = reply.problem(422);
    assert_eq!(reply.pointers(), ["/target"], "{problem}");
    assert!(problem.to_string().contains("no release point over the terrain lands on the target"), "{problem}");
    // Flying west, the ridge is behind the target: the release point is found.
    let west = with(body, "/aircraft/velocity/track_deg", json!(270));
    let answer = ok(&config, "/v1/release-point", &west).await;
    assert!(num(&answer, "/miss_distance_m") < 1e-3, "{answer}");
}

#[tokio::test]
async fn the_release_point_over_terrain_is_refused_where_it_cannot_be_had() {
    let config = config(&[tilted("plan-refusals", 2.0)]);
    let mut local = release_point(500.0, "numerical");
    local.as_object_mut().expect("an object").remove("origin");
    let cases = [
        (local, "/ground", "give the target's lat_deg and lon_deg, or an origin"),
        (set(release_point(500.0, "numerical"), "ground_elevation_m", json!(1000)), "/ground_elevation_m", "terrain"),
        (with(release_point(500.0, "numerical"), "/origin/lat_deg", json!(38.0)), "/origin", "outside every"),
        (with(release_point(500.0, "numerical"), "/aircraft/up_m", json!(5)), "/aircraft/up_m", "below the terrain"),
    ];
    for (body, pointer, words) in cases {
        let reply = post(&config, "/v1/release-point", &body).await;
        let problem = reply.problem(422);
        assert!(reply.pointers().contains(&pointer.to_owned()), "{pointer}: {problem}");
        assert!(problem.to_string().contains(words), "{words}: {problem}");
    }
}

/// Monte Carlo samples of a dispersion test.
const SAMPLES: u64 = 800;

/// A dispersion of the drop released at (LAT, LON), 300 m above the terrain, flying east.
fn dispersion(method: &str) -> Value {
    let mut body = json!({
        "release": {
            "position": {"lat_deg": LAT, "lon_deg": LON, "up_m": 300},
            "velocity": {"east_mps": 40, "north_mps": 0, "up_mps": 0}
        },
        "cargo": {"mass_kg": 10, "drag_coefficient": 1.05, "reference_area_m2": 0.09},
        "atmosphere": {"density_kg_m3": 1.225},
        "ground": "terrain",
        "uncertainty": {"wind_mps": 2.0, "release_timing_s": 0.3},
        "method": method
    });
    if method == "monte_carlo" {
        body["samples"] = json!(SAMPLES);
        body["seed"] = json!(7);
    }
    body
}

/// The standard deviations east and north of a dispersion answer, m.
fn sigmas(answer: &Value) -> (f64, f64) {
    (num(answer, "/dispersion/sigma_east_m"), num(answer, "/dispersion/sigma_north_m"))
}

#[tokio::test]
async fn a_dispersion_onto_a_rising_slope_is_shorter_along_it() {
    // 20 m a column: a slope of 0.47 rising east, into which the fall is thrown.
    let slope = config(&[tilted("spread-slope", 20.0)]);
    let flat = config(&[tilted("spread-flat", 0.0)]);
    let on_slope = ok(&slope, "/v1/dispersion", &dispersion("monte_carlo")).await;
    let on_flat = ok(&flat, "/v1/dispersion", &dispersion("monte_carlo")).await;
    let (slope_east, slope_north) = sigmas(&on_slope);
    let (flat_east, flat_north) = sigmas(&on_flat);
    // The same draws: a draw carried farther east lands higher and sooner on the slope, and
    // one landing sooner drifts less to the side too.
    assert!(slope_east < 0.9 * flat_east, "east {slope_east} vs {flat_east}");
    assert!(slope_north < flat_north, "north {slope_north} vs {flat_north}");
    assert_eq!(on_slope["nominal"]["terrain"]["model"], "plane.tif", "{}", on_slope["nominal"]);
    // The mean and the target are on the slope under them.
    for pointer in ["/dispersion/mean_impact", "/dispersion/target"] {
        let point = on_slope.pointer(pointer).expect("a point");
        let expected = column_height(20.0, column_of(num(point, "/lon_deg")));
        assert!((num(point, "/altitude_msl_m") - expected).abs() < 1e-6, "{pointer}: {point} vs {expected}");
    }
    // The linearized method's sensitivities land on the slope too: it agrees with the sampled
    // spread to within 4 standard errors of a standard deviation from 800 samples (2.5 %).
    let linearized = ok(&slope, "/v1/dispersion", &dispersion("linearized")).await;
    let (lin_east, lin_north) = sigmas(&linearized);
    assert!((lin_east - slope_east).abs() < 0.1 * slope_east, "east {lin_east} vs {slope_east}");
    assert!((lin_north - slope_north).abs() < 0.1 * slope_north, "north {lin_north} vs {slope_north}");
}

#[tokio::test]
async fn a_spread_reaching_beyond_the_terrain_is_refused_naming_how_far() {
    let config = config(&[tilted("spread-edge", 2.0)]);
    // Released 5.5 columns (236 m) west of the model's east edge: the nominal fall lands 176 m
    // east of the release, a wind uncertainty of 15 m/s (a spread of 100 m) carries draws past it.
    let lon = WEST + 194.5 * CELL;
    let body = with(dispersion("monte_carlo"), "/release/position/lon_deg", json!(lon));
    let body = with(body, "/uncertainty", json!({"wind_mps": 15.0}));
    let reply = post(&config, "/v1/dispersion", &body).await;
    let problem = reply.problem(422);
    assert_eq!(reply.pointers(), ["/uncertainty"], "{problem}");
    let text = problem.to_string();
    assert!(text.contains("draws leave the loaded terrain") && text.contains("from the nominal impact"), "{text}");
}

#[tokio::test]
async fn a_stick_over_rising_ground_lands_each_bundle_on_the_terrain_under_it() {
    let slope = config(&[tilted("stick-slope", 20.0)]);
    let mut body = dispersion("linearized");
    body["stick"] = json!({"count": 3, "interval_s": 1});
    let answer = ok(&slope, "/v1/dispersion", &body).await;
    let bundles = answer["stick"]["bundles"].as_array().expect("bundles");
    for bundle in bundles {
        let impact = &bundle["impact"];
        let expected = column_height(20.0, column_of(num(impact, "/lon_deg")));
        assert!((num(impact, "/altitude_msl_m") - expected).abs() < 1e-6, "{impact} vs {expected}");
    }
    // Each later bundle leaves 40 m farther east, over higher ground: it falls less far and for
    // less time, so the impacts lie closer than 40 m (on a plane: 40 m to a millimetre).
    for pair in bundles.windows(2) {
        let gap = num(&pair[1], "/impact/east_m") - num(&pair[0], "/impact/east_m");
        assert!(gap > 20.0 && gap < 39.0, "{gap}");
        assert!(num(&pair[1], "/time_of_fall_s") < num(&pair[0], "/time_of_fall_s"));
    }
}

#[tokio::test]
async fn a_sticks_release_point_over_a_slope_puts_its_centre_on_the_target() {
    let per_column = 20.0;
    let config = config(&[tilted("stick-plan-slope", per_column as f32)]);
    let mut body = release_point(500.0, "numerical");
    body["stick"] = json!({"count": 3, "interval_s": 1});
    let answer = ok(&config, "/v1/release-point", &body).await;
    let stick = &answer["stick"];
    assert!(num(&stick["aimed"], "/miss_distance_m") < 1e-3, "{stick}");
    let bundles = stick["bundles"].as_array().expect("bundles");
    let east = |k: usize| num(&bundles[k], "/impact/east_m");
    assert!(((east(0) + east(2)) / 2.0 - 500.0).abs() < 1e-3, "{stick}");
    for bundle in bundles {
        let impact = &bundle["impact"];
        let expected = column_height(per_column, column_of(num(impact, "/lon_deg")));
        assert!((num(impact, "/altitude_msl_m") - expected).abs() < 1e-6, "{impact} vs {expected}");
    }
    // Over rising ground the later bundles land sooner, so the pattern is shorter than 80 m.
    assert!(num(stick, "/pattern_length_m") < 79.0, "{stick}");
    // With a zone and an uncertainty: the probabilities, and the acceptability region from each
    // candidate's own falls (20 m apart: 10 x 5 of them), with a note that says so.
    body["uncertainty"] = json!({"wind_mps": 1.0});
    body["drop_zone"] = zone();
    body["region_spacing_m"] = json!(20);
    let answer = ok(&config, "/v1/release-point", &body).await;
    assert!(answer["drop_zone"]["probability_all_inside"]["probability"].is_f64(), "{}", answer["drop_zone"]);
    let region = &answer["acceptability_region"];
    assert_eq!((region["columns"].as_u64(), region["rows"].as_u64()), (Some(10), Some(5)), "{region}");
    assert!(num(region, "/area_m2") > 0.0 && num(region, "/window/length_m") > 0.0, "{region}");
    let notes = answer["notes"].as_array().unwrap();
    assert!(notes.iter().any(|n| n.as_str().unwrap().starts_with("over terrain each of the acceptability region's")));
    // The drop zone's heading search over terrain: its windows sampled like the region's, so
    // the best heading's is the answer's region's.
    body["optimize"] = json!("drop_zone");
    // In calm air a heading is required; the search replaces it.
    body["aircraft"]["velocity"] = json!({"airspeed_mps": 40, "heading_deg": 90});
    body["heading_range"] = json!({"from_deg": 80, "to_deg": 100});
    let answer = ok(&config, "/v1/release-point", &body).await;
    let best = &answer["optimization"];
    assert!((80.0..=100.0).contains(&num(best, "/heading_deg")), "{best}");
    // Three 10 degrees apart, then 1 degree apart within 10 of the best (and within the range);
    // calm air has no into-the-wind heading to compare.
    let evaluated = best["headings_evaluated"].as_u64().unwrap();
    assert!((3 + 10..=3 + 20).contains(&evaluated), "{evaluated}");
    assert!(best.get("into_wind_heading_deg").is_none());
    let window = num(&answer, "/acceptability_region/window/length_m");
    assert!((num(best, "/release_window_m") - window).abs() < 1e-9, "{best} against {window}");
    assert!(num(best, "/probability_all_inside") > 0.5, "{best}");
}

/// A 200 by 100 m drop zone around the point 500 m east of the origin.
fn zone() -> Value {
    json!({"points": [
        {"east_m": 400, "north_m": -50}, {"east_m": 600, "north_m": -50},
        {"east_m": 600, "north_m": 50}, {"east_m": 400, "north_m": 50}
    ]})
}

#[tokio::test]
async fn over_flat_terrain_the_simulated_region_is_the_planes() {
    // Terrain at 1000 m everywhere: each candidate's falls land where the plane's rigid shift
    // puts them, so the two regions (on the same grid, from the same draws) agree.
    let config = config(&[tilted("flat-region", 0.0)]);
    let mut body = release_point(500.0, "numerical");
    body["stick"] = json!({"count": 3, "interval_s": 1});
    body["uncertainty"] = json!({"wind_mps": 1.0, "release_timing_s": 0.3});
    body["drop_zone"] = zone();
    body["region_spacing_m"] = json!(12.5);
    let terrain = ok(&config, "/v1/release-point", &body).await;
    let mut plane = body.clone();
    plane.as_object_mut().unwrap().remove("ground");
    plane["ground_elevation_m"] = json!(column_height(0.0, 0.0));
    let plane = ok(&config, "/v1/release-point", &plane).await;
    let (a, b) = (&terrain["acceptability_region"], &plane["acceptability_region"]);
    assert_eq!((a["columns"].as_u64(), a["rows"].as_u64()), (Some(16), Some(8)));
    for key in ["columns", "rows", "spacing_m", "draws"] {
        assert_eq!(a[key], b[key], "{key}");
    }
    // Candidates whose share sits within a draw or two of the level may fall either way.
    let cell = 12.5 * 12.5;
    assert!(
        (num(a, "/area_m2") - num(b, "/area_m2")).abs() <= 2.0 * cell,
        "{} against {}",
        num(a, "/area_m2"),
        num(b, "/area_m2")
    );
    assert!(num(b, "/area_m2") > 20.0 * cell, "{b}");
    assert!((num(a, "/best_probability") - num(b, "/best_probability")).abs() < 1e-3);
    // The terrain's window is sampled every 12.5 m, the plane's exact.
    for end in ["/window/start_m", "/window/end_m"] {
        assert!((num(a, end) - num(b, end)).abs() <= 12.5, "{end}: {} against {}", num(a, end), num(b, end));
    }
}
