//! `POST /v1/trajectory` with `"ground": "terrain"` through the router: each sample's terrain
//! height against `GET /v1/terrain/elevation` at its latitude and longitude (a real model) and
//! against a tilted plane's closed form, its height above the terrain, the CSV's columns, and the
//! SVG's terrain profile and contour lines (its plot kept as `docs/plots/trajectory_terrain.svg`,
//! which README shows); on the plane none of them.

use std::sync::Arc;

use axum::body::Body;
use axum::http::{Request, StatusCode, header};
use serde_json::{Value, json};

use crate::support::dem::{self, GeoTiff};
use crate::support::router::{num, send_with};
use crate::support::{Config, Reply, terrain};

/// The SRTM model of eastern Anatolia, 3 arc-seconds.
fn srtm() -> Config {
    let models = terrain::load(&[dem::real("srtm_ref.tif")], 256 << 20).expect("the model loads");
    Config { terrain: Arc::new(models), ..Config::default() }
}

/// A model of 200 x 200 cells of 0.0005 degrees from (40.4 E, 39.6 N), rising 2 m a column east
/// and 1 m a row south from 1000 m.
fn tilted() -> Config {
    let dir = dem::directory("trajectory-plane");
    let path = GeoTiff::area((200, 200), 0.0005, (40.4, 39.6), |row, column| 1000.0 + 2.0 * column as f32 + row as f32)
        .write(&dir, "plane.tif");
    Config { terrain: Arc::new(terrain::load(&[path], 256 << 20).expect("the model loads")), ..Config::default() }
}

/// A drop at 40 m/s east, 400 m above the terrain under (lat, lon), with `"ground": "terrain"`.
fn drop(lat: f64, lon: f64, model: &str) -> Value {
    json!({
        "release": {
            "position": {"lat_deg": lat, "lon_deg": lon, "up_m": 400},
            "velocity": {"east_mps": 40, "north_mps": 10, "up_mps": 0}
        },
        "cargo": {"mass_kg": 10, "drag_coefficient": 1.05, "reference_area_m2": 0.09},
        "atmosphere": {"density_kg_m3": 1.225},
        "wind": {"east_mps": -3, "north_mps": 6},
        "model": model,
        "ground": "terrain",
        "sampling": {"points": 60}
    })
}

async fn post(config: &Config, uri: &str, body: &Value) -> Reply {
    let request = Request::post(uri)
        .header(header::CONTENT_TYPE, "application/json")
        .body(Body::from(body.to_string()))
        .expect("request");
    let reply = send_with(config, request).await;
    assert_eq!(reply.status, StatusCode::OK, "{}", reply.text);
    reply
}

async fn elevation(config: &Config, lat: f64, lon: f64) -> f64 {
    let uri = format!("/v1/terrain/elevation?lat_deg={lat}&lon_deg={lon}");
    let reply = send_with(config, Request::get(uri).body(Body::empty()).expect("request")).await;
    assert_eq!(reply.status, StatusCode::OK, "{}", reply.text);
    num(&reply.json(), "/elevation_msl_m")
}

/// The samples of a trajectory answer.
fn samples(answer: &Value) -> &[Value] {
    answer["samples"].as_array().expect("samples")
}

#[tokio::test]
async fn each_sample_has_the_terrain_the_elevation_endpoint_gives_under_it() {
    let config = srtm();
    let answer = post(&config, "/v1/trajectory", &drop(39.5, 40.4, "numerical")).await.json();
    let samples = samples(&answer);
    assert_eq!(samples.len(), 60);
    let mut varies = (f64::INFINITY, f64::NEG_INFINITY);
    for sample in samples {
        let terrain = num(sample, "/terrain_msl_m");
        let expected = elevation(&config, num(sample, "/lat_deg"), num(sample, "/lon_deg")).await;
        assert!((terrain - expected).abs() < 1e-6, "{sample}: against {expected}");
        let above = num(sample, "/height_above_terrain_m");
        assert!((above - (num(sample, "/altitude_msl_m") - terrain)).abs() < 1e-9, "{sample}");
        varies = (varies.0.min(terrain), varies.1.max(terrain));
    }
    assert!(varies.1 - varies.0 > 1.0, "the terrain under the path varies: {varies:?}");
    let (first, last) = (&samples[0], &samples[samples.len() - 1]);
    assert!((num(first, "/height_above_terrain_m") - 400.0).abs() < 1e-9, "{first}");
    assert!(num(last, "/height_above_terrain_m").abs() < 1e-6, "{last}");
    assert!((num(last, "/terrain_msl_m") - num(&answer, "/impact/terrain/impact_terrain_msl_m")).abs() < 1e-6);
}

