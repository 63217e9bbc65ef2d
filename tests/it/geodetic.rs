//! Geodetic positions in and out, and GeoJSON, through the real router.

use crate::support::Reply;
use crate::support::examples;
use crate::support::router::*;
use axum::body::Body;
use axum::http::{Request, header};
use geographiclib_rs::{Geodesic, InverseGeodesic};
use serde_json::{Value, json};

/// Zurich, 408 m above mean sea level.
const LAT: f64 = 47.3769;
const LON: f64 = 8.5417;

fn geodetic_scenario() -> Value {
    let mut body =
        with(reference(), "/release/position", json!({"lat_deg": LAT, "lon_deg": LON, "altitude_msl_m": 608}));
    body.as_object_mut().unwrap().insert("ground_elevation_m".into(), json!(408));
    body
}

async fn post_accept(uri: &str, accept: &str, body: &Value) -> Reply {
    send(
        Request::post(uri)
            .header(header::CONTENT_TYPE, "application/json")
            .header(header::ACCEPT, accept)
            .body(Body::from(body.to_string()))
            .unwrap(),
    )
    .await
}

#[tokio::test]
async fn a_geodetic_release_lands_where_the_local_one_does() {
    let local = ok("/v1/impact", &reference()).await;
    let geodetic = ok("/v1/impact", &geodetic_scenario()).await;
    // Same physics: the frame's origin is the release point's ground projection.
    assert!(impact_gap(&local, &geodetic) < 1e-9);
    assert_eq!(num(&geodetic, "/frame/lat_deg"), LAT);
    assert_eq!(num(&geodetic, "/impact/altitude_msl_m"), 408.0);
    // At sea level, the impact's latitude and longitude lie at the local east/north distance
    // and bearing (at 408 m the ground is 408 / 6.4e6 larger than the ellipsoid geodesic).
    let sea_level = with(
        with(geodetic_scenario(), "/ground_elevation_m", json!(0)),
        "/release/position/altitude_msl_m",
        json!(200),
    );
    let geodetic = ok("/v1/impact", &sea_level).await;
    let (east, north) = (num(&geodetic, "/impact/east_m"), num(&geodetic, "/impact/north_m"));
    let (lat, lon) = (num(&geodetic, "/impact/lat_deg"), num(&geodetic, "/impact/lon_deg"));
    let (distance, azimuth, _, _): (f64, f64, f64, f64) = Geodesic::wgs84().inverse(LAT, LON, lat, lon);
    assert!((distance - east.hypot(north)).abs() < 0.01, "{distance} vs {}", east.hypot(north));
    let bearing = east.atan2(north).to_degrees().rem_euclid(360.0);
    assert!((azimuth.rem_euclid(360.0) - bearing).abs() * distance.to_radians() < 0.01);
    // Local responses have no geodetic fields.
    assert!(local["impact"].get("lat_deg").is_none() && local.get("frame").is_none());
}

#[tokio::test]
async fn an_origin_places_local_positions_on_the_earth() {
    let mut body = reference();
    body.as_object_mut().unwrap().insert("origin".into(), json!({"lat_deg": LAT, "lon_deg": LON}));
    body.as_object_mut().unwrap().insert("ground_elevation_m".into(), json!(408));
    let anchored = ok("/v1/impact", &body).await;
    let geodetic = ok("/v1/impact", &geodetic_scenario()).await;
    assert!((num(&anchored, "/impact/lat_deg") - num(&geodetic, "/impact/lat_deg")).abs() < 1e-12);
    // A release given geodetically relative to a different origin sits at its offset.
    let mut offset = geodetic_scenario();
    offset.as_object_mut().unwrap().insert("origin".into(), json!({"lat_deg": LAT - 0.01, "lon_deg": LON}));
    let moved = ok("/v1/impact", &offset).await;
    assert!((num(&moved, "/impact/north_m") - num(&geodetic, "/impact/north_m") - 1111.9).abs() < 2.0);
    assert!((num(&moved, "/impact/lat_deg") - num(&geodetic, "/impact/lat_deg")).abs() < 1e-9);
}

