//! The OpenAPI document made exact where the derived schemas cannot be.
//!
//! The schemas derived from the request types say which fields exist and their types; this adds
//! what the server checks beyond that, so that a client generated from the document, or a
//! validator, accepts what the server accepts: the range of every number (from the same limits
//! the checks use), the sizes of lists and strings, the forms of which exactly one must be given,
//! the fields that belong to one mode, a batch item's request chosen by its `kind`, and the
//! formats each operation answers in. Requests never hold `null` (the server refuses it: leave
//! the field out), so no schema allows it.
//!
//! What stays unsaid is what JSON Schema cannot state: rules across fields (a height trigger
//! below the release height, the 11 km ceiling, weights matching members, two heights of one
//! point that disagree, a drop zone's ring that crosses itself or is not closed), work budgets
//! and the integrator's step limit.

use serde_json::{Map, Value, json};

use crate::api::catalogue;
use crate::api::check::fields;
use crate::api::formats::Format;
use crate::api::http::{batch, dispersion, release_point, trajectory};
use crate::api::openapi::examples;
use crate::api::wire::MAX_ITEMS;
use crate::ballistics::limits::{self, Limit};
use crate::ballistics::{
    MAX_KEPT_POINTS, MAX_SAMPLES, MIN_INTERVAL_S, MIN_SAMPLES, SIGMA_LIMITS, TARGET_RADIUS_M, atmosphere, parachute,
    sounding, stick, wind, zone,
};

/// The document of `api`, made exact for a server whose trajectories hold at most
/// `max_trajectory_points` samples.
pub fn exact(api: utoipa::openapi::OpenApi, max_trajectory_points: usize) -> Value {
    let mut document = serde_json::to_value(api).unwrap_or_default();
    strip_null(&mut document);
    let schemas = &mut document["components"]["schemas"];
    for (schema, property, keywords) in properties(max_trajectory_points) {
        if let Some(Value::Object(target)) = schemas.pointer_mut(&format!("/{schema}/properties/{property}")) {
            merge(target, keywords);
        }
    }
    for (schema, rules) in rules() {
        if let Some(Value::Object(target)) = schemas.get_mut(schema) {
            target.insert("allOf".into(), Value::Array(rules));
        }
    }
    batch_items(schemas);
    ensemble_members(schemas);
    for (path, formats) in [
        ("/v1/trajectory", &trajectory::FORMATS[..]),
        ("/v1/release-point", &release_point::FORMATS[..]),
        ("/v1/batch", &batch::FORMATS[..]),
        ("/v1/dispersion", &dispersion::FORMATS[..]),
    ] {
        offer(&mut document, path, formats);
    }
    document
}

/// `[min, max]` or `(min, max]` of a limit.
fn within(limit: Limit) -> Value {
    let lower = if limit.min_inclusive { "minimum" } else { "exclusiveMinimum" };
    json!({ lower: limit.min, "maximum": limit.max })
}

/// `[-max, max]`: a signed component whose magnitude `limit` bounds.
fn signed(limit: Limit) -> Value {
    json!({ "minimum": -limit.max, "maximum": limit.max })
}

/// `[min, max]`.
fn closed(min: f64, max: f64) -> Value {
    json!({ "minimum": min, "maximum": max })
}

/// A pattern for plain text ([`limits::is_plain_text`]): no character of the Basic Multilingual
/// Plane that the rule refuses, as ranges of `\uXXXX` (JSON Schema's regular expressions have no
/// Unicode categories without a flag; the few format characters beyond the plane, such as the
/// tags, are refused by the service all the same).
fn plain_text_pattern() -> String {
    let refused = |c: &char| !limits::is_plain_text(c.encode_utf8(&mut [0; 4]));
    let mut ranges: Vec<(u32, u32)> = Vec::new();
    for c in ('\0'..='\u{ffff}').filter(refused) {
        let code = u32::from(c);
        match ranges.last_mut() {
            Some((_, end)) if *end + 1 == code => *end = code,
            _ => ranges.push((code, code)),
        }
    }
    let class: String = ranges
        .iter()
        .map(
            |&(start, end)| {
                if start == end { format!("\\u{start:04x}") } else { format!("\\u{start:04x}-\\u{end:04x}") }
            },
        )
        .collect();
    format!("^[^{class}]*$")
}

