//! Work and output budgets, the heavy pool's queue, cancellation and streamed batches, through
//! the real router.

use std::time::{Duration, Instant};

use crate::support::Reply;
use crate::support::router::*;
use crate::support::{
    Config, DispersionRequest, Operation, ReleasePointRequest, Settings, TrajectoryRequest, Work, app, dispersion,
    examples, release_point, trajectory,
};
use axum::Router;
use axum::body::Body;
use axum::http::{Request, header};
use http_body_util::BodyExt;
use serde_json::{Value, json};
use tower::ServiceExt;

/// The operations' settings of a default server.
fn settings() -> Settings {
    Settings { max_trajectory_points: 10_000, terrain: Default::default() }
}

fn monte_carlo(samples: u64) -> Value {
    let mut body = examples::dispersion_local();
    body["method"] = json!("monte_carlo");
    body["samples"] = json!(samples);
    body
}

async fn call(router: &Router, uri: &str, body: &Value, accept: Option<&str>) -> Reply {
    let mut request = Request::post(uri).header(header::CONTENT_TYPE, "application/json");
    if let Some(accept) = accept {
        request = request.header(header::ACCEPT, accept);
    }
    let response = router.clone().oneshot(request.body(Body::from(body.to_string())).unwrap()).await.unwrap();
    let (head, body) = response.into_parts();
    Reply::new(head, &body.collect().await.unwrap().to_bytes())
}

/// The value of an unlabelled metric.
async fn metric(router: &Router, name: &str) -> f64 {
    let response = router.clone().oneshot(Request::get("/metrics").body(Body::empty()).unwrap()).await.unwrap();
    let text = String::from_utf8(response.into_body().collect().await.unwrap().to_bytes().to_vec()).unwrap();
    text.lines()
        .find_map(|line| line.strip_prefix(&format!("{name} ")))
        .and_then(|value| value.parse().ok())
        .unwrap_or_else(|| panic!("no {name} in\n{text}"))
}

#[tokio::test]
async fn a_monte_carlo_run_over_the_work_budget_is_refused_at_once_naming_the_samples() {
    let router = app(&Config { work_budget_evaluations: 100_000, ..Config::default() });
    let started = Instant::now();
    let reply = call(&router, "/v1/dispersion", &monte_carlo(5_000), None).await;
    let problem = reply.problem(422);
    assert!(started.elapsed() < Duration::from_secs(1));
    let detail = problem["detail"].as_str().unwrap();
    assert!(detail.contains("work budget of 100000"), "{detail}");
    let errors = problem["errors"].as_array().unwrap();
    assert_eq!(errors[0]["pointer"], "/samples", "{problem}");
    // The nominal fall of this drop takes 231 evaluations; the hint is what fits beside it.
    let each = num(&ok("/v1/impact", &reference()).await, "/solver/evaluations") as u64;
    let fit = (100_000 - each) / each;
    let message = errors[0]["detail"].as_str().unwrap();
    assert!(message.contains(&format!("5000 Monte Carlo samples of about {each} evaluations each")), "{message}");
    assert!(message.contains(&format!("at most {fit} fit")), "{message}");
    // And that many do fit.
    assert_eq!(call(&router, "/v1/dispersion", &monte_carlo(fit), None).await.status, 200);
    assert_eq!(call(&router, "/v1/dispersion", &monte_carlo(fit + 1), None).await.status, 422);
}

#[tokio::test]
async fn a_drop_zones_point_tests_are_charged_to_the_work_budget() {
    // 100,000 linearized draws against 200 vertices: 3 + 20 evaluations a draw, 2.3 million.
    let ring: Vec<Value> = (0..200)
        .map(|i| {
            let angle = std::f64::consts::TAU * f64::from(i) / 200.0;
            json!({"east_m": 173.0 + 30.0 * angle.cos(), "north_m": 22.0 + 30.0 * angle.sin()})
        })
        .collect();
    let mut body = examples::dispersion_local();
    body["drop_zone"] = json!({"points": ring});
    let router = app(&Config { work_budget_evaluations: 1_000_000, ..Config::default() });
    let problem = call(&router, "/v1/dispersion", &body, None).await.problem(422);
    let errors = problem["errors"].as_array().unwrap();
    assert_eq!(errors[0]["pointer"], "/drop_zone", "{problem}");
    let message = errors[0]["detail"].as_str().unwrap();
    assert!(message.contains("100000 draws tested against the drop zone of about 23 evaluations each"), "{message}");
    // A square's four vertices cost 3 + 1 evaluations a draw, and fit.
    body["drop_zone"] = json!({"points": [ring[0], ring[50], ring[100], ring[150]]});
    assert_eq!(call(&router, "/v1/dispersion", &body, None).await.status, 200);
}