#[tokio::test]
async fn geodetic_targets_plan_releases_that_land_on_them() {
    let request = json!({
        "target": {"lat_deg": LAT, "lon_deg": LON},
        "aircraft": {"altitude_msl_m": 558, "velocity": {"airspeed_mps": 30}},
        "current_position": {"lat_deg": LAT - 0.02, "lon_deg": LON + 0.03},
        "cargo": {"mass_kg": 10, "drag_coefficient": 1.05, "reference_area_m2": 0.09},
        "wind": {"speed_mps": 6, "from_deg": 300},
        "ground_elevation_m": 408
    });
    let plan = ok("/v1/release-point", &request).await;
    assert_eq!(num(&plan, "/release_point/up_m"), 150.0);
    assert!(num(&plan, "/target/east_m").abs() < 1e-9 && num(&plan, "/target/north_m").abs() < 1e-9);
    assert!((num(&plan, "/predicted_impact/lat_deg") - LAT).abs() < 1e-8);
    assert!((num(&plan, "/predicted_impact/lon_deg") - LON).abs() < 1e-8);
    // Releasing at the returned latitude and longitude lands on the target.
    let release = &plan["release_point"];
    let impact = json!({
        "release": {
            "position": {"lat_deg": release["lat_deg"], "lon_deg": release["lon_deg"], "up_m": 150},
            "velocity": {"east_mps": plan["release_velocity"]["east_mps"], "north_mps": plan["release_velocity"]["north_mps"]}
        },
        "cargo": request["cargo"], "wind": request["wind"], "ground_elevation_m": 408
    });
    let impact = ok("/v1/impact", &impact).await;
    let (miss, _, _, _): (f64, f64, f64, f64) =
        Geodesic::wgs84().inverse(LAT, LON, num(&impact, "/impact/lat_deg"), num(&impact, "/impact/lon_deg"));
    assert!(miss < 0.01, "miss {miss} m");
    assert!((num(&plan, "/current_position/lat_deg") - (LAT - 0.02)).abs() < 1e-9);
}

#[tokio::test]
async fn mixed_frames_and_bad_coordinates_are_refused() {
    let mixed =
        with(reference(), "/release/position", json!({"east_m": 10, "lat_deg": LAT, "lon_deg": LON, "up_m": 100}));
    let reply = post("/v1/impact", &mixed).await;
    assert_eq!(reply.pointers(), ["/release/position"]);
    assert!(reply.text.contains("disagree"), "{}", reply.text);
    let half = with(reference(), "/release/position", json!({"lat_deg": LAT, "up_m": 100}));
    assert_eq!(post("/v1/impact", &half).await.pointers(), ["/release/position"]);
    let out = with(reference(), "/release/position", json!({"lat_deg": 91, "lon_deg": 181, "up_m": 100}));
    assert_eq!(post("/v1/impact", &out).await.pointers(), ["/release/position/lat_deg", "/release/position/lon_deg"]);
    let heights = with(reference(), "/release/position", json!({"up_m": 100, "altitude_msl_m": 100.002}));
    assert_eq!(post("/v1/impact", &heights).await.pointers(), ["/release/position"]);
    let mut origin = reference();
    origin.as_object_mut().unwrap().insert("origin".into(), json!({"lat_deg": -95, "lon_deg": 0}));
    assert_eq!(post("/v1/impact", &origin).await.pointers(), ["/origin/lat_deg"]);
    let request = json!({
        "target": {"east_m": 0, "north_m": 0},
        "aircraft": {"up_m": 150, "velocity": {"airspeed_mps": 30}},
        "current_position": {"lat_deg": LAT, "lon_deg": LON},
        "cargo": {"mass_kg": 10, "drag_coefficient": 1.05, "reference_area_m2": 0.09},
        "wind": {"speed_mps": 6, "from_deg": 300}
    });
    assert_eq!(post("/v1/release-point", &request).await.pointers(), ["/current_position"]);
}