/// A bearing, `[0, 360)` degrees.
fn bearing() -> Value {
    json!({ "minimum": 0, "exclusiveMaximum": 360 })
}

/// A list of `min` to `max` items.
fn items(min: usize, max: usize) -> Value {
    json!({ "minItems": min, "maxItems": max })
}

/// The keywords each property takes beyond its type: `(schema, property, keywords)`, the
/// requests' and a GeoJSON feature's open properties.
fn properties(max_trajectory_points: usize) -> Vec<(&'static str, &'static str, Value)> {
    let speed = limits::RELEASE_SPEED_MPS;
    let wind_speed = limits::WIND_SPEED_MPS;
    let horizontal = within(limits::HORIZONTAL_M);
    // An altitude is a height above a ground plane at an elevation: both ranges bound it.
    let (elevation, up) = (limits::GROUND_ELEVATION_M, limits::RELEASE_UP_M);
    let altitude = closed(elevation.min + up.min, elevation.max + up.max);
    let mut list = vec![
        ("PositionInput", "altitude_msl_m", altitude.clone()),
        ("AircraftInput", "altitude_msl_m", altitude),
        ("PositionInput", "east_m", horizontal.clone()),
        ("PositionInput", "north_m", horizontal.clone()),
        ("PositionInput", "lat_deg", closed(-90.0, 90.0)),
        ("PositionInput", "lon_deg", closed(-180.0, 180.0)),
        ("PositionInput", "up_m", within(limits::RELEASE_UP_M)),
        ("GroundPointInput", "east_m", horizontal.clone()),
        ("GroundPointInput", "north_m", horizontal.clone()),
        ("GroundPointInput", "lat_deg", closed(-90.0, 90.0)),
        ("GroundPointInput", "lon_deg", closed(-180.0, 180.0)),
        ("OriginInput", "lat_deg", closed(-90.0, 90.0)),
        ("OriginInput", "lon_deg", closed(-180.0, 180.0)),
        ("AircraftInput", "up_m", within(limits::RELEASE_UP_M)),
        ("VelocityVector", "east_mps", signed(speed)),
        ("VelocityVector", "north_mps", signed(speed)),
        ("VelocityVector", "up_mps", signed(speed)),
        ("CargoDrag", "mass_kg", within(limits::MASS_KG)),
        ("CargoDrag", "drag_coefficient", within(limits::DRAG_COEFFICIENT)),
        ("CargoDrag", "reference_area_m2", within(limits::REFERENCE_AREA_M2)),
        ("CargoDrag", "parachutes", items(1, parachute::MAX_STAGES)),
        ("CargoBallistic", "mass_kg", within(limits::MASS_KG)),
        ("CargoBallistic", "ballistic_coefficient_kg_m2", within(limits::BALLISTIC_COEFFICIENT_KG_M2)),
        ("CargoBallistic", "parachutes", items(1, parachute::MAX_STAGES)),
        (
            "ParachuteInput",
            "name",
            json!({"minLength": 1, "maxLength": parachute::MAX_NAME_CHARS, "pattern": plain_text_pattern()}),
        ),
        ("ParachuteInput", "drag_area_m2", within(parachute::DRAG_AREA_M2)),
        ("BatchItem", "id", json!({"pattern": plain_text_pattern()})),
        ("ParachuteInput", "drag_coefficient", within(limits::DRAG_COEFFICIENT)),
        ("ParachuteInput", "nominal_diameter_m", within(parachute::NOMINAL_DIAMETER_M)),
        ("ParachuteInput", "rate_of_descent_mps", within(parachute::RATE_OF_DESCENT_MPS)),
        ("ParachuteInput", "deploy_after_s", within(parachute::DEPLOY_AFTER_S)),
        ("ParachuteInput", "deploy_at_up_m", within(parachute::DEPLOY_AT_UP_M)),
        ("ParachuteInput", "deploy_at_height_above_terrain_m", within(parachute::DEPLOY_AT_HEIGHT_ABOVE_TERRAIN_M)),
        ("ParachuteInput", "line_stretch_s", within(parachute::LINE_STRETCH_S)),
        ("ParachuteInput", "inflation_time_s", within(parachute::INFLATION_TIME_S)),
        ("ParachuteInput", "fill_constant", within(parachute::FILL_CONSTANT)),
        ("ParachuteInput", "inflation_exponent", within(parachute::INFLATION_EXPONENT)),
        ("ParachuteInput", "opening_force_coefficient", within(parachute::OPENING_FORCE_COEFFICIENT)),
        ("ParachuteInput", "canopy", json!({"enum": catalogue::ids()})),
        ("ParachuteInput", "rated_mass_kg", within(parachute::RATED_MASS_KG)),
        ("ParachuteInput", "rated_density_kg_m3", within(parachute::RATED_DENSITY_KG_M3)),
        ("ParachuteInput", "rated_altitude_msl_m", within(parachute::RATED_ALTITUDE_MSL_M)),
        ("ParachuteInput", "count", json!({"minimum": 1, "maximum": parachute::MAX_CLUSTER})),
        ("ParachuteInput", "cluster_efficiency", within(parachute::CLUSTER_EFFICIENCY)),
        ("VelocityHeading", "indicated_airspeed_mps", within(speed)),
        ("AircraftHeading", "indicated_airspeed_mps", within(speed)),
        ("WindVector", "east_mps", signed(wind_speed)),
        ("WindVector", "north_mps", signed(wind_speed)),
        ("WindFrom", "speed_mps", within(wind_speed)),
        ("WindFrom", "from_deg", bearing()),
        ("WindLayer", "up_m", within(limits::WIND_UP_M)),
        ("WindLayer", "speed_mps", within(wind_speed)),
        ("WindLayer", "from_deg", bearing()),
        ("WindLayers", "layers", items(1, limits::MAX_WIND_LAYERS)),
        ("WindShear", "reference_up_m", within(limits::WIND_UP_M)),
        ("WindShear", "speed_mps", within(wind_speed)),
        ("WindShear", "from_deg", bearing()),
        ("WindShear", "power_law_exponent", within(limits::POWER_LAW_EXPONENT)),
        ("WindShear", "roughness_length_m", within(limits::ROUGHNESS_LENGTH_M)),
        ("WindEnsemble", "ensemble", items(2, wind::MAX_MEMBERS)),
        ("WindEnsemble", "weights", json!({"minItems": 2, "maxItems": wind::MAX_MEMBERS, "items": {"minimum": 0}})),
        ("AtmosphereConstant", "density_kg_m3", within(limits::DENSITY_KG_M3)),
        ("AtmosphereIsa", "temperature_deviation_k", within(limits::TEMPERATURE_DEVIATION_K)),
        ("AtmosphereSurface", "qnh_hpa", within(atmosphere::QNH_HPA)),
        ("AtmosphereSurface", "surface_pressure_hpa", within(atmosphere::SURFACE_PRESSURE_HPA)),
        ("AtmosphereSurface", "surface_temperature_c", within(atmosphere::SURFACE_TEMPERATURE_C)),
        ("AtmosphereSurface", "surface_dewpoint_c", closed(-100.0, atmosphere::SURFACE_TEMPERATURE_C.max)),
        ("SoundingInput", "levels", items(sounding::MIN_LEVELS, sounding::MAX_LEVELS)),
        ("SoundingLevelInput", "altitude_msl_m", within(sounding::ALTITUDE_MSL_M)),
        ("SoundingLevelInput", "pressure_hpa", within(sounding::PRESSURE_HPA)),
        ("SoundingLevelInput", "temperature_c", within(sounding::TEMPERATURE_C)),
        ("SoundingLevelInput", "dewpoint_c", within(sounding::TEMPERATURE_C)),
        ("SoundingLevelInput", "relative_humidity_percent", within(sounding::RELATIVE_HUMIDITY_PERCENT)),
        ("SoundingLevelInput", "wind_speed_mps", within(sounding::LEVEL_WIND_SPEED_MPS)),
        ("SoundingLevelInput", "wind_from_deg", bearing()),
        ("SamplingInterval", "interval_s", closed(MIN_INTERVAL_S, 3_600.0)),
        ("SamplingPoints", "points", json!({"minimum": 2, "maximum": max_trajectory_points})),
        ("HeadingRangeInput", "from_deg", bearing()),
        ("HeadingRangeInput", "to_deg", bearing()),
        ("ReleasePointRequest", "target_radius_m", within(TARGET_RADIUS_M)),
        ("ReleasePointRequest", "probability", json!({"exclusiveMinimum": 0, "exclusiveMaximum": 1})),
        ("DispersionRequest", "samples", json!({"minimum": MIN_SAMPLES, "maximum": MAX_SAMPLES})),
        ("DispersionRequest", "seed", json!({"minimum": 0, "maximum": u64::MAX})),
        ("DispersionRequest", "keep_points", json!({"minimum": 0, "maximum": MAX_KEPT_POINTS})),
        ("StickInput", "count", json!({"minimum": 1, "maximum": stick::MAX_BUNDLES})),
        ("StickInput", "interval_s", closed(0.0, stick::MAX_INTERVAL_S)),
        ("StickInput", "exit_jitter_s", closed(0.0, stick::MAX_EXIT_JITTER_S)),
        // One ring of 4 to 201 positions (the vertices and the closing one), each [lon, lat].
        (
            "ZonePolygonInput",
            "coordinates",
            json!({"items": {"minItems": 4, "maxItems": zone::MAX_VERTICES + 1, "items": {
                "minItems": 2,
                "maxItems": 3,
                // (With prefixItems, `items` types only the positions after them: an altitude.)
                "prefixItems": [
                    {"type": "number", "minimum": -180.0, "maximum": 180.0},
                    {"type": "number", "minimum": -90.0, "maximum": 90.0}
                ]
            }}}),
        ),
        ("BatchRequest", "items", items(1, MAX_ITEMS)),
        // An answer's: any members, so that generated clients can read them.
        ("Feature", "properties", json!({"additionalProperties": true})),
    ];
    for (schema, velocity) in [("VelocityTrack", "ground_speed_mps"), ("AircraftTrack", "ground_speed_mps")]
        .into_iter()
        .chain([("VelocityHeading", "airspeed_mps"), ("AircraftHeading", "airspeed_mps")])
    {
        list.push((schema, velocity, within(speed)));
        list.push((schema, "vertical_speed_mps", signed(speed)));
    }
    list.extend([
        ("VelocityTrack", "track_deg", bearing()),
        ("AircraftTrack", "track_deg", bearing()),
        ("VelocityHeading", "heading_deg", bearing()),
        ("AircraftHeading", "heading_deg", bearing()),
    ]);
    for scenario in ["ScenarioRequest", "TrajectoryRequest", "DispersionRequest", "ReleasePointRequest"] {
        list.push((scenario, "ground_elevation_m", within(limits::GROUND_ELEVATION_M)));
        list.push((scenario, "gravity_mps2", within(limits::GRAVITY_MPS2)));
    }
    for limit in SIGMA_LIMITS {
        list.push(("UncertaintyInput", fields::name(limit.param), within(limit)));
    }
    list
}

