//! `"ground": "terrain"` on the scenario requests through the router: a drop onto a tilted
//! plane the test writes against the closed form, a flat model at the reference height against
//! the plane, the terrain figures of the answer, and every refusal with its pointer.

use std::path::PathBuf;
use std::sync::Arc;

use axum::body::Body;
use axum::http::{Request, StatusCode, header};
use geographiclib_rs::{Geodesic, InverseGeodesic};
use serde_json::{Value, json};

use crate::support::dem::{self, GeoTiff};
use crate::support::router::{num, send_with, with};
use crate::support::{Config, Reply, terrain};

/// The model's north-west corner and its cell, degrees: 200 x 200 cells of 0.0005 degrees.
pub(super) const WEST: f64 = 40.4;
pub(super) const NORTH: f64 = 39.6;
pub(super) const CELL: f64 = 0.0005;
/// Where the drops are released: inside the model, at a cell's centre.
pub(super) const LAT: f64 = 39.55025;
pub(super) const LON: f64 = 40.45025;

pub(super) fn config(paths: &[PathBuf]) -> Config {
    Config { terrain: Arc::new(terrain::load(paths, 256 << 20).expect("the models load")), ..Config::default() }
}

/// A model rising `per_column` metres a column east from 1000 m.
pub(super) fn tilted(name: &str, per_column: f32) -> PathBuf {
    let dir = dem::directory(name);
    GeoTiff::area((200, 200), CELL, (WEST, NORTH), |_, column| 1000.0 + per_column * column as f32)
        .write(&dir, "plane.tif")
}

/// A drop at 40 m/s east, 300 m above the terrain under it, released at (LAT, LON).
fn drop(model: &str) -> Value {
    json!({
        "release": {
            "position": {"lat_deg": LAT, "lon_deg": LON, "up_m": 300},
            "velocity": {"east_mps": 40, "north_mps": 0, "up_mps": 0}
        },
        "cargo": {"mass_kg": 10, "drag_coefficient": 1.05, "reference_area_m2": 0.09},
        "atmosphere": {"density_kg_m3": 1.225},
        "model": model,
        "ground": "terrain"
    })
}

/// `body` with its member `key` set to `value`.
pub(super) fn set(mut body: Value, key: &str, value: Value) -> Value {
    body[key] = value;
    body
}

pub(super) async fn post(config: &Config, uri: &str, body: &Value) -> Reply {
    let request = Request::post(uri)
        .header(header::CONTENT_TYPE, "application/json")
        .body(Body::from(body.to_string()))
        .expect("request");
    send_with(config, request).await
}

pub(super) async fn ok(config: &Config, uri: &str, body: &Value) -> Value {
    let reply = post(config, uri, body).await;
    assert_eq!(reply.status, StatusCode::OK, "{}", reply.text);
    reply.json()
}

/// Metres per degree of longitude at `lat`, `height_m` above the ellipsoid (where the frame's
/// ground points are), from a geodesic on it (not the crate's formula) scaled by the radius of
/// the parallel at that height.
pub(super) fn metres_per_degree_east(lat: f64, height_m: f64) -> f64 {
    let east: f64 = Geodesic::wgs84().inverse(lat, 0.0, lat, 1e-4);
    let prime_vertical = 6_378_137.0 / (1.0 - 6.694_379_990_14e-3 * lat.to_radians().sin().powi(2)).sqrt();
    east / 1e-4 * (prime_vertical + height_m) / prime_vertical
}

#[tokio::test]
async fn a_vacuum_drop_onto_a_tilted_plane_model_lands_where_the_closed_form_says() {
    let config = config(&[tilted("drop-plane", 2.0)]);
    // up = a east over the reference plane at the release's ground point.
    let reference = 1000.0 + 2.0 * ((LON - WEST) / CELL - 0.5);
    let a = 2.0 / (CELL * metres_per_degree_east(LAT, reference));
    let g = 9.80665;
    let t = (-40.0 * a + ((40.0 * a).powi(2) + 2.0 * g * 300.0).sqrt()) / g;
    let answer = ok(&config, "/v1/impact", &drop("vacuum")).await;
    assert!((num(&answer, "/time_of_fall_s") - t).abs() < 1e-6, "{} vs {t}", num(&answer, "/time_of_fall_s"));
    assert!((num(&answer, "/impact/east_m") - 40.0 * t).abs() < 1e-3, "{answer}");
    assert!((num(&answer, "/impact/up_m") - a * 40.0 * t).abs() < 1e-3, "{answer}");
    assert!((num(&answer, "/frame/ground_elevation_m") - reference).abs() < 1e-6);
    assert!((num(&answer, "/terrain/release_height_above_terrain_m") - 300.0).abs() < 1e-9);
    assert!((num(&answer, "/terrain/impact_terrain_msl_m") - (reference + a * 40.0 * t)).abs() < 1e-3);
    assert!((num(&answer, "/terrain/impact_slope_deg") - a.atan().to_degrees()).abs() < 1e-3);
    assert!((num(&answer, "/terrain/impact_aspect_deg") - 270.0).abs() < 1e-3, "downhill to the west");
    assert_eq!(answer["terrain"]["model"], "plane.tif");
    assert!(answer["terrain"].get("ridge_clearance_m").is_none(), "the height above it only falls");
    // The full model and the closed form over it land on the slope too, the closed form at the
    // numerical impact's height (and says so).
    let numerical = ok(&config, "/v1/impact", &drop("numerical")).await;
    let analytic = ok(&config, "/v1/impact", &drop("analytic")).await;
    assert!(num(&numerical, "/impact/up_m") > 1.0);
    assert_eq!(num(&analytic, "/impact/up_m"), num(&numerical, "/impact/up_m"));
    assert!(analytic["notes"].to_string().contains("level ground"), "{}", analytic["notes"]);
}

