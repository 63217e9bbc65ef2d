//! Parachute stages on every endpoint, through the real router: the answer's stages, the
//! failure cases, the release plan's CARP figures, trajectories, dispersion, and bad input.

use crate::support::router::*;
use axum::body::Body;
use axum::http::{Request, header};
use serde_json::{Value, json};

#[tokio::test]
async fn an_impact_reports_each_stage_its_opening_load_and_its_failure_case() {
    let answer = ok("/v1/impact", &bundle()).await;
    let stage = &answer["stages"][0];
    assert_eq!(stage["name"], "cargo canopy");
    assert_eq!(stage["deployed"], true);
    assert_eq!(stage["deploy_time_s"], 1.0);
    assert_eq!(stage["inflation_start_time_s"], 1.5);
    assert_eq!(stage["full_open_time_s"], 3.0);
    let lost = num(stage, "/height_lost_m");
    assert!((lost - (150.0 - num(stage, "/full_open_position/up_m"))).abs() < 1e-9);
    // Knacke's estimate is Cx (1.5) X1 q D; the simulated peak of a monotone growth stays below
    // q D, here far below: the 100 kg load slows while its canopy fills (a finite-mass opening).
    let (peak, estimate) = (num(stage, "/peak_drag_force_n"), num(stage, "/opening_force_estimate_n"));
    let x1 = num(stage, "/force_reduction_factor");
    assert!(peak < estimate / (1.5 * x1) && peak > 2.0 * 100.0 * 9.80665, "{peak} vs {estimate}");
    assert!((num(stage, "/peak_deceleration_g") - peak / (100.0 * 9.80665)).abs() < 1e-9);
    // Under the canopy the bundle lands at about its rate; without it, far faster and later east.
    assert!((num(&answer, "/impact_velocity/up_mps") + 7.0).abs() < 0.2);
    let failed = &stage["if_fails"];
    assert!(num(failed, "/impact_velocity/speed_mps") > 30.0);
    assert!(num(failed, "/time_of_fall_s") < num(&answer, "/time_of_fall_s"));
    let free = ok(
        "/v1/impact",
        &with(bundle(), "/cargo", json!({"mass_kg": 100, "drag_coefficient": 1.0, "reference_area_m2": 0.5})),
    )
    .await;
    assert_eq!(failed["impact"], free["impact"], "the failure case is the free fall");
    assert_eq!(answer["notes"], json!([]));
}

#[tokio::test]
async fn a_trigger_after_the_impact_is_reported_undeployed_with_a_note() {
    let body = with(bundle(), "/cargo/parachutes/0/deploy_after_s", json!(60));
    let answer = ok("/v1/impact", &body).await;
    assert_eq!(answer["stages"][0]["deployed"], false);
    assert!(answer["stages"][0].get("deploy_time_s").is_none());
    let notes = answer["notes"].as_array().unwrap();
    assert!(notes.iter().any(|n| n.as_str().unwrap().contains("did not deploy")), "{notes:?}");
}

