//! Drop zones on the dispersion endpoint, through the router: the probability of landing inside,
//! the edge's distances, the zone's forms and its refusals.

use crate::support::examples;
use crate::support::router::*;
use serde_json::{Value, json};

fn insert(mut body: Value, key: &str, value: Value) -> Value {
    body.as_object_mut().expect("an object").insert(key.into(), value);
    body
}

/// A rectangle's corners as local points, counter-clockwise from the south-west.
fn rectangle(west: f64, south: f64, east: f64, north: f64) -> Value {
    json!({"points": [
        {"east_m": west, "north_m": south}, {"east_m": east, "north_m": south},
        {"east_m": east, "north_m": north}, {"east_m": west, "north_m": north}
    ]})
}

/// The bivariate normal's mass over a rectangle, by the midpoint rule on a 600 x 600 grid
/// (independent of the service's sampling).
fn normal_mass(mean: (f64, f64), cov: (f64, f64, f64), west: f64, south: f64, east: f64, north: f64) -> f64 {
    let (a, b, c) = cov;
    let det = a * c - b * b;
    let n = 600;
    let (dx, dy) = ((east - west) / f64::from(n), (north - south) / f64::from(n));
    let mut sum = 0.0;
    for i in 0..n {
        for j in 0..n {
            let x = west + (f64::from(i) + 0.5) * dx - mean.0;
            let y = south + (f64::from(j) + 0.5) * dy - mean.1;
            let q = (c * x * x - 2.0 * b * x * y + a * y * y) / det;
            sum += (-0.5 * q).exp();
        }
    }
    sum * dx * dy / (std::f64::consts::TAU * det.sqrt())
}

fn probability(reply: &Value) -> (f64, f64) {
    (
        num(reply, "/drop_zone/probability_all_inside/probability"),
        num(reply, "/drop_zone/probability_all_inside/standard_error"),
    )
}

#[tokio::test]
async fn the_linearized_probability_inside_is_the_normal_mass_over_the_zone() {
    let plain = ok("/v1/dispersion", &examples::dispersion_local()).await;
    let d = &plain["dispersion"];
    let mean = (num(d, "/mean_impact/east_m"), num(d, "/mean_impact/north_m"));
    let cov =
        (num(d, "/covariance/east_east_m2"), num(d, "/covariance/east_north_m2"), num(d, "/covariance/north_north_m2"));
    let (sx, sy) = (cov.0.sqrt(), cov.2.sqrt());
    // Off centre: 1.5 sigma west to 0.5 east, 1 sigma south to 2 north.
    let (west, south, east, north) = (mean.0 - 1.5 * sx, mean.1 - sy, mean.0 + 0.5 * sx, mean.1 + 2.0 * sy);
    let body = insert(examples::dispersion_local(), "drop_zone", rectangle(west, south, east, north));
    let reply = ok("/v1/dispersion", &body).await;
    assert_eq!(reply["dispersion"], plain["dispersion"], "a zone changes nothing else");
    let zone = &reply["drop_zone"];
    assert_eq!(zone["draws"], 100_000);
    assert_eq!(zone["probability_inside"].as_array().unwrap().len(), 1);
    assert_eq!(zone["probability_inside"][0], zone["probability_all_inside"]);
    let (p, se) = probability(&reply);
    let mass = normal_mass(mean, cov, west, south, east, north);
    assert!((p - mass).abs() < 3.0 * se, "{p} +- {se} against {mass}");
    assert!((se - (p * (1.0 - p) / 1e5).sqrt()).abs() < 1e-12);
    assert!((num(zone, "/area_m2") - (east - west) * (north - south)).abs() < 1e-6 * (east - west) * (north - south));
    // Seeded: the same answer again.
    assert_eq!(ok("/v1/dispersion", &body).await, reply);
    // The release flies east: ahead is east of the nominal impact, left is north.
    let at = (num(&reply, "/nominal/impact/east_m"), num(&reply, "/nominal/impact/north_m"));
    assert_eq!(zone["nominal_inside"], true);
    let edges = &zone["edge_distances"];
    for (pointer, expected) in
        [("/ahead_m", east - at.0), ("/behind_m", at.0 - west), ("/left_m", north - at.1), ("/right_m", at.1 - south)]
    {
        assert!((num(edges, pointer) - expected).abs() < 1e-6, "{pointer}: {} against {expected}", num(edges, pointer));
    }
    // Six sigmas on every side: every draw.
    let wide = rectangle(mean.0 - 6.0 * sx, mean.1 - 6.0 * sy, mean.0 + 6.0 * sx, mean.1 + 6.0 * sy);
    let all = ok("/v1/dispersion", &insert(examples::dispersion_local(), "drop_zone", wide)).await;
    assert_eq!(probability(&all), (1.0, 0.0));
}

