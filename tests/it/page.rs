//! The planner page through the router: `GET /` and its two assets, their media types, the
//! Content-Security-Policy, and what the HTML may reference (only `/planner/*`, nothing inline,
//! nothing from elsewhere). The page itself runs in a browser in `tests/browser/test_planner.py`.

use std::collections::BTreeSet;

use crate::support::Reply;
use crate::support::router::*;
use axum::body::Body;
use axum::http::{Request, StatusCode, header};
use serde_json::Value;

const INDEX: &str = include_str!("../../assets/planner/index.html");
const SCRIPT: &str = include_str!("../../assets/planner/app.js");
const STYLE: &str = include_str!("../../assets/planner/style.css");

const POLICY: &str = "default-src 'self'; script-src 'self'; style-src 'self'; img-src 'self' blob: data:; \
                      connect-src 'self'; object-src 'none'; base-uri 'none'; frame-ancestors 'none'; \
                      form-action 'self'";

async fn get(uri: &str) -> Reply {
    send(Request::get(uri).body(Body::empty()).expect("request")).await
}

/// Every `<tag ...>` opening tag of `html`.
fn tags<'a>(html: &'a str, tag: &str) -> Vec<&'a str> {
    let open = format!("<{tag}");
    html.match_indices(&open)
        .filter(|(at, _)| html[at + open.len()..].starts_with([' ', '>', '\n']))
        .map(|(at, _)| &html[at..at + html[at..].find('>').expect("a closed tag") + 1])
        .collect()
}

/// The value of attribute `name` in an opening tag.
fn attribute<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let start = tag.find(&key)? + key.len();
    Some(&tag[start..start + tag[start..].find('"')?])
}

/// Every value of attribute `name` anywhere in `html`.
fn attributes<'a>(html: &'a str, name: &str) -> Vec<&'a str> {
    let key = format!(" {name}=\"");
    html.match_indices(&key)
        .map(|(at, _)| {
            let start = at + key.len();
            &html[start..start + html[start..].find('"').expect("a closed attribute")]
        })
        .collect()
}

#[tokio::test]
async fn the_page_and_its_assets_are_served_with_their_types_and_the_policy() {
    for (uri, media_type, body) in [
        ("/", "text/html; charset=utf-8", INDEX),
        ("/planner/app.js", "text/javascript; charset=utf-8", SCRIPT),
        ("/planner/style.css", "text/css; charset=utf-8", STYLE),
    ] {
        let reply = get(uri).await;
        assert_eq!(reply.status, StatusCode::OK, "{uri}");
        assert_eq!(reply.content_type(), media_type, "{uri}");
        assert_eq!(reply.headers[header::CONTENT_SECURITY_POLICY], POLICY, "{uri}");
        assert_eq!(reply.headers[header::X_CONTENT_TYPE_OPTIONS], "nosniff", "{uri}");
        assert_eq!(reply.text, body, "{uri}: the embedded file");
    }
}

#[tokio::test]
async fn the_policy_allows_this_origin_only_and_nothing_inline() {
    let reply = get("/").await;
    let policy = reply.headers[header::CONTENT_SECURITY_POLICY].to_str().unwrap();
    let directives: Vec<(&str, Vec<&str>)> = policy
        .split(';')
        .map(|d| {
            let mut words = d.split_whitespace();
            (words.next().unwrap(), words.collect())
        })
        .collect();
    let sources = |name: &str| directives.iter().find(|(n, _)| *n == name).map(|(_, s)| s.clone()).unwrap();
    assert_eq!(sources("script-src"), ["'self'"]);
    assert_eq!(sources("style-src"), ["'self'"]);
    assert_eq!(sources("connect-src"), ["'self'"]);
    assert_eq!(sources("img-src"), ["'self'", "blob:", "data:"], "plots are blob: images, the favicon data:");
    assert_eq!(sources("frame-ancestors"), ["'none'"]);
    assert!(!policy.contains("unsafe"), "{policy}");
}

#[tokio::test]
async fn index_references_only_planner_assets_and_they_exist() {
    let mut assets = BTreeSet::new();
    for tag in tags(INDEX, "script").into_iter().chain(tags(INDEX, "link")).chain(tags(INDEX, "img")) {
        let url = attribute(tag, "src").or_else(|| attribute(tag, "href")).unwrap_or_else(|| panic!("{tag}"));
        if url == "data:," {
            assert_eq!(attribute(tag, "rel"), Some("icon"), "only the empty favicon is inline: {tag}");
            continue;
        }
        assert!(url.starts_with("/planner/"), "not a /planner/ asset: {tag}");
        assets.insert(url);
    }
    assert_eq!(assets, BTreeSet::from(["/planner/app.js", "/planner/style.css"]));
    for asset in assets {
        assert_eq!(get(asset).await.status, StatusCode::OK, "{asset}");
    }
    // Links (navigation, not assets) stay on this origin too.
    for href in tags(INDEX, "a").into_iter().filter_map(|tag| attribute(tag, "href")) {
        assert!(href.starts_with('#') || (href.starts_with('/') && !href.starts_with("//")), "{href}");
    }
    for (name, text) in [("index.html", INDEX), ("app.js", SCRIPT), ("style.css", STYLE)] {
        for external in ["http://", "https://"] {
            assert!(!text.contains(external), "{name} names `{external}`");
        }
    }
    // The style loads nothing (no fonts, no images, no other sheets).
    for load in ["@import", "url(", "@font-face"] {
        assert!(!STYLE.contains(load), "style.css uses `{load}`");
    }
}