#[tokio::test]
async fn a_position_from_an_answer_can_be_sent_back_with_its_frame() {
    // A release point planned on the earth, sent back whole (local and geodetic, up_m and
    // altitude_msl_m) with the answer's frame, lands on the target.
    let plan = ok("/v1/release-point", &examples::release_point_geodetic()).await;
    let request = examples::release_point_geodetic();
    let impact = json!({
        "release": {"position": plan["release_point"], "velocity": {
            "east_mps": plan["release_velocity"]["east_mps"], "north_mps": plan["release_velocity"]["north_mps"]}},
        "origin": {"lat_deg": plan["frame"]["lat_deg"], "lon_deg": plan["frame"]["lon_deg"]},
        "cargo": request["cargo"], "wind": request["wind"], "ground_elevation_m": request["ground_elevation_m"]
    });
    let answer = ok("/v1/impact", &impact).await;
    let target = &plan["target"];
    let miss = (num(&answer, "/impact/east_m") - num(target, "/east_m"))
        .hypot(num(&answer, "/impact/north_m") - num(target, "/north_m"));
    assert!(miss < 0.01, "miss {miss} m");
    // The same position a metre off in its local form is refused, naming it.
    let mut off = impact.clone();
    off["release"]["position"]["east_m"] = json!(num(&plan, "/release_point/east_m") + 1.0);
    let reply = post("/v1/impact", &off).await;
    assert_eq!(reply.pointers(), ["/release/position"]);
    assert!(reply.text.contains("disagree"), "{}", reply.text);
}

/// Parses a GeoJSON text with the validating `geojson` crate.
fn parse(text: &str) -> geojson::FeatureCollection {
    match text.parse::<geojson::GeoJson>().expect("valid GeoJSON") {
        geojson::GeoJson::FeatureCollection(collection) => collection,
        other => panic!("not a FeatureCollection: {other:?}"),
    }
}

#[tokio::test]
async fn trajectories_come_out_as_geojson_in_lon_lat_order() {
    let mut body = geodetic_scenario();
    body.as_object_mut().unwrap().insert("sampling".into(), json!({"points": 10}));
    let json = ok("/v1/trajectory", &body).await;
    for reply in [
        post_accept("/v1/trajectory", "application/geo+json", &body).await,
        post("/v1/trajectory?format=geojson", &body).await,
    ] {
        assert_eq!(reply.status, 200, "{}", reply.text);
        assert_eq!(reply.content_type(), "application/geo+json");
        let collection = parse(&reply.text);
        assert_eq!(collection.features.len(), 3);
        let line = collection.features[0].geometry.as_ref().unwrap();
        let geojson::GeometryValue::LineString { coordinates: positions } = &line.value else {
            panic!("not a line: {line:?}")
        };
        assert_eq!(positions.len(), 10);
        for (position, sample) in positions.iter().zip(json["samples"].as_array().unwrap()) {
            assert_eq!(position[0], num(sample, "/lon_deg"), "longitude first");
            assert_eq!(position[1], num(sample, "/lat_deg"));
            assert_eq!(position[2], num(sample, "/altitude_msl_m"));
        }
        assert!((positions[0][0] - LON).abs() < 1e-12 && (positions[0][1] - LAT).abs() < 1e-12);
        let impact = &collection.features[2];
        let geojson::GeometryValue::Point { coordinates: point } = &impact.geometry.as_ref().unwrap().value else {
            panic!("not a point")
        };
        assert_eq!(point[..2], [num(&json, "/impact/impact/lon_deg"), num(&json, "/impact/impact/lat_deg")]);
        let properties = impact.properties.as_ref().unwrap();
        assert_eq!(properties["kind"], "impact");
        assert_eq!(properties["model"], "numerical");
        assert_eq!(properties["time_of_fall_s"], json["impact"]["time_of_fall_s"]);
        assert_eq!(properties["impact_energy_j"], json["impact"]["impact_energy_j"]);
    }
    // CSV gains latitude and longitude columns.
    let csv = post_accept("/v1/trajectory", "text/csv", &body).await;
    assert!(csv.text.lines().next().unwrap().ends_with(",lat_deg,lon_deg"));
    // Without positions on the earth there is no GeoJSON.
    let local = post_accept("/v1/trajectory", "application/geo+json", &reference()).await;
    assert_eq!(local.pointers(), ["/origin"]);
}

