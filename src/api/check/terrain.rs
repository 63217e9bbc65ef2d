//! The point of `GET /v1/terrain/elevation` from its query string: each parameter given once, a
//! number of degrees within its range, nothing else; otherwise a 400 naming the parameter.

use super::query::{bad, degrees, pairs};
use crate::api::error::Problem;
use crate::api::wire::TerrainPoint;

/// The point the query string `query` names.
pub fn point(query: Option<&str>) -> Result<TerrainPoint, Problem> {
    let (mut lat, mut lon) = (None, None);
    for (name, value) in &pairs(query)? {
        let (slot, range) = match name.as_str() {
            "lat_deg" => (&mut lat, 90.0),
            "lon_deg" => (&mut lon, 180.0),
            other => return Err(bad(format!("unknown query parameter `{other}`: give lat_deg and lon_deg"))),
        };
        if slot.is_some() {
            return Err(bad(format!("{name} is given twice")));
        }
        *slot = Some(degrees(name, value, range)?);
    }
    match (lat, lon) {
        (Some(lat_deg), Some(lon_deg)) => Ok(TerrainPoint { lat_deg, lon_deg }),
        (None, _) => Err(bad("lat_deg is missing: give lat_deg and lon_deg, WGS84 degrees".into())),
        (_, None) => Err(bad("lon_deg is missing: give lat_deg and lon_deg, WGS84 degrees".into())),
    }
}
