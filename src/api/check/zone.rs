//! A request's drop zone: its vertices in either form (points, local or geodetic, or a GeoJSON
//! Polygon), located in the request's frame and checked as a simple polygon.

use nalgebra::Vector2;

use super::fields::FieldProblems;
use super::position::{Horizontal, ground_point, locate};

use crate::api::error::FieldProblem;
use crate::api::geodesy::{GeoPoint, Placement};
use crate::api::wire::{DropZoneInput, ZonePolygonInput};
use crate::ballistics::zone::{DropZone, MAX_VERTICES};

/// Where the zone's problems are reported.
const POINTER: &str = "/drop_zone";
/// Most positions a ring may list: the vertices and a closing one.
const MAX_POSITIONS: usize = MAX_VERTICES + 1;

/// The optional `drop_zone` of a request, its vertices read, located once the frame is known.
pub struct ZoneRequest(Option<Ring>);

enum Ring {
    /// Each vertex with its pointer, in the form given.
    Points(Vec<(String, Horizontal)>),
    /// A GeoJSON ring's vertices (the closing position dropped).
    Geodetic(Vec<GeoPoint>),
}

impl TryFrom<Option<&DropZoneInput>> for ZoneRequest {
    type Error = FieldProblems;

    fn try_from(input: Option<&DropZoneInput>) -> Result<Self, FieldProblems> {
        let ring = match input {
            None => return Ok(Self(None)),
            Some(DropZoneInput::Points(zone)) => {
                if zone.points.len() > MAX_POSITIONS {
                    return Err(too_many(&format!("{POINTER}/points"), zone.points.len()));
                }
                let (points, problems): (Vec<_>, Vec<_>) = zone
                    .points
                    .iter()
                    .enumerate()
                    .map(|(i, point)| {
                        let pointer = format!("{POINTER}/points/{i}");
                        ground_point(&pointer, point).map(|h| (pointer, h))
                    })
                    .partition(Result::is_ok);
                if !problems.is_empty() {
                    return Err(problems.into_iter().filter_map(Result::err).flatten().collect());
                }
                Ring::Points(points.into_iter().filter_map(Result::ok).collect())
            }
            Some(DropZoneInput::Polygon(polygon)) => Ring::Geodetic(geojson_ring(polygon)?),
        };
        Ok(Self(Some(ring)))
    }
}

impl ZoneRequest {
    /// The zone in the frame of `placement`, when the request gave one.
    pub fn locate(&self, placement: &Placement) -> Result<Option<DropZone>, FieldProblems> {
        let Some(ring) = &self.0 else {
            return Ok(None);
        };
        let local: Vec<Vector2<f64>> = match ring {
            Ring::Points(points) => points
                .iter()
                .map(|(pointer, point)| locate(pointer, point, placement.frame.as_ref()))
                .collect::<Result<_, _>>()?,
            Ring::Geodetic(points) => {
                let Some(frame) = &placement.frame else {
                    return Err(vec![FieldProblem::new(
                        POINTER,
                        "a GeoJSON zone is geodetic: it needs a frame on the earth (a geodetic release or target, or \
                         an origin)",
                    )]);
                };
                points
                    .iter()
                    .map(|&point| {
                        let (east, north) = frame.to_local(point);
                        Vector2::new(east, north)
                    })
                    .collect()
            }
        };
        DropZone::new(&local).map(Some).map_err(|error| vec![FieldProblem::new(POINTER, error.to_string())])
    }
}

fn too_many(pointer: &str, count: usize) -> FieldProblems {
    vec![FieldProblem::new(
        pointer,
        format!("a drop zone has at most {MAX_VERTICES} vertices (and a closing one), got {count} positions"),
    )]
}

/// The vertices of a GeoJSON Polygon's one ring, its closing position dropped.
fn geojson_ring(polygon: &ZonePolygonInput) -> Result<Vec<GeoPoint>, FieldProblems> {
    let pointer = format!("{POINTER}/coordinates");
    let ring = match polygon.coordinates.as_slice() {
        [ring] => ring,
        [] => return Err(vec![FieldProblem::new(pointer.as_str(), "needs the zone's outer ring")]),
        [_, ..] => {
            return Err(vec![FieldProblem::new(
                format!("{pointer}/1"),
                "a drop zone has no holes: give its outer ring only",
            )]);
        }
    };
    let pointer = format!("{pointer}/0");
    if ring.len() > MAX_POSITIONS {
        return Err(too_many(&pointer, ring.len()));
    }
    if ring.len() < 4 || ring.first() != ring.last() {
        return Err(vec![FieldProblem::new(
            pointer.as_str(),
            "a GeoJSON ring lists at least 4 positions and is closed: its last position repeats its first (RFC \
             7946, 3.1.6)",
        )]);
    }
    let mut problems = Vec::new();
    let mut points = Vec::with_capacity(ring.len() - 1);
    for (i, position) in ring[..ring.len() - 1].iter().enumerate() {
        let at = format!("{pointer}/{i}");
        match position.as_slice() {
            [lon, lat] | [lon, lat, _] => match GeoPoint::new(&at, *lat, *lon) {
                Ok(point) => points.push(point),
                // At the position's elements: the longitude first, then the latitude.
                Err(found) => problems.extend(found.into_iter().map(|problem| {
                    let element = if problem.pointer.as_str().ends_with("/lat_deg") { 1 } else { 0 };
                    FieldProblem::new(format!("{at}/{element}"), problem.detail)
                })),
            },
            _ => problems.push(FieldProblem::new(
                at.as_str(),
                "a GeoJSON position is [lon_deg, lat_deg] (an altitude may follow)",
            )),
        }
    }
    if problems.is_empty() { Ok(points) } else { Err(problems) }
}
