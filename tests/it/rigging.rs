//! Parachutes as crews rig them, through the real router: Knacke's opening load with Pflanz's
//! factor, the canopy catalogue and a stage that names an entry, rated descent, clusters and an
//! indicated airspeed.

use crate::support::router::*;
use axum::body::Body;
use axum::http::{Request, StatusCode};
use serde_json::{Value, json};

const G: f64 = 9.80665;

/// A load of `mass_kg` under `stage` (opened at release) from 1,000 m through the ISA, calm.
fn under(mass_kg: f64, stage: Value) -> Value {
    json!({
        "release": {"position": {"up_m": 1000}, "velocity": {"east_mps": 0}},
        "cargo": {"mass_kg": mass_kg, "drag_coefficient": 1.0, "reference_area_m2": 0.3, "parachutes": [stage]},
        "atmosphere": {"model": "isa"}
    })
}

async fn pointers(body: &Value) -> Vec<String> {
    let reply = post("/v1/impact", body).await;
    assert_eq!(reply.status.as_u16(), 422, "{}", reply.text);
    reply.pointers()
}

#[tokio::test]
async fn the_bundles_opening_estimate_is_knackes_cx_x1_q_d_near_6_kn() {
    let answer = ok("/v1/impact", &bundle()).await;
    let stage = &answer["stages"][0];
    let (a, x1) = (num(stage, "/ballistic_parameter"), num(stage, "/force_reduction_factor"));
    // j = 2 and A below 2/3: the maximum is inside the filling, X1 = (4/9) (3A/2)^(2/3).
    assert!(a < 2.0 / 3.0, "{a}");
    assert!((x1 - 4.0 / 9.0 * (1.5 * a).powf(2.0 / 3.0)).abs() < 1e-12, "{x1}");
    assert!((0.09..0.11).contains(&x1), "X1 about 0.1: {x1}");
    let (peak, simulated) = (num(stage, "/peak_drag_force_n"), num(stage, "/simulated_force_reduction_factor"));
    let full_load = peak / simulated;
    let estimate = num(stage, "/opening_force_estimate_n");
    assert!((estimate - 1.5 * x1 * full_load).abs() < 1e-9 * estimate);
    assert!((5_500.0..7_000.0).contains(&estimate), "near 6 kN: {estimate}");
    // The simulation, with gravity and the load's own drag, is close to Pflanz's factor.
    assert!((simulated - x1).abs() < 0.1 * x1, "{simulated} vs {x1}");
    // The drag area used: 2 m g0 / (1.225 v^2).
    assert!((num(stage, "/drag_area_m2") - 2.0 * 100.0 * G / (1.225 * 49.0)).abs() < 1e-9);
}

#[tokio::test]
async fn an_instant_filling_has_no_finite_ballistic_parameter_and_x1_one() {
    let body = with(bundle(), "/cargo/parachutes/0/inflation_time_s", json!(0));
    let stage = &ok("/v1/impact", &body).await["stages"][0];
    assert!(stage.get("ballistic_parameter").is_none(), "{stage}");
    assert_eq!(stage["force_reduction_factor"], 1.0);
    assert!((num(stage, "/simulated_force_reduction_factor") - 1.0).abs() < 1e-9);
}

#[tokio::test]
async fn the_catalogue_lists_each_canopy_with_the_source_of_every_figure() {
    let reply = send(Request::get("/v1/parachutes").body(Body::empty()).expect("request")).await;
    assert_eq!(reply.status, StatusCode::OK);
    let catalogue = reply.json();
    let canopies = catalogue["canopies"].as_array().expect("canopies");
    let ids: Vec<&str> = canopies.iter().filter_map(|c| c["id"].as_str()).collect();
    for id in ["T-10", "T-11", "MC-6", "G-12", "G-14", "26-ft-HV"] {
        assert!(ids.contains(&id), "{id} in {ids:?}");
    }
    assert!(!ids.contains(&"G-11"), "nothing sourced for the G-11");
    for canopy in canopies {
        let sources = canopy["sources"].as_object().expect("sources");
        let figures = canopy
            .as_object()
            .expect("entry")
            .keys()
            .filter(|key| !["id", "name", "sources", "notes"].contains(&key.as_str()));
        let figures: Vec<&String> = figures.collect();
        assert_eq!(figures, sources.keys().collect::<Vec<_>>(), "{}", canopy["id"]);
        assert!(sources.values().all(|s| s["source"].as_str().is_some_and(|s| !s.is_empty())));
    }
}

