//! SVG plots (`?format=svg`) through the real router: parsed as XML and checked element by
//! element, and kept stable by snapshots: `docs/plots/*.svg`, which README shows, must be what
//! the server draws today (`UPDATE_PLOTS=1 cargo test --test it plots::` rewrites them after a
//! deliberate change).

use crate::support::Reply;
use crate::support::examples;
use crate::support::router::*;
use axum::body::Body;
use axum::http::{Request, header};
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

/// `svg` must be the snapshot `docs/plots/{name}.svg` (rewritten with `UPDATE_PLOTS=1`): the same
/// text, except that each number may differ by one unit of its last printed digit.
///
/// Not byte for byte: the plotted values come from the solver, which calls the C library's
/// transcendental functions, and those differ by an ulp between processors (glibc picks FMA or
/// AVX code paths at run time). A coordinate rounded to a whole pixel near a half then flips by
/// one on another machine. Anything else (an element, an attribute, a label's wording, a pixel
/// moved by two) is a difference.
pub(crate) fn snapshot(name: &str, svg: &str) {
    let path = format!("{}/docs/plots/{name}.svg", env!("CARGO_MANIFEST_DIR"));
    if std::env::var_os("UPDATE_PLOTS").is_some() {
        std::fs::write(&path, svg).expect("write the snapshot");
        return;
    }
    let kept = std::fs::read_to_string(&path).unwrap_or_default();
    if let Err(difference) = same_drawing(&kept, svg) {
        panic!("{path} is not what the server draws ({difference}): rerun with UPDATE_PLOTS=1 if the change is meant");
    }
}

/// Splits `text` into the text between numbers and the numbers, each number with the size of one
/// unit of its last printed digit. Digits inside a name or a colour are text.
fn numbers_apart(text: &str) -> (Vec<&str>, Vec<(f64, f64)>) {
    let bytes = text.as_bytes();
    let (mut between, mut numbers, mut start, mut i) = (Vec::new(), Vec::new(), 0, 0);
    while i < bytes.len() {
        let word = |b: &u8| b.is_ascii_alphanumeric() || *b == b'_' || *b == b'#';
        if word(&bytes[i]) && !bytes[i].is_ascii_digit() {
            // A name or a colour (`x1`, `CEP90`, `#00FF00`): no number in it.
            while i < bytes.len() && word(&bytes[i]) {
                i += 1;
            }
            continue;
        }
        let sign = usize::from(bytes[i] == b'-' && bytes.get(i + 1).is_some_and(u8::is_ascii_digit));
        if !(bytes[i].is_ascii_digit() || sign == 1) {
            i += 1;
            continue;
        }
        let begin = i;
        i += sign;
        while i < bytes.len() && bytes[i].is_ascii_digit() {
            i += 1;
        }
        let mut decimals = 0;
        if i + 1 < bytes.len() && bytes[i] == b'.' && bytes[i + 1].is_ascii_digit() {
            i += 1;
            while i < bytes.len() && bytes[i].is_ascii_digit() {
                i += 1;
                decimals += 1;
            }
        }
        between.push(&text[start..begin]);
        let value: f64 = text[begin..i].parse().expect("a number");
        numbers.push((value, 10f64.powi(-decimals)));
        start = i;
    }
    between.push(&text[start..]);
    (between, numbers)
}

/// Whether two drawings are the same up to one unit of each number's last printed digit.
fn same_drawing(kept: &str, drawn: &str) -> Result<(), String> {
    let (kept_text, kept_numbers) = numbers_apart(kept);
    let (drawn_text, drawn_numbers) = numbers_apart(drawn);
    if let Some(at) = kept_text.iter().zip(&drawn_text).position(|(a, b)| a != b) {
        return Err(format!("text {:?} kept, {:?} drawn", kept_text[at], drawn_text[at]));
    }
    if kept_text.len() != drawn_text.len() {
        return Err(format!("{} numbers kept, {} drawn", kept_numbers.len(), drawn_numbers.len()));
    }
    for ((a, unit_a), (b, unit_b)) in kept_numbers.iter().zip(&drawn_numbers) {
        if (a - b).abs() > unit_a.max(*unit_b) * (1.0 + 1e-9) {
            return Err(format!("{a} kept, {b} drawn"));
        }
    }
    Ok(())
}