/// `keys` all present.
fn given(keys: &[&str]) -> Value {
    json!({ "required": keys })
}

/// Exactly one of `keys` present.
fn exactly_one(keys: &[&str]) -> Value {
    json!({ "oneOf": keys.iter().map(|key| given(&[key])).collect::<Vec<_>>() })
}

/// At least one of `keys` present.
fn at_least_one(keys: &[&str]) -> Value {
    json!({ "anyOf": keys.iter().map(|key| given(&[key])).collect::<Vec<_>>() })
}

/// Not both of `a` and `b`.
fn at_most_one(a: &str, b: &str) -> Value {
    json!({ "not": given(&[a, b]) })
}

/// `then` present whenever `when` is.
fn needs(when: &str, then: &[&str]) -> Value {
    let mut both = vec![when];
    both.extend_from_slice(then);
    json!({ "anyOf": [{ "not": given(&[when]) }, given(&both)] })
}

/// At least one of `then` present whenever `when` is.
fn needs_any(when: &str, then: &[&str]) -> Value {
    let mut any = vec![json!({ "not": given(&[when]) })];
    any.extend(then.iter().map(|key| given(&[key])));
    json!({ "anyOf": any })
}

/// `a` and `b` both present or both absent.
fn together(a: &str, b: &str) -> Value {
    json!({ "allOf": [needs(a, &[b]), needs(b, &[a])] })
}

