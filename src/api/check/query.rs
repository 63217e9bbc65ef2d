//! Query strings of the GET-style parameters (`/v1/terrain/elevation`, a GRIB2 body's point): the
//! name-value pairs and a parameter's degrees, each problem a 400 naming the parameter.

use axum::http::StatusCode;

use crate::api::error::Problem;

/// A 400 problem with `detail`.
pub fn bad(detail: String) -> Problem {
    Problem::new(StatusCode::BAD_REQUEST, detail)
}

/// The name-value pairs of `query`, in order.
pub fn pairs(query: Option<&str>) -> Result<Vec<(String, String)>, Problem> {
    serde_urlencoded::from_str(query.unwrap_or_default()).map_err(|error| bad(format!("invalid query string: {error}")))
}

/// The degrees of parameter `name`, within [-`range`, `range`].
pub fn degrees(name: &str, value: &str, range: f64) -> Result<f64, Problem> {
    let degrees = value
        .trim()
        .parse::<f64>()
        .ok()
        .filter(|d| d.is_finite())
        .ok_or_else(|| bad(format!("{name} must be a number of degrees, not `{value}`")))?;
    if !(-range..=range).contains(&degrees) {
        return Err(bad(format!("{name} must be in [-{range}, {range}] degrees, not {degrees}")));
    }
    Ok(degrees)
}
