//! SVG plots (`?format=svg`) through the real router: parsed as XML and checked element by
//! element, and kept stable by snapshots: `docs/plots/*.svg`, which README shows, must be what
//! the server draws today (`UPDATE_PLOTS=1 cargo test --test plots` rewrites them after a
//! deliberate change).

mod common;

use airdrop_planner::api::examples;
use axum::body::Body;
use axum::http::{Request, header};
use common::*;
use serde_json::{Value, json};

/// POSTs `body` to `uri` asking for SVG with `accept`, and returns the answer.
async fn svg(uri: &str, body: &Value, accept: &str) -> Reply {
    send(
        Request::post(uri)
            .header(header::CONTENT_TYPE, "application/json")
            .header(header::ACCEPT, accept)
            .body(Body::from(body.to_string()))
            .expect("request"),
    )
    .await
}

/// The plot of `body` at `uri`, checked to be an 800 x 600 SVG document.
async fn plot(uri: &str, body: &Value) -> String {
    let reply = svg(&format!("{uri}?format=svg"), body, "*/*").await;
    assert_eq!(reply.status, 200, "{}", reply.text);
    assert_eq!(reply.content_type(), "image/svg+xml");
    let document = roxmltree::Document::parse(&reply.text).expect("well-formed SVG");
    let root = document.root_element();
    assert_eq!(root.tag_name().name(), "svg");
    assert_eq!((root.attribute("width"), root.attribute("height")), (Some("800"), Some("600")));
    reply.text
}

/// Every `<text>` of `svg`, trimmed, as the XML parser reads it (entities resolved).
fn texts(svg: &str) -> Vec<String> {
    let document = roxmltree::Document::parse(svg).expect("well-formed SVG");
    document
        .descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| n.text().unwrap_or_default().trim().to_owned())
        .collect()
}

/// How many elements of `svg` have the tag `tag`.
fn count(svg: &str, tag: &str) -> usize {
    roxmltree::Document::parse(svg).expect("well-formed SVG").descendants().filter(|n| n.has_tag_name(tag)).count()
}

/// `svg` must be the snapshot `docs/plots/{name}.svg` (rewritten with `UPDATE_PLOTS=1`).
fn snapshot(name: &str, svg: &str) {
    let path = format!("{}/docs/plots/{name}.svg", env!("CARGO_MANIFEST_DIR"));
    if std::env::var_os("UPDATE_PLOTS").is_some() {
        std::fs::write(&path, svg).expect("write the snapshot");
        return;
    }
    let kept = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(kept == svg, "{path} is not what the server draws: rerun with UPDATE_PLOTS=1 if the change is meant");
}

fn has(texts: &[String], wanted: &str) {
    assert!(texts.iter().any(|t| t == wanted), "no text {wanted:?} in {texts:?}");
}

#[tokio::test]
async fn a_trajectory_plot_has_a_side_view_and_a_plan_view_with_their_legends_and_units() {
    let svg = plot("/v1/trajectory", &examples::trajectory_geodetic()).await;
    let texts = texts(&svg);
    for wanted in [
        "Side view",
        "Plan view (north up)",
        "distance along the ground track (m)",
        "height above the ground (m)",
        "east (m)",
        "north (m)",
        "trajectory",
        "ground track",
        "release",
        "impact",
        "wind (where the air goes)",
    ] {
        has(&texts, wanted);
    }
    // Two views, each a path for the track and markers for the release and impact.
    assert!(count(&svg, "polyline") >= 2, "{svg}");
    assert!(count(&svg, "circle") >= 4);
    // The layered wind of the example differs by height: an arrow label per distinct band.
    assert!(texts.iter().filter(|t| t.contains(" m/s from ")).count() >= 2, "{texts:?}");
    snapshot("trajectory", &svg);
}

#[tokio::test]
async fn stage_names_are_escaped_and_their_events_are_marked() {
    let mut body = examples::scenario_parachute();
    body["cargo"]["parachutes"][0]["name"] = json!("main <canopy> & \"co\"");
    body["sampling"] = json!({"points": 50});
    let svg = plot("/v1/trajectory", &body).await;
    // Parsed back, the name is the request's: the backend escaped it.
    let texts = texts(&svg);
    has(&texts, "main <canopy> & \"co\": deployed");
    has(&texts, "main <canopy> & \"co\": fully open");
    assert!(!svg.contains("<canopy>"), "an unescaped name");
    // The deployment is a triangle marker (a polygon) in the side view and in its legend.
    assert!(count(&svg, "polygon") >= 2, "{svg}");
}

#[tokio::test]
async fn a_dispersion_plot_shows_the_ellipses_the_ceps_the_mean_the_target_and_the_points() {
    let mut body = examples::dispersion_geodetic();
    body["keep_points"] = json!(300);
    let answer = ok("/v1/dispersion", &body).await;
    let svg = plot("/v1/dispersion", &body).await;
    let texts = texts(&svg);
    for wanted in ["Landing dispersion (north up)", "1-sigma ellipse", "2-sigma ellipse", "mean impact", "target"] {
        has(&texts, wanted);
    }
    has(&texts, "Monte Carlo impacts");
    let cep = |key: &str| num(&answer, &format!("/dispersion/cep_around_mean/{key}"));
    has(&texts, &format!("CEP50 {:.1} m", cep("cep50_m")));
    has(&texts, &format!("CEP90 {:.1} m", cep("cep90_m")));
    // Every kept point, the mean's marker and the legend's.
    assert!(count(&svg, "circle") >= 300 + 2, "{}", count(&svg, "circle"));
    snapshot("dispersion", &svg);
}

#[tokio::test]
async fn a_release_plan_shows_the_run_in_the_window_and_the_wind() {
    let mut body = examples::release_point_local();
    body["target_radius_m"] = json!(25);
    let svg = plot("/v1/release-point", &body).await;
    let texts = texts(&svg);
    for wanted in [
        "Release plan (north up)",
        "run-in",
        "release window",
        "aircraft now",
        "release point",
        "predicted impact",
        "target",
        "wind at release (where the air goes)",
    ] {
        has(&texts, wanted);
    }
    snapshot("release_point", &svg);
}

#[tokio::test]
async fn svg_is_negotiated_by_accept_and_refused_where_it_is_not_offered() {
    let reply = svg("/v1/trajectory", &examples::trajectory_local(), "image/svg+xml").await;
    assert_eq!((reply.status.as_u16(), reply.content_type()), (200, "image/svg+xml"));
    let reply = svg("/v1/dispersion", &examples::dispersion_local(), "image/svg+xml, application/json;q=0.5").await;
    assert_eq!(reply.content_type(), "image/svg+xml");
    // The release point offers JSON, GeoJSON and SVG: CSV is not acceptable.
    svg("/v1/release-point", &examples::release_point_local(), "text/csv").await.problem(406);
    // A bad request is still a problem, not a plot.
    let bad = with(examples::trajectory_local(), "/cargo/mass_kg", json!(-1));
    assert_eq!(svg("/v1/trajectory?format=svg", &bad, "*/*").await.pointers(), ["/cargo/mass_kg"]);
}
