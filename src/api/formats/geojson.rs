//! GeoJSON (RFC 7946) views of a trajectory and of a release plan, for map frontends.
//!
//! Positions are `[longitude, latitude, altitude above mean sea level]`, longitude first as the
//! RFC says. Features carry simplestyle properties (`marker-color`, `stroke`) that geojson.io
//! and many viewers draw.

use axum::http::StatusCode;
use axum::response::Response;
use serde::Serialize;
use serde_json::{Map, Value, json};
use utoipa::ToSchema;

use super::ellipse_outline;
use super::svg::release_ellipses;
use crate::api::error::{FieldProblem, Problem};
use crate::api::geodesy::{GeoPoint, LocalFrame};
use crate::api::wire::{ImpactResponse, PointOutput, PositionOutput, ReleasePointResponse, SampleOutput, StageOutput};

/// A feature collection as a GeoJSON answer.
pub fn response(collection: FeatureCollection) -> Response {
    super::json::body(&collection, super::GEO_JSON)
}

/// `FeatureCollection`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, ToSchema)]
pub enum FeatureCollectionType {
    /// The only value.
    FeatureCollection,
}

/// `Feature`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, ToSchema)]
pub enum FeatureType {
    /// The only value.
    Feature,
}

/// A GeoJSON geometry: positions are [longitude, latitude, altitude above mean sea level].
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
#[serde(tag = "type")]
pub enum Geometry {
    /// One position.
    Point {
        /// [longitude deg, latitude deg, altitude m].
        #[schema(example = json!([8.5417, 47.3769, 608.0]))]
        coordinates: [f64; 3],
    },
    /// A line through positions.
    LineString {
        /// [longitude deg, latitude deg, altitude m] positions.
        #[schema(example = json!([[8.5417, 47.3769, 608.0], [8.5440, 47.3771, 408.0]]))]
        coordinates: Vec<[f64; 3]>,
    },
    /// An area: its outer ring, closed, counter-clockwise.
    Polygon {
        /// One ring of [longitude deg, latitude deg, altitude m] positions, the last repeating
        /// the first.
        #[schema(example = json!([[[8.5417, 47.3769, 408.0], [8.5430, 47.3769, 408.0], [8.5430, 47.3778, 408.0], [8.5417, 47.3769, 408.0]]]))]
        coordinates: Vec<Vec<[f64; 3]>>,
    },
    /// Areas in parts: per part its outer ring, closed, counter-clockwise, then its holes,
    /// closed, clockwise.
    MultiPolygon {
        /// Per part, its rings of [longitude deg, latitude deg, altitude m] positions, the last
        /// of each repeating its first.
        #[schema(example = json!([[[[8.5417, 47.3769, 558.0], [8.5430, 47.3769, 558.0], [8.5430, 47.3778, 558.0], [8.5417, 47.3769, 558.0]]]]))]
        coordinates: Vec<Vec<Vec<[f64; 3]>>>,
    },
}

/// A GeoJSON feature.
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
#[schema(example = json!({
    "type": "Feature",
    "geometry": {"type": "Point", "coordinates": [8.5440, 47.3771, 408.0]},
    "properties": {"kind": "impact", "model": "numerical", "time_of_fall_s": 8.19, "marker-color": "#d62728"}
}))]
pub struct Feature {
    /// `Feature`.
    #[serde(rename = "type")]
    pub kind: FeatureType,
    /// Where it is.
    pub geometry: Geometry,
    /// What it is: `kind` (release, impact, trajectory, target, release_point, predicted_impact,
    /// run_in, stage, drop_zone, ellipse_2sigma, bundle_impact, aimed_impact, acceptability_region)
    /// and the figures that go with it, in the units of the JSON responses.
    #[schema(value_type = Object)]
    pub properties: Map<String, Value>,
}

/// A GeoJSON feature collection.
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
pub struct FeatureCollection {
    /// `FeatureCollection`.
    #[serde(rename = "type")]
    pub kind: FeatureCollectionType,
    /// The features.
    pub features: Vec<Feature>,
}

fn no_geodetic_frame() -> Problem {
    Problem::invalid(vec![FieldProblem::new(
        "/origin",
        "GeoJSON needs positions on the earth: give the reference point as lat_deg/lon_deg, or an origin",
    )])
}

fn position(p: &PositionOutput) -> Result<[f64; 3], Problem> {
    match (p.lon_deg, p.lat_deg) {
        (Some(lon), Some(lat)) => Ok([lon, lat, p.altitude_msl_m]),
        _ => Err(no_geodetic_frame()),
    }
}

fn feature(geometry: Geometry, properties: Value) -> Feature {
    let properties = match properties {
        Value::Object(map) => map,
        _ => Map::new(),
    };
    Feature { kind: FeatureType::Feature, geometry, properties }
}

