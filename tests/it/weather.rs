//! Weather in the forms crews have it, through the real router: soundings, surface observations,
//! the ballistic wind and the air used, forecast ensembles, and `POST /v1/soundings`.

use crate::support::Reply;
use crate::support::router::*;
use crate::support::{Config, app, examples};
use axum::body::Body;
use axum::http::{Request, header};
use http_body_util::BodyExt;
use serde_json::{Value, json};
use tower::ServiceExt;

fn close(what: &str, a: f64, b: f64, tolerance: f64) {
    assert!((a - b).abs() <= tolerance, "{what}: {a} against {b} (tolerance {tolerance})");
}

/// POSTs `text` as `content_type` to `/v1/soundings`.
async fn table(text: &str, content_type: &str) -> Reply {
    send(
        Request::post("/v1/soundings")
            .header(header::CONTENT_TYPE, content_type)
            .body(Body::from(text.to_owned()))
            .expect("request"),
    )
    .await
}

#[tokio::test]
async fn qnh_1013_25_with_30_c_at_sea_level_is_the_isa_15_k_warmer() {
    let body = |atmosphere: Value| {
        let mut body = examples::scenario_surface();
        body["atmosphere"] = atmosphere;
        body["ground_elevation_m"] = json!(0);
        body
    };
    let surface = ok("/v1/impact", &body(json!({"qnh_hpa": 1013.25, "surface_temperature_c": 30}))).await;
    let isa = ok("/v1/impact", &body(json!({"model": "isa", "temperature_deviation_k": 15}))).await;
    for pointer in ["/time_of_fall_s", "/impact/east_m", "/air/release/density_kg_m3", "/air/release/pressure_hpa"] {
        close(pointer, num(&surface, pointer), num(&isa, pointer), 1e-9 * num(&isa, pointer).abs().max(1.0));
    }
    close("ground temperature", num(&isa, "/air/ground/temperature_c"), 30.0, 1e-9);
    close("ground pressure", num(&isa, "/air/ground/pressure_hpa"), 1013.25, 1e-9);
}

#[tokio::test]
async fn a_qnh_is_reduced_to_the_ground_by_the_standard_atmosphere() {
    // 1016 hPa at 20 m: 1016 (1 - 0.0065 h / 288.15)^(g0 / (R_d 0.0065)), h = 20 m geometric as
    // geopotential height.
    let answer = ok("/v1/impact", &examples::scenario_surface()).await;
    let h = 6_356_766.0 * 20.0 / (6_356_766.0 + 20.0);
    let expected = 1016.0 * (1.0 - 0.0065 * h / 288.15_f64).powf(9.80665 / (287.05 * 0.0065));
    close("surface pressure", num(&answer, "/air/ground/pressure_hpa"), expected, 1e-9);
    close("surface temperature", num(&answer, "/air/ground/temperature_c"), 22.0, 1e-9);
    // 800 m higher, the standard lapse rate (6.5 K per km of geopotential height).
    let cooled = 22.0 - num(&answer, "/air/release/temperature_c");
    close("lapse over 800 m", cooled, 0.0065 * 800.0, 0.01);
}

#[tokio::test]
async fn a_humid_hot_day_is_thinner_air_than_a_dry_one() {
    let air = |dewpoint: Value| async move {
        let mut body = examples::scenario_surface();
        body["atmosphere"] = json!({"surface_pressure_hpa": 1013.25, "surface_temperature_c": 24});
        if !dewpoint.is_null() {
            body["atmosphere"]["surface_dewpoint_c"] = dewpoint;
        }
        num(&ok("/v1/impact", &body).await, "/air/ground/density_kg_m3")
    };
    let (dry, humid) = (air(Value::Null).await, air(json!(18)).await);
    // e = 20.6 hPa at an 18 C dewpoint: T_v is 0.78 % above T, the density as much below.
    let thinner = 1.0 - humid / dry;
    assert!((0.0075..0.0081).contains(&thinner), "{thinner}");
}

