//! Sticks of bundles on the dispersion endpoint, through the router: each bundle's release,
//! impact and dispersion, the pattern, the probabilities inside a drop zone, and the refusals.

use crate::support::examples;
use crate::support::router::*;
use serde_json::{Value, json};

fn insert(mut body: Value, key: &str, value: Value) -> Value {
    body.as_object_mut().expect("an object").insert(key.into(), value);
    body
}

fn stick(count: u64, interval_s: f64) -> Value {
    insert(examples::dispersion_local(), "stick", json!({"count": count, "interval_s": interval_s}))
}

#[tokio::test]
async fn a_stick_answers_for_each_bundle_and_its_pattern() {
    let reply = ok("/v1/dispersion", &stick(3, 1.0)).await;
    let bundles = reply["stick"]["bundles"].as_array().unwrap();
    assert_eq!(bundles.len(), 3);
    // The first bundle is the green light: the top-level answer is its own.
    assert_eq!(bundles[0]["dispersion"], reply["dispersion"]);
    assert_eq!(bundles[0]["impact"], reply["nominal"]["impact"]);
    assert_eq!(bundles[0]["time_of_fall_s"], reply["nominal"]["time_of_fall_s"]);
    for (k, bundle) in bundles.iter().enumerate() {
        assert_eq!(num(bundle, "/exit_s"), k as f64);
        // The aircraft flies east at 50 m/s: each release 50 m on, each impact too (the wind and
        // the air are the same everywhere at one height).
        assert!((num(bundle, "/release/east_m") - 50.0 * k as f64).abs() < 1e-9);
        let step = num(bundle, "/impact/east_m") - num(&bundles[0], "/impact/east_m");
        assert!((step - 50.0 * k as f64).abs() < 1e-3, "bundle {k}: {step}");
        assert!((num(bundle, "/impact/north_m") - num(&bundles[0], "/impact/north_m")).abs() < 1e-3);
    }
    assert!((num(&reply, "/stick/pattern_length_m") - 100.0).abs() < 2e-3);
    assert!((num(&reply, "/stick/pattern_direction_deg") - 90.0).abs() < 1e-3);
    // A stick of one is the cargo alone, with its bundle listed.
    let one = ok("/v1/dispersion", &stick(1, 0.0)).await;
    let alone = ok("/v1/dispersion", &examples::dispersion_local()).await;
    assert_eq!(one["dispersion"], alone["dispersion"]);
    assert!(one["stick"].get("pattern_direction_deg").is_none());
    assert!(alone.get("stick").is_none());
}

#[tokio::test]
async fn every_bundle_of_a_stick_in_a_zone_is_less_likely_than_each_and_more_than_their_product() {
    let plain = ok("/v1/dispersion", &stick(3, 0.6)).await;
    let first = (num(&plain, "/nominal/impact/east_m"), num(&plain, "/nominal/impact/north_m"));
    // A strip along the track from 20 m short of the first impact to 20 m past the last.
    let (west, east) = (first.0 - 20.0, first.0 + 60.0 + 20.0);
    let zone = json!({"points": [
        {"east_m": west, "north_m": first.1 - 15.0}, {"east_m": east, "north_m": first.1 - 15.0},
        {"east_m": east, "north_m": first.1 + 15.0}, {"east_m": west, "north_m": first.1 + 15.0}
    ]});
    for method in ["linearized", "monte_carlo"] {
        let body = insert(insert(stick(3, 0.6), "drop_zone", zone.clone()), "method", json!(method));
        let reply = ok("/v1/dispersion", &body).await;
        let z = &reply["drop_zone"];
        let each: Vec<f64> =
            z["probability_inside"].as_array().unwrap().iter().map(|p| num(p, "/probability")).collect();
        let all = num(z, "/probability_all_inside/probability");
        assert_eq!(each.len(), 3);
        assert!(each.iter().all(|&p| all <= p), "{method}: {all} against {each:?}");
        // The bundles share the wind and the release errors: far more often all inside than if
        // they were independent.
        let product: f64 = each.iter().product();
        assert!(all > product + 0.05, "{method}: {all} against the product {product}");
        assert_eq!(z["nominal_inside"], true);
        // The pattern's edges: 20 m behind the first impact, 20 m ahead of the last.
        assert!((num(z, "/edge_distances/behind_m") - 20.0).abs() < 1e-3, "{z}");
        assert!((num(z, "/edge_distances/ahead_m") - 20.0).abs() < 2e-3, "{z}");
    }
}

