//! The service against an independent integration of drops onto real terrain: scipy's DOP853
//! with a small maximum step, its own reader of `tests/data/terrain/srtm_ref.tif` and pymap3d's
//! tangent plane (tests/reference/terrain.py, its figures and requests in terrain.json), for a
//! drop onto a slope, onto a ridge's flank and under a canopy drifting 55 s: the time of fall to
//! 1e-3 s and the impact to 5 cm.

use std::sync::Arc;

use axum::body::Body;
use axum::http::{Request, StatusCode, header};
use serde_json::Value;

use crate::support::dem::real;
use crate::support::router::{num, send_with};
use crate::support::{Config, terrain};

/// Posts the reference's request of `case` to `/v1/impact` with the model loaded and holds the
/// answer to the reference's figures.
async fn matches_the_reference(case: &str) {
    let reference: Value =
        serde_json::from_str(include_str!("../../reference/terrain.json")).expect("the reference figures");
    let expected = &reference["cases"][case];
    let config = Config {
        terrain: Arc::new(terrain::load(&[real("srtm_ref.tif")], 256 << 20).expect("the model loads")),
        ..Config::default()
    };
    let request = Request::post("/v1/impact")
        .header(header::CONTENT_TYPE, "application/json")
        .body(Body::from(expected["request"].to_string()))
        .expect("request");
    let reply = send_with(&config, request).await;
    assert_eq!(reply.status, StatusCode::OK, "{case}: {}", reply.text);
    let answer = reply.json();
    // Shown with every assertion: the frame's and the impact's terrain heights of both sides.
    let context = format!(
        "reference elevation {} against {}, impact terrain {} against {}",
        num(&answer, "/frame/ground_elevation_m"),
        num(expected, "/reference_elevation_m"),
        num(&answer, "/terrain/impact_terrain_msl_m"),
        num(expected, "/impact_terrain_msl_m"),
    );
    let time = (num(&answer, "/time_of_fall_s") - num(expected, "/time_of_fall_s")).abs();
    assert!(time <= 1e-3, "{case}: time of fall differs by {time:.3e} s ({context})");
    let squares: f64 = ["east_m", "north_m", "up_m"]
        .iter()
        .map(|axis| num(&answer, &format!("/impact/{axis}")) - num(expected, &format!("/impact/{axis}")))
        .map(|d| d * d)
        .sum();
    let position = squares.sqrt();
    assert!(position <= 0.05, "{case}: impact differs by {position:.3e} m ({context})");
    let altitude = (num(&answer, "/impact/altitude_msl_m") - num(expected, "/impact/altitude_msl_m")).abs();
    assert!(altitude <= 0.05, "{case}: impact altitude differs by {altitude:.3e} m ({context})");
    eprintln!("{case}: time of fall {time:.3e} s, impact {position:.3e} m, altitude {altitude:.3e} m apart");
}

#[tokio::test]
async fn a_drop_onto_a_slope_matches_an_independent_integration() {
    matches_the_reference("slope").await;
}

#[tokio::test]
async fn a_drop_onto_a_ridges_flank_matches_an_independent_integration() {
    matches_the_reference("ridge_flank").await;
}

#[tokio::test]
async fn a_canopy_drifting_onto_terrain_matches_an_independent_integration() {
    matches_the_reference("canopy_drift").await;
}