#[tokio::test]
async fn a_batch_over_the_output_budget_is_refused_with_its_costliest_items() {
    let router = app(&Config { output_budget_points: 1_000, ..Config::default() });
    let mut trajectory = reference();
    trajectory["sampling"] = json!({"points": 300});
    let mut short = reference();
    short["sampling"] = json!({"interval_s": 2});
    let items: Vec<Value> = (0..4)
        .map(|_| json!({"kind": "trajectory", "request": trajectory}))
        .chain([json!({"kind": "trajectory", "request": short})])
        .collect();
    let problem = call(&router, "/v1/batch", &json!({ "items": items }), None).await.problem(422);
    assert!(problem["detail"].as_str().unwrap().contains("1206 output points"), "{problem}");
    let pointers: Vec<&str> =
        problem["errors"].as_array().unwrap().iter().map(|e| e["pointer"].as_str().unwrap()).collect();
    assert_eq!(
        pointers,
        [
            "/items",
            "/items/0/request/sampling/points",
            "/items/1/request/sampling/points",
            "/items/2/request/sampling/points",
            "/items/3/request/sampling/points",
            "/items/4/request/sampling/interval_s"
        ]
    );
    // Three long ones and the short one fit.
    let fitting = json!({ "items": items[1..].to_vec() });
    assert_eq!(call(&router, "/v1/batch", &fitting, None).await.status, 200);
}

#[tokio::test]
async fn estimates_bound_the_work_a_request_does() {
    // The admitted estimate must not fall short of the counted work by more than the margin the
    // work is given (1.5), nor overstate it grossly: checked for every kind of heavy request.
    fn check(what: &str, estimate: u64, work: &Work) {
        let spent = work.spent() as f64;
        assert!(spent <= 1.5 * estimate as f64, "{what}: spent {spent}, estimated {estimate}");
        assert!(spent >= 0.25 * estimate as f64, "{what}: spent {spent}, estimated {estimate}");
    }
    for body in [monte_carlo(2_000), examples::dispersion_local()] {
        let request: DispersionRequest = serde_json::from_value(body).unwrap();
        let work = Work::unlimited();
        let prepared = dispersion::Prepared::prepare(&request, &settings(), &work).unwrap();
        let estimate = prepared.cost().evaluations();
        prepared.answer(&work).unwrap();
        check("dispersion", estimate, &work);
    }
    let mut optimized = examples::release_point_optimized();
    optimized["target_radius_m"] = json!(25);
    for body in [optimized, examples::release_point_local()] {
        let request: ReleasePointRequest = serde_json::from_value(body).unwrap();
        let work = Work::unlimited();
        let prepared = release_point::Prepared::prepare(&request, &settings(), &work).unwrap();
        let estimate = prepared.cost().evaluations();
        prepared.answer(&work).unwrap();
        check("release point", estimate, &work);
    }
    let request: TrajectoryRequest = serde_json::from_value(examples::trajectory_geodetic()).unwrap();
    let work = Work::unlimited();
    let prepared = trajectory::Prepared::prepare(&request, &settings(), &work).unwrap();
    let estimate = prepared.cost().evaluations();
    prepared.answer(&work).unwrap();
    check("trajectory", estimate, &work);
}

#[tokio::test]
async fn a_full_heavy_queue_is_answered_503_at_once_while_light_requests_go_on() {
    let config = Config { workers: 1, work_queue: 0, request_timeout: Duration::from_secs(60), ..Config::default() };
    let router = app(&config);
    let running = tokio::spawn({
        let router = router.clone();
        async move { call(&router, "/v1/dispersion", &monte_carlo(4_000), None).await }
    });
    while metric(&router, "work_running").await < 1.0 {
        tokio::time::sleep(Duration::from_millis(5)).await;
    }
    let started = Instant::now();
    let refused = call(&router, "/v1/dispersion", &monte_carlo(4_000), None).await;
    refused.problem(503);
    assert_eq!(refused.headers.get(header::RETRY_AFTER).unwrap(), "1");
    assert!(started.elapsed() < Duration::from_millis(500));
    // A light request does not wait for the pool at all.
    assert_eq!(call(&router, "/v1/impact", &reference(), None).await.status, 200);
    assert!(started.elapsed() < Duration::from_millis(500));
    assert_eq!(metric(&router, "work_refused_total").await, 1.0);
    assert_eq!(running.await.unwrap().status, 200);
}

