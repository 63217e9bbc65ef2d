//! The service's Monte Carlo of a stick against an independent one (tests/reference/sticks.py,
//! numpy only, its figures in sticks.json): three bundles over a rectangular zone, the errors of
//! a pass shared and each bundle's own drawn apart; each bundle's probability of landing inside
//! and all three's within three standard errors of the difference.

use crate::support::router::*;
use serde_json::{Value, json};

fn reference() -> Value {
    serde_json::from_str(include_str!("../../reference/sticks.json")).expect("the reference figures")
}

#[tokio::test]
async fn a_sticks_probabilities_match_an_independent_monte_carlo() {
    let reference = reference();
    let zone = &reference["zone"];
    let (west, south, east, north) =
        (num(zone, "/west_m"), num(zone, "/south_m"), num(zone, "/east_m"), num(zone, "/north_m"));
    let body = json!({
        "release": {"position": {"up_m": 200}, "velocity": {"east_mps": 50}},
        "cargo": {"mass_kg": 10, "drag_coefficient": 1.05, "reference_area_m2": 0.09},
        "wind": {"east_mps": -3, "north_mps": 5},
        "atmosphere": {"density_kg_m3": 1.225},
        "uncertainty": {"wind_mps": 1.5, "wind_direction_deg": 10, "release_timing_s": 0.2,
                        "release_horizontal_m": 3, "release_vertical_m": 2, "release_velocity_mps": 0.5,
                        "drag_coefficient_relative": 0.05, "mass_relative": 0.01},
        "stick": {"count": 3, "interval_s": 1, "exit_jitter_s": 0.2},
        "drop_zone": {"points": [{"east_m": west, "north_m": south}, {"east_m": east, "north_m": south},
                                 {"east_m": east, "north_m": north}, {"east_m": west, "north_m": north}]},
        "method": "monte_carlo", "samples": 10000, "seed": 3
    });
    let reply = ok("/v1/dispersion", &body).await;
    let ours = &reply["drop_zone"];
    let agree = |what: &str, ours: &Value, theirs: &Value| {
        let (p, q) = (num(ours, "/probability"), num(theirs, "/probability"));
        let bound = 3.0 * num(ours, "/standard_error").hypot(num(theirs, "/standard_error"));
        assert!((p - q).abs() <= bound, "{what}: {p} against {q} (bound {bound})");
    };
    for k in 0..3 {
        agree(&format!("bundle {k}"), &ours["probability_inside"][k], &reference["probability_inside"][k]);
    }
    agree("all three", &ours["probability_all_inside"], &reference["probability_all_inside"]);
    // Both see the correlation: all three inside more often than the product says.
    let product = num(&reference, "/product_of_each");
    assert!(num(&reference, "/probability_all_inside/probability") > product + 0.02);
    assert!(num(ours, "/probability_all_inside/probability") > product + 0.02);
}
