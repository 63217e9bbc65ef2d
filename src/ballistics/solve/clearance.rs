//! How close a path over terrain passes the ground before it lands: the smallest height above
//! the terrain at a local minimum of that height (a ridge the path clears).

use super::impact::simulate_path;
use super::integrator::Tolerances;
use super::minimum::golden_section;
use super::outcome::{Impact, Model, SolveError};
use crate::ballistics::model::scenario::Scenario;

/// Points along the fall at which the height above the terrain is first compared.
const GRID: usize = 400;
/// Golden-section refinements of each local minimum found on the grid.
const REFINEMENTS: usize = 40;

/// The impact of `scenario` under `model`, the smallest height above the terrain at a local
/// minimum of that height before the impact (none when it only decreases, or on the plane),
/// and the surface checks this took.
pub fn ridge_clearance(
    scenario: &Scenario,
    model: Model,
    tolerances: &Tolerances,
) -> Result<(Impact, Option<f64>, u32), SolveError> {
    let (impact, path) = simulate_path(scenario, model, tolerances)?;
    let ground = scenario.ground();
    if ground.surface().is_none() {
        return Ok((impact, None, 0));
    }
    let end = impact.time_of_fall_s();
    let mut checks = 0;
    let mut clearance = |t: f64| -> Result<f64, SolveError> {
        let sample = path.sample_at(&[t])[0];
        checks += 1;
        let terrain = ground.height_m(sample.position.x, sample.position.y).map_err(SolveError::OffTerrain)?;
        Ok(sample.position.z - terrain)
    };
    let times: Vec<f64> = (0..=GRID).map(|i| end * i as f64 / GRID as f64).collect();
    let heights = times.iter().map(|&t| clearance(t)).collect::<Result<Vec<f64>, SolveError>>()?;
    let mut lowest: Option<f64> = None;
    for i in 1..GRID - 1 {
        if !(heights[i] < heights[i - 1] && heights[i] <= heights[i + 1]) {
            continue;
        }
        let mut sections = 0;
        let refined = golden_section(&mut clearance, (times[i - 1], times[i + 1]), |_, _| {
            sections += 1;
            sections <= REFINEMENTS
        })?;
        let minimum = refined.min(heights[i]);
        lowest = Some(lowest.map_or(minimum, |l| l.min(minimum)));
    }
    Ok((impact, lowest, checks))
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use nalgebra::Vector3;

    use super::*;
    use crate::ballistics::model::ground::Ground;
    use crate::ballistics::testing::*;
    use crate::ballistics::*;

    #[test]
    fn a_ridge_passed_shows_its_clearance_and_a_slope_shows_none() {
        let s = scenario(
            Cargo::new(10.0, 1.05, 0.09).unwrap(),
            200.0,
            Vector3::new(50.0, 0.0, 0.0),
            environment(0.0, Wind::Calm),
        );
        // The parabola is at 200 - g t^2 / 2 when east is 50 t: at 100 m (t = 2) it is 180.39 m up.
        let height = 200.0 - 0.5 * G * 4.0;
        let ridge = Ridge { at_east_m: 100.0, peak_m: height - 3.0, half_width_m: 20.0 };
        let over_ridge = s.clone().on_ground(Ground::Terrain(Arc::new(ridge))).unwrap();
        let (impact, clearance, checks) = ridge_clearance(&over_ridge, Model::Vacuum, &Tolerances::default()).unwrap();
        assert!(impact.at.position.x > 120.0, "it clears the ridge");
        let clearance = clearance.unwrap();
        // The crest is a kink: the golden-section search ends within a micrometre of it.
        assert!((clearance - 3.0).abs() < 1e-6, "{clearance}");
        assert!(checks as usize > GRID);
        let slope = s.on_ground(Ground::Terrain(Arc::new(TiltedPlane { slope: (0.2, 0.0), offset: 0.0 }))).unwrap();
        assert_eq!(ridge_clearance(&slope, Model::Vacuum, &Tolerances::default()).unwrap().1, None);
    }
}