#[tokio::test]
async fn heavy_work_whose_request_went_away_stops_within_a_solve() {
    let config = Config { workers: 1, request_timeout: Duration::from_secs(60), ..Config::default() };
    let router = app(&config);
    let abandoned = tokio::spawn({
        let router = router.clone();
        async move { call(&router, "/v1/dispersion", &monte_carlo(50_000), None).await }
    });
    while metric(&router, "work_running").await < 1.0 {
        tokio::time::sleep(Duration::from_millis(5)).await;
    }
    abandoned.abort();
    let left = Instant::now();
    while metric(&router, "work_running").await > 0.0 {
        assert!(left.elapsed() < Duration::from_secs(2), "the work kept running");
        tokio::time::sleep(Duration::from_millis(5)).await;
    }
    assert_eq!(metric(&router, "work_cancelled_total").await, 1.0);
    // The pool is free again at once.
    assert_eq!(call(&router, "/v1/dispersion", &monte_carlo(100), None).await.status, 200);
}

#[tokio::test]
async fn heavy_work_does_not_run_past_its_deadline() {
    let config = Config { workers: 1, request_timeout: Duration::from_millis(300), ..Config::default() };
    let router = app(&config);
    // Expected to end in time (about 50 ms at the pool's assumed speed), it takes longer than the
    // deadline in a debug build: answered 408, and its work stopped there. (An optimized build
    // may answer it in time.)
    let started = Instant::now();
    let reply = call(&router, "/v1/dispersion", &monte_carlo(5_000), None).await;
    assert!(matches!(reply.status.as_u16(), 200 | 408), "{}", reply.text);
    assert!(started.elapsed() < Duration::from_secs(2));
    while metric(&router, "work_running").await > 0.0 {
        assert!(started.elapsed() < Duration::from_secs(2), "the work kept running past its deadline");
        tokio::time::sleep(Duration::from_millis(5)).await;
    }
}

#[tokio::test]
async fn heavy_work_that_would_miss_its_deadline_is_refused_at_once() {
    let config = Config { workers: 1, request_timeout: Duration::from_millis(300), ..Config::default() };
    let router = app(&config);
    let started = Instant::now();
    let reply = call(&router, "/v1/dispersion", &monte_carlo(50_000), None).await;
    let problem = reply.problem(503);
    assert!(problem["detail"].as_str().unwrap().contains("past its deadline"), "{problem}");
    assert!(reply.headers.get(header::RETRY_AFTER).is_some());
    assert!(started.elapsed() < Duration::from_millis(500));
    assert_eq!(metric(&router, "work_refused_total").await, 1.0);
}

#[tokio::test]
async fn a_request_asking_more_than_the_budget_is_refused_for_the_budget_not_shed() {
    // 40 bundles of 100,000 samples: 4 million falls, far past the budget and, at the pool's
    // speed, past the deadline. The estimate is waited for as the budget at most, so the
    // request is checked and refused with the fields to change, not told to retry.
    let router = app(&Config::default());
    let mut body = monte_carlo(100_000);
    body["stick"] = json!({"count": 40, "interval_s": 0.5});
    let reply = call(&router, "/v1/dispersion", &body, None).await;
    let problem = reply.problem(422);
    assert!(problem["detail"].as_str().unwrap().contains("work budget"), "{problem}");
    assert_eq!(metric(&router, "work_refused_total").await, 0.0);
}

/// The lines of an NDJSON answer, parsed.
fn lines(reply: &Reply) -> Vec<Value> {
    assert_eq!(reply.status, 200, "{}", reply.text);
    assert_eq!(reply.content_type(), "application/x-ndjson");
    assert!(reply.text.ends_with('\n'));
    reply.text.lines().map(|line| serde_json::from_str(line).unwrap()).collect()
}