fn point(p: &PositionOutput, properties: Value) -> Result<Feature, Problem> {
    Ok(feature(Geometry::Point { coordinates: position(p)? }, properties))
}

/// The 2-sigma ellipses of a release plan (each bundle's, else the cargo's) as polygons on the
/// ground, each with its bundle (none for one cargo) and its probability.
fn ellipses(plan: &ReleasePointResponse) -> Result<Vec<Feature>, Problem> {
    let mut features = Vec::new();
    let ellipses: Vec<_> = release_ellipses(plan).collect();
    if ellipses.is_empty() {
        return Ok(features);
    }
    let frame = match &plan.frame {
        Some(frame) => LocalFrame::new(
            GeoPoint::new("/origin", frame.lat_deg, frame.lon_deg).map_err(Problem::invalid)?,
            frame.ground_elevation_m,
        ),
        None => return Err(no_geodetic_frame()),
    };
    let bundled = plan.stick.as_ref().is_some_and(|stick| stick.bundles.iter().any(|b| b.dispersion.is_some()));
    for (k, (mean, ellipse)) in ellipses.into_iter().enumerate() {
        let mut ring: Vec<[f64; 3]> = ellipse_outline((mean.east_m, mean.north_m), ellipse)
            .into_iter()
            .map(|(east, north)| {
                let at = frame.to_geodetic(east, north);
                [at.lon_deg, at.lat_deg, mean.altitude_msl_m]
            })
            .collect();
        // Counter-clockwise, as RFC 7946 asks of an outer ring: the outline turns clockwise.
        ring.reverse();
        features.push(feature(
            Geometry::Polygon { coordinates: vec![ring] },
            json!({
                "kind": "ellipse_2sigma", "bundle": bundled.then_some(k), "probability": ellipse.probability,
                "semi_major_m": ellipse.semi_major_m, "semi_minor_m": ellipse.semi_minor_m,
                "orientation_deg": ellipse.orientation_deg, "stroke": "#ff7f0e", "fill-opacity": 0.0
            }),
        ));
    }
    Ok(features)
}

/// `ring` as GeoJSON positions at `altitude_msl_m`, closed (its first position repeated).
fn closed_ring(ring: &[PointOutput], altitude_msl_m: f64) -> Result<Vec<[f64; 3]>, Problem> {
    let mut positions = ring
        .iter()
        .map(|v| match (v.lon_deg, v.lat_deg) {
            (Some(lon), Some(lat)) => Ok([lon, lat, altitude_msl_m]),
            _ => Err(no_geodetic_frame()),
        })
        .collect::<Result<Vec<_>, _>>()?;
    positions.extend(positions.first().copied());
    Ok(positions)
}

/// The trajectory as a line, with the release and impact points.
pub fn trajectory(samples: &[SampleOutput], impact: &ImpactResponse) -> Result<FeatureCollection, Problem> {
    let coordinates = samples
        .iter()
        .map(|s| match (s.lon_deg, s.lat_deg) {
            (Some(lon), Some(lat)) => Ok([lon, lat, s.altitude_msl_m]),
            _ => Err(no_geodetic_frame()),
        })
        .collect::<Result<Vec<_>, _>>()?;
    let (Some(first), Some(release)) = (coordinates.first().copied(), samples.first()) else {
        return Err(Problem::new(StatusCode::INTERNAL_SERVER_ERROR, "a trajectory without samples"));
    };
    let times: Vec<f64> = samples.iter().map(|s| s.t_s).collect();
    let line = feature(
        Geometry::LineString { coordinates },
        json!({
            "kind": "trajectory", "model": impact.model, "time_of_fall_s": impact.time_of_fall_s,
            "times_s": times, "stroke": "#d62728", "stroke-width": 3
        }),
    );
    let release = feature(
        Geometry::Point { coordinates: first },
        json!({
            "kind": "release", "model": impact.model, "up_m": release.up_m, "speed_mps": release.speed_mps,
            "marker-color": "#1f77b4", "marker-symbol": "airport"
        }),
    );
    let landing = point(
        &impact.impact,
        json!({
            "kind": "impact", "model": impact.model, "time_of_fall_s": impact.time_of_fall_s,
            "impact_speed_mps": impact.impact_velocity.speed_mps, "impact_energy_j": impact.impact_energy_j,
            "impact_angle_deg": impact.impact_angle_deg, "marker-color": "#d62728", "marker-symbol": "cross"
        }),
    )?;
    let mut features = vec![line, release, landing];
    features.extend(stage_points(&impact.stages)?);
    Ok(FeatureCollection { kind: FeatureCollectionType::FeatureCollection, features })
}