#[tokio::test]
async fn the_ballistic_wind_times_the_time_of_fall_is_the_drift() {
    for (uri, body) in [
        ("/v1/impact", examples::scenario_sounding()),
        ("/v1/impact", examples::scenario_geodetic()),
        ("/v1/release-point", examples::release_point_local()),
    ] {
        let answer = ok(uri, &body).await;
        let t = num(&answer, "/time_of_fall_s");
        let wind = &answer["ballistic_wind"];
        let drift = num(&answer, "/drift_m");
        close("drift length", num(wind, "/speed_mps") * t, drift, 1e-9 * drift.max(1.0));
        if let Some(east) = answer.pointer("/drift/east_m") {
            close("drift east", num(wind, "/east_mps") * t, east.as_f64().unwrap(), 1e-9 * drift.max(1.0));
            close("drift north", num(wind, "/north_mps") * t, num(&answer, "/drift/north_m"), 1e-9 * drift.max(1.0));
        }
    }
    // In a constant wind the ballistic wind is that wind.
    let answer = ok("/v1/impact", &examples::scenario_surface()).await;
    close("constant wind", num(&answer, "/ballistic_wind/speed_mps"), 7.0, 1e-9);
    close("its direction", num(&answer, "/ballistic_wind/from_deg"), 90.0, 1e-6);
}

#[tokio::test]
async fn a_sounding_gives_the_air_and_the_wind_and_refuses_both_beside_it() {
    let answer = ok("/v1/impact", &examples::scenario_sounding()).await;
    // At the ground, the lowest level: its measured pressure and temperature.
    close("ground pressure", num(&answer, "/air/ground/pressure_hpa"), 1014.0, 1e-9);
    close("ground temperature", num(&answer, "/air/ground/temperature_c"), 22.0, 1e-9);
    assert!(answer["notes"].as_array().unwrap().is_empty(), "{}", answer["notes"]);
    // The levels' winds blow from the east-north-east: the drift goes west and south.
    assert!(num(&answer, "/drift/east_m") < -100.0 && num(&answer, "/drift/north_m") < 0.0);
    // The same levels' winds as a layered wind over the same air give the same drop.
    let levels = examples::scenario_sounding()["sounding"]["levels"].clone();
    let layers: Vec<Value> = levels
        .as_array()
        .unwrap()
        .iter()
        .map(|l| json!({"up_m": num(l, "/altitude_msl_m") - 20.0, "speed_mps": l["wind_speed_mps"], "from_deg": l["wind_from_deg"]}))
        .collect();
    let mut layered = examples::scenario_sounding();
    layered["wind"] = json!({"layers": layers});
    layered["sounding"]["levels"].as_array_mut().unwrap().iter_mut().for_each(|l| {
        l.as_object_mut().unwrap().remove("wind_speed_mps");
        l.as_object_mut().unwrap().remove("wind_from_deg");
    });
    let both = post("/v1/impact", &layered).await;
    assert_eq!(both.pointers(), ["/wind"]);
    let mut body = examples::scenario_sounding();
    body["atmosphere"] = json!({"model": "isa"});
    body["wind"] = json!({"speed_mps": 3, "from_deg": 10});
    assert_eq!(post("/v1/impact", &body).await.pointers(), ["/wind", "/atmosphere"]);
}

#[tokio::test]
async fn a_fall_leaving_the_sounding_says_so() {
    let body = with(examples::scenario_sounding(), "/release/position/up_m", json!(1500));
    let answer = ok("/v1/impact", &body).await;
    let notes = answer["notes"].as_array().unwrap();
    assert!(
        notes.iter().any(|n| n.as_str().unwrap().contains("leaves the sounding's levels (20 to 1077 m)")),
        "{notes:?}"
    );
    // Above the top level the standard lapse rate: 6.5 K per km (of geopotential height).
    let above = 1520.0 - 1077.183;
    close("temperature above", num(&answer, "/air/release/temperature_c"), 15.0 - 0.0065 * above, 0.01);
}