#[tokio::test]
async fn a_flat_model_at_the_reference_height_gives_the_planes_answers() {
    let config = config(&[tilted("drop-flat", 0.0)]);
    let on_plane = |model: &str| {
        let mut body = drop(model);
        body.as_object_mut().expect("an object").remove("ground");
        with(body, "/release/position", json!({"lat_deg": LAT, "lon_deg": LON, "up_m": 300}))
    };
    for model in ["numerical", "analytic", "vacuum"] {
        let terrain = ok(&config, "/v1/impact", &drop(model)).await;
        let plane = ok(&config, "/v1/impact", &set(on_plane(model), "ground_elevation_m", json!(1000.0))).await;
        for pointer in ["/time_of_fall_s", "/impact/east_m", "/impact/north_m", "/impact_velocity/up_mps"] {
            let (a, b) = (num(&terrain, pointer), num(&plane, pointer));
            assert!((a - b).abs() <= 1e-9 * b.abs().max(1.0), "{model} {pointer}: {a} vs {b}");
        }
        let time = ok(&config, "/v1/time-to-target", &drop(model)).await;
        assert!((num(&time, "/time_of_fall_s") - num(&plane, "/time_of_fall_s")).abs() < 1e-9);
    }
    // A trajectory ends at the same impact.
    let path = ok(&config, "/v1/trajectory", &drop("numerical")).await;
    let last = path["samples"].as_array().and_then(|s| s.last()).expect("samples").clone();
    assert!(num(&last, "/up_m").abs() < 1e-6, "{last}");
    assert_eq!(path["impact"]["terrain"]["model"], "plane.tif");
}

#[tokio::test]
async fn terrain_is_refused_where_it_cannot_be_had_with_the_pointer_concerned() {
    let loaded = config(&[tilted("drop-refusals", 2.0)]);
    let cases = [
        (Config::default(), drop("numerical"), "/ground", "no elevation model"),
        (
            loaded.clone(),
            with(drop("numerical"), "/release/position", json!({"east_m": 0, "north_m": 0, "up_m": 300})),
            "/ground",
            "position on the earth",
        ),
        (loaded.clone(), set(drop("numerical"), "ground_elevation_m", json!(1000)), "/ground_elevation_m", "terrain"),
        (
            loaded.clone(),
            with(drop("numerical"), "/release/position/lat_deg", json!(38.0)),
            "/release/position",
            "outside every elevation model",
        ),
        (
            loaded.clone(),
            with(
                set(drop("numerical"), "origin", json!({"lat_deg": LAT, "lon_deg": LON})),
                "/release/position",
                json!({"east_m": 500, "north_m": 0, "up_m": 20}),
            ),
            "/release/position",
            "at or below the terrain",
        ),
        (
            loaded.clone(),
            with(
                with(drop("numerical"), "/release/position/lon_deg", json!(WEST + 0.0001)),
                "/release/velocity/east_mps",
                json!(-40),
            ),
            "/ground",
            "leaves the terrain",
        ),
    ];
    for (config, body, pointer, words) in cases {
        let reply = post(&config, "/v1/impact", &body).await;
        let problem = reply.problem(422);
        assert!(reply.pointers().contains(&pointer.to_owned()), "{pointer}: {problem}");
        assert!(problem.to_string().contains(words), "{words}: {problem}");
    }
}

