//! The seed paper's non-dimensional analysis of a fall (eq. 13, 17-19, 30).

use crate::ballistics::model::scenario::Scenario;

/// The paper's characteristic numbers for one fall.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperAnalysis {
    /// Fall time in vacuum from rest, t0 = sqrt(2 h / g), s.
    pub t0_s: f64,
    /// B0 = k h / m = Cd S rho h / (2 m), with the density at release height.
    pub b0: f64,
    /// The "quality" parameter Gr = 1 / (2 B0); `None` without drag (or with so little that it
    /// overflows).
    pub gr: Option<f64>,
    /// T_t = t_fall / t0.
    pub dimensionless_time: f64,
}

/// The analysis of `scenario` for a fall lasting `time_of_fall_s`. Under parachutes, B0 and Gr
/// are those of the last stage's full drag area ([`Cargo::final_drag_area_m2`]).
///
/// [`Cargo::final_drag_area_m2`]: crate::ballistics::Cargo::final_drag_area_m2
pub fn paper_analysis(scenario: &Scenario, time_of_fall_s: f64) -> PaperAnalysis {
    let h = scenario.height_m();
    let t0_s = (2.0 * h / scenario.environment().gravity_mps2()).sqrt();
    let b0 = scenario.cargo().final_drag_per_mass(scenario.release_density_kg_m3()) * h;
    PaperAnalysis {
        t0_s,
        b0,
        gr: Some(0.5 / b0).filter(|gr| gr.is_finite()),
        dimensionless_time: time_of_fall_s / t0_s,
    }
}
