//! The acceptability region of a release point with a drop zone and an uncertainty, through the
//! router: the green lights reaching the probability, the window along the run-in, the levels
//! nested, an empty region, a widened grid and the refusals.

use crate::support::router::*;
use serde_json::{Value, json};

/// A stick of three into a 200 m square zone around the target, flying into a 6 m/s wind.
fn request() -> Value {
    json!({
        "target": {"east_m": 1000, "north_m": 500},
        "aircraft": {"up_m": 150, "velocity": {"airspeed_mps": 30}},
        "cargo": {"mass_kg": 10, "drag_coefficient": 1.05, "reference_area_m2": 0.09},
        "wind": {"speed_mps": 6, "from_deg": 300},
        "uncertainty": {"wind_mps": 1.0, "release_timing_s": 0.3, "mass_relative": 0.02},
        "stick": {"count": 3, "interval_s": 1},
        "drop_zone": {"points": square(1000.0, 500.0, 100.0)}
    })
}

/// The corners of a square of half side `half` around (`east`, `north`).
fn square(east: f64, north: f64, half: f64) -> Value {
    let corners = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)];
    corners.iter().map(|(x, y)| json!({"east_m": east + half * x, "north_m": north + half * y})).collect()
}

fn ring(points: &Value) -> Vec<(f64, f64)> {
    points.as_array().unwrap().iter().map(|p| (num(p, "/east_m"), num(p, "/north_m"))).collect()
}

fn shoelace(ring: &[(f64, f64)]) -> f64 {
    let n = ring.len();
    0.5 * (0..n).map(|i| ring[i].0 * ring[(i + 1) % n].1 - ring[(i + 1) % n].0 * ring[i].1).sum::<f64>()
}

fn encloses(ring: &[(f64, f64)], (x, y): (f64, f64)) -> bool {
    let n = ring.len();
    let mut inside = false;
    for i in 0..n {
        let (a, b) = (ring[i], ring[(i + 1) % n]);
        if (a.1 > y) != (b.1 > y) && x < a.0 + (y - a.1) / (b.1 - a.1) * (b.0 - a.0) {
            inside = !inside;
        }
    }
    inside
}

/// The region's area from its rings (outer rings counter-clockwise, holes clockwise).
fn ring_area(region: &Value) -> f64 {
    region["parts"]
        .as_array()
        .unwrap()
        .iter()
        .map(|part| {
            let holes =
                part.get("holes").map_or(0.0, |h| h.as_array().unwrap().iter().map(|r| shoelace(&ring(r))).sum());
            shoelace(&ring(&part["outer"])) + holes
        })
        .sum()
}

#[tokio::test]
async fn a_release_points_region_holds_the_green_lights_that_reach_the_probability() {
    let reply = ok("/v1/release-point", &request()).await;
    let region = &reply["acceptability_region"];
    assert_eq!((region["probability"].as_f64(), region["draws"].as_u64()), (Some(0.9), Some(10_000)));
    assert_eq!(
        (region["spacing_m"].as_f64(), region["columns"].as_u64(), region["rows"].as_u64()),
        (Some(2.0), Some(100), Some(100))
    );
    let parts = region["parts"].as_array().unwrap();
    assert_eq!(parts.len(), 1, "{region}");
    // The planned green light lands all three inside with 0.9 or more, so it lies in the region.
    assert!(num(&reply, "/drop_zone/probability_all_inside/probability") > 0.95);
    let release = (num(&reply, "/release_point/east_m"), num(&reply, "/release_point/north_m"));
    let outer = ring(&parts[0]["outer"]);
    assert!(encloses(&outer, release), "{release:?} outside {outer:?}");
    // Its area is its cells', its rings counter-clockwise.
    let area = num(region, "/area_m2");
    assert!((ring_area(region) - area).abs() < 1e-6 * area && area > 10_000.0, "{area} against {}", ring_area(region));
    // The window along the run-in holds the planned green light, in metres and seconds at the
    // ground speed, and its two ends lie on the region's edge (within a cell).
    let window = &region["window"];
    let (start, end) = (num(window, "/start_m"), num(window, "/end_m"));
    assert!(start < 0.0 && end > 0.0, "{window}");
    let speed = num(&reply, "/ground_speed_mps");
    assert!(
        (num(window, "/start_s") - start / speed).abs() < 1e-9 && (num(window, "/end_s") - end / speed).abs() < 1e-9
    );
    let track = num(&reply, "/track_deg").to_radians();
    let at = |offset: f64| (release.0 + offset * track.sin(), release.1 + offset * track.cos());
    for (end, outward) in [(start, -1.0), (end, 1.0)] {
        assert!(encloses(&outer, at(end - outward * 3.0)) && !encloses(&outer, at(end + outward * 3.0)), "{end}");
    }
    // Across the track it reaches both sides of the run-in line.
    assert!(num(region, "/across_track/left_m") > 10.0 && num(region, "/across_track/right_m") > 10.0, "{region}");
    assert!(num(region, "/best_probability") >= 0.99);
    assert!(reply["notes"].as_array().unwrap().is_empty(), "{}", reply["notes"]);
}

