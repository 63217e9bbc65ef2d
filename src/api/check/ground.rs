//! `"ground": "terrain"` checked: the loaded models, a position on the earth, the reference
//! elevation under the frame's origin, and the release above the terrain under it.

use std::sync::Arc;

use super::fields::FieldProblems;
use crate::api::error::FieldProblem;
use crate::api::geodesy::{GeoPoint, LocalFrame};
use crate::api::surface::FrameSurface;
use crate::api::wire::{GroundName, ScenarioFields};
use crate::ballistics::ground::Ground;
use crate::ballistics::{GroundError, Scenario};
use crate::terrain::{Lookup, Terrain};

/// The terrain a request lands on and the reference elevation it gives the frame.
pub struct Reference {
    /// The loaded models.
    pub terrain: Arc<Terrain>,
    /// The terrain's height under the frame's origin above mean sea level, m.
    pub elevation_m: f64,
}

/// What a request says about its ground: what it lands on, the models the operation can land
/// on, the plane's elevation it gave, and the frame's origin on the earth (its pointer and
/// point; `None` when it has no position on the earth, then `needs` says what to give).
pub struct Asked<'a> {
    /// The ground asked for.
    pub ground: Option<GroundName>,
    /// The elevation models the operation lands on.
    pub terrain: Option<&'a Arc<Terrain>>,
    /// The plane's elevation the request gave.
    pub ground_elevation_m: Option<f64>,
    /// The frame's origin: its pointer and the point (`None` inside when it is invalid, which
    /// is reported where positions are checked).
    pub origin: Option<(&'static str, Option<GeoPoint>)>,
    /// What to give when there is no origin, in words.
    pub needs: &'static str,
}

/// The reference of `fields` when they ask for `"ground": "terrain"`, or why it cannot be had.
pub fn reference(fields: &ScenarioFields<'_>) -> Result<Option<Reference>, FieldProblems> {
    let position = &fields.release.position;
    let origin = match (fields.origin, position.lat_deg, position.lon_deg) {
        (Some(origin), _, _) => Some(("/origin", GeoPoint::new("/origin", origin.lat_deg, origin.lon_deg).ok())),
        (None, Some(lat), Some(lon)) => Some(("/release/position", GeoPoint::new("/release/position", lat, lon).ok())),
        (None, _, _) => None,
    };
    reference_of(Asked {
        ground: fields.ground,
        terrain: fields.terrain,
        ground_elevation_m: fields.ground_elevation_m,
        origin,
        needs: "give the release's lat_deg and lon_deg, or an origin",
    })
}

/// The reference `asked` for when it is `"ground": "terrain"`, or why it cannot be had.
pub fn reference_of(asked: Asked<'_>) -> Result<Option<Reference>, FieldProblems> {
    if asked.ground.unwrap_or_default() == GroundName::Plane {
        return Ok(None);
    }
    let Some(terrain) = asked.terrain else {
        return Err(vec![FieldProblem::new(
            "/ground",
            "this operation does not land on terrain yet: leave out ground or give \"plane\"",
        )]);
    };
    let mut problems = Vec::new();
    if terrain.is_empty() {
        problems.push(FieldProblem::new(
            "/ground",
            "no elevation model is loaded on this server (it starts with --terrain PATH to load some): \"terrain\" \
             cannot be used",
        ));
    }
    if asked.ground_elevation_m.is_some() {
        problems.push(FieldProblem::new(
            "/ground_elevation_m",
            "not with \"ground\": \"terrain\": the terrain under the frame's origin gives the reference elevation",
        ));
    }
    let Some((pointer, origin)) = asked.origin else {
        problems
            .push(FieldProblem::new("/ground", format!("\"terrain\" needs a position on the earth: {}", asked.needs)));
        return Err(problems);
    };
    if !problems.is_empty() {
        return Err(problems);
    }
    // An invalid latitude or longitude is reported where the position is checked.
    let Some(origin) = origin else {
        return Ok(Some(Reference { terrain: terrain.clone(), elevation_m: 0.0 }));
    };
    let elevation_m = match terrain.at(origin.lat_deg, origin.lon_deg) {
        Lookup::Found(found) => found.height_msl_m,
        lookup => return Err(vec![FieldProblem::new(pointer, off_terrain(lookup, origin))]),
    };
    Ok(Some(Reference { terrain: terrain.clone(), elevation_m }))
}

/// The terrain of `reference` as the ground of `frame`.
pub fn surface(frame: LocalFrame, reference: &Reference) -> Ground {
    Ground::Terrain(Arc::new(FrameSurface::new(reference.terrain.clone(), frame, reference.elevation_m)))
}

/// Why `point` has no terrain, in words.
fn off_terrain(lookup: Lookup, point: GeoPoint) -> String {
    let (lat, lon) = (point.lat_deg, point.lon_deg);
    match lookup {
        Lookup::Void { .. } => format!("the elevation model has a void at ({lat}, {lon}): no terrain height there"),
        _ => format!("({lat}, {lon}) is outside every elevation model loaded (GET /v1/terrain lists them)"),
    }
}

/// `scenario` in `frame` falling onto the terrain of `reference`.
pub fn onto_terrain(scenario: Scenario, frame: LocalFrame, reference: &Reference) -> Result<Scenario, FieldProblems> {
    let release = scenario.position();
    scenario.on_ground(surface(frame, reference)).map_err(|error| {
        let detail = match error {
            GroundError::Off(off) => {
                let point = frame.to_geodetic(off.east_m, off.north_m);
                let lookup = if off.void { Lookup::Void { model: 0 } } else { Lookup::Outside };
                format!("the release is not over the terrain: {}", off_terrain(lookup, point))
            }
            GroundError::NotAbove { terrain_m } => format!(
                "the release at {:.2} m above the reference plane is at or below the terrain under it, {:.2} m above \
                 it ({:.2} m above mean sea level)",
                release.z,
                terrain_m,
                terrain_m + reference.elevation_m
            ),
        };
        vec![FieldProblem::new("/release/position", detail)]
    })
}
