//! `POST /v1/soundings` with a GRIB2 forecast, through the real router: the NAM analysis
//! (Lambert conformal, grid-relative winds) and the GFS forecast (global 2.5 degree grid) of
//! `tests/data/forecasts`, the query's checks, hostile files, and the profile sent on as a
//! sounding to `/v1/impact`.

use crate::support::router::*;
use crate::support::{Config, Reply, examples};
use axum::body::Body;
use axum::http::{Request, header};
use serde_json::{Value, json};

/// The NAM analysis of 2018-09-17 00Z on AWIPS grid 211 (Lambert conformal, 93 x 65).
pub const NAM: &[u8] = include_bytes!("../data/forecasts/nam.t00z.awp21100.tm00.grib2");
/// The GFS forecast of 2011-01-10 12Z + 120 h on the global 2.5 degree grid (144 x 73).
pub const GFS: &[u8] = include_bytes!("../data/forecasts/gfs.t12z.pgrbf120.2p5deg.grib2");

/// POSTs `bytes` as `content_type` to `/v1/soundings?{query}` on a server of `config`.
pub async fn forecast_with(config: &Config, bytes: &[u8], content_type: &str, query: &str) -> Reply {
    let request = Request::post(format!("/v1/soundings?{query}"))
        .header(header::CONTENT_TYPE, content_type)
        .body(Body::from(bytes.to_vec()))
        .expect("request");
    send_with(config, request).await
}

/// POSTs `bytes` as `application/x-grib` to `/v1/soundings?{query}`.
pub async fn forecast(bytes: &[u8], query: &str) -> Reply {
    forecast_with(&Config::default(), bytes, "application/x-grib", query).await
}

/// The 200 answer for `bytes` at `query`.
pub async fn profile(bytes: &[u8], query: &str) -> Value {
    let reply = forecast(bytes, query).await;
    assert_eq!(reply.status, 200, "{}", reply.text);
    reply.json()
}

fn levels(answer: &Value) -> &Vec<Value> {
    answer["levels"].as_array().expect("levels")
}

#[tokio::test]
async fn the_nam_profile_at_denver_starts_at_the_model_surface_with_winds_turned_to_true_north() {
    let answer = profile(NAM, "lat_deg=39.74&lon_deg=-104.99").await;
    let source = &answer["source"];
    assert_eq!(source["centre"], 7);
    assert_eq!(source["reference_time"], "2018-09-17T00:00:00Z");
    assert_eq!(source["valid_time"], "2018-09-17T00:00:00Z");
    assert_eq!(source["grid"]["template"], "3.30");
    assert_eq!((source["grid"]["columns"].as_u64(), source["grid"]["rows"].as_u64()), (Some(93), Some(65)));
    assert_eq!(source["grid"]["grid_relative_winds"], true);
    // n (lon - LoV) = sin 25 deg x (-104.99 - -95) = -4.22 deg.
    let rotation = source["grid"]["wind_rotation_deg"].as_f64().unwrap();
    assert!((rotation + 4.22).abs() < 0.01, "{rotation}");
    let neighbours = source["neighbours"].as_array().unwrap();
    assert_eq!(neighbours.len(), 4);
    // 81 km cells: every corner within a cell's diagonal.
    assert!(neighbours.iter().all(|n| n["distance_m"].as_f64().unwrap() < 81_271.0 * 1.42), "{neighbours:?}");
    let weights: f64 = neighbours.iter().map(|n| n["weight"].as_f64().unwrap()).sum();
    assert!((weights - 1.0).abs() < 1e-12);
    // Denver's model terrain is about 1.6 km high: 1000 to 850 hPa lie below it.
    let orography = source["orography_m"].as_f64().unwrap();
    assert!((1300.0..2000.0).contains(&orography), "{orography}");
    let levels = levels(&answer);
    assert_eq!(levels[0]["altitude_msl_m"].as_f64(), Some(orography));
    assert!(levels[0]["pressure_hpa"].as_f64().unwrap() < 870.0);
    let skipped: Vec<f64> =
        answer["skipped_levels"].as_array().unwrap().iter().map(|s| s["pressure_hpa"].as_f64().unwrap()).collect();
    assert!(skipped.contains(&1000.0) && skipped.contains(&900.0), "{skipped:?}");
    assert_eq!(levels.len() + skipped.len(), 19 + 1);
    // Heights rise and pressures fall, level by level.
    for pair in levels.windows(2) {
        assert!(pair[1]["altitude_msl_m"].as_f64() > pair[0]["altitude_msl_m"].as_f64(), "{pair:?}");
        assert!(pair[1]["pressure_hpa"].as_f64() < pair[0]["pressure_hpa"].as_f64(), "{pair:?}");
    }
    assert!(levels.iter().all(|l| l["wind_speed_mps"].is_number() && l["relative_humidity_percent"].is_number()));
}

#[tokio::test]
async fn a_gfs_point_on_the_0_meridian_is_read_between_the_last_and_the_first_column() {
    let answer = profile(GFS, "lat_deg=51.25&lon_deg=-1.25").await;
    let source = &answer["source"];
    assert_eq!(source["grid"]["template"], "3.0");
    assert_eq!(source["grid"]["resolution"], "2.5 x 2.5 deg");
    assert_eq!(source["grid"]["grid_relative_winds"], false);
    assert_eq!(source["valid_time"], "2011-01-15T12:00:00Z");
    let columns: Vec<u64> =
        source["neighbours"].as_array().unwrap().iter().map(|n| n["column"].as_u64().unwrap()).collect();
    assert_eq!(columns, [143, 0, 143, 0]);
    let levels = levels(&answer);
    // 26 isobaric levels, some below the surface, and the surface itself.
    assert!(levels.len() > 20, "{}", levels.len());
    assert_eq!(levels.last().unwrap()["pressure_hpa"], 10.0);
}

