//! Answers in formats other than JSON, and the negotiation of the format: one [`Format`] and
//! every media type the service answers in.

pub mod batch;
pub mod csv;
pub mod geojson;
pub mod json;
pub mod relief;
pub mod svg;
pub mod wyoming;

use axum::http::{HeaderMap, StatusCode, header};
use serde::Deserialize;
use utoipa::IntoParams;

use crate::api::error::Problem;
use crate::api::wire::EllipseOutput;

/// `application/json`.
pub const JSON: &str = "application/json";
/// `text/csv`.
pub const CSV: &str = "text/csv";
/// GeoJSON, RFC 7946.
pub const GEO_JSON: &str = "application/geo+json";
/// Newline-delimited JSON: one JSON object per line.
pub const NDJSON: &str = "application/x-ndjson";
/// An SVG image.
pub const SVG: &str = "image/svg+xml";

/// Formats a response can be sent in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum Format {
    /// `application/json`.
    Json,
    /// `text/csv` with a header row (trajectories).
    Csv,
    /// `application/geo+json`, RFC 7946.
    Geojson,
    /// `application/x-ndjson`: one JSON object per line, streamed (batches).
    Ndjson,
    /// `image/svg+xml`: a plot of the answer.
    Svg,
}

/// The `format` query parameter, which overrides the `Accept` header.
#[derive(Debug, Deserialize, IntoParams)]
#[into_params(parameter_in = Query)]
pub struct FormatQuery {
    /// Output format; without it the `Accept` header decides (JSON by default).
    pub format: Option<Format>,
}

impl Format {
    /// The value of the `format` query parameter that asks for this format.
    pub fn name(self) -> &'static str {
        match self {
            Self::Json => "json",
            Self::Csv => "csv",
            Self::Geojson => "geojson",
            Self::Ndjson => "ndjson",
            Self::Svg => "svg",
        }
    }

    /// The media type of this format.
    pub fn media_type(self) -> &'static str {
        match self {
            Self::Json => JSON,
            Self::Csv => CSV,
            Self::Geojson => GEO_JSON,
            Self::Ndjson => NDJSON,
            Self::Svg => SVG,
        }
    }

    /// The format asked for by the query string, else by the `Accept` header, among `offered`
    /// (the first of which is the default).
    pub fn negotiate(query: Option<&str>, headers: &HeaderMap, offered: &[Self]) -> Result<Self, Problem> {
        let names = || offered.iter().map(|f| f.media_type()).collect::<Vec<_>>().join(", ");
        let query: FormatQuery = serde_urlencoded::from_str(query.unwrap_or_default())
            .map_err(|error| Problem::new(StatusCode::BAD_REQUEST, format!("invalid query string: {error}")))?;
        if let Some(format) = query.format {
            return if offered.contains(&format) {
                Ok(format)
            } else {
                Err(Problem::new(StatusCode::BAD_REQUEST, format!("this operation answers in {} only", names())))
            };
        }
        let Some(accept) = headers.get(header::ACCEPT) else {
            return Ok(offered[0]);
        };
        let accept = accept.to_str().unwrap_or_default();
        Self::from_accept(accept, offered).ok_or_else(|| {
            Problem::new(
                StatusCode::NOT_ACCEPTABLE,
                format!("cannot answer in `{accept}`: this operation answers in {}", names()),
            )
        })
    }

    /// The best of `offered` in an `Accept` header, honouring q-values; wildcards pick the
    /// first offered that fits; `None` if none fits.
    fn from_accept(accept: &str, offered: &[Self]) -> Option<Self> {
        let mut best: Option<(f32, Self)> = None;
        for range in accept.split(',') {
            let mut parts = range.split(';');
            let media = parts.next().unwrap_or_default().trim().to_ascii_lowercase();
            let q = parts
                .filter_map(|p| p.trim().strip_prefix("q=").and_then(|q| q.trim().parse::<f32>().ok()))
                .next()
                .unwrap_or(1.0);
            let fits = |format: &&Self| {
                let (kind, _) = format.media_type().split_once('/').unwrap_or_default();
                media == "*/*" || media == format.media_type() || media == format!("{kind}/*")
            };
            let Some(format) = offered.iter().find(fits) else {
                continue;
            };
            if q > 0.0 && best.is_none_or(|(best_q, _)| q > best_q) {
                best = Some((q, *format));
            }
        }
        best.map(|(_, format)| format)
    }
}

/// The outline of `ellipse` around `center` (east, north, m), as 97 points (the last repeating the
/// first).
pub fn ellipse_outline(center: (f64, f64), ellipse: &EllipseOutput) -> Vec<(f64, f64)> {
    let (sin, cos) = ellipse.orientation_deg.to_radians().sin_cos();
    (0..=96)
        .map(|k| {
            let a = std::f64::consts::TAU * f64::from(k) / 96.0;
            let (major, minor) = (ellipse.semi_major_m * a.cos(), ellipse.semi_minor_m * a.sin());
            // The major axis points `orientation_deg` clockwise from north.
            (center.0 + major * sin + minor * cos, center.1 + major * cos - minor * sin)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn accept_headers_pick_the_preferred_format() {
        let all = [Format::Json, Format::Csv, Format::Geojson];
        assert_eq!(Format::from_accept("text/csv", &all), Some(Format::Csv));
        assert_eq!(Format::from_accept("application/json, text/csv", &all), Some(Format::Json));
        assert_eq!(Format::from_accept("application/json;q=0.5, text/csv", &all), Some(Format::Csv));
        assert_eq!(Format::from_accept("application/geo+json", &all), Some(Format::Geojson));
        assert_eq!(Format::from_accept("*/*", &all), Some(Format::Json));
        assert_eq!(Format::from_accept("application/*", &all), Some(Format::Json));
        assert_eq!(Format::from_accept("text/*", &all), Some(Format::Csv));
        assert_eq!(Format::from_accept("text/csv;q=0", &all), None);
        assert_eq!(Format::from_accept("application/xml", &all), None);
        assert_eq!(Format::from_accept("text/csv", &[Format::Json, Format::Geojson]), None);
    }
}