/// `key` present only with `mode` set to `value`.
fn only_in_mode(key: &str, mode: &str, value: &str) -> Value {
    json!({ "anyOf": [
        { "not": given(&[key]) },
        { "required": [mode], "properties": { mode: { "const": value } } }
    ]})
}

/// A stage's rules that depend on the catalogue entry it names: without a drag form of its own
/// the entry must publish a rate of descent (and the weight it is rated at, or the stage gives
/// `rated_mass_kg`); a drag coefficient or fill constant needs a nominal diameter, the stage's
/// or the entry's; a rating field rates the stage's own `rate_of_descent_mps` or, without any
/// drag form of the stage's own, the entry's.
fn canopy_rules() -> Vec<Value> {
    let own_form = at_least_one(&["drag_area_m2", "drag_coefficient", "rate_of_descent_mps"]);
    let rated = catalogue::ids_with(|entry| entry.rate_of_descent_mps.is_some());
    let weightless = catalogue::ids_with(|entry| entry.rate_of_descent_mps.is_some() && entry.rated_mass_kg.is_none());
    let named = |ids: &[&str]| json!({ "required": ["canopy"], "properties": { "canopy": { "enum": ids } } });
    let entry_rate = json!({ "allOf": [
        named(&rated),
        { "not": at_least_one(&["drag_area_m2", "drag_coefficient"]) }
    ]});
    let measured = catalogue::ids_with(|entry| entry.nominal_diameter_m.is_some());
    let mut list = vec![
        json!({ "anyOf": [{ "not": given(&["canopy"]) }, own_form.clone(), named(&rated)] }),
        json!({ "anyOf": [{ "not": named(&weightless) }, own_form, given(&["rated_mass_kg"])] }),
    ];
    // A drag coefficient or a fill constant is on a nominal diameter: the stage's or its entry's.
    list.extend(["drag_coefficient", "fill_constant"].map(
        |field| json!({ "anyOf": [{ "not": given(&[field]) }, given(&["nominal_diameter_m"]), named(&measured)] }),
    ));
    list.extend(["rated_mass_kg", "rated_density_kg_m3", "rated_altitude_msl_m"].map(
        |field| json!({ "anyOf": [{ "not": given(&[field]) }, given(&["rate_of_descent_mps"]), entry_rate.clone()] }),
    ));
    list
}

