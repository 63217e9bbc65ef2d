//! The loaded elevation models and the terrain at a point into their answers.

use crate::api::check::scenario::CheckedScenario;
use crate::api::geodesy::Placement;
use crate::api::wire::{
    ElevationResponse, FeatureCollectionType, FeatureType, PolygonType, Rectangle, TerrainModel,
    TerrainModelProperties, TerrainModels, TerrainOutput, TerrainPoint,
};
use crate::ballistics::{Impact, Scenario};
use crate::terrain::{Elevation, Grid, Lookup, Sampling, Terrain};

/// The models as a GeoJSON FeatureCollection, a Polygon each.
pub fn models(terrain: &Terrain) -> TerrainModels {
    TerrainModels {
        kind: FeatureCollectionType::FeatureCollection,
        features: terrain.models().iter().map(model).collect(),
    }
}

/// One model as a GeoJSON Feature.
fn model(grid: &Grid) -> TerrainModel {
    let b = grid.bounds();
    let (west, south, east, north) = (b.west_deg, b.south_deg, b.east_deg, b.north_deg);
    let (resolution_east_m, resolution_north_m) = grid.cell_m();
    let (columns, rows) = grid.size();
    let range = grid.height_range();
    TerrainModel {
        kind: FeatureType::Feature,
        geometry: Rectangle {
            kind: PolygonType::Polygon,
            coordinates: vec![vec![[west, south], [east, south], [east, north], [west, north], [west, south]]],
        },
        properties: TerrainModelProperties {
            file: grid.name().to_owned(),
            resolution_east_m,
            resolution_north_m,
            min_elevation_msl_m: range.map(|(low, _)| low),
            max_elevation_msl_m: range.map(|(_, high)| high),
            columns,
            rows,
            sampling: match grid.sampling() {
                Sampling::Area => "area",
                Sampling::Point => "point",
            }
            .to_owned(),
        },
    }
}

/// The terrain `found` at `point`, from a model of `terrain`.
pub fn elevation(terrain: &Terrain, point: TerrainPoint, found: Elevation) -> ElevationResponse {
    ElevationResponse {
        lat_deg: point.lat_deg,
        lon_deg: point.lon_deg,
        elevation_msl_m: found.height_msl_m,
        model: terrain.models().get(found.model).map(|grid| grid.name().to_owned()).unwrap_or_default(),
        slope_deg: found.slope_deg,
        aspect_deg: found.aspect_deg,
    }
}

/// The terrain a fall of `checked` met: under its release and at `impact`, with how close it
/// passed a ridge (`ridge_clearance_m`); none on the plane.
pub fn fall(checked: &CheckedScenario, impact: &Impact, ridge_clearance_m: Option<f64>) -> Option<TerrainOutput> {
    met(checked.terrain.as_deref(), &checked.placement, &checked.scenario, impact, ridge_clearance_m)
}

/// The terrain of `terrain` a fall of `scenario` placed by `placement` met: under its release
/// and at `impact`, with how close it passed a ridge; none on the plane or without a frame.
pub fn met(
    terrain: Option<&Terrain>,
    placement: &Placement,
    scenario: &Scenario,
    impact: &Impact,
    ridge_clearance_m: Option<f64>,
) -> Option<TerrainOutput> {
    let terrain = terrain?;
    let frame = placement.frame?;
    let point = frame.to_geodetic(impact.at.position.x, impact.at.position.y);
    let Lookup::Found(found) = terrain.at(point.lat_deg, point.lon_deg) else {
        return None;
    };
    let grid = terrain.models().get(found.model)?;
    let (cell_east_m, cell_north_m) = grid.cell_m();
    Some(TerrainOutput {
        model: grid.name().to_owned(),
        cell_east_m,
        cell_north_m,
        release_height_above_terrain_m: scenario.height_m() - scenario.ground_under_release_m(),
        impact_terrain_msl_m: found.height_msl_m,
        impact_slope_deg: found.slope_deg,
        impact_aspect_deg: found.aspect_deg,
        ridge_clearance_m,
    })
}