#[tokio::test]
async fn levels_beyond_the_model_are_refused_only_where_the_fall_passes() {
    let mut body = examples::scenario_sounding();
    body["sounding"]["levels"][3]["wind_speed_mps"] = json!(60);
    let reply = post("/v1/impact", &body).await;
    assert_eq!(reply.pointers(), ["/sounding/levels/3/wind_speed_mps"]);
    // Released below that level, the fall never reaches it.
    body["release"]["position"]["up_m"] = json!(300);
    ok("/v1/impact", &body).await;
    // A level above 11 km is fine above the fall.
    let mut high = examples::scenario_sounding();
    high["sounding"]["levels"]
        .as_array_mut()
        .unwrap()
        .push(json!({"altitude_msl_m": 12500, "pressure_hpa": 180, "temperature_c": -56, "wind_speed_mps": 70, "wind_from_deg": 270}));
    ok("/v1/impact", &high).await;
}

#[tokio::test]
async fn a_bad_sounding_is_a_422_naming_the_level() {
    let cases: [(&str, Value, &str); 5] = [
        ("/sounding/levels/2/altitude_msl_m", json!(100), "/sounding/levels/2"),
        ("/sounding/levels/1/pressure_hpa", json!(1020), "/sounding/levels/1"),
        ("/sounding/levels/1/dewpoint_c", json!(25), "/sounding/levels/1/dewpoint_c"),
        ("/sounding/levels/0/temperature_c", json!(95), "/sounding/levels/0/temperature_c"),
        ("/sounding/levels", json!([]), "/sounding/levels"),
    ];
    for (pointer, value, expected) in cases {
        let reply = post("/v1/impact", &with(examples::scenario_sounding(), pointer, value)).await;
        assert_eq!(reply.pointers(), [expected], "{pointer}: {}", reply.text);
    }
    let mut body = examples::scenario_sounding();
    body["sounding"]["levels"][1]["relative_humidity_percent"] = json!(50);
    assert_eq!(post("/v1/impact", &body).await.pointers(), ["/sounding/levels/1"]);
    let mut body = examples::scenario_sounding();
    body["sounding"]["levels"][1].as_object_mut().unwrap().remove("wind_from_deg");
    assert_eq!(post("/v1/impact", &body).await.pointers(), ["/sounding/levels/1"]);
}

#[tokio::test]
async fn bad_surface_observations_are_422_in_the_users_units() {
    let cases: [(Value, &str, &str); 4] = [
        (json!({"qnh_hpa": 200, "surface_temperature_c": 20}), "/atmosphere/qnh_hpa", "got 200"),
        (json!({"surface_temperature_c": 20}), "/atmosphere", "exactly one of qnh_hpa"),
        (json!({"qnh_hpa": 1013, "surface_temperature_c": 90}), "/atmosphere/surface_temperature_c", "got 90"),
        (
            json!({"qnh_hpa": 1013, "surface_temperature_c": 20, "surface_dewpoint_c": 21}),
            "/atmosphere/surface_dewpoint_c",
            "got 21",
        ),
    ];
    for (atmosphere, pointer, detail) in cases {
        let reply = post("/v1/impact", &with(examples::scenario_surface(), "/atmosphere", atmosphere)).await;
        let problem = reply.problem(422);
        assert_eq!(problem["errors"][0]["pointer"], pointer, "{problem}");
        assert!(problem["errors"][0]["detail"].as_str().unwrap().contains(detail), "{problem}");
    }
}

#[tokio::test]
async fn an_ensemble_of_identical_members_is_that_wind() {
    let member = json!({"layers": [{"up_m": 0, "speed_mps": 4, "from_deg": 110}, {"up_m": 800, "speed_mps": 10, "from_deg": 60}]});
    let single = with(examples::scenario_ensemble(), "/wind", member.clone());
    let ensemble =
        with(examples::scenario_ensemble(), "/wind", json!({"ensemble": [member.clone(), member.clone(), member]}));
    let (a, b) = (ok("/v1/impact", &single).await, ok("/v1/impact", &ensemble).await);
    assert!(impact_gap(&a, &b) < 1e-9);
    close("time", num(&a, "/time_of_fall_s"), num(&b, "/time_of_fall_s"), 1e-12);
    let members = b["ensemble_impacts"].as_array().unwrap();
    assert_eq!(members.len(), 3);
    for member in members {
        assert!(num(member, "/offset_m") < 1e-9, "{member}");
        close("weight", num(member, "/weight"), 1.0 / 3.0, 1e-15);
    }
    assert!(a.get("ensemble_impacts").is_none());
}