#[test]
fn nothing_inline_that_the_policy_would_block() {
    for tag in tags(INDEX, "script") {
        assert!(attribute(tag, "src").is_some(), "an inline script: {tag}");
    }
    assert!(INDEX.matches("<script").count() == INDEX.matches("></script>").count(), "a script with a body");
    assert!(tags(INDEX, "style").is_empty(), "a <style> element");
    assert!(attributes(INDEX, "style").is_empty(), "a style attribute");
    for tag in INDEX.split('<').skip(1) {
        let opening = &tag[..tag.find('>').unwrap_or(tag.len())];
        assert!(!opening.split_whitespace().any(|word| word.starts_with("on") && word.contains('=')), "{opening}");
    }
    for forbidden in
        ["eval(", "new Function", ".style.", "innerHTML", "outerHTML", "document.write", "setAttribute(\"style\""]
    {
        assert!(!SCRIPT.contains(forbidden), "app.js uses `{forbidden}`");
    }
    assert!(INDEX.contains(r#"<link rel="icon" href="data:,">"#), "no favicon request (a 404 in the console)");
}

#[test]
fn every_control_has_a_visible_label() {
    // The page's own controls have ids and <label for>; the rows of the templates get their ids
    // from data-lid and their labels' `for` from data-for when a row is added.
    let (page, templates) = INDEX.split_once("<template").expect("the row templates");
    let templates = format!("<template{templates}");
    let labelled: BTreeSet<&str> = attributes(page, "for").into_iter().collect();
    let lids: BTreeSet<&str> = attributes(&templates, "data-for").into_iter().collect();
    let mut controls = 0;
    for kind in ["input", "select", "textarea"] {
        for tag in tags(page, kind) {
            if attribute(tag, "type") == Some("hidden") {
                continue;
            }
            let id = attribute(tag, "id").unwrap_or_else(|| panic!("a control without an id: {tag}"));
            assert!(labelled.contains(id), "no <label for=\"{id}\">");
            controls += 1;
        }
        for tag in tags(&templates, kind) {
            let lid = attribute(tag, "data-lid").unwrap_or_else(|| panic!("a row control without data-lid: {tag}"));
            assert!(lids.contains(lid), "no <label data-for=\"{lid}\"> in the row template");
            controls += 1;
        }
    }
    assert!(controls > 60, "{controls} controls");
    let ids = attributes(page, "id");
    assert_eq!(ids.len(), ids.iter().collect::<BTreeSet<_>>().len(), "duplicate ids");
}

#[test]
fn every_field_the_forms_send_is_a_field_of_the_api() {
    // The names the forms write (data-key, and the options of the selects that choose a key) are
    // property names of the OpenAPI document's request schemas: a typo would be a 422 for "unknown
    // field" at every send.
    let document: Value = serde_json::from_str(include_str!("../../openapi/openapi.json")).expect("the document");
    let mut properties = BTreeSet::new();
    for schema in document["components"]["schemas"].as_object().expect("schemas").values() {
        if let Some(object) = schema["properties"].as_object() {
            properties.extend(object.keys().cloned());
        }
    }
    let mut keys: Vec<&str> = attributes(INDEX, "data-key");
    for select in tags(INDEX, "select").into_iter().filter(|tag| attribute(tag, "data-key-for").is_some()) {
        let start = INDEX.find(select).expect("the select") + select.len();
        let options = &INDEX[start..start + INDEX[start..].find("</select>").expect("closed")];
        keys.extend(attributes(options, "value").into_iter().filter(|value| !value.is_empty()));
    }
    assert!(keys.len() > 50, "{keys:?}");
    for key in keys {
        assert!(properties.contains(key), "`{key}` is no field of the API");
    }
}

#[test]
fn every_value_a_select_sends_is_one_the_api_takes() {
    // A <select data-key="field"> sends its option's value as the field's value: each (but the
    // empty "not sent") must be in the enum of a request property of that name.
    let document: Value = serde_json::from_str(include_str!("../../openapi/openapi.json")).expect("the document");
    let schemas = document["components"]["schemas"].as_object().expect("schemas");
    let enum_of = |property: &Value| -> Vec<String> {
        let schema = match property["$ref"].as_str() {
            Some(reference) => &schemas[reference.trim_start_matches("#/components/schemas/")],
            None => property,
        };
        schema["enum"].as_array().into_iter().flatten().filter_map(|v| v.as_str().map(str::to_owned)).collect()
    };
    let mut checked = 0;
    for select in tags(INDEX, "select") {
        let Some(key) = attribute(select, "data-key") else { continue };
        let taken: BTreeSet<String> = schemas
            .iter()
            .filter(|(name, _)| name.ends_with("Request") || name.ends_with("Input"))
            .filter_map(|(_, schema)| schema["properties"].get(key))
            .flat_map(enum_of)
            .collect();
        let start = INDEX.find(select).expect("the select") + select.len();
        let options = &INDEX[start..start + INDEX[start..].find("</select>").expect("closed")];
        for value in attributes(options, "value").into_iter().filter(|value| !value.is_empty()) {
            assert!(taken.contains(value), "`{key}`: `{value}` is not one of {taken:?}");
            checked += 1;
        }
    }
    // ground, model, method, optimize (dispersion, drop_zone) and aim (center, first, last).
    assert!(checked >= 11, "{checked} values");
}