/// The deployment and full-open points of the parachute stages.
fn stage_points(stages: &[StageOutput]) -> Result<Vec<Feature>, Problem> {
    let mut features = Vec::new();
    for stage in stages {
        if let (Some(at), Some(t)) = (&stage.deploy_position, stage.deploy_time_s) {
            let properties = json!({
                "kind": "deploy", "stage": stage.name, "deploy_time_s": t, "deploy_speed_mps": stage.deploy_speed_mps,
                "marker-color": "#9467bd", "marker-symbol": "triangle"
            });
            features.push(point(at, properties)?);
        }
        if let (Some(at), Some(t)) = (&stage.full_open_position, stage.full_open_time_s) {
            let properties = json!({
                "kind": "full_open", "stage": stage.name, "full_open_time_s": t, "height_lost_m": stage.height_lost_m,
                "peak_drag_force_n": stage.peak_drag_force_n, "marker-color": "#9467bd", "marker-symbol": "circle"
            });
            features.push(point(at, properties)?);
        }
    }
    Ok(features)
}

/// The target, the release point, the predicted impact, the run-in from the current position
/// (when given) to the release point, the stages, and with them the drop zone (a polygon), the
/// acceptability region (a multipolygon) and a stick's bundles' impacts and aimed point.
pub fn release_point(plan: &ReleasePointResponse) -> Result<FeatureCollection, Problem> {
    let mut features = vec![
        point(&plan.target, json!({"kind": "target", "marker-color": "#2ca02c", "marker-symbol": "star"}))?,
        point(
            &plan.release_point,
            json!({
                "kind": "release_point", "model": plan.model, "track_deg": plan.track_deg,
                "ground_speed_mps": plan.ground_speed_mps, "heading_deg": plan.heading_deg,
                "airspeed_mps": plan.airspeed_mps, "time_of_fall_s": plan.time_of_fall_s,
                "marker-color": "#1f77b4", "marker-symbol": "airport"
            }),
        )?,
        point(
            &plan.predicted_impact,
            json!({
                "kind": "predicted_impact", "miss_distance_m": plan.miss_distance_m,
                "impact_speed_mps": plan.impact_velocity.speed_mps, "impact_energy_j": plan.impact_energy_j,
                "marker-color": "#d62728", "marker-symbol": "cross"
            }),
        )?,
    ];
    if let Some(current) = &plan.current_position {
        features.push(feature(
            Geometry::LineString { coordinates: vec![position(current)?, position(&plan.release_point)?] },
            json!({
                "kind": "run_in", "distance_to_release_m": plan.distance_to_release_m,
                "time_to_release_s": plan.time_to_release_s, "cross_track_error_m": plan.cross_track_error_m,
                "stroke": "#1f77b4", "stroke-dasharray": "4"
            }),
        ));
    }
    features.extend(stage_points(&plan.stages)?);
    if let Some(zone) = &plan.drop_zone {
        let ring = closed_ring(&zone.vertices, plan.target.altitude_msl_m)?;
        let all = zone.probability_all_inside.map(|p| p.probability);
        features.push(feature(
            Geometry::Polygon { coordinates: vec![ring] },
            json!({
                "kind": "drop_zone", "area_m2": zone.area_m2, "nominal_inside": zone.nominal_inside,
                "probability_all_inside": all, "stroke": "#17becf", "fill": "#17becf", "fill-opacity": 0.15
            }),
        ));
    }
    if let Some(region) = &plan.acceptability_region {
        // The green-light points, at the release altitude.
        let altitude = plan.release_point.altitude_msl_m;
        let parts = region
            .parts
            .iter()
            .map(|part| {
                std::iter::once(&part.outer).chain(&part.holes).map(|ring| closed_ring(ring, altitude)).collect()
            })
            .collect::<Result<Vec<_>, _>>()?;
        features.push(feature(
            Geometry::MultiPolygon { coordinates: parts },
            json!({
                "kind": "acceptability_region", "probability": region.probability, "area_m2": region.area_m2,
                "spacing_m": region.spacing_m, "best_probability": region.best_probability,
                "stroke": "#2ca02c", "fill": "#2ca02c", "fill-opacity": 0.2
            }),
        ));
    }
    features.extend(ellipses(plan)?);
    if let Some(stick) = &plan.stick {
        for (k, bundle) in stick.bundles.iter().enumerate() {
            features.push(point(
                &bundle.impact,
                json!({
                    "kind": "bundle_impact", "bundle": k, "exit_s": bundle.exit_s,
                    "time_of_fall_s": bundle.time_of_fall_s, "marker-color": "#d62728", "marker-size": "small"
                }),
            )?);
        }
        if let Some(aimed) = &stick.aimed {
            features.push(point(
                &aimed.impact,
                json!({"kind": "aimed_impact", "aim": aimed.aim, "miss_distance_m": aimed.miss_distance_m}),
            )?);
        }
    }
    Ok(FeatureCollection { kind: FeatureCollectionType::FeatureCollection, features })
}