#[tokio::test]
async fn an_ensemble_answers_for_its_mean_and_lists_each_member() {
    let answer = ok("/v1/impact", &examples::scenario_ensemble()).await;
    let members = answer["ensemble_impacts"].as_array().unwrap();
    assert_eq!(members.len(), 3);
    let weights: Vec<f64> = members.iter().map(|m| num(m, "/weight")).collect();
    assert_eq!(weights, [0.5, 0.25, 0.25]);
    // The constant member's ballistic wind is its wind.
    close("member 2", num(&members[2], "/ballistic_wind/speed_mps"), 9.0, 1e-9);
    assert!(answer["notes"][0].as_str().unwrap().contains("weighted mean profile of the 3"));
    // The release point is planned for the mean; each member then misses the target by its offset.
    let mut plan = examples::release_point_local();
    plan["wind"] = examples::scenario_ensemble()["wind"].clone();
    let planned = ok("/v1/release-point", &plan).await;
    let members = planned["ensemble_impacts"].as_array().unwrap();
    let target = (num(&planned, "/target/east_m"), num(&planned, "/target/north_m"));
    for member in members {
        let miss = (num(member, "/impact/east_m") - target.0).hypot(num(member, "/impact/north_m") - target.1);
        close("miss", num(member, "/offset_m"), miss, 1e-9);
    }
}

#[tokio::test]
async fn a_members_impact_is_the_drop_in_that_members_wind() {
    // With the ground velocity given, a member's wind changes only the fall.
    let mut body = examples::scenario_ensemble();
    body["release"]["velocity"] = json!({"east_mps": -30, "north_mps": 0, "up_mps": 0});
    let answer = ok("/v1/impact", &body).await;
    for (i, member) in answer["ensemble_impacts"].as_array().unwrap().iter().enumerate() {
        let alone = ok("/v1/impact", &with(body.clone(), "/wind", body["wind"]["ensemble"][i].clone())).await;
        assert!(impact_gap(member, &alone) < 1e-9, "member {i}");
        close("time", num(member, "/time_of_fall_s"), num(&alone, "/time_of_fall_s"), 1e-12);
    }
}

#[tokio::test]
async fn an_ensembles_dispersion_adds_its_spread_and_says_what_the_ceps_mean() {
    let mut body = examples::scenario_ensemble();
    body["release"]["velocity"] = json!({"east_mps": -30, "north_mps": 0, "up_mps": 0});
    body["uncertainty"] = json!({"wind_mps": 0.5});
    let linearized = ok("/v1/dispersion", &with(body.clone(), "/uncertainty", json!({"wind_mps": 0.5}))).await;
    let dispersion = &linearized["dispersion"];
    let budget = dispersion["error_budget"].as_array().unwrap();
    let spread = budget.iter().find(|c| c["input"] == "ensemble_spread").expect("the spread in the budget");
    assert!(num(spread, "/variance_m2") > 100.0, "{spread}");
    let notes = dispersion["notes"].as_array().unwrap();
    assert!(notes[0].as_str().unwrap().contains("total covariance"), "{notes:?}");
    // The members lie tens of metres apart against a metre or two of wind error: far apart.
    assert!(notes.iter().any(|n| n.as_str().unwrap().contains("far apart")), "{notes:?}");
    // The linearized mean is the weighted mean of the members' impacts.
    let members = linearized["nominal"]["ensemble_impacts"].as_array().unwrap();
    let mean_east: f64 = members.iter().map(|m| num(m, "/weight") * num(m, "/impact/east_m")).sum();
    close("mean east", num(dispersion, "/mean_impact/east_m"), mean_east, 1e-6);
    let mut monte_carlo = body.clone();
    monte_carlo["method"] = json!("monte_carlo");
    monte_carlo["samples"] = json!(2000);
    let sampled = ok("/v1/dispersion", &monte_carlo).await;
    let notes = sampled["dispersion"]["notes"].as_array().unwrap();
    assert!(notes[0].as_str().unwrap().contains("empirical radii"), "{notes:?}");
    // The samples' mean is the weighted mean of the members' impacts, to its standard error.
    let sigma = num(&sampled, "/dispersion/sigma_east_m") / 2000f64.sqrt();
    close("sampled mean east", num(&sampled, "/dispersion/mean_impact/east_m"), mean_east, 4.0 * sigma);
}