#[tokio::test]
async fn the_monte_carlo_probability_inside_is_the_share_of_its_samples_inside() {
    let samples = 2000;
    let body = examples::dispersion_local();
    let body =
        insert(insert(insert(body, "method", json!("monte_carlo")), "samples", json!(samples)), "seed", json!(5));
    let body = insert(body, "keep_points", json!(samples));
    let plain = ok("/v1/dispersion", &body).await;
    let d = &plain["dispersion"];
    let mean = (num(d, "/mean_impact/east_m"), num(d, "/mean_impact/north_m"));
    let (west, south, east, north) = (mean.0 - 20.0, mean.1 - 5.0, mean.0 + 10.0, mean.1 + 30.0);
    let reply = ok("/v1/dispersion", &insert(body, "drop_zone", rectangle(west, south, east, north))).await;
    assert_eq!(reply["dispersion"], plain["dispersion"]);
    let inside = d["points"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|p| {
            let (x, y) = (num(p, "/east_m"), num(p, "/north_m"));
            (west..=east).contains(&x) && (south..=north).contains(&y)
        })
        .count();
    assert!(inside > 100 && inside < samples - 100, "a zone that splits the samples: {inside}");
    assert_eq!(reply["drop_zone"]["draws"], samples);
    let (p, _) = probability(&reply);
    assert_eq!(p, inside as f64 / samples as f64);
}

#[tokio::test]
async fn a_zone_as_geodetic_points_or_geojson_is_one_zone_and_its_vertices_come_back_on_the_earth() {
    let corners = [(8.5440, 47.3760), (8.5460, 47.3760), (8.5460, 47.3775), (8.5440, 47.3775)];
    let points =
        json!({"points": corners.iter().map(|(lon, lat)| json!({"lat_deg": lat, "lon_deg": lon})).collect::<Vec<_>>()});
    let mut ring: Vec<Value> = corners.iter().map(|(lon, lat)| json!([lon, lat])).collect();
    ring.push(ring[0].clone());
    let geojson = json!({"type": "Polygon", "coordinates": [ring]});
    let a = ok("/v1/dispersion", &insert(examples::dispersion_geodetic(), "drop_zone", points)).await;
    let b = ok("/v1/dispersion", &insert(examples::dispersion_geodetic(), "drop_zone", geojson)).await;
    assert_eq!(a, b);
    let vertices = a["drop_zone"]["vertices"].as_array().unwrap();
    assert_eq!(vertices.len(), 4);
    for (vertex, (lon, lat)) in vertices.iter().zip(corners) {
        assert!((num(vertex, "/lat_deg") - lat).abs() < 1e-9 && (num(vertex, "/lon_deg") - lon).abs() < 1e-9);
    }
    // The Monte Carlo draws of the example: its 2,000 samples.
    assert_eq!(a["drop_zone"]["draws"], 2000);
}

#[tokio::test]
async fn a_nominal_impact_outside_the_zone_is_noted_and_has_no_edge_distances() {
    let body = insert(examples::dispersion_local(), "drop_zone", rectangle(1000.0, 1000.0, 1100.0, 1100.0));
    let reply = ok("/v1/dispersion", &body).await;
    assert_eq!(reply["drop_zone"]["nominal_inside"], false);
    assert!(reply["drop_zone"].get("edge_distances").is_none());
    assert_eq!(probability(&reply), (0.0, 0.0));
    let notes = reply["dispersion"]["notes"].as_array().unwrap();
    assert!(notes.iter().any(|n| n == "the nominal impact lies outside the drop zone"), "{notes:?}");
    let aimed = insert(body, "target", json!({"east_m": 1050, "north_m": 1050}));
    let reply = ok("/v1/dispersion", &aimed).await;
    assert!(!reply["dispersion"]["notes"].as_array().unwrap().iter().any(|n| n.as_str().unwrap().contains("outside")));
}