#[tokio::test]
async fn a_t11_at_its_rated_weight_descends_at_its_published_rate() {
    // 19 ft/s for a 385 lb jumper ("around 19": half a foot per second either way); no density
    // is published, so the rating is taken at sea level, where the ISA's ground is.
    let answer =
        ok("/v1/impact", &under(385.0 * 0.453_592_37, json!({"name": "T-11", "canopy": "T-11", "deploy_after_s": 0})))
            .await;
    let rate = -num(&answer, "/impact_velocity/up_mps");
    assert!((rate - 19.0 * 0.3048).abs() < 0.5 * 0.3048, "{rate} m/s");
    assert!((rate - 5.7912).abs() < 1e-3, "{rate}");
    let stage = &answer["stages"][0];
    assert_eq!(stage["canopy"]["id"], "T-11");
    assert_eq!(stage["canopy"]["sources"]["rate_of_descent_mps"]["as_published"], "19 ft/s");
    assert_eq!(stage["canopy"]["sources"]["rated_mass_kg"]["as_published"], "385 lb");
    let notes = answer["notes"].to_string();
    assert!(notes.contains("1.225") && notes.contains("T-11"), "{notes}");
}

#[tokio::test]
async fn a_canopy_without_a_drag_form_needs_the_stages_own() {
    let g12 = json!({"name": "main", "canopy": "G-12", "deploy_after_s": 0});
    assert_eq!(pointers(&under(1000.0, g12.clone())).await, ["/cargo/parachutes/0/canopy"]);
    // A drag coefficient on the catalogue's 64 ft.
    let mut with_cd = g12;
    with_cd["drag_coefficient"] = json!(0.8);
    let stage = &ok("/v1/impact", &under(1000.0, with_cd)).await["stages"][0];
    let d0 = 64.0 * 0.3048;
    assert!((num(stage, "/drag_area_m2") - 0.8 * std::f64::consts::PI * d0 * d0 / 4.0).abs() < 1e-9);
    assert_eq!(stage["canopy"]["sources"]["nominal_diameter_m"]["as_published"], "64 ft");
    // The T-10's rate has no published weight: the stage says what its figure is for.
    let t10 = json!({"name": "main", "canopy": "T-10", "deploy_after_s": 0});
    assert_eq!(pointers(&under(120.0, t10.clone())).await, ["/cargo/parachutes/0/canopy"]);
    let mut rated = t10;
    rated["rated_mass_kg"] = json!(140);
    let stage = &ok("/v1/impact", &under(120.0, rated)).await["stages"][0];
    assert!((num(stage, "/drag_area_m2") - 2.0 * 140.0 * G / (1.225 * 6.7056 * 6.7056)).abs() < 1e-9);
    assert_eq!(stage["canopy"]["sources"].as_object().map(|s| s.len()), Some(1), "only the rate was taken");
    // Unknown, and case matters.
    let unknown = json!({"name": "main", "canopy": "g-12", "drag_area_m2": 50, "deploy_after_s": 0});
    assert_eq!(pointers(&under(100.0, unknown)).await, ["/cargo/parachutes/0/canopy"]);
}

#[tokio::test]
async fn a_stage_overrides_its_canopys_figures_and_a_heavy_load_gets_a_note() {
    let own = json!({"name": "main", "canopy": "T-11", "rate_of_descent_mps": 6, "deploy_after_s": 0});
    let answer = ok("/v1/impact", &under(250.0, own)).await;
    let stage = &answer["stages"][0];
    assert_eq!(stage["canopy"]["id"], "T-11");
    assert_eq!(stage["canopy"]["sources"], json!({}), "no figure was taken from the entry");
    assert!((num(stage, "/drag_area_m2") - 2.0 * 250.0 * G / (1.225 * 36.0)).abs() < 1e-9);
    let notes = answer["notes"].to_string();
    assert!(notes.contains("published limit") && notes.contains("400 lb"), "{notes}");
    // Two of them share the load: no note.
    let pair = json!({"name": "main", "canopy": "T-11", "rate_of_descent_mps": 6, "count": 2, "deploy_after_s": 0});
    let answer = ok("/v1/impact", &under(250.0, pair)).await;
    assert!(!answer["notes"].to_string().contains("published limit"), "{}", answer["notes"]);
}