#[tokio::test]
async fn bad_stages_are_refused_naming_their_fields() {
    let stage = |fields: Value| with(bundle(), "/cargo/parachutes/0", fields);
    let cases = [
        (stage(json!({"name": "x", "deploy_after_s": 1})), "/cargo/parachutes/0"),
        (
            stage(json!({"name": "x", "drag_area_m2": 5, "rate_of_descent_mps": 7, "deploy_after_s": 1})),
            "/cargo/parachutes/0",
        ),
        (stage(json!({"name": "x", "drag_area_m2": 5})), "/cargo/parachutes/0"),
        (
            stage(json!({"name": "x", "drag_area_m2": 5, "deploy_after_s": 1, "deploy_at_up_m": 50})),
            "/cargo/parachutes/0",
        ),
        (stage(json!({"name": "x", "drag_area_m2": 0, "deploy_after_s": 1})), "/cargo/parachutes/0/drag_area_m2"),
        (
            stage(json!({"name": "x", "drag_coefficient": 0.8, "deploy_after_s": 1})),
            "/cargo/parachutes/0/drag_coefficient",
        ),
        (
            stage(json!({"name": "x", "drag_coefficient": 0.8, "nominal_diameter_m": -2, "deploy_after_s": 1})),
            "/cargo/parachutes/0/nominal_diameter_m",
        ),
        (stage(json!({"name": "x", "drag_area_m2": 5, "deploy_after_s": -1})), "/cargo/parachutes/0/deploy_after_s"),
        (stage(json!({"name": "x", "drag_area_m2": 5, "deploy_at_up_m": 150})), "/cargo/parachutes/0/deploy_at_up_m"),
        (stage(json!({"name": "x", "drag_area_m2": 5, "deploy_at_up_m": 0})), "/cargo/parachutes/0/deploy_at_up_m"),
        (
            stage(json!({"name": "x", "drag_area_m2": 5, "deploy_after_s": 1, "fill_constant": 6})),
            "/cargo/parachutes/0/fill_constant",
        ),
        (
            stage(
                json!({"name": "x", "drag_area_m2": 5, "deploy_after_s": 1, "fill_constant": 0, "nominal_diameter_m": 5}),
            ),
            "/cargo/parachutes/0/fill_constant",
        ),
        (
            stage(
                json!({"name": "x", "drag_area_m2": 5, "deploy_after_s": 1, "inflation_time_s": 1, "fill_constant": 6,
                         "nominal_diameter_m": 5}),
            ),
            "/cargo/parachutes/0",
        ),
        (
            stage(json!({"name": "x", "drag_area_m2": 5, "deploy_after_s": 1, "inflation_time_s": -1})),
            "/cargo/parachutes/0/inflation_time_s",
        ),
        (
            stage(json!({"name": "x", "drag_area_m2": 5, "deploy_after_s": 1, "inflation_exponent": 0})),
            "/cargo/parachutes/0/inflation_exponent",
        ),
        (
            stage(json!({"name": "x", "drag_area_m2": 5, "deploy_after_s": 1, "line_stretch_s": -0.1})),
            "/cargo/parachutes/0/line_stretch_s",
        ),
        (stage(json!({"name": "", "drag_area_m2": 5, "deploy_after_s": 1})), "/cargo/parachutes/0/name"),
        (with(bundle(), "/cargo/parachutes", json!([])), "/cargo/parachutes"),
        (
            {
                let mut vacuum = bundle();
                vacuum["model"] = json!("vacuum");
                vacuum
            },
            "/model",
        ),
    ];
    for (body, pointer) in cases {
        let reply = post("/v1/impact", &body).await;
        assert_eq!(reply.pointers(), [pointer], "{}", reply.text);
    }
    let five = json!({"name": "x", "drag_area_m2": 5, "deploy_after_s": 1});
    let reply = post("/v1/impact", &with(bundle(), "/cargo/parachutes", json!([five, five, five, five, five]))).await;
    assert_eq!(reply.pointers(), ["/cargo/parachutes"]);
    // An unknown field of a stage is a typo, not a default.
    let reply =
        post("/v1/impact", &stage(json!({"name": "x", "drag_area_m2": 5, "deploy_after_s": 1, "deploy_at_m": 3})))
            .await;
    assert_eq!(reply.status.as_u16(), 422);
}

#[tokio::test]
async fn a_release_point_plans_the_parachuted_drop_with_its_carp_figures() {
    let body = json!({
        "target": {"east_m": 0, "north_m": 0},
        "aircraft": {"up_m": 150, "velocity": {"airspeed_mps": 60}},
        "cargo": bundle()["cargo"],
        "wind": {"speed_mps": 5, "from_deg": 270}
    });
    let plan = ok("/v1/release-point", &body).await;
    assert!(num(&plan, "/miss_distance_m") < 1e-6);
    let stage = &plan["stages"][0];
    let open_up = num(stage, "/full_open_position/up_m");
    assert!((num(&plan, "/height_lost_m") - (150.0 - open_up)).abs() < 1e-9);
    let under = num(&plan, "/time_of_fall_s") - num(stage, "/full_open_time_s");
    assert!((num(&plan, "/time_under_canopy_s") - under).abs() < 1e-9);
    // Into a wind from 270 the aircraft flies west; most of its throw happens before the canopy opens.
    assert!(
        num(&plan, "/forward_travel_m") > 60.0
            && num(&plan, "/forward_travel_m") < num(&plan, "/forward_throw_m") + 1.0
    );
}

#[tokio::test]
async fn trajectories_sample_every_event_and_mark_their_stage() {
    let mut body = bundle();
    body["cargo"]["parachutes"][0]["name"] = json!("canopy, \"big\"");
    body["sampling"] = json!({"points": 4});
    let path = ok("/v1/trajectory", &body).await;
    let samples = path["samples"].as_array().unwrap();
    let times: Vec<f64> = samples.iter().map(|s| s["t_s"].as_f64().unwrap()).collect();
    for event in [1.0, 1.5, 3.0] {
        assert!(times.contains(&event), "{event} not in {times:?}");
    }
    assert!(samples[0].get("stage").is_none());
    assert_eq!(samples.last().unwrap()["stage"], "canopy, \"big\"");
    let csv = send(
        Request::post("/v1/trajectory?format=csv")
            .header(header::CONTENT_TYPE, "application/json")
            .body(Body::from(body.to_string()))
            .unwrap(),
    )
    .await;
    let lines: Vec<&str> = csv.text.lines().collect();
    assert!(lines[0].ends_with(",speed_mps,stage"), "{}", lines[0]);
    assert!(lines[1].ends_with(','), "free fall has an empty stage: {}", lines[1]);
    assert!(lines.last().unwrap().ends_with(",\"canopy, \"\"big\"\"\""), "{}", lines.last().unwrap());
    let mut geodetic = body.clone();
    geodetic["origin"] = json!({"lat_deg": 47.0, "lon_deg": 8.0});
    let geojson = send(
        Request::post("/v1/trajectory?format=geojson")
            .header(header::CONTENT_TYPE, "application/json")
            .body(Body::from(geodetic.to_string()))
            .unwrap(),
    )
    .await
    .json();
    let kinds: Vec<&str> =
        geojson["features"].as_array().unwrap().iter().map(|f| f["properties"]["kind"].as_str().unwrap()).collect();
    assert_eq!(kinds, ["trajectory", "release", "impact", "deploy", "full_open"]);
}

