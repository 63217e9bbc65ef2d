//! The trajectory as CSV (`text/csv` with a header row), numbers in the shortest form that reads
//! back exactly, as in the JSON.

use axum::http::{HeaderValue, header};
use axum::response::{IntoResponse, Response};

use crate::api::wire::{SampleOutput, TrajectoryResponse};

/// The CSV header, in the order of [`csv_row`]; `lat_deg,lon_deg` follow when the frame is on
/// the earth, `terrain_msl_m,height_above_terrain_m` when the fall is over terrain, and `stage`
/// when the cargo has parachutes.
const CSV_HEADER: &str = "t_s,east_m,north_m,up_m,altitude_msl_m,east_mps,north_mps,up_mps,speed_mps";

/// The samples of `response` as a CSV answer, with their latitudes and longitudes when
/// `geodetic`.
pub fn trajectory(response: &TrajectoryResponse, geodetic: bool) -> Response {
    let mut csv = String::with_capacity(CSV_HEADER.len() + response.samples.len() * 160);
    csv.push_str(CSV_HEADER);
    csv.push_str(if geodetic { ",lat_deg,lon_deg" } else { "" });
    let terrain = response.samples.iter().any(|s| s.terrain_msl_m.is_some());
    csv.push_str(if terrain { ",terrain_msl_m,height_above_terrain_m" } else { "" });
    let staged = !response.impact.stages.is_empty();
    csv.push_str(if staged { ",stage\n" } else { "\n" });
    response.samples.iter().for_each(|s| csv_row(&mut csv, s, terrain, staged));
    ([(header::CONTENT_TYPE, HeaderValue::from_static("text/csv; charset=utf-8"))], csv).into_response()
}

/// One CSV row, numbers in the shortest form that reads back exactly (as in the JSON), the
/// terrain's two cells when the fall is over `terrain` (empty under a sample where it has no
/// height), and the stage's name (see [`text_cell`]) when the cargo has parachutes.
fn csv_row(csv: &mut String, s: &SampleOutput, terrain: bool, staged: bool) {
    let mut buffer = ryu::Buffer::new();
    let values = [s.t_s, s.east_m, s.north_m, s.up_m, s.altitude_msl_m, s.east_mps, s.north_mps, s.up_mps, s.speed_mps];
    let geodetic = s.lat_deg.into_iter().chain(s.lon_deg);
    for (i, value) in values.into_iter().chain(geodetic).enumerate() {
        if i > 0 {
            csv.push(',');
        }
        // Adding zero writes a negative zero as zero, as the JSON does.
        csv.push_str(buffer.format_finite(value + 0.0));
    }
    if terrain {
        for value in [s.terrain_msl_m, s.height_above_terrain_m] {
            csv.push(',');
            if let Some(value) = value {
                csv.push_str(buffer.format_finite(value + 0.0));
            }
        }
    }
    if staged {
        csv.push(',');
        text_cell(csv, s.stage.as_deref().unwrap_or_default());
    }
    csv.push('\n');
}

/// A text cell: with a leading `'` when it begins with `=`, `+`, `-`, `@`, a tab or a carriage
/// return, so that a spreadsheet shows it rather than evaluating it as a formula (OWASP's CSV
/// injection), and RFC 4180 quoted when it needs to be.
fn text_cell(csv: &mut String, text: &str) {
    let guard = if text.starts_with(['=', '+', '-', '@', '\t', '\r']) { "'" } else { "" };
    if text.contains([',', '"', '\n', '\r']) {
        csv.push('"');
        csv.push_str(guard);
        csv.push_str(&text.replace('"', "\"\""));
        csv.push('"');
    } else {
        csv.push_str(guard);
        csv.push_str(text);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cell(text: &str) -> String {
        let mut csv = String::new();
        text_cell(&mut csv, text);
        csv
    }

    #[test]
    fn a_cell_a_spreadsheet_would_evaluate_is_written_as_text() {
        assert_eq!(cell("=1+1"), "'=1+1");
        assert_eq!(cell("@SUM(A1)"), "'@SUM(A1)");
        assert_eq!(cell("+cmd|' /C calc'!A0"), "'+cmd|' /C calc'!A0");
        assert_eq!(cell("-2"), "'-2");
        assert_eq!(cell("\tx"), "'\tx");
        assert_eq!(cell("\rx"), "\"'\rx\"");
        assert_eq!(cell("=a,b"), "\"'=a,b\"");
        assert_eq!(cell("main"), "main");
        assert_eq!(cell("say \"hi\", then"), "\"say \"\"hi\"\", then\"");
        assert_eq!(cell("a=b"), "a=b");
    }
}