#[tokio::test]
async fn a_higher_probability_gives_a_region_within_the_lower_ones() {
    let mut areas = Vec::new();
    let mut windows = Vec::new();
    for probability in [0.5, 0.9, 0.99] {
        let mut body = request();
        body["probability"] = json!(probability);
        let region = ok("/v1/release-point", &body).await["acceptability_region"].clone();
        areas.push(num(&region, "/area_m2"));
        windows.push((num(&region, "/window/start_m"), num(&region, "/window/end_m")));
    }
    assert!(areas[0] > areas[1] && areas[1] > areas[2], "{areas:?}");
    assert!(windows[0].0 < windows[1].0 && windows[1].0 < windows[2].0, "{windows:?}");
    assert!(windows[0].1 > windows[1].1 && windows[1].1 > windows[2].1, "{windows:?}");
}

#[tokio::test]
async fn a_zone_too_small_for_the_spread_has_an_empty_region_and_says_how_close_it_came() {
    // A 70 m square holds the 48 m pattern, but not with a 3 m/s wind error.
    let mut body = request();
    body["drop_zone"] = json!({"points": square(1000.0, 500.0, 35.0)});
    body["uncertainty"]["wind_mps"] = json!(3);
    let reply = ok("/v1/release-point", &body).await;
    let region = &reply["acceptability_region"];
    assert_eq!(region["parts"], json!([]));
    assert_eq!(num(region, "/area_m2"), 0.0);
    assert!(region.get("window").is_none() && region.get("across_track").is_none(), "{region}");
    let best = num(region, "/best_probability");
    assert!(best > 0.0 && best < 0.9, "{best}");
    let notes = reply["notes"].as_array().unwrap();
    assert!(notes.iter().any(|n| n.as_str().unwrap().starts_with("no green light gives every bundle")), "{notes:?}");
    assert!(region["best_release_point"]["east_m"].is_f64());
}

#[tokio::test]
async fn a_wide_zone_widens_the_spacing_and_says_so() {
    let mut body = request();
    body["drop_zone"] = json!({"points": [
        {"east_m": 0, "north_m": 400}, {"east_m": 2000, "north_m": 400},
        {"east_m": 2000, "north_m": 600}, {"east_m": 0, "north_m": 600}
    ]});
    let reply = ok("/v1/release-point", &body).await;
    let region = &reply["acceptability_region"];
    assert_eq!(
        (region["spacing_m"].as_f64(), region["columns"].as_u64(), region["rows"].as_u64()),
        (Some(8.0), Some(250), Some(25))
    );
    let notes = reply["notes"].as_array().unwrap();
    assert!(notes.iter().any(|n| n.as_str().unwrap().contains("8.00 m apart, not 2 m: 250 x 25 of them")), "{notes:?}");
    // The spacing asked for is kept when the zone allows it.
    let mut fine = request();
    fine["region_spacing_m"] = json!(5);
    assert_eq!(ok("/v1/release-point", &fine).await["acceptability_region"]["columns"], 40);
}

#[tokio::test]
async fn a_single_cargo_has_a_region_too_and_no_zone_or_uncertainty_none() {
    let mut single = request();
    single.as_object_mut().unwrap().remove("stick");
    let one = ok("/v1/release-point", &single).await;
    let three = ok("/v1/release-point", &request()).await;
    // Three bundles need more room than one.
    let area = |reply: &Value| num(reply, "/acceptability_region/area_m2");
    assert!(area(&one) > area(&three) * 1.1, "{} against {}", area(&one), area(&three));
    let mut exact = request();
    exact.as_object_mut().unwrap().remove("uncertainty");
    assert!(ok("/v1/release-point", &exact).await.get("acceptability_region").is_none());
}

