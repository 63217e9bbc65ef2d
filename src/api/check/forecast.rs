//! The query of `POST /v1/soundings` with a GRIB2 body: `lat_deg` and `lon_deg` (required),
//! `valid_time` (RFC 3339, optional), each given once and nothing else; otherwise a 400 naming
//! the parameter.

use serde::Deserialize;
use utoipa::IntoParams;

use super::query::{bad, degrees, pairs};
use crate::api::error::Problem;
use crate::forecast::time::{self, Seconds};

/// The query parameters of a GRIB2 body (the Wyoming table takes none).
#[derive(Debug, Clone, Deserialize, IntoParams)]
#[into_params(parameter_in = Query)]
pub struct ForecastQuery {
    /// Latitude of the drop, WGS84 degrees north, [-90, 90] (required with a GRIB2 body).
    #[param(minimum = -90.0, maximum = 90.0, example = 39.74)]
    pub lat_deg: Option<f64>,
    /// Longitude of the drop, WGS84 degrees east, [-180, 180] (required with a GRIB2 body).
    #[param(minimum = -180.0, maximum = 180.0, example = -104.99)]
    pub lon_deg: Option<f64>,
    /// The valid time to read, RFC 3339 (required when the file holds several; it must be one of them exactly).
    #[param(example = "2018-09-17T00:00:00Z")]
    pub valid_time: Option<String>,
}

/// The point and valid time a GRIB2 body is read at.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForecastPoint {
    /// Latitude, degrees.
    pub lat_deg: f64,
    /// Longitude, degrees.
    pub lon_deg: f64,
    /// The valid time asked for, if one was.
    pub valid_time: Option<Seconds>,
}

/// The point and valid time of the query string `query`.
pub fn point(query: Option<&str>) -> Result<ForecastPoint, Problem> {
    let (mut lat, mut lon, mut valid) = (None, None, None);
    for (name, value) in &pairs(query)? {
        let seen = match name.as_str() {
            "lat_deg" => lat.replace(degrees(name, value, 90.0)?).is_some(),
            "lon_deg" => lon.replace(degrees(name, value, 180.0)?).is_some(),
            "valid_time" => {
                let (seconds, fraction) = time::parse(value).ok_or_else(|| {
                    bad(format!("valid_time must be an RFC 3339 time such as 2018-09-17T00:00:00Z, not `{value}`"))
                })?;
                if fraction != 0.0 {
                    return Err(bad(format!(
                        "valid_time must be a whole second: forecast files hold no fractions (`{value}`)"
                    )));
                }
                valid.replace(seconds).is_some()
            }
            other => {
                return Err(bad(format!(
                    "unknown query parameter `{other}`: a GRIB2 body takes lat_deg, lon_deg and valid_time"
                )));
            }
        };
        if seen {
            return Err(bad(format!("{name} is given twice")));
        }
    }
    match (lat, lon) {
        (Some(lat_deg), Some(lon_deg)) => Ok(ForecastPoint { lat_deg, lon_deg, valid_time: valid }),
        (None, _) => Err(bad("lat_deg is missing: a GRIB2 body is read at lat_deg and lon_deg, WGS84 degrees".into())),
        (_, None) => Err(bad("lon_deg is missing: a GRIB2 body is read at lat_deg and lon_deg, WGS84 degrees".into())),
    }
}

#[cfg(test)]
mod tests {
    use axum::http::StatusCode;

    use super::*;

    #[test]
    fn each_parameter_is_checked_and_named() {
        let point = point(Some("lat_deg=39.74&lon_deg=-104.99&valid_time=2018-09-17T00:00:00Z")).unwrap();
        assert_eq!((point.lat_deg, point.lon_deg), (39.74, -104.99));
        assert_eq!(point.valid_time, time::parse("2018-09-17T00:00:00Z").map(|t| t.0));
        for (query, named) in [
            ("lon_deg=1", "lat_deg is missing"),
            ("lat_deg=1", "lon_deg is missing"),
            ("lat_deg=x&lon_deg=1", "lat_deg must be a number"),
            ("lat_deg=91&lon_deg=1", "lat_deg must be in"),
            ("lat_deg=1&lon_deg=1&lat_deg=2", "lat_deg is given twice"),
            ("lat_deg=1&lon_deg=1&valid_time=tomorrow", "valid_time must be an RFC 3339"),
            ("lat_deg=1&lon_deg=1&valid_time=2018-09-17T00:00:00.5Z", "valid_time must be a whole second"),
            ("lat_deg=1&lon_deg=1&level=850", "unknown query parameter `level`"),
        ] {
            let problem = super::point(Some(query)).unwrap_err();
            assert_eq!(problem.status(), StatusCode::BAD_REQUEST);
            assert!(problem.document().detail.contains(named), "{query}: {:?}", problem.document().detail);
        }
    }
}