/// The rules across the fields of a schema: `(schema, rules that all hold)`.
fn rules() -> Vec<(&'static str, Vec<Value>)> {
    let monte_carlo = |key| only_in_mode(key, "method", "monte_carlo");
    let weather = || vec![at_most_one("sounding", "wind"), at_most_one("sounding", "atmosphere")];
    let mut dispersion = weather();
    dispersion.extend([
        // An uncertainty, or a forecast ensemble's spread or a stick's exit jitter alone.
        json!({ "anyOf": [
            given(&["uncertainty"]),
            { "required": ["wind"], "properties": { "wind": given(&["ensemble"]) } },
            { "required": ["stick"], "properties": { "stick": given(&["exit_jitter_s"]) } }
        ] }),
        monte_carlo("samples"),
        monte_carlo("seed"),
        monte_carlo("keep_points"),
    ]);
    // Only the release point aims a stick.
    dispersion.push(json!({ "properties": { "stick": { "not": given(&["aim"]) } } }));
    let mut release_point = weather();
    release_point.extend([
        // A stick takes the drop zone's heading search, not the dispersion's.
        json!({ "not": { "required": ["stick", "optimize"], "properties": { "optimize": { "const": "dispersion" } } } }),
        at_most_one("stick", "target_radius_m"),
        json!({ "anyOf": [
            { "not": { "required": ["optimize"], "properties": { "optimize": { "const": "drop_zone" } } } },
            given(&["drop_zone"])
        ] }),
        needs("heading_range", &["optimize"]),
        needs("optimize", &["uncertainty"]),
        needs("probability", &["uncertainty"]),
        needs_any("probability", &["target_radius_m", "drop_zone"]),
        needs("region_spacing_m", &["drop_zone", "uncertainty"]),
    ]);
    vec![
        ("ScenarioRequest", weather()),
        ("TrajectoryRequest", weather()),
        ("DispersionRequest", dispersion),
        ("ReleasePointRequest", release_point),
        ("PositionInput", vec![together("lat_deg", "lon_deg"), at_least_one(&["up_m", "altitude_msl_m"])]),
        ("GroundPointInput", vec![together("lat_deg", "lon_deg")]),
        ("StickInput", vec![at_least_one(&["count", "bundles"])]),
        ("AircraftInput", vec![at_least_one(&["up_m", "altitude_msl_m"])]),
        ("VelocityVector", vec![json!({"minProperties": 1})]),
        ("WindVector", vec![json!({"minProperties": 1})]),
        ("WindShear", vec![exactly_one(&["power_law_exponent", "roughness_length_m"])]),
        ("AtmosphereSurface", vec![exactly_one(&["qnh_hpa", "surface_pressure_hpa"])]),
        (
            "SoundingLevelInput",
            vec![
                at_least_one(&["altitude_msl_m", "pressure_hpa"]),
                at_most_one("dewpoint_c", "relative_humidity_percent"),
                together("wind_speed_mps", "wind_from_deg"),
            ],
        ),
        (
            "ParachuteInput",
            vec![
                // One drag form, or a catalogue entry's (which may lack one: the server says so).
                at_least_one(&["drag_area_m2", "drag_coefficient", "rate_of_descent_mps", "canopy"]),
                at_most_one("drag_area_m2", "drag_coefficient"),
                at_most_one("drag_area_m2", "rate_of_descent_mps"),
                at_most_one("drag_coefficient", "rate_of_descent_mps"),
                exactly_one(&["deploy_after_s", "deploy_at_up_m", "deploy_at_height_above_terrain_m"]),
                at_most_one("inflation_time_s", "fill_constant"),
                at_most_one("rated_density_kg_m3", "rated_altitude_msl_m"),
            ]
            .into_iter()
            .chain(canopy_rules())
            .collect(),
        ),
        ("VelocityHeading", vec![exactly_one(&["airspeed_mps", "indicated_airspeed_mps"])]),
        ("AircraftHeading", vec![exactly_one(&["airspeed_mps", "indicated_airspeed_mps"])]),
    ]
}