#[tokio::test]
async fn an_ensembles_members_count_against_the_work_budget() {
    // The mean's fall and three members' falls: four falls of about 400 evaluations.
    let body = examples::scenario_ensemble();
    let evaluations = num(&ok("/v1/impact", &body).await, "/solver/evaluations") as u64;
    let router = app(&Config { work_budget_evaluations: 2 * evaluations, ..Config::default() });
    let request = Request::post("/v1/impact")
        .header(header::CONTENT_TYPE, "application/json")
        .body(Body::from(body.to_string()))
        .unwrap();
    let response = router.oneshot(request).await.unwrap();
    assert_eq!(response.status(), 422);
    let bytes = response.into_body().collect().await.unwrap().to_bytes();
    let problem: Value = serde_json::from_slice(&bytes).unwrap();
    let pointers: Vec<&str> =
        problem["errors"].as_array().unwrap().iter().filter_map(|e| e["pointer"].as_str()).collect();
    assert!(pointers.contains(&"/wind/ensemble"), "{problem}");
}

const TABLE: &str = examples::SOUNDING_TABLE;

#[tokio::test]
async fn a_wyoming_table_becomes_levels_that_a_drop_can_use() {
    let reply = table(TABLE, "text/plain; charset=utf-8").await;
    assert_eq!(reply.status, 200, "{}", reply.text);
    let answer = reply.json();
    assert_eq!(answer["title"], "94610 YPPH Perth Airport Observations at 00Z 22 Mar 2010");
    assert_eq!(answer["skipped_rows"], 0);
    let levels = answer["levels"].as_array().unwrap();
    assert_eq!(levels.len(), 6);
    // 136 m of geopotential height is 136.003 m geometric; 10 knots 5.144 m/s.
    assert_eq!(
        levels[1],
        json!({"altitude_msl_m": 136.003, "pressure_hpa": 1000.0, "temperature_c": 20.6,
        "dewpoint_c": 18.1, "wind_speed_mps": 5.144, "wind_from_deg": 100.0})
    );
    // The levels, sent back, are the sounding of a drop: the example's (the first five).
    let mut body = examples::scenario_sounding();
    body["sounding"]["levels"] = answer["levels"].clone();
    let from_table = ok("/v1/impact", &body).await;
    let example = ok("/v1/impact", &examples::scenario_sounding()).await;
    assert!(impact_gap(&from_table, &example) < 1e-6);
}

#[tokio::test]
async fn a_real_tables_row_below_the_surface_is_skipped_and_the_rest_flies() {
    let reply = table(include_str!("../data/soundings/bna_day1.txt"), "text/plain").await;
    assert_eq!(reply.status, 200, "{}", reply.text);
    let answer = reply.json();
    assert_eq!(answer["title"], "72327 BNA Nashville Observations at 12Z 20 Feb 2014");
    assert_eq!(answer["skipped_rows"], 1);
    let levels = answer["levels"].as_array().unwrap();
    assert_eq!(levels.len(), 80);
    // The first level kept is the surface, 990 hPa at 180 m of geopotential height.
    assert_eq!(levels[0]["pressure_hpa"], 990.0);
    let mut body = examples::scenario_sounding();
    body["sounding"] = json!({"levels": levels});
    body["ground_elevation_m"] = json!(180);
    body["release"]["position"]["up_m"] = json!(1500);
    let answer = ok("/v1/impact", &body).await;
    close("surface pressure", num(&answer, "/air/ground/pressure_hpa"), 990.0, 0.01);
    // A south-westerly jet of 40 knots at 1 km: the drift goes north-east.
    assert!(num(&answer, "/drift/east_m") > 0.0 && num(&answer, "/drift/north_m") > 0.0);
}