#[tokio::test]
async fn the_profile_sent_as_a_sounding_gives_a_drop() {
    let answer = profile(NAM, "lat_deg=39.74&lon_deg=-104.99").await;
    let levels = levels(&answer);
    let ground = levels[0]["altitude_msl_m"].as_f64().unwrap();
    let mut body = examples::scenario_sounding();
    body["sounding"] = json!({"levels": levels});
    body["ground_elevation_m"] = json!(ground);
    body["release"]["position"]["up_m"] = json!(1500);
    let impact = ok("/v1/impact", &body).await;
    assert!(num(&impact, "/time_of_fall_s") > 1.0, "{impact}");
    let pressure = num(&impact, "/air/ground/pressure_hpa");
    assert!((pressure - levels[0]["pressure_hpa"].as_f64().unwrap()).abs() < 0.01, "{pressure}");
}

#[tokio::test]
async fn the_query_is_checked_parameter_by_parameter() {
    for (query, named) in [
        ("lon_deg=-104.99", "lat_deg"),
        ("lat_deg=39.74", "lon_deg"),
        ("lat_deg=north&lon_deg=-104.99", "lat_deg"),
        ("lat_deg=39.74&lon_deg=-104.99&valid_time=soon", "valid_time"),
    ] {
        let reply = forecast(NAM, query).await;
        let problem = reply.problem(400);
        assert!(problem["detail"].as_str().unwrap().contains(named), "{query}: {problem}");
    }
    // A valid time the file does not have lists the one it has.
    let reply = forecast(NAM, "lat_deg=39.74&lon_deg=-104.99&valid_time=2018-09-17T03:00:00Z").await;
    let detail = reply.problem(422)["detail"].as_str().unwrap().to_owned();
    assert!(detail.contains("2018-09-17T00:00:00Z"), "{detail}");
    // The same instant in another offset matches.
    let answer = profile(NAM, "lat_deg=39.74&lon_deg=-104.99&valid_time=2018-09-16T19:00:00-05:00").await;
    assert_eq!(answer["source"]["valid_time"], "2018-09-17T00:00:00Z");
}

#[tokio::test]
async fn octet_stream_is_read_when_it_starts_with_the_grib_magic() {
    let reply =
        forecast_with(&Config::default(), NAM, "application/octet-stream", "lat_deg=39.74&lon_deg=-104.99").await;
    assert_eq!(reply.status, 200, "{}", reply.text);
    let reply = forecast_with(&Config::default(), b"PK\x03\x04 a zip file", "application/octet-stream", "").await;
    reply.problem(415);
}

#[tokio::test]
async fn hostile_and_broken_files_are_422_with_what_is_wrong() {
    let point = "lat_deg=39.74&lon_deg=-104.99";
    let detail = |reply: Reply| reply.problem(422)["detail"].as_str().unwrap().to_owned();
    // GRIB edition 1.
    let mut grib1 = b"GRIB\x00\x00\x1c\x01".to_vec();
    grib1.extend_from_slice(&[0; 24]);
    assert!(detail(forecast(&grib1, point).await).contains("edition 1"));
    // Not GRIB at all.
    assert!(detail(forecast(b"hello, world", point).await).contains("not a GRIB2 file"));
    // Cut short in its first message.
    assert!(detail(forecast(&NAM[..50_000], point).await).contains("truncated"));
    // A point outside the grid.
    assert!(detail(forecast(NAM, "lat_deg=-30&lon_deg=20").await).contains("outside the file's grid"));
    // A message that declares a grid of 4,294,967,295 points in 68 bytes.
    let mut huge = b"GRIB\0\0\0\x02".to_vec();
    huge.extend_from_slice(&68u64.to_be_bytes());
    huge.extend_from_slice(&[0, 0, 0, 21, 1]);
    huge.extend_from_slice(&[0; 16]);
    huge.extend_from_slice(&[0, 0, 0, 27, 3, 0, 0xff, 0xff, 0xff, 0xff]);
    huge.extend_from_slice(&[0; 17]);
    huge.extend_from_slice(b"7777");
    assert_eq!(huge.len(), 68);
    assert!(detail(forecast(&huge, point).await).contains("4294967295 points"));
    // A file without the fields a profile needs: the GFS file's last message alone.
    let last = last_message(GFS);
    assert!(detail(forecast(last, "lat_deg=0&lon_deg=0").await).contains("geopotential height"));
}

#[tokio::test]
async fn a_grib_body_over_its_limit_is_413() {
    let config = Config { grib_body_limit_bytes: 1_000_000, ..Config::default() };
    let reply = forecast_with(&config, NAM, "application/x-grib", "lat_deg=39.74&lon_deg=-104.99").await;
    reply.problem(413);
    // The ordinary body limit still holds for tables.
    let reply = forecast_with(&config, &vec![b'x'; 100_000], "text/plain", "").await;
    reply.problem(413);
}

/// The last message of a GRIB2 file (its total length is in octets 9 to 16).
fn last_message(file: &[u8]) -> &[u8] {
    let mut start = 0;
    loop {
        let length = u64::from_be_bytes(file[start + 8..start + 16].try_into().unwrap()) as usize;
        if start + length >= file.len() {
            return &file[start..];
        }
        start += length;
    }
}