#[tokio::test]
async fn release_plans_come_out_as_geojson() {
    let request = json!({
        "target": {"lat_deg": LAT, "lon_deg": LON},
        "aircraft": {"up_m": 150, "velocity": {"airspeed_mps": 30}},
        "current_position": {"east_m": 2000, "north_m": 0},
        "cargo": {"mass_kg": 10, "drag_coefficient": 1.05, "reference_area_m2": 0.09},
        "wind": {"speed_mps": 6, "from_deg": 300}
    });
    let json = ok("/v1/release-point", &request).await;
    let reply = post_accept("/v1/release-point", "application/geo+json", &request).await;
    assert_eq!(reply.status, 200, "{}", reply.text);
    let collection = parse(&reply.text);
    let kinds: Vec<_> = collection.features.iter().map(|f| f.properties.as_ref().unwrap()["kind"].clone()).collect();
    assert_eq!(kinds, ["target", "release_point", "predicted_impact", "run_in"]);
    let geojson::GeometryValue::Point { coordinates: release } =
        &collection.features[1].geometry.as_ref().unwrap().value
    else {
        panic!()
    };
    assert_eq!(release[..2], [num(&json, "/release_point/lon_deg"), num(&json, "/release_point/lat_deg")]);
    let geojson::GeometryValue::LineString { coordinates: run_in } =
        &collection.features[3].geometry.as_ref().unwrap().value
    else {
        panic!()
    };
    assert_eq!(run_in[0][..2], [num(&json, "/current_position/lon_deg"), num(&json, "/current_position/lat_deg")]);
    assert_eq!(run_in[1][..2], release[..2]);
    post_accept("/v1/release-point", "text/csv", &request).await.problem(406);
}

/// A release point onto the target at (LAT, LON) dropping `stick` into a geodetic zone around it.
fn zoned_release_point(stick: Value) -> Value {
    let corners = [(8.5400, 47.3760), (8.5435, 47.3760), (8.5435, 47.3778), (8.5400, 47.3778)];
    let points: Vec<Value> = corners.iter().map(|(lon, lat)| json!({"lat_deg": lat, "lon_deg": lon})).collect();
    json!({
        "target": {"lat_deg": LAT, "lon_deg": LON},
        "aircraft": {"up_m": 150, "velocity": {"airspeed_mps": 30}},
        "cargo": {"mass_kg": 10, "drag_coefficient": 1.05, "reference_area_m2": 0.09},
        "wind": {"speed_mps": 6, "from_deg": 300},
        "stick": stick,
        "drop_zone": {"points": points}
    })
}

#[tokio::test]
async fn a_sticks_release_point_as_geojson_has_the_zone_and_every_bundles_impact() {
    let request = zoned_release_point(json!({"count": 3, "interval_s": 1, "aim": "center"}));
    let json = ok("/v1/release-point", &request).await;
    let reply = post_accept("/v1/release-point", "application/geo+json", &request).await;
    assert_eq!(reply.status, 200, "{}", reply.text);
    let collection = parse(&reply.text);
    let kinds: Vec<_> = collection.features.iter().map(|f| f.properties.as_ref().unwrap()["kind"].clone()).collect();
    assert_eq!(
        kinds,
        [
            "target",
            "release_point",
            "predicted_impact",
            "drop_zone",
            "bundle_impact",
            "bundle_impact",
            "bundle_impact",
            "aimed_impact"
        ]
    );
    let geojson::GeometryValue::Polygon { coordinates: rings } =
        &collection.features[3].geometry.as_ref().unwrap().value
    else {
        panic!()
    };
    assert_eq!(rings.len(), 1);
    assert_eq!(rings[0].len(), 5, "four vertices and the closing one");
    assert_eq!(rings[0][0], rings[0][4]);
    for (k, feature) in collection.features[4..7].iter().enumerate() {
        let geojson::GeometryValue::Point { coordinates } = &feature.geometry.as_ref().unwrap().value else { panic!() };
        let impact = &json["stick"]["bundles"][k]["impact"];
        assert_eq!(coordinates[..2], [num(impact, "/lon_deg"), num(impact, "/lat_deg")]);
    }
}

