//! The point of `GET /v1/terrain/elevation` from its query string: each parameter given once, a
//! number of degrees within its range, nothing else; otherwise a 400 naming the parameter.

use axum::http::StatusCode;

use crate::api::error::Problem;
use crate::api::wire::TerrainPoint;

/// The point the query string `query` names.
pub fn point(query: Option<&str>) -> Result<TerrainPoint, Problem> {
    let bad = |detail: String| Problem::new(StatusCode::BAD_REQUEST, detail);
    let pairs: Vec<(String, String)> = serde_urlencoded::from_str(query.unwrap_or_default())
        .map_err(|error| bad(format!("invalid query string: {error}")))?;
    let (mut lat, mut lon) = (None, None);
    for (name, value) in &pairs {
        let (slot, range) = match name.as_str() {
            "lat_deg" => (&mut lat, 90.0),
            "lon_deg" => (&mut lon, 180.0),
            other => return Err(bad(format!("unknown query parameter `{other}`: give lat_deg and lon_deg"))),
        };
        if slot.is_some() {
            return Err(bad(format!("{name} is given twice")));
        }
        let degrees = value
            .trim()
            .parse::<f64>()
            .ok()
            .filter(|d| d.is_finite())
            .ok_or_else(|| bad(format!("{name} must be a number of degrees, not `{value}`")))?;
        if !(-range..=range).contains(&degrees) {
            return Err(bad(format!("{name} must be in [-{range}, {range}] degrees, not {degrees}")));
        }
        *slot = Some(degrees);
    }
    match (lat, lon) {
        (Some(lat_deg), Some(lon_deg)) => Ok(TerrainPoint { lat_deg, lon_deg }),
        (None, _) => Err(bad("lat_deg is missing: give lat_deg and lon_deg, WGS84 degrees".into())),
        (_, None) => Err(bad("lon_deg is missing: give lat_deg and lon_deg, WGS84 degrees".into())),
    }
}