#[tokio::test]
async fn a_radar_altimeter_trigger_fires_at_its_height_above_the_terrain_under_the_cargo() {
    let config = config(&[tilted("drop-radar", 2.0)]);
    let canopy = |trigger: &str, height: f64| {
        let parachute = json!({"name": "main", "rate_of_descent_mps": 6, "line_stretch_s": 0.5, trigger: height});
        with(
            drop("numerical"),
            "/cargo",
            json!({"mass_kg": 10, "drag_coefficient": 1.05, "reference_area_m2": 0.09, "parachutes": [parachute]}),
        )
    };
    let radar = ok(&config, "/v1/impact", &canopy("deploy_at_height_above_terrain_m", 150.0)).await;
    let fired = num(&radar, "/stages/0/deploy_time_s");
    // The path sampled at the deploy time: 150 m above the terrain under it.
    let sampled = set(canopy("deploy_at_height_above_terrain_m", 150.0), "sampling", json!({"interval_s": fired}));
    let path = ok(&config, "/v1/trajectory", &sampled).await;
    let at = &path["samples"][1];
    assert!((num(at, "/t_s") - fired).abs() < 1e-9, "{at}");
    assert!((num(at, "/height_above_terrain_m") - 150.0).abs() < 1e-6, "{at}");
    // The terrain rises east under the drift: the radar fires before the barometric altimeter.
    let barometric = ok(&config, "/v1/impact", &canopy("deploy_at_up_m", 150.0)).await;
    assert!(fired < num(&barometric, "/stages/0/deploy_time_s") - 0.1, "{fired} vs {barometric}");
    // On the plane the two read the same ground.
    let plane = |trigger: &str| {
        let mut body = canopy(trigger, 150.0);
        body.as_object_mut().expect("an object").remove("ground");
        body
    };
    let (a, b) = (
        ok(&config, "/v1/impact", &plane("deploy_at_height_above_terrain_m")).await,
        ok(&config, "/v1/impact", &plane("deploy_at_up_m")).await,
    );
    assert_eq!(a["stages"], b["stages"]);
    assert_eq!(a["impact"], b["impact"]);
    // At or above the release's height above the terrain, and beside another trigger: refused.
    let high = post(&config, "/v1/impact", &canopy("deploy_at_height_above_terrain_m", 300.0)).await;
    assert!(
        high.problem(422).to_string().contains("below the release height above the ground under it"),
        "{}",
        high.text
    );
    assert_eq!(high.pointers(), ["/cargo/parachutes/0/deploy_at_height_above_terrain_m"]);
    let both = with(canopy("deploy_at_up_m", 150.0), "/cargo/parachutes/0/deploy_at_up_m", json!(150));
    let mut both = both;
    both["cargo"]["parachutes"][0]["deploy_at_height_above_terrain_m"] = json!(150);
    let two = post(&config, "/v1/impact", &both).await;
    assert!(two.problem(422).to_string().contains("more than one trigger"), "{}", two.text);
}

#[tokio::test]
async fn batch_items_over_terrain_are_answered_as_their_endpoints_answer() {
    let config = config(&[tilted("drop-batch", 2.0)]);
    let trajectory = set(drop("numerical"), "sampling", json!({"points": 5}));
    let release_point = json!({
        "origin": {"lat_deg": LAT, "lon_deg": LON},
        "target": {"east_m": 500, "north_m": 0},
        "aircraft": {"up_m": 300, "velocity": {"ground_speed_mps": 40, "track_deg": 90}},
        "cargo": {"mass_kg": 10, "drag_coefficient": 1.05, "reference_area_m2": 0.09},
        "atmosphere": {"density_kg_m3": 1.225},
        "ground": "terrain"
    });
    let outside = with(drop("numerical"), "/release/position/lat_deg", json!(38.0));
    let body = json!({"items": [
        {"kind": "impact", "request": drop("numerical")},
        {"kind": "time_to_target", "request": drop("vacuum")},
        {"kind": "release_point", "request": release_point},
        {"kind": "trajectory", "request": trajectory},
        {"kind": "impact", "request": outside},
    ]});
    let batch = ok(&config, "/v1/batch", &body).await;
    assert_eq!((batch["succeeded"].as_u64(), batch["failed"].as_u64()), (Some(4), Some(1)), "{batch}");
    let results = batch["results"].as_array().expect("results");
    assert_eq!(results[0]["result"], ok(&config, "/v1/impact", &drop("numerical")).await);
    assert_eq!(results[1]["result"], ok(&config, "/v1/time-to-target", &drop("vacuum")).await);
    assert_eq!(results[2]["result"], ok(&config, "/v1/release-point", &release_point).await);
    assert_eq!(results[3]["result"], ok(&config, "/v1/trajectory", &trajectory).await);
    assert!(results[0]["result"]["terrain"]["model"] == "plane.tif", "{}", results[0]);
    assert_eq!(results[4]["status"], 422);
    assert_eq!(results[4]["problem"]["errors"][0]["pointer"], "/items/4/request/release/position");
}