#[tokio::test]
async fn on_a_tilted_plane_the_terrain_under_a_sample_is_the_planes_height() {
    let config = tilted();
    let (lat, lon) = (39.55025, 40.45025);
    let answer = post(&config, "/v1/trajectory", &drop(lat, lon, "vacuum")).await.json();
    let metres = |lat: f64, lon: f64| {
        // The model's bilinear surface is the plane itself: 2 m a column east, 1 m a row south,
        // sample (row, column) at the centre of its cell.
        let (column, row) = ((lon - 40.4) / 0.0005 - 0.5, (39.6 - lat) / 0.0005 - 0.5);
        1000.0 + 2.0 * column + row
    };
    for sample in samples(&answer) {
        let expected = metres(num(sample, "/lat_deg"), num(sample, "/lon_deg"));
        assert!((num(sample, "/terrain_msl_m") - expected).abs() < 1e-6, "{sample}: against {expected}");
    }
    let reference = metres(lat, lon);
    assert!((num(&answer, "/impact/frame/ground_elevation_m") - reference).abs() < 1e-6, "{answer}");
}

#[tokio::test]
async fn the_csv_has_the_terrain_columns_with_terrain_only() {
    let config = srtm();
    let body = drop(39.5, 40.4, "numerical");
    let json = post(&config, "/v1/trajectory", &body).await.json();
    let csv = post(&config, "/v1/trajectory?format=csv", &body).await.text;
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().expect("a header").split(',').collect();
    let column = |name: &str| header.iter().position(|h| *h == name).unwrap_or_else(|| panic!("{name}: {header:?}"));
    let (terrain, above) = (column("terrain_msl_m"), column("height_above_terrain_m"));
    assert_eq!((terrain, above), (column("lon_deg") + 1, column("lon_deg") + 2));
    for (line, sample) in lines.zip(samples(&json)) {
        let cells: Vec<f64> = line.split(',').map(|cell| cell.parse().expect("a number")).collect();
        assert_eq!(cells[terrain], num(sample, "/terrain_msl_m"), "{line}");
        assert_eq!(cells[above], num(sample, "/height_above_terrain_m"), "{line}");
    }
    // On the plane: neither the fields nor the columns.
    let mut plane = body.clone();
    plane.as_object_mut().expect("an object").remove("ground");
    let json = post(&config, "/v1/trajectory", &plane).await.json();
    assert!(
        samples(&json).iter().all(|s| s.get("terrain_msl_m").is_none() && s.get("height_above_terrain_m").is_none())
    );
    let csv = post(&config, "/v1/trajectory?format=csv", &plane).await.text;
    assert!(!csv.lines().next().unwrap_or_default().contains("terrain"), "{csv}");
}

/// The stroke colour of the terrain's profile and contours.
const TERRAIN: &str = "#8C564B";

#[tokio::test]
async fn the_plot_draws_the_terrain_profile_and_its_contour_lines() {
    let config = srtm();
    let body = drop(39.5, 40.4, "numerical");
    let svg = post(&config, "/v1/trajectory?format=svg", &body).await.text;
    crate::plots::snapshot("trajectory_terrain", &svg);
    let document = roxmltree::Document::parse(&svg).expect("well-formed SVG");
    let texts: Vec<&str> =
        document.descendants().filter(|n| n.has_tag_name("text")).filter_map(|n| n.text()).map(str::trim).collect();
    assert!(texts.contains(&"terrain"), "{texts:?}");
    let contours = texts.iter().find(|t| t.starts_with("terrain contours every ")).expect("the contours' legend");
    let interval: f64 = contours["terrain contours every ".len()..]
        .split(' ')
        .next()
        .and_then(|v| v.parse().ok())
        .expect("an interval");
    assert!([1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0].contains(&interval), "{contours}");
    assert!(texts.contains(&"height above the reference plane (m)"), "{texts:?}");
    // The profile: a filled polygon and its outline; the contours: several polylines.
    let stroked = |tag: &str| {
        document.descendants().filter(|n| n.has_tag_name(tag) && n.attribute("stroke") == Some(TERRAIN)).count()
    };
    let filled =
        document.descendants().filter(|n| n.has_tag_name("polygon") && n.attribute("fill") == Some(TERRAIN)).count();
    assert!(filled >= 1, "a filled profile");
    assert!(stroked("polyline") >= 5, "the profile's outline and the contour lines: {}", stroked("polyline"));
    // On the plane, none of it.
    let mut plane = body.clone();
    plane.as_object_mut().expect("an object").remove("ground");
    let svg = post(&config, "/v1/trajectory?format=svg", &plane).await.text;
    assert!(!svg.contains(TERRAIN) && !svg.contains("terrain"), "the plane's plot has no terrain");
}