#[tokio::test]
async fn time_to_target_gives_the_staged_time_and_the_last_stages_figures() {
    let answer = ok("/v1/time-to-target", &bundle()).await;
    let impact = ok("/v1/impact", &bundle()).await;
    assert_eq!(answer["time_of_fall_s"], impact["time_of_fall_s"]);
    // The canopy's terminal speed at the release density (1.2075 kg/m^3 at 150 m in the ISA).
    let terminal = num(&answer, "/terminal_speed_mps");
    assert!((terminal - 7.0 * (1.225f64 / 1.2075).sqrt()).abs() < 0.01, "{terminal}");
    let vacuum = &answer["models"][2];
    assert!(vacuum["unavailable"].as_str().unwrap().contains("no parachute"));
    assert!(answer["notes"].as_array().unwrap().iter().any(|n| n.as_str().unwrap().contains("last stage")));
}

#[tokio::test]
async fn stage_uncertainties_enter_the_error_budget_and_the_monte_carlo_run() {
    let mut body = bundle();
    body["uncertainty"] = json!({"wind_mps": 1, "deployment_delay_s": 0.3, "drag_area_relative": 0.1});
    let linear = ok("/v1/dispersion", &body).await;
    let budget = linear["dispersion"]["error_budget"].as_array().unwrap();
    let delay = budget.iter().find(|c| c["input"] == "deployment_delay").unwrap();
    assert_eq!(delay["stage"], "cargo canopy");
    assert!(delay["fraction"].as_f64().unwrap() > 0.0);
    assert!(budget.iter().any(|c| c["input"] == "drag_area" && c["stage"] == "cargo canopy"));
    body["method"] = json!("monte_carlo");
    body["samples"] = json!(400);
    let sampled = ok("/v1/dispersion", &body).await;
    let (l, s) = (num(&linear, "/dispersion/sigma_east_m"), num(&sampled, "/dispersion/sigma_east_m"));
    assert!((s - l).abs() / l < 0.25, "{s} vs {l}");
    assert_eq!(sampled["nominal"]["stages"][0]["deploy_time_s"], 1.0);
}

#[tokio::test]
async fn a_drogue_then_main_by_altimeter_opens_in_order_under_any_model() {
    let body = json!({
        "release": {"position": {"up_m": 2000}, "velocity": {"east_mps": 40}},
        "cargo": {"mass_kg": 500, "ballistic_coefficient_kg_m2": 800, "parachutes": [
            {"name": "drogue", "drag_coefficient": 0.5, "nominal_diameter_m": 2, "deploy_after_s": 0.5,
             "fill_constant": 6, "inflation_exponent": 1},
            {"name": "main", "rate_of_descent_mps": 8, "deploy_at_up_m": 400, "line_stretch_s": 0.8,
             "inflation_time_s": 3, "inflation_exponent": 6}
        ]},
        "wind": {"layers": [{"up_m": 0, "speed_mps": 4, "from_deg": 200}, {"up_m": 2000, "speed_mps": 12, "from_deg": 250}]}
    });
    let numerical = ok("/v1/impact", &body).await;
    let mut analytic = body.clone();
    analytic["model"] = json!("analytic");
    let analytic = ok("/v1/impact", &analytic).await;
    for answer in [&numerical, &analytic] {
        let stages = answer["stages"].as_array().unwrap();
        assert_eq!(stages.len(), 2);
        assert!((num(&stages[1], "/deploy_position/up_m") - 400.0).abs() < 1e-6, "{}", stages[1]);
        assert!(num(&stages[0], "/full_open_time_s") <= num(&stages[1], "/deploy_time_s"));
    }
    // Knacke's filling time of the drogue: n D0 / V.
    let drogue = &numerical["stages"][0];
    let filling = num(drogue, "/full_open_time_s") - num(drogue, "/inflation_start_time_s");
    assert!((filling - 6.0 * 2.0 / num(drogue, "/deploy_speed_mps")).abs() < 1e-9, "{filling}");
    // The drogue's failure case: the main alone, still at 400 m.
    let failed = &numerical["stages"][0]["if_fails"];
    assert!(num(failed, "/time_of_fall_s") < num(&numerical, "/time_of_fall_s"));
}

#[tokio::test]
async fn a_batch_item_with_parachutes_answers_as_its_endpoint() {
    let batch = ok("/v1/batch", &json!({"items": [{"kind": "impact", "request": bundle()}]})).await;
    assert_eq!(batch["results"][0]["result"], ok("/v1/impact", &bundle()).await);
}