#[tokio::test]
async fn a_rated_descent_scales_with_its_weight_and_air() {
    let stage = |extra: Value| {
        let mut stage = json!({"name": "main", "rate_of_descent_mps": 6, "deploy_after_s": 0});
        stage.as_object_mut().expect("object").extend(extra.as_object().expect("object").clone());
        under(200.0, stage)
    };
    let area = |answer: &Value| num(&answer["stages"][0], "/drag_area_m2");
    let plain = ok("/v1/impact", &stage(json!({}))).await;
    let at_sea_level = ok("/v1/impact", &stage(json!({"rated_altitude_msl_m": 0}))).await;
    assert!((area(&at_sea_level) / area(&plain) - 1.0).abs() < 1e-4);
    let rated = ok("/v1/impact", &stage(json!({"rated_mass_kg": 100, "rated_density_kg_m3": 1.0}))).await;
    assert!((area(&rated) - 2.0 * 100.0 * G / (1.0 * 36.0)).abs() < 1e-9);
    // At 3,000 m of the ISA (0.9093 kg/m^3).
    let high = ok("/v1/impact", &stage(json!({"rated_altitude_msl_m": 3000}))).await;
    assert!((area(&high) / area(&plain) - 1.225 / 0.9093).abs() < 1e-3);
    let cases = [
        (stage(json!({"rated_density_kg_m3": 1.0, "rated_altitude_msl_m": 0})), "/cargo/parachutes/0"),
        (stage(json!({"rated_altitude_msl_m": 12_000})), "/cargo/parachutes/0/rated_altitude_msl_m"),
        (stage(json!({"rated_density_kg_m3": 0})), "/cargo/parachutes/0/rated_density_kg_m3"),
        (stage(json!({"rated_mass_kg": 0})), "/cargo/parachutes/0/rated_mass_kg"),
        (
            under(200.0, json!({"name": "main", "drag_area_m2": 40, "rated_mass_kg": 100, "deploy_after_s": 0})),
            "/cargo/parachutes/0/rated_mass_kg",
        ),
    ];
    for (body, pointer) in cases {
        assert_eq!(pointers(&body).await, [pointer], "{body}");
    }
}

#[tokio::test]
async fn a_cluster_of_two_at_efficiency_one_is_one_canopy_of_twice_the_drag_area() {
    let single = json!({"name": "main", "drag_area_m2": 60, "deploy_after_s": 1, "inflation_time_s": 2});
    let cluster = json!({"name": "main", "drag_area_m2": 30, "count": 2, "deploy_after_s": 1, "inflation_time_s": 2});
    let (one, two) = (ok("/v1/impact", &under(500.0, single)).await, ok("/v1/impact", &under(500.0, cluster)).await);
    assert_eq!(one["impact"], two["impact"]);
    assert_eq!(one["stages"][0]["peak_drag_force_n"], two["stages"][0]["peak_drag_force_n"]);
    let lossy = json!({"name": "main", "drag_area_m2": 30, "count": 3, "cluster_efficiency": 0.9, "deploy_after_s": 1});
    let stage = &ok("/v1/impact", &under(500.0, lossy)).await["stages"][0];
    assert!((num(stage, "/drag_area_m2") - 81.0).abs() < 1e-9);
    let stage = |extra: Value| {
        let mut stage = json!({"name": "main", "drag_area_m2": 30, "deploy_after_s": 1});
        stage.as_object_mut().expect("object").extend(extra.as_object().expect("object").clone());
        under(500.0, stage)
    };
    for (extra, pointer) in [
        (json!({"count": 9}), "/cargo/parachutes/0/count"),
        (json!({"count": 0}), "/cargo/parachutes/0/count"),
        (json!({"cluster_efficiency": 1.5}), "/cargo/parachutes/0/cluster_efficiency"),
        (json!({"cluster_efficiency": 0}), "/cargo/parachutes/0/cluster_efficiency"),
    ] {
        assert_eq!(pointers(&stage(extra.clone())).await, [pointer], "{extra}");
    }
    assert_eq!(post("/v1/impact", &stage(json!({"count": 2.5}))).await.status.as_u16(), 422);
}

/// The reference drop released on a heading at `velocity`, from `up_m` over the ground.
fn heading(velocity: Value, atmosphere: Value, up_m: f64) -> Value {
    let body = with(reference(), "/release/velocity", velocity);
    let body = with(body, "/release/position", json!({"up_m": up_m}));
    let mut body = body;
    body["atmosphere"] = atmosphere;
    body
}