/// A batch item as one schema per `kind`, each with its operation's request.
fn batch_items(schemas: &mut Value) {
    let Some(Value::Object(template)) = schemas.get("BatchItem").cloned() else {
        return;
    };
    let kinds = [
        ("impact", "BatchImpactItem", "ScenarioRequest", examples::scenario_local()),
        ("time_to_target", "BatchTimeToTargetItem", "ScenarioRequest", examples::scenario_local()),
        ("release_point", "BatchReleasePointItem", "ReleasePointRequest", examples::release_point_local()),
        ("trajectory", "BatchTrajectoryItem", "TrajectoryRequest", examples::trajectory_local()),
    ];
    let mut mapping = Map::new();
    for (kind, name, request, example) in &kinds {
        let mut item = template.clone();
        item.insert("description".into(), json!(format!("A batch item of kind `{kind}`.")));
        item["properties"]["kind"] = json!({"type": "string", "const": kind, "description": "The operation."});
        item["properties"]["request"] = json!({"$ref": format!("#/components/schemas/{request}")});
        item.insert("example".into(), json!({"kind": kind, "id": "leg-1", "request": example}));
        schemas[*name] = Value::Object(item);
        mapping.insert((*kind).into(), json!(format!("#/components/schemas/{name}")));
    }
    let description = template.get("description").cloned().unwrap_or_default();
    schemas["BatchItem"] = json!({
        "description": description,
        "oneOf": kinds.iter().map(|(_, name, _, _)| json!({"$ref": format!("#/components/schemas/{name}")})).collect::<Vec<_>>(),
        "discriminator": {"propertyName": "kind", "mapping": mapping},
    });
    if let Value::Object(map) = schemas {
        // Each item's request and kind are now its own schema's.
        map.remove("BatchRequestBody");
        map.remove("BatchKind");
    }
}