#[tokio::test]
async fn batches_stream_as_ndjson_one_result_per_line_in_order_small_and_large() {
    let router = app(&Config::default());
    let items = |count: usize| -> Value {
        let items: Vec<Value> = (0..count)
            .map(|i| {
                let mass = if i == 1 { -1.0 } else { 10.0 + i as f64 };
                json!({"kind": "impact", "id": format!("leg-{i}"), "request": with(reference(), "/cargo/mass_kg", json!(mass))})
            })
            .collect();
        json!({ "items": items })
    };
    // Three items answer inline; 400 exceed the light limit and stream from the heavy pool.
    for count in [3, 400] {
        let body = items(count);
        let streamed = lines(&call(&router, "/v1/batch", &body, Some("application/x-ndjson")).await);
        let whole = call(&router, "/v1/batch", &body, None).await.json();
        assert_eq!(streamed.len(), count);
        assert_eq!(whole["results"].as_array().unwrap(), &streamed, "the same results, line by line");
        assert_eq!(streamed[1]["status"], 422);
        assert_eq!(streamed[1]["problem"]["errors"][0]["pointer"], "/items/1/request/cargo/mass_kg");
        assert!(streamed.iter().enumerate().all(|(i, r)| r["index"] == i && r["id"] == format!("leg-{i}")));
        assert_eq!((whole["succeeded"].as_u64(), whole["failed"].as_u64()), (Some(count as u64 - 1), Some(1)));
    }
    // The query form, and a refusal before the first line is a problem, not a stream.
    let reply = call(&router, "/v1/batch?format=ndjson", &items(2), None).await;
    assert_eq!(lines(&reply).len(), 2);
    let router = app(&Config { work_budget_evaluations: 10_000, ..Config::default() });
    call(&router, "/v1/batch", &items(400), Some("application/x-ndjson")).await.problem(422);
}

#[tokio::test]
async fn a_reader_that_never_reads_a_stream_holds_its_worker_no_longer_than_the_deadline() {
    // Long enough for the items to be probed before the answer's head, on a slow machine too.
    let config = Config { workers: 1, request_timeout: Duration::from_secs(2), ..Config::default() };
    let router = app(&config);
    let items: Vec<Value> = (0..400).map(|_| json!({"kind": "impact", "request": reference()})).collect();
    let request = Request::post("/v1/batch")
        .header(header::CONTENT_TYPE, "application/json")
        .header(header::ACCEPT, "application/x-ndjson")
        .body(Body::from(json!({ "items": items }).to_string()))
        .unwrap();
    // The answer's head arrives; its body is never read.
    let response = router.clone().oneshot(request).await.unwrap();
    assert_eq!(response.status(), 200);
    let started = Instant::now();
    while metric(&router, "work_running").await > 0.0 {
        assert!(started.elapsed() < Duration::from_secs(5), "the stream held its worker past its deadline");
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
    drop(response);
}

#[tokio::test]
async fn an_impossible_sample_count_is_a_422_not_a_refusal_of_the_pool() {
    // Found by schemathesis: 2^63 samples once read as a heavy run's size.
    let router = app(&Config::default());
    let reply = call(&router, "/v1/dispersion", &monte_carlo(1 << 63), None).await;
    assert_eq!(reply.pointers(), ["/samples"]);
}

#[tokio::test]
async fn an_acceptability_regions_rows_are_charged_to_the_work_budget() {
    // A 200 m square zone at 2 m: 100 rows and the window's line of 10,000 draws, each a crossing
    // of the zone (1 evaluation for 4 vertices): a million evaluations for the rows alone.
    let zone = json!({"points": [
        {"east_m": 900, "north_m": 400}, {"east_m": 1100, "north_m": 400},
        {"east_m": 1100, "north_m": 600}, {"east_m": 900, "north_m": 600}
    ]});
    let mut body = examples::release_point_local();
    body["uncertainty"] = json!({"wind_mps": 1.0});
    body["drop_zone"] = zone;
    let router = app(&Config { work_budget_evaluations: 1_200_000, ..Config::default() });
    let problem = call(&router, "/v1/release-point", &body, None).await.problem(422);
    let errors = problem["errors"].as_array().unwrap();
    let pointers: Vec<&str> = errors.iter().map(|e| e["pointer"].as_str().unwrap()).collect();
    assert!(pointers.contains(&"/region_spacing_m"), "{problem}");
    let message = problem.to_string();
    assert!(
        message.contains("1010000 rows of the acceptability region and its window of about 1 evaluations each"),
        "{message}"
    );
    // A coarser grid has fewer rows, and fits.
    body["region_spacing_m"] = json!(10);
    assert_eq!(call(&router, "/v1/release-point", &body, None).await.status, 200);
}