#[tokio::test]
async fn bundles_may_differ_and_a_jitter_is_an_uncertainty_of_its_own() {
    let light = json!({"mass_kg": 5, "drag_coefficient": 1.05, "reference_area_m2": 0.09});
    let heavy = json!({"mass_kg": 40, "drag_coefficient": 1.05, "reference_area_m2": 0.09});
    let body = insert(examples::dispersion_local(), "stick", json!({"interval_s": 1, "bundles": [light, heavy]}));
    let reply = ok("/v1/dispersion", &body).await;
    let bundles = reply["stick"]["bundles"].as_array().unwrap();
    // The light bundle drifts back with the air, the heavy one carries on: farther apart than 50 m.
    let gap = num(&bundles[1], "/impact/east_m") - num(&bundles[0], "/impact/east_m");
    assert!(gap > 55.0, "{gap}");
    // The top-level answer is the first bundle's (the light one), not the request's cargo.
    let alone = ok("/v1/impact", &with(examples::scenario_local(), "/cargo", light)).await;
    assert_eq!(reply["nominal"]["impact"], alone["impact"]);
    // Without an uncertainty, a jitter of the later exits spreads only the later bundles.
    let mut jittered = examples::scenario_local();
    jittered["stick"] = json!({"count": 2, "interval_s": 1, "exit_jitter_s": 0.3});
    let reply = ok("/v1/dispersion", &jittered).await;
    let sigma = |k: usize| num(&reply["stick"]["bundles"][k], "/dispersion/sigma_east_m");
    assert!(sigma(0) < 1e-9, "{}", sigma(0));
    assert!((sigma(1) - 50.0 * 0.3).abs() < 0.5, "a 0.3 s jitter at 50 m/s: {}", sigma(1));
}

#[tokio::test]
async fn bad_sticks_are_refused_at_their_pointers() {
    let with_stick = |value: Value| insert(examples::dispersion_local(), "stick", value);
    let cargo = json!({"mass_kg": 10, "drag_coefficient": 1.05, "reference_area_m2": 0.09});
    let cases = [
        (json!({"interval_s": 1}), vec!["/stick"]),
        (json!({"count": 0, "interval_s": 1}), vec!["/stick/count"]),
        (json!({"count": 41, "interval_s": 1}), vec!["/stick/count"]),
        (
            json!({"count": 2, "interval_s": 10.5, "exit_jitter_s": -1}),
            vec!["/stick/interval_s", "/stick/exit_jitter_s"],
        ),
        (json!({"count": 3, "interval_s": 1, "bundles": [cargo.clone(), cargo.clone()]}), vec!["/stick/count"]),
        (
            json!({"interval_s": 1, "bundles": [cargo, {"mass_kg": -1, "ballistic_coefficient_kg_m2": 50}]}),
            vec!["/stick/bundles/1/mass_kg"],
        ),
        (json!({"count": 2}), vec!["/stick"]),
    ];
    for (value, pointers) in cases {
        let reply = post("/v1/dispersion", &with_stick(value.clone())).await;
        assert_eq!(reply.pointers(), pointers, "{value}");
    }
    // A descending aircraft whose later exit would be under the ground.
    let mut diving = with_stick(json!({"count": 3, "interval_s": 10}));
    diving["release"]["velocity"]["up_mps"] = json!(-15);
    let problem = post("/v1/dispersion", &diving).await.problem(422);
    assert_eq!(problem["errors"][0]["pointer"], "/stick", "{problem}");
    assert!(problem["errors"][0]["detail"].as_str().unwrap().contains("bundle 2, released 20 s after the first"));
}

fn planned(stick: Value) -> Value {
    insert(examples::release_point_local(), "stick", stick)
}