#[tokio::test]
async fn a_regions_fields_without_what_they_need_are_refused() {
    let mut spacing_alone = request();
    spacing_alone.as_object_mut().unwrap().remove("drop_zone");
    spacing_alone["region_spacing_m"] = json!(2);
    assert_eq!(post("/v1/release-point", &spacing_alone).await.pointers(), ["/region_spacing_m"]);
    for bad in [json!(0), json!(0.05), json!(5000), json!(-1)] {
        let mut body = request();
        body["region_spacing_m"] = bad;
        assert_eq!(post("/v1/release-point", &body).await.pointers(), ["/region_spacing_m"]);
    }
    let mut probability_alone = request();
    probability_alone.as_object_mut().unwrap().remove("drop_zone");
    probability_alone["probability"] = json!(0.8);
    assert_eq!(post("/v1/release-point", &probability_alone).await.pointers(), ["/probability"]);
    let mut certain = request();
    certain.as_object_mut().unwrap().remove("uncertainty");
    certain["probability"] = json!(0.8);
    assert_eq!(post("/v1/release-point", &certain).await.pointers(), ["/probability"]);
    let mut out_of_range = request();
    out_of_range["probability"] = json!(1.0);
    assert_eq!(post("/v1/release-point", &out_of_range).await.pointers(), ["/probability"]);
}

/// A strip 300 m long and 40 m wide around the target, its long axis at `axis_deg`.
fn strip(axis_deg: f64) -> Value {
    let (sin, cos) = axis_deg.to_radians().sin_cos();
    let corners = [(-150.0, -20.0), (150.0, -20.0), (150.0, 20.0), (-150.0, 20.0)];
    let points: Vec<Value> = corners
        .iter()
        .map(|(a, b)| json!({"east_m": 1000.0 + a * sin - b * cos, "north_m": 500.0 + a * cos + b * sin}))
        .collect();
    json!({"points": points})
}

fn bearing_difference(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(360.0);
    d.min(360.0 - d)
}

#[tokio::test]
async fn optimizing_for_a_drop_zone_flies_the_stick_along_it() {
    // Four bundles 1 s apart (about 80 m of pattern) into a strip 40 m wide along 45 degrees, a
    // light wind from 300: into the wind the pattern lies across the strip and never fits.
    let mut body = request();
    body["wind"] = json!({"speed_mps": 3, "from_deg": 300});
    body["stick"] = json!({"count": 4, "interval_s": 1});
    body["drop_zone"] = strip(45.0);
    body["optimize"] = json!("drop_zone");
    let reply = ok("/v1/release-point", &body).await;
    let best = &reply["optimization"];
    // The full circle's 36 headings 10 degrees apart, 20 more 1 degree apart around the best,
    // and the into-the-wind heading.
    assert_eq!(best["headings_evaluated"], 57);
    let track = num(&reply, "/track_deg");
    assert!(bearing_difference(track, 45.0).min(bearing_difference(track, 225.0)) < 10.0, "track {track}");
    let (p, window) = (num(best, "/probability_all_inside"), num(best, "/release_window_m"));
    assert!(p > 0.99 && window > 100.0, "{best}");
    assert_eq!(num(best, "/into_wind_heading_deg"), 300.0);
    assert!(num(best, "/into_wind_probability_all_inside") < 0.01, "{best}");
    assert!(best.get("cep90_m").is_none());
    // The answer is the best heading's: its zone's probability from its own 100,000 draws, and
    // its region's window the search's.
    assert!(num(&reply, "/drop_zone/probability_all_inside/probability") > 0.99);
    assert!((num(&reply, "/acceptability_region/window/length_m") - window).abs() < 1e-9);
    assert!(num(&reply, "/miss_distance_m") < 1e-3);
    // A heading range keeps the search inside it.
    body["heading_range"] = json!({"from_deg": 20, "to_deg": 40});
    let bounded = ok("/v1/release-point", &body).await;
    let heading = num(&bounded, "/optimization/heading_deg");
    assert!((20.0..=40.0).contains(&heading), "{heading}");
}

#[tokio::test]
async fn optimizing_for_a_drop_zone_needs_one_an_uncertainty_and_an_airspeed() {
    let mut body = request();
    body["optimize"] = json!("drop_zone");
    body.as_object_mut().unwrap().remove("drop_zone");
    assert_eq!(post("/v1/release-point", &body).await.pointers(), ["/drop_zone"]);
    let mut body = request();
    body["optimize"] = json!("drop_zone");
    body.as_object_mut().unwrap().remove("uncertainty");
    assert_eq!(post("/v1/release-point", &body).await.pointers(), ["/uncertainty"]);
    let mut body = request();
    body["optimize"] = json!("drop_zone");
    body["aircraft"]["velocity"] = json!({"ground_speed_mps": 25, "track_deg": 300});
    assert_eq!(post("/v1/release-point", &body).await.pointers(), ["/aircraft/velocity"]);
    // A stick still does not take the dispersion's search.
    let mut body = request();
    body["optimize"] = json!("dispersion");
    assert_eq!(post("/v1/release-point", &body).await.pointers(), ["/optimize"]);
}