#[tokio::test]
async fn a_forecast_ensemble_alone_is_an_uncertainty() {
    let member = |east: f64| json!({"east_mps": east, "north_mps": 0});
    let body = with(examples::scenario_local(), "/wind", json!({"ensemble": [member(-3.0), member(3.0)]}));
    let reply = ok("/v1/dispersion", &body).await;
    assert!(num(&reply, "/dispersion/covariance/east_east_m2") > 1.0, "the members' spread");
    // Half of the mixture lands in a zone around one member's impact.
    let one = ok("/v1/impact", &with(examples::scenario_local(), "/wind", member(3.0))).await;
    let (x, y) = (num(&one, "/impact/east_m"), num(&one, "/impact/north_m"));
    let zoned = ok("/v1/dispersion", &insert(body, "drop_zone", rectangle(x - 1.0, y - 1.0, x + 1.0, y + 1.0))).await;
    let (p, se) = probability(&zoned);
    assert!((p - 0.5).abs() < 3.0 * se, "{p}");
    // Without an ensemble, still refused.
    assert_eq!(post("/v1/dispersion", &examples::scenario_local()).await.pointers(), ["/uncertainty"]);
}

#[tokio::test]
async fn bad_drop_zones_are_refused_at_their_pointers() {
    let zoned = |zone: Value| insert(examples::dispersion_local(), "drop_zone", zone);
    let pointers = |zone: Value| async move { post("/v1/dispersion", &zoned(zone)).await.pointers() };
    let local = |points: &[(f64, f64)]| json!({"points": points.iter().map(|(e, n)| json!({"east_m": e, "north_m": n})).collect::<Vec<_>>()});
    let ring = |positions: Vec<Value>| json!({"type": "Polygon", "coordinates": [positions]});
    let square = vec![json!([8.0, 47.0]), json!([8.01, 47.0]), json!([8.01, 47.01]), json!([8.0, 47.0])];
    let cases = [
        (local(&[(0.0, 0.0), (10.0, 0.0)]), "/drop_zone"),
        (local(&[(0.0, 0.0), (10.0, 0.0), (20.0, 0.0)]), "/drop_zone"),
        (local(&[(0.0, 0.0), (10.0, 10.0), (10.0, 0.0), (0.0, 10.0)]), "/drop_zone"),
        (local(&[(0.0, 0.0), (60_000.0, 0.0), (0.0, 10.0)]), "/drop_zone"),
        (json!({"points": [{"lat_deg": 47.0, "lon_deg": 8.0}, {"east_m": 1}, {"north_m": 1}]}), "/drop_zone/points/0"),
        (
            json!({"points": [{"east_m": 0}, {"east_m": 1, "lat_deg": 91, "lon_deg": 0}, {"north_m": 1}]}),
            "/drop_zone/points/1/lat_deg",
        ),
        (ring(square.clone()), "/drop_zone"),
        (json!({"type": "Polygon", "coordinates": [square.clone(), square.clone()]}), "/drop_zone/coordinates/1"),
        (json!({"type": "Polygon", "coordinates": []}), "/drop_zone/coordinates"),
        (ring(square[..3].to_vec()), "/drop_zone/coordinates/0"),
        (
            ring(vec![json!([8.0, 47.0]), json!([8.01]), json!([8.01, 47.01]), json!([8.0, 47.0])]),
            "/drop_zone/coordinates/0/1",
        ),
        (json!({"vertices": []}), "/drop_zone"),
        (local(&(0..202).map(|i| (f64::from(i), f64::from(i % 2))).collect::<Vec<_>>()), "/drop_zone/points"),
    ];
    for (zone, pointer) in cases {
        assert_eq!(pointers(zone.clone()).await, [pointer], "{zone}");
    }
    // The geodetic zone is refused for want of a frame, not for its shape.
    let problem = post("/v1/dispersion", &zoned(ring(square))).await.problem(422);
    assert!(problem.to_string().contains("needs a frame on the earth"), "{problem}");
}