/// An ensemble's members: any wind form but an ensemble.
fn ensemble_members(schemas: &mut Value) {
    let Some(forms) = schemas.pointer("/WindInput/oneOf").and_then(Value::as_array).cloned() else {
        return;
    };
    let members: Vec<Value> =
        forms.into_iter().filter(|form| form["$ref"] != "#/components/schemas/WindEnsemble").collect();
    schemas["WindMember"] = json!({"description": "A wind of any form but an ensemble.", "oneOf": members});
    if let Some(Value::Object(ensemble)) = schemas.pointer_mut("/WindEnsemble/properties/ensemble") {
        ensemble.insert("items".into(), json!({"$ref": "#/components/schemas/WindMember"}));
    }
}

/// The `format` query parameter of the operation at `path` lists only the formats it answers in.
fn offer(document: &mut Value, path: &str, formats: &[Format]) {
    let names: Vec<Value> = formats.iter().map(|format| json!(format.name())).collect();
    let Some(Value::Array(parameters)) =
        document.pointer_mut(&format!("/paths/{}/post/parameters", path.replace('/', "~1")))
    else {
        return;
    };
    for parameter in parameters.iter_mut().filter(|p| p["name"] == "format") {
        parameter["schema"] = json!({"type": "string", "enum": names});
    }
}

/// Removes `null` from every type union and every `oneOf` of the document.
fn strip_null(value: &mut Value) {
    match value {
        Value::Object(map) => {
            if let Some(Value::Array(types)) = map.get_mut("type") {
                types.retain(|t| t != "null");
                if types.len() == 1 {
                    let only = types.remove(0);
                    map.insert("type".into(), only);
                }
            }
            if let Some(Value::Array(branches)) = map.get_mut("oneOf") {
                branches.retain(|branch| branch.get("type").is_none_or(|t| t != "null"));
                if branches.len() == 1 {
                    let only = branches.remove(0);
                    map.remove("oneOf");
                    merge(map, only);
                }
            }
            map.values_mut().for_each(strip_null);
        }
        Value::Array(items) => items.iter_mut().for_each(strip_null),
        _ => {}
    }
}