#[test]
fn a_drawing_may_differ_by_one_unit_of_a_last_digit_and_nothing_else() {
    let kept = r##"<line x1="111" y1="-545" stroke="#000009"/><text font-size="14.5">CEP90 27.3 m</text>"##;
    assert_eq!(same_drawing(kept, kept), Ok(()));
    assert_eq!(same_drawing(kept, &kept.replace("111", "112")), Ok(()));
    assert_eq!(same_drawing(kept, &kept.replace("27.3", "27.4")), Ok(()));
    assert!(same_drawing(kept, &kept.replace("111", "113")).is_err(), "two pixels");
    assert!(same_drawing(kept, &kept.replace("27.3", "27.5")).is_err(), "two units");
    assert!(same_drawing(kept, &kept.replace("x1=", "x2=")).is_err(), "an attribute");
    assert!(same_drawing(kept, &kept.replace("m<", "km<")).is_err(), "a unit");
    assert!(same_drawing(kept, &kept.replace("CEP90", "CEP91")).is_err(), "a name");
    assert!(same_drawing(kept, &kept.replace("#000009", "#000008")).is_err(), "a colour");
    assert_eq!(same_drawing(kept, &kept.replace("-545", "-544")), Ok(()));
    assert!(same_drawing(kept, &kept.replace("<line", "<path")).is_err(), "an element");
    assert!(same_drawing(kept, &format!("{kept}<line/>")).is_err(), "an element added");
    assert!(same_drawing(kept, &kept.replace(r#" y1="-545""#, "")).is_err(), "a number removed");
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
async fn a_dispersion_plot_outlines_the_drop_zone_with_the_probability_inside() {
    let mut body = examples::dispersion_local();
    body["drop_zone"] = json!({"points": [
        {"east_m": 150, "north_m": 10}, {"east_m": 200, "north_m": 10},
        {"east_m": 200, "north_m": 35}, {"east_m": 160, "north_m": 40}
    ]});
    let answer = ok("/v1/dispersion", &body).await;
    let svg = plot("/v1/dispersion", &body).await;
    let inside = num(&answer, "/drop_zone/probability_all_inside/probability");
    assert!(inside > 0.01 && inside < 0.99, "a zone that holds part of the spread: {inside}");
    has(&texts(&svg), &format!("drop zone: {:.1} % inside", 100.0 * inside));
    // The zone's outline: its colour, in the chart and in the legend.
    assert_eq!(svg.matches("stroke=\"#17BECF\"").count(), 2, "{svg}");
    snapshot("dispersion_zone", &svg);
}

#[tokio::test]
async fn a_stick_plot_shows_every_bundle_in_the_zone() {
    let mut body = examples::dispersion_local();
    body["stick"] = json!({"count": 3, "interval_s": 0.8});
    body["drop_zone"] = json!({"points": [
        {"east_m": 140, "north_m": 0}, {"east_m": 280, "north_m": 0},
        {"east_m": 280, "north_m": 45}, {"east_m": 140, "north_m": 45}
    ]});
    let answer = ok("/v1/dispersion", &body).await;
    let svg = plot("/v1/dispersion", &body).await;
    let texts = texts(&svg);
    has(&texts, "later bundles' 2-sigma ellipses");
    has(&texts, "bundles' nominal impacts");
    let all = num(&answer, "/drop_zone/probability_all_inside/probability");
    has(&texts, &format!("drop zone: {:.1} % inside", 100.0 * all));
    // Three nominal impacts, the mean's marker and two legend markers.
    assert_eq!(count(&svg, "circle"), 3 + 1 + 2, "{svg}");
    snapshot("dispersion_stick", &svg);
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

#[tokio::test]
async fn a_release_plan_plot_shows_the_zone_the_region_and_its_window() {
    let mut body = examples::release_point_local();
    // Without the aircraft's position 1 km away, the plot is the zone's.
    body.as_object_mut().unwrap().remove("current_position");
    body["uncertainty"] = json!({"wind_mps": 1.0, "release_timing_s": 0.3, "mass_relative": 0.02});
    body["stick"] = json!({"count": 3, "interval_s": 1});
    body["drop_zone"] = json!({"points": [
        {"east_m": 960, "north_m": 470}, {"east_m": 1040, "north_m": 470},
        {"east_m": 1040, "north_m": 530}, {"east_m": 960, "north_m": 530}
    ]});
    let answer = ok("/v1/release-point", &body).await;
    let svg = plot("/v1/release-point", &body).await;
    let texts = texts(&svg);
    let all = num(&answer, "/drop_zone/probability_all_inside/probability");
    has(&texts, &format!("drop zone: {:.1} % inside", 100.0 * all));
    has(&texts, "green lights with 90 % all inside");
    has(&texts, "green-light window");
    has(&texts, "bundles' nominal impacts");
    has(&texts, "2-sigma ellipses");
    // The region's one ring, in the chart and in the legend; the zone's outline likewise.
    assert_eq!(answer["acceptability_region"]["parts"].as_array().unwrap().len(), 1);
    assert_eq!(svg.matches("stroke=\"#17BECF\"").count(), 2, "{svg}");
    snapshot("release_point_region", &svg);
}