#[tokio::test]
async fn a_release_points_region_as_geojson_is_a_multipolygon_at_the_release_altitude() {
    let mut request = zoned_release_point(json!({"count": 2, "interval_s": 1}));
    request["uncertainty"] = json!({"wind_mps": 1.0, "release_timing_s": 0.3});
    let json = ok("/v1/release-point", &request).await;
    let region = &json["acceptability_region"];
    let reply = post_accept("/v1/release-point", "application/geo+json", &request).await;
    assert_eq!(reply.status, 200, "{}", reply.text);
    let collection = parse(&reply.text);
    let feature = collection
        .features
        .iter()
        .find(|f| f.properties.as_ref().unwrap()["kind"] == "acceptability_region")
        .expect("the region's feature");
    let geojson::GeometryValue::MultiPolygon { coordinates: parts } = &feature.geometry.as_ref().unwrap().value else {
        panic!("{feature:?}")
    };
    let answer_parts = region["parts"].as_array().unwrap();
    assert_eq!(parts.len(), answer_parts.len());
    assert!(!parts.is_empty());
    let altitude = num(&json, "/release_point/altitude_msl_m");
    for (rings, part) in parts.iter().zip(answer_parts) {
        let outer = part["outer"].as_array().unwrap();
        assert_eq!(rings[0].len(), outer.len() + 1, "closed");
        assert_eq!(rings[0].first(), rings[0].last());
        for (position, vertex) in rings[0].iter().zip(outer) {
            assert_eq!(position[..], [num(vertex, "/lon_deg"), num(vertex, "/lat_deg"), altitude]);
        }
    }
    assert_eq!(feature.properties.as_ref().unwrap()["probability"], 0.9);
    // Each bundle's 2-sigma ellipse, a closed counter-clockwise ring around its mean impact.
    let ellipses: Vec<_> =
        collection.features.iter().filter(|f| f.properties.as_ref().unwrap()["kind"] == "ellipse_2sigma").collect();
    assert_eq!(ellipses.len(), 2);
    for (k, ellipse) in ellipses.iter().enumerate() {
        assert_eq!(ellipse.properties.as_ref().unwrap()["bundle"], k);
        let geojson::GeometryValue::Polygon { coordinates: rings } = &ellipse.geometry.as_ref().unwrap().value else {
            panic!()
        };
        let ring = &rings[0];
        assert_eq!((ring.len(), ring.first()), (97, ring.last()));
        let twice_area: f64 = ring.windows(2).map(|p| p[0][0] * p[1][1] - p[1][0] * p[0][1]).sum();
        assert!(twice_area > 0.0, "counter-clockwise");
        let mean = &json["stick"]["bundles"][k]["dispersion"]["mean_impact"];
        let (lon, lat) = (num(mean, "/lon_deg"), num(mean, "/lat_deg"));
        let centre = ring[..96].iter().fold([0.0, 0.0], |c, p| [c[0] + p[0] / 96.0, c[1] + p[1] / 96.0]);
        assert!((centre[0] - lon).abs() < 1e-7 && (centre[1] - lat).abs() < 1e-7, "{centre:?} against {lon}, {lat}");
    }
}