#[tokio::test]
async fn rows_without_a_temperature_are_skipped_and_counted() {
    let text = TABLE.replace(
        " 1014.0     20   22.0   18.2     79  13.14    115      7  294.0  331.7  296.3",
        " 1020.0    -30                                                               \n 1014.0     20   22.0   18.2     79  13.14    115      7  294.0  331.7  296.3",
    );
    let answer = table(&text, "text/plain").await.json();
    assert_eq!(answer["skipped_rows"], 1);
    assert_eq!(answer["levels"].as_array().unwrap().len(), 6);
}

#[tokio::test]
async fn a_malformed_table_is_a_422_naming_its_line() {
    let text = TABLE.replace(" 1000.0    136   20.6", " 1000.0    136   2O.6");
    let problem = table(&text, "text/plain").await.problem(422);
    let detail = problem["errors"][0]["detail"].as_str().unwrap();
    assert_eq!(detail, "line 8: TEMP column: \"2O.6\" is not a number");
    let problem = table("PRES HGHT\n1000 100\n", "text/plain").await.problem(422);
    assert!(problem["errors"][0]["detail"].as_str().unwrap().contains("no header line"), "{problem}");
    table(TABLE, "application/json").await.problem(415);
}

#[tokio::test]
async fn a_table_value_the_sounding_input_refuses_is_a_422_naming_its_line_and_column() {
    // DRCT 999 (missing) was read as a wind from 279 deg; a height at the earth's radius answered
    // a null altitude. Neither is a level the sounding input takes.
    let row = " 1000.0    136   20.6";
    let direction = TABLE.lines().find(|line| line.starts_with(row)).expect("the row");
    let missing = format!("{}{}{}", &direction[..42], "    999", &direction[49..]);
    let problem = table(&TABLE.replace(direction, &missing), "text/plain").await.problem(422);
    let detail = problem["errors"][0]["detail"].as_str().unwrap();
    assert!(detail.starts_with("line 8: DRCT column: must be a finite number in [0, 360]"), "{detail}");
    let radius = format!("{}{}{}", &direction[..7], "6356766", &direction[14..]);
    let problem = table(&TABLE.replace(direction, &radius), "text/plain").await.problem(422);
    assert!(problem["errors"][0]["detail"].as_str().unwrap().starts_with("line 8: HGHT column"), "{problem}");
}

#[tokio::test]
async fn a_sounding_that_grows_too_hot_extended_down_to_the_ground_is_refused_at_its_lowest_level() {
    // Found by schemathesis: a lowest level 27.6 km up at 54.9 C with a dewpoint of 0 C, over a
    // ground at sea level, extended down at 6.5 K/km, gave NaN air and "the step size vanished".
    let body = json!({
        "release": {"position": {"up_m": 1000}, "velocity": {"east_mps": 50}},
        "cargo": {"mass_kg": 10, "drag_coefficient": 1.05, "reference_area_m2": 0.09},
        "sounding": {"levels": [
            {"altitude_msl_m": 27628.43, "pressure_hpa": 84.26, "temperature_c": 54.9, "dewpoint_c": 0.0},
            {"altitude_msl_m": 33070.19, "temperature_c": 0.0}
        ]}
    });
    let reply = post("/v1/impact", &body).await;
    assert_eq!(reply.status.as_u16(), 422, "{}", reply.text);
    assert_eq!(reply.pointers(), ["/sounding/levels/0"], "{}", reply.text);
    assert!(reply.text.contains("give a level nearer the ground"), "{}", reply.text);
}
