//! The cargo: a point mass with quadratic drag, and its parachute stages.

use super::limits::{self, ParamError};
use super::parachute::{self, Stage};

/// A cargo's mass, its own drag area (drag coefficient times reference area) and its parachute
/// stages, in the order they open (none for a free fall).
#[derive(Debug, Clone, PartialEq)]
pub struct Cargo {
    mass_kg: f64,
    drag_area_m2: f64,
    stages: Vec<Stage>,
}

impl Cargo {
    /// A cargo of `mass_kg` with drag coefficient `drag_coefficient` on `reference_area_m2`.
    pub fn new(mass_kg: f64, drag_coefficient: f64, reference_area_m2: f64) -> Result<Self, Vec<ParamError>> {
        limits::check_all(&[
            (limits::MASS_KG, mass_kg),
            (limits::DRAG_COEFFICIENT, drag_coefficient),
            (limits::REFERENCE_AREA_M2, reference_area_m2),
        ])?;
        Ok(Self { mass_kg, drag_area_m2: drag_coefficient * reference_area_m2, stages: Vec::new() })
    }

    /// A cargo of `mass_kg` given by its ballistic coefficient m / (Cd S), kg/m^2.
    pub fn from_ballistic_coefficient(mass_kg: f64, ballistic_coefficient_kg_m2: f64) -> Result<Self, Vec<ParamError>> {
        limits::check_all(&[
            (limits::MASS_KG, mass_kg),
            (limits::BALLISTIC_COEFFICIENT_KG_M2, ballistic_coefficient_kg_m2),
        ])?;
        Ok(Self { mass_kg, drag_area_m2: mass_kg / ballistic_coefficient_kg_m2, stages: Vec::new() })
    }

    /// The same cargo under 1 to [`parachute::MAX_STAGES`] parachute stages, opening in order.
    pub fn with_stages(self, stages: Vec<Stage>) -> Result<Self, ParamError> {
        parachute::check_count(stages.len())?;
        Ok(Self { stages, ..self })
    }

    /// The parachute stages, in the order they open.
    pub fn stages(&self) -> &[Stage] {
        &self.stages
    }

    /// The same cargo without stage `index` (what happens if it fails to open).
    pub fn without_stage(&self, index: usize) -> Self {
        let mut stages = self.stages.clone();
        stages.remove(index);
        self.with_stages_unchecked(stages)
    }

    /// The same cargo with its stages replaced (an uncertainty's draw of them).
    pub(crate) fn with_stages_unchecked(&self, stages: Vec<Stage>) -> Self {
        Self { mass_kg: self.mass_kg, drag_area_m2: self.drag_area_m2, stages }
    }

    /// The drag area of the last stage once fully open, or the cargo's own without stages, m^2.
    pub fn final_drag_area_m2(&self) -> f64 {
        self.stages.last().map_or(self.drag_area_m2, Stage::drag_area_m2)
    }

    /// Mass, kg.
    pub fn mass_kg(&self) -> f64 {
        self.mass_kg
    }

    /// Drag area Cd S, m^2.
    pub fn drag_area_m2(&self) -> f64 {
        self.drag_area_m2
    }

    /// The drag factor k / m = rho Cd S / (2 m) in air of `density_kg_m3`, 1/m.
    #[inline]
    pub fn drag_per_mass(&self, density_kg_m3: f64) -> f64 {
        0.5 * density_kg_m3 * self.drag_area_m2 / self.mass_kg
    }

    /// The drag factor of the last stage once fully open (the cargo's own without stages) in air
    /// of `density_kg_m3`, 1/m.
    pub fn final_drag_per_mass(&self, density_kg_m3: f64) -> f64 {
        0.5 * density_kg_m3 * self.final_drag_area_m2() / self.mass_kg
    }

    /// Terminal speed sqrt(m g / k) in air of `density_kg_m3`, m/s (infinite without drag).
    pub fn terminal_speed_mps(&self, density_kg_m3: f64, gravity_mps2: f64) -> f64 {
        (gravity_mps2 / self.drag_per_mass(density_kg_m3)).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ballistic_coefficient_is_an_equivalent_description() {
        let direct = Cargo::new(10.0, 1.05, 0.09).unwrap();
        let by_beta = Cargo::from_ballistic_coefficient(10.0, 10.0 / (1.05 * 0.09)).unwrap();
        assert!((direct.drag_area_m2() - by_beta.drag_area_m2()).abs() < 1e-15);
    }

    #[test]
    fn terminal_speed_of_the_reference_cargo() {
        let cargo = Cargo::new(10.0, 1.05, 0.09).unwrap();
        let k: f64 = 0.5 * 1.225 * 1.05 * 0.09;
        assert!((cargo.terminal_speed_mps(1.225, 9.80665) - (10.0 * 9.80665 / k).sqrt()).abs() < 1e-12);
    }

    #[test]
    fn every_bad_parameter_is_reported() {
        assert_eq!(Cargo::new(0.0, -1.0, f64::NAN).unwrap_err().len(), 3);
    }
}
