//! Request examples for the OpenAPI document: each endpoint in the local frame and on the earth.

use serde_json::{Value, json};

/// The seed paper's reference drop in the local frame.
pub fn scenario_local() -> Value {
    json!({
        "release": {
            "position": {"east_m": 0, "north_m": 0, "up_m": 200},
            "velocity": {"east_mps": 50, "north_mps": 0, "up_mps": 0}
        },
        "cargo": {"mass_kg": 10, "drag_coefficient": 1.05, "reference_area_m2": 0.09},
        "wind": {"east_mps": -3, "north_mps": 5},
        "atmosphere": {"density_kg_m3": 1.225},
        "model": "numerical"
    })
}

/// A drop over Zurich given geodetically, with a measured wind profile and the ISA.
pub fn scenario_geodetic() -> Value {
    json!({
        "release": {
            "position": {"lat_deg": 47.3769, "lon_deg": 8.5417, "altitude_msl_m": 608},
            "velocity": {"airspeed_mps": 35, "heading_deg": 250}
        },
        "cargo": {"mass_kg": 5, "ballistic_coefficient_kg_m2": 60},
        "wind": {"layers": [
            {"up_m": 10, "speed_mps": 3, "from_deg": 240},
            {"up_m": 200, "speed_mps": 7, "from_deg": 255}
        ]},
        "atmosphere": {"model": "isa", "temperature_deviation_k": 5},
        "ground_elevation_m": 408
    })
}

/// [`scenario_local`] with a sampling.
pub fn trajectory_local() -> Value {
    with(scenario_local(), "sampling", json!({"interval_s": 0.5}))
}

/// A humanitarian bundle under a cargo parachute: 100 kg released at 60 m/s from 150 m, a
/// static line opening a 7 m/s canopy 1 s after release.
pub fn scenario_parachute() -> Value {
    json!({
        "release": {"position": {"up_m": 150}, "velocity": {"ground_speed_mps": 60, "track_deg": 90}},
        "cargo": {"mass_kg": 100, "drag_coefficient": 1.0, "reference_area_m2": 0.5, "parachutes": [
            {"name": "cargo canopy", "rate_of_descent_mps": 7, "deploy_after_s": 1, "line_stretch_s": 0.5,
             "inflation_time_s": 1.5, "inflation_exponent": 2}
        ]},
        "wind": {"speed_mps": 5, "from_deg": 270}
    })
}

/// A heavy load on a drogue, then a main canopy opened by an altimeter at 400 m.
pub fn release_point_parachute() -> Value {
    json!({
        "target": {"east_m": 0, "north_m": 0},
        "aircraft": {"up_m": 2000, "velocity": {"airspeed_mps": 70}},
        "cargo": {"mass_kg": 500, "ballistic_coefficient_kg_m2": 800, "parachutes": [
            {"name": "drogue", "drag_coefficient": 0.5, "nominal_diameter_m": 2, "deploy_after_s": 0.5,
             "fill_constant": 6},
            {"name": "main", "rate_of_descent_mps": 8, "deploy_at_up_m": 400, "line_stretch_s": 0.8,
             "inflation_time_s": 3, "inflation_exponent": 6}
        ]},
        "wind": {"layers": [{"up_m": 0, "speed_mps": 4, "from_deg": 200}, {"up_m": 2000, "speed_mps": 12, "from_deg": 250}]}
    })
}

/// [`scenario_geodetic`] with a sampling.
pub fn trajectory_geodetic() -> Value {
    with(scenario_geodetic(), "sampling", json!({"points": 20}))
}

/// An uncertainty of the kind a field team states.
fn uncertainty() -> Value {
    json!({
        "wind_mps": 1.5, "wind_direction_deg": 10, "release_timing_s": 0.2, "release_horizontal_m": 3,
        "release_vertical_m": 2, "release_velocity_mps": 0.5, "drag_coefficient_relative": 0.05, "mass_relative": 0.01
    })
}

fn with(mut body: Value, key: &str, value: Value) -> Value {
    if let Some(object) = body.as_object_mut() {
        object.insert(key.into(), value);
    }
    body
}

/// The seed drop's dispersion, linearized.
pub fn dispersion_local() -> Value {
    with(scenario_local(), "uncertainty", uncertainty())
}

/// The geodetic drop's dispersion by Monte Carlo, with points to plot.
pub fn dispersion_geodetic() -> Value {
    let body = with(scenario_geodetic(), "uncertainty", uncertainty());
    let body = with(with(body, "method", json!("monte_carlo")), "samples", json!(2000));
    with(with(body, "seed", json!(7)), "keep_points", json!(50))
}

/// A release point in the local frame, flying into the wind.
pub fn release_point_local() -> Value {
    json!({
        "target": {"east_m": 1000, "north_m": 500},
        "aircraft": {"up_m": 150, "velocity": {"airspeed_mps": 30}},
        "current_position": {"east_m": 2000, "north_m": 0},
        "cargo": {"mass_kg": 10, "drag_coefficient": 1.05, "reference_area_m2": 0.09},
        "wind": {"speed_mps": 6, "from_deg": 300}
    })
}

/// A release point for a target given geodetically, with the aircraft's position.
pub fn release_point_geodetic() -> Value {
    json!({
        "target": {"lat_deg": 47.3769, "lon_deg": 8.5417},
        "aircraft": {"altitude_msl_m": 558, "velocity": {"ground_speed_mps": 25, "track_deg": 270}},
        "current_position": {"lat_deg": 47.3775, "lon_deg": 8.5700},
        "cargo": {"mass_kg": 10, "drag_coefficient": 1.05, "reference_area_m2": 0.09},
        "wind": {"speed_mps": 6, "from_deg": 300},
        "ground_elevation_m": 408
    })
}

/// The release with the smallest landing dispersion at 30 m/s airspeed, and its window for a
/// 25 m landing radius.
pub fn release_point_optimized() -> Value {
    let body = with(release_point_local(), "uncertainty", uncertainty());
    let body = with(with(body, "optimize", json!("dispersion")), "target_radius_m", json!(25));
    with(body, "probability", json!(0.9))
}

/// A batch mixing the kinds and a bad item.
pub fn batch() -> Value {
    json!({"items": [
        {"kind": "impact", "id": "local", "request": scenario_local()},
        {"kind": "time_to_target", "id": "geodetic", "request": scenario_geodetic()},
        {"kind": "release_point", "id": "plan", "request": release_point_geodetic()},
        {"kind": "impact", "id": "bad", "request": {
            "release": {"position": {"up_m": 200}, "velocity": {"east_mps": 50}},
            "cargo": {"mass_kg": -10, "drag_coefficient": 1.05, "reference_area_m2": 0.09}
        }}
    ]})
}
