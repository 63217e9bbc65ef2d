//! `GET /v1/terrain` and `GET /v1/terrain/elevation` through the router, and the terrain's
//! figures in `/metrics`.

use std::sync::Arc;

use axum::body::Body;
use axum::http::{Request, StatusCode};

use crate::support::dem::{self, GeoTiff, Samples};
use crate::support::router::send_with;
use crate::support::{Config, Reply, terrain};

fn config(paths: &[std::path::PathBuf]) -> Config {
    Config { terrain: Arc::new(terrain::load(paths, 256 << 20).expect("the models load")), ..Config::default() }
}

fn real() -> Config {
    config(&[dem::real("rmnp-dem.tif"), dem::real("srtm_ref.tif")])
}

async fn get(config: &Config, uri: &str) -> Reply {
    send_with(config, Request::get(uri).body(Body::empty()).expect("request")).await
}

#[tokio::test]
async fn the_models_are_a_geojson_feature_collection() {
    let reply = get(&real(), "/v1/terrain").await;
    assert_eq!(reply.status, StatusCode::OK, "{}", reply.text);
    assert_eq!(reply.content_type(), "application/geo+json");
    let collection: geojson::FeatureCollection =
        reply.text.parse::<geojson::GeoJson>().expect("GeoJSON").try_into().expect("a collection");
    assert_eq!(collection.features.len(), 2);
    let body = reply.json();
    let srtm = &body["features"][1];
    assert_eq!(srtm["geometry"]["type"], "Polygon");
    assert_eq!(srtm["geometry"]["coordinates"][0][0][0], 40.0);
    assert_eq!(srtm["geometry"]["coordinates"][0][2][1], 40.0);
    let properties = &srtm["properties"];
    assert_eq!(properties["file"], "srtm_ref.tif");
    assert_eq!(
        (properties["min_elevation_msl_m"].as_f64(), properties["max_elevation_msl_m"].as_f64()),
        (Some(1111.0), Some(3270.0))
    );
    let north_m = properties["resolution_north_m"].as_f64().unwrap();
    assert!((north_m - 92.5).abs() < 0.1, "{north_m}");
    let rocky = &body["features"][0]["properties"];
    assert_eq!(
        (rocky["min_elevation_msl_m"].as_f64(), rocky["max_elevation_msl_m"].as_f64()),
        (Some(2281.0), Some(4261.0))
    );
    assert_eq!(
        (rocky["columns"].as_u64(), rocky["rows"].as_u64(), rocky["sampling"].as_str()),
        (Some(152), Some(187), Some("area"))
    );
    let none = get(&Config::default(), "/v1/terrain").await.json();
    assert_eq!(none, serde_json::json!({"type": "FeatureCollection", "features": []}));
}

#[tokio::test]
async fn the_elevation_at_a_point_names_its_model() {
    let config = real();
    // The middle of samples (500, 300) to (501, 301) of srtm_ref.tif: 2202, 2214, 2152, 2174.
    let (lat, lon) = (40.0 - 501.0 / 1200.0, 40.0 + 301.0 / 1200.0);
    let reply = get(&config, &format!("/v1/terrain/elevation?lat_deg={lat}&lon_deg={lon}")).await;
    assert_eq!(reply.status, StatusCode::OK, "{}", reply.text);
    let body = reply.json();
    assert!((body["elevation_msl_m"].as_f64().unwrap() - 2185.5).abs() < 1e-6, "{body}");
    assert_eq!(body["model"], "srtm_ref.tif");
    assert_eq!((body["lat_deg"].as_f64(), body["lon_deg"].as_f64()), (Some(lat), Some(lon)));
    let aspect = body["aspect_deg"].as_f64().unwrap();
    assert!((0.0..360.0).contains(&aspect) && body["slope_deg"].as_f64().unwrap() > 0.0, "{body}");
    let rocky = get(&config, "/v1/terrain/elevation?lon_deg=-105.7&lat_deg=40.3").await.json();
    assert_eq!(rocky["model"], "rmnp-dem.tif");
    let height = rocky["elevation_msl_m"].as_f64().unwrap();
    assert!((2281.0..=4261.0).contains(&height), "{rocky}");
}

#[tokio::test]
async fn where_there_is_no_terrain_the_answer_is_404() {
    let config = real();
    let outside = get(&config, "/v1/terrain/elevation?lat_deg=0&lon_deg=0").await.problem(404);
    assert!(outside["detail"].as_str().unwrap().contains("no elevation model covers lat 0, lon 0"), "{outside}");
    let none = get(&Config::default(), "/v1/terrain/elevation?lat_deg=40.3&lon_deg=-105.7").await.problem(404);
    assert!(none["detail"].as_str().unwrap().contains("0 loaded"), "{none}");
    let dir = dem::directory("endpoint-void");
    let mut model = GeoTiff::area((4, 4), 0.1, (0.0, 1.0), |_, _| 0.0);
    model.samples = Samples::I16(vec![-9999; 16]);
    model.nodata = Some("-9999".into());
    let void = config_of(model.write(&dir, "void.tif"));
    let problem = get(&void, "/v1/terrain/elevation?lat_deg=0.8&lon_deg=0.2").await.problem(404);
    assert!(problem["detail"].as_str().unwrap().contains("is void in void.tif"), "{problem}");
    assert!(get(&void, "/v1/terrain").await.json()["features"][0]["properties"].get("min_elevation_msl_m").is_none());
}

fn config_of(path: std::path::PathBuf) -> Config {
    config(&[path])
}

#[tokio::test]
async fn a_missing_or_wrong_parameter_is_400_naming_it() {
    let config = real();
    for (query, named) in [
        ("", "lat_deg is missing"),
        ("?lat_deg=40", "lon_deg is missing"),
        ("?lon_deg=40", "lat_deg is missing"),
        ("?lat_deg=91&lon_deg=0", "lat_deg must be in [-90, 90]"),
        ("?lat_deg=0&lon_deg=-180.5", "lon_deg must be in [-180, 180]"),
        ("?lat_deg=north&lon_deg=0", "lat_deg must be a number of degrees, not `north`"),
        ("?lat_deg=NaN&lon_deg=0", "lat_deg must be a number"),
        ("?lat_deg=inf&lon_deg=0", "lat_deg must be a number"),
        ("?lat_deg=1&lat_deg=2&lon_deg=0", "lat_deg is given twice"),
        ("?lat_deg=1&lon_deg=0&alt_m=3", "unknown query parameter `alt_m`"),
    ] {
        let problem = get(&config, &format!("/v1/terrain/elevation{query}")).await.problem(400);
        assert!(problem["detail"].as_str().unwrap().contains(named), "{query}: {problem}");
    }
}

#[tokio::test]
async fn the_metrics_say_how_many_models_their_bytes_and_bounds() {
    let text = get(&real(), "/metrics").await.text;
    for line in [
        "terrain_models 2",
        "terrain_memory_bytes 4113696",
        "terrain_bounds_degrees{edge=\"west\"} -105.9125",
        "terrain_bounds_degrees{edge=\"north\"} 40.5536",
        "terrain_bounds_degrees{edge=\"east\"} 40.8333",
        "terrain_bounds_degrees{edge=\"south\"} 39.1666",
    ] {
        assert!(text.lines().any(|l| l.starts_with(line)), "{line} missing");
    }
    let none = get(&Config::default(), "/metrics").await.text;
    assert!(none.contains("terrain_models 0\n") && !none.contains("terrain_bounds_degrees{"), "{none}");
}