/// Merges the members of `from` (an object) into `into`, objects member by member.
fn merge(into: &mut Map<String, Value>, from: Value) {
    let Value::Object(from) = from else {
        return;
    };
    for (key, value) in from {
        match (into.get_mut(&key), value) {
            (Some(Value::Object(existing)), Value::Object(more)) => merge(existing, Value::Object(more)),
            (_, value) => {
                into.insert(key, value);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The names of the schemas a request body or parameter of `document` reaches.
    fn request_schemas(document: &Value) -> Vec<String> {
        fn walk(value: &Value, schemas: &Value, found: &mut Vec<String>) {
            match value {
                Value::Object(map) => {
                    if let Some(name) = map.get("$ref").and_then(Value::as_str).and_then(|r| r.rsplit('/').next())
                        && !found.iter().any(|f| f == name)
                    {
                        found.push(name.to_owned());
                        walk(&schemas[name], schemas, found);
                    }
                    map.values().for_each(|v| walk(v, schemas, found));
                }
                Value::Array(items) => items.iter().for_each(|v| walk(v, schemas, found)),
                _ => {}
            }
        }
        let mut found = Vec::new();
        for operation in document["paths"].as_object().into_iter().flat_map(|paths| paths.values()) {
            for part in ["requestBody", "parameters"] {
                for method in operation.as_object().into_iter().flat_map(|o| o.values()) {
                    walk(&method[part], &document["components"]["schemas"], &mut found);
                }
            }
        }
        found
    }

    #[test]
    fn every_number_and_list_of_a_request_is_bounded() {
        let document = crate::api::openapi();
        let schemas = &document["components"]["schemas"];
        let names = request_schemas(&document);
        assert!(names.len() > 30, "{names:?}");
        for name in names {
            for (field, property) in schemas[&name]["properties"].as_object().into_iter().flatten() {
                let has = |keys: [&str; 2]| keys.iter().any(|k| property.get(*k).is_some());
                match property["type"].as_str() {
                    Some("number" | "integer") => assert!(
                        has(["minimum", "exclusiveMinimum"]) && has(["maximum", "exclusiveMaximum"]),
                        "{name}.{field} has no range"
                    ),
                    Some("array") => {
                        assert!(has(["minItems", "minItems"]) && has(["maxItems", "maxItems"]), "{name}.{field}")
                    }
                    // A batch item's id is any plain-text label of the caller's, of any length.
                    Some("string") if field == "id" => {}
                    Some("string") => assert!(
                        has(["enum", "const"]) || property.get("maxLength").is_some(),
                        "{name}.{field} is an unbounded string"
                    ),
                    _ => {}
                }
                assert!(
                    property["type"] != "null" && property["type"].as_array().is_none(),
                    "{name}.{field} is nullable"
                );
            }
        }
    }

    #[test]
    fn a_batch_item_is_chosen_by_its_kind() {
        let document = crate::api::openapi();
        let item = &document["components"]["schemas"]["BatchItem"];
        assert_eq!(item["discriminator"]["propertyName"], "kind");
        let mapping = item["discriminator"]["mapping"].as_object().unwrap();
        assert_eq!(mapping.len(), 4);
        for (kind, reference) in mapping {
            let name = reference.as_str().unwrap().rsplit('/').next().unwrap();
            assert_eq!(document["components"]["schemas"][name]["properties"]["kind"]["const"], kind.as_str());
        }
    }

    #[test]
    fn the_format_parameter_offers_what_each_operation_answers_in() {
        let document = crate::api::openapi();
        let formats = |path: &str| {
            let parameters = &document["paths"][path]["post"]["parameters"];
            parameters.as_array().unwrap().iter().find(|p| p["name"] == "format").unwrap()["schema"]["enum"].clone()
        };
        assert_eq!(formats("/v1/trajectory"), json!(["json", "csv", "geojson", "svg"]));
        assert_eq!(formats("/v1/release-point"), json!(["json", "geojson", "svg"]));
        assert_eq!(formats("/v1/dispersion"), json!(["json", "svg"]));
        assert_eq!(formats("/v1/batch"), json!(["json", "ndjson"]));
    }
}