#[tokio::test]
async fn an_indicated_airspeed_is_the_true_one_at_sea_level_and_faster_up_high() {
    let sea = json!({"density_kg_m3": 1.225});
    let indicated =
        ok("/v1/impact", &heading(json!({"indicated_airspeed_mps": 40, "heading_deg": 90}), sea.clone(), 200.0)).await;
    let true_airspeed = ok("/v1/impact", &heading(json!({"airspeed_mps": 40, "heading_deg": 90}), sea, 200.0)).await;
    assert_eq!(indicated["impact"], true_airspeed["impact"]);
    assert!((num(&indicated, "/release_true_airspeed_mps") - 40.0).abs() < 1e-9);
    // 3,000 m above a sea-level ground of the ISA: EAS sqrt(1.225 / rho).
    let isa = json!({"model": "isa"});
    let high =
        ok("/v1/impact", &heading(json!({"indicated_airspeed_mps": 40, "heading_deg": 90}), isa.clone(), 3000.0)).await;
    let rho = num(&high, "/air/release/density_kg_m3");
    assert!((num(&high, "/release_true_airspeed_mps") - 40.0 * (1.225 / rho).sqrt()).abs() < 1e-9);
    let cases = [
        (json!({"airspeed_mps": 40, "indicated_airspeed_mps": 40, "heading_deg": 90}), "/release/velocity"),
        (json!({"indicated_airspeed_mps": 95, "heading_deg": 90}), "/release/velocity/indicated_airspeed_mps"),
        (json!({"indicated_airspeed_mps": -1, "heading_deg": 90}), "/release/velocity/indicated_airspeed_mps"),
        (json!({"heading_deg": 90}), "/release/velocity"),
    ];
    for (velocity, pointer) in cases {
        assert_eq!(pointers(&heading(velocity.clone(), isa.clone(), 3000.0)).await, [pointer], "{velocity}");
    }
}

#[tokio::test]
async fn a_release_point_flown_at_an_indicated_airspeed_plans_with_its_true_one() {
    let plan = |velocity: Value, atmosphere: Value| {
        json!({
            "target": {"east_m": 1000, "north_m": 500},
            "aircraft": {"up_m": 2000, "velocity": velocity},
            "cargo": {"mass_kg": 10, "drag_coefficient": 1.05, "reference_area_m2": 0.09},
            "wind": {"speed_mps": 6, "from_deg": 300},
            "atmosphere": atmosphere
        })
    };
    let sea = json!({"density_kg_m3": 1.225});
    let indicated = ok("/v1/release-point", &plan(json!({"indicated_airspeed_mps": 30}), sea.clone())).await;
    let true_airspeed = ok("/v1/release-point", &plan(json!({"airspeed_mps": 30}), sea)).await;
    assert_eq!(indicated["release_point"], true_airspeed["release_point"]);
    assert!((num(&indicated, "/airspeed_mps") - 30.0).abs() < 1e-12);
    // 2,000 m up in the ISA: the answer's airspeed is the true one, EAS sqrt(1.225 / rho).
    let isa = json!({"model": "isa"});
    let high = ok("/v1/release-point", &plan(json!({"indicated_airspeed_mps": 30}), isa.clone())).await;
    let rho = num(&high, "/air/release/density_kg_m3");
    assert!((num(&high, "/airspeed_mps") - 30.0 * (1.225 / rho).sqrt()).abs() < 1e-9);
    let same = ok("/v1/release-point", &plan(json!({"airspeed_mps": num(&high, "/airspeed_mps")}), isa.clone())).await;
    assert_eq!(high["release_point"], same["release_point"]);
    for (velocity, pointer) in [
        (json!({"airspeed_mps": 30, "indicated_airspeed_mps": 30}), "/aircraft/velocity"),
        (json!({"indicated_airspeed_mps": 99}), "/aircraft/velocity/indicated_airspeed_mps"),
        (json!({"indicated_airspeed_mps": -1}), "/aircraft/velocity/indicated_airspeed_mps"),
        (json!({"heading_deg": 90}), "/aircraft/velocity"),
    ] {
        let reply = post("/v1/release-point", &plan(velocity.clone(), isa.clone())).await;
        assert_eq!(reply.status.as_u16(), 422, "{velocity}: {}", reply.text);
        assert_eq!(reply.pointers(), [pointer], "{velocity}");
    }
}
