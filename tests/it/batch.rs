//! `POST /v1/batch` through the real router.

use crate::support::router::*;
use axum::body::Body;
use axum::http::{Request, header};
use serde_json::{Value, json};

fn release_point() -> Value {
    json!({
        "target": {"east_m": 1000, "north_m": 500},
        "aircraft": {"up_m": 150, "velocity": {"airspeed_mps": 30}},
        "cargo": {"mass_kg": 10, "drag_coefficient": 1.05, "reference_area_m2": 0.09},
        "wind": {"speed_mps": 6, "from_deg": 300}
    })
}

#[tokio::test]
async fn every_kind_is_answered_in_order_as_its_own_endpoint_would() {
    let mut trajectory = reference();
    trajectory.as_object_mut().unwrap().insert("sampling".into(), json!({"points": 5}));
    let body = json!({"items": [
        {"kind": "impact", "id": "first", "request": reference()},
        {"kind": "time_to_target", "request": reference()},
        {"kind": "release_point", "request": release_point()},
        {"kind": "trajectory", "request": trajectory},
    ]});
    let batch = ok("/v1/batch", &body).await;
    assert_eq!((batch["succeeded"].as_u64(), batch["failed"].as_u64()), (Some(4), Some(0)));
    let results = batch["results"].as_array().unwrap();
    assert_eq!(results[0]["id"], "first");
    assert!(results[1].get("id").is_none());
    assert_eq!(results[0]["result"], ok("/v1/impact", &reference()).await);
    assert_eq!(results[1]["result"], ok("/v1/time-to-target", &reference()).await);
    assert_eq!(results[2]["result"], ok("/v1/release-point", &release_point()).await);
    assert_eq!(results[3]["result"], ok("/v1/trajectory", &trajectory).await);
    assert!(results.iter().enumerate().all(|(i, r)| r["index"] == i && r["status"] == 200));
}

#[tokio::test]
async fn one_bad_item_does_not_fail_the_others() {
    let body = json!({"items": [
        {"kind": "impact", "request": reference()},
        {"kind": "impact", "request": with(reference(), "/cargo/mass_kg", json!(-1))},
        {"kind": "teleport", "request": {}},
        "not an object",
        {"kind": "impact", "request": {"release": 1}},
        {"kind": "impact", "request": with(reference(), "/model", json!("analytic"))},
    ]});
    let batch = ok("/v1/batch", &body).await;
    assert_eq!((batch["succeeded"].as_u64(), batch["failed"].as_u64()), (Some(2), Some(4)));
    let results = batch["results"].as_array().unwrap();
    assert_eq!(results[0]["status"], 200);
    assert_eq!(results[1]["status"], 422);
    assert_eq!(results[1]["problem"]["errors"][0]["pointer"], "/items/1/request/cargo/mass_kg");
    assert_eq!(results[2]["problem"]["errors"][0]["pointer"], "/items/2/kind");
    assert_eq!(results[3]["problem"]["errors"][0]["pointer"], "/items/3");
    assert_eq!(results[4]["problem"]["errors"][0]["pointer"], "/items/4/request/release");
    assert_eq!(results[5]["result"]["model"], "analytic");
}

#[tokio::test]
async fn a_sweep_of_1000_impacts_fits_in_one_batch_and_1001_does_not() {
    let item = |i: usize| json!({"kind": "impact", "id": i.to_string(), "request": with(reference(), "/release/position/up_m", json!(50 + i))});
    let items: Vec<Value> = (0..1000).map(item).collect();
    let batch = ok("/v1/batch", &json!({ "items": items })).await;
    assert_eq!(batch["succeeded"], 1000);
    let times: Vec<f64> =
        batch["results"].as_array().unwrap().iter().map(|r| num(r, "/result/time_of_fall_s")).collect();
    assert!(times.windows(2).all(|w| w[1] > w[0]), "higher releases fall longer, in order");
    let items: Vec<Value> = (0..1001).map(item).collect();
    assert_eq!(post("/v1/batch", &json!({ "items": items })).await.pointers(), ["/items"]);
    assert_eq!(post("/v1/batch", &json!({"items": []})).await.pointers(), ["/items"]);
}

#[tokio::test]
async fn the_batch_body_limit_is_its_own() {
    let padding = " ".repeat(5 * 1024 * 1024);
    let request = Request::post("/v1/batch")
        .header(header::CONTENT_TYPE, "application/json")
        .body(Body::from(format!("{{{padding}}}")))
        .unwrap();
    send(request).await.problem(413);
}

#[tokio::test]
async fn a_release_points_stick_zone_and_region_are_answered_in_a_batch_as_the_endpoint_would() {
    let zone = json!({"points": [
        {"east_m": 900, "north_m": 400}, {"east_m": 1100, "north_m": 400},
        {"east_m": 1100, "north_m": 600}, {"east_m": 900, "north_m": 600}
    ]});
    let mut planned = release_point();
    planned["uncertainty"] = json!({"wind_mps": 1.0, "release_timing_s": 0.3});
    planned["stick"] = json!({"count": 3, "interval_s": 1, "aim": "first"});
    planned["drop_zone"] = zone;
    let mut bad = planned.clone();
    bad["region_spacing_m"] = json!(0);
    let body = json!({"items": [
        {"kind": "release_point", "request": planned},
        {"kind": "release_point", "request": bad},
    ]});
    let batch = ok("/v1/batch", &body).await;
    let results = batch["results"].as_array().unwrap();
    assert_eq!(results[0]["result"], ok("/v1/release-point", &planned).await);
    assert!(results[0]["result"]["acceptability_region"]["area_m2"].as_f64().unwrap() > 0.0);
    assert_eq!(results[0]["result"]["stick"]["bundles"].as_array().unwrap().len(), 3);
    assert_eq!(results[1]["problem"]["errors"][0]["pointer"], "/items/1/request/region_spacing_m");
}