#[tokio::test]
async fn a_sticks_release_point_puts_the_aimed_impact_on_the_target() {
    let target = (1000.0, 500.0);
    for (aim, pick) in [("center", None), ("first", Some(0)), ("last", Some(3))] {
        let reply = ok("/v1/release-point", &planned(json!({"count": 4, "interval_s": 1.5, "aim": aim}))).await;
        let stick = &reply["stick"];
        let bundles = stick["bundles"].as_array().unwrap();
        assert_eq!(bundles.len(), 4);
        // The release point is the green light: the first bundle's release.
        assert_eq!(bundles[0]["release"], reply["release_point"]);
        assert_eq!(bundles[0]["impact"], reply["predicted_impact"]);
        let impact = |k: usize| (num(&bundles[k], "/impact/east_m"), num(&bundles[k], "/impact/north_m"));
        let aimed = match pick {
            Some(k) => impact(k),
            None => ((impact(0).0 + impact(3).0) / 2.0, (impact(0).1 + impact(3).1) / 2.0),
        };
        let miss = (aimed.0 - target.0).hypot(aimed.1 - target.1);
        assert!(miss < 1e-3, "{aim}: {miss}");
        assert_eq!(stick["aimed"]["aim"], aim);
        assert!((num(&stick["aimed"], "/miss_distance_m") - miss).abs() < 1e-9);
        assert_eq!(num(&reply, "/miss_distance_m"), num(&stick["aimed"], "/miss_distance_m"));
        // The exits lie a ground speed times the interval apart along the track, and so do the
        // impacts (the wind and the air are the same at every point of one height).
        let speed = num(&reply, "/ground_speed_mps");
        let release = |k: usize| (num(&bundles[k], "/release/east_m"), num(&bundles[k], "/release/north_m"));
        for k in 1..4 {
            let step = (release(k).0 - release(k - 1).0).hypot(release(k).1 - release(k - 1).1);
            assert!((step - speed * 1.5).abs() < 1e-6, "{aim} bundle {k}: {step}");
            let landed = (impact(k).0 - impact(k - 1).0).hypot(impact(k).1 - impact(k - 1).1);
            assert!((landed - speed * 1.5).abs() < 1e-3, "{aim} bundle {k}: {landed}");
        }
        assert!((num(stick, "/pattern_direction_deg") - num(&reply, "/track_deg")).abs() < 1e-6);
    }
}

#[tokio::test]
async fn a_release_point_says_how_likely_its_stick_lands_in_the_zone() {
    let zone = json!({"points": [
        {"east_m": 900, "north_m": 400}, {"east_m": 1100, "north_m": 400},
        {"east_m": 1100, "north_m": 600}, {"east_m": 900, "north_m": 600}
    ]});
    let uncertainty = json!({"wind_mps": 1.0, "release_timing_s": 0.3, "mass_relative": 0.02});
    // Without an uncertainty: where the nominal impacts are, no probabilities.
    let exact = insert(planned(json!({"count": 3, "interval_s": 1})), "drop_zone", zone.clone());
    let reply = ok("/v1/release-point", &exact).await;
    assert_eq!(reply["drop_zone"]["nominal_inside"], true);
    assert!(reply["drop_zone"].get("probability_all_inside").is_none());
    assert!(reply["drop_zone"]["edge_distances"]["ahead_m"].is_f64());
    // With one: each bundle's and all three's, from the linearized joint distribution.
    let uncertain = insert(exact, "uncertainty", uncertainty.clone());
    let reply = ok("/v1/release-point", &uncertain).await;
    let z = &reply["drop_zone"];
    assert_eq!(z["draws"], 100_000);
    let each: Vec<f64> = z["probability_inside"].as_array().unwrap().iter().map(|p| num(p, "/probability")).collect();
    let all = num(z, "/probability_all_inside/probability");
    assert_eq!(each.len(), 3);
    assert!(all > 0.5 && each.iter().all(|&p| all <= p), "{all} {each:?}");
    // The single cargo's release point with a zone: its dispersion is the one it had without.
    let single = insert(insert(examples::release_point_local(), "uncertainty", uncertainty), "drop_zone", zone);
    let with_zone = ok("/v1/release-point", &single).await;
    let mut without = single.clone();
    without.as_object_mut().unwrap().remove("drop_zone");
    assert_eq!(with_zone["dispersion"], ok("/v1/release-point", &without).await["dispersion"]);
    assert_eq!(with_zone["drop_zone"]["probability_inside"].as_array().unwrap().len(), 1);
}

#[tokio::test]
async fn what_a_stick_does_not_take_yet_is_refused_by_name() {
    let stick = json!({"count": 2, "interval_s": 1});
    let optimized =
        insert(insert(planned(stick.clone()), "optimize", json!("dispersion")), "uncertainty", json!({"wind_mps": 1}));
    assert_eq!(post("/v1/release-point", &optimized).await.pointers(), ["/optimize"]);
    let windowed = insert(planned(stick.clone()), "target_radius_m", json!(20));
    assert_eq!(post("/v1/release-point", &windowed).await.pointers(), ["/target_radius_m"]);
    let aimed = insert(examples::dispersion_local(), "stick", json!({"count": 2, "interval_s": 1, "aim": "last"}));
    assert_eq!(post("/v1/dispersion", &aimed).await.pointers(), ["/stick/aim"]);
}
