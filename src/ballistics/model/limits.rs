//! The physical ranges the model accepts, and the error that names a value outside them.
//!
//! Every core value is built through a constructor that checks its inputs against these limits,
//! so a value that exists is valid and the equations need no defensive checks. The lower bounds
//! are physical (a gram, a square millimetre, a drag coefficient of 0.01, a tenth of a m/s^2 of
//! gravity), not just "positive": a subnormal input would overflow the closed forms.

use std::fmt;

/// An input value that is outside the range the model accepts.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamError {
    /// The parameter's name, as the API spells the field (`mass_kg`, `from_deg`, ...).
    pub param: String,
    /// What is wrong with it, in words a person can act on.
    pub message: String,
}

impl ParamError {
    /// An error about `param`.
    pub fn new(param: impl Into<String>, message: impl Into<String>) -> Self {
        Self { param: param.into(), message: message.into() }
    }

    /// The same error, with `prefix` put before the parameter's name (`layers/2` + `up_m`).
    pub fn within(self, prefix: &str) -> Self {
        let param = if self.param.is_empty() { prefix.to_owned() } else { format!("{prefix}/{}", self.param) };
        Self { param, ..self }
    }
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.param, self.message)
    }
}

/// A closed or half-open interval of accepted values for one named quantity.
#[derive(Debug, Clone, Copy)]
pub struct Limit {
    /// The field name, with its unit (`mass_kg`).
    pub param: &'static str,
    /// Smallest accepted value.
    pub min: f64,
    /// Whether `min` itself is accepted.
    pub min_inclusive: bool,
    /// Largest accepted value (inclusive).
    pub max: f64,
}

impl Limit {
    const fn open(param: &'static str, min: f64, max: f64) -> Self {
        Self { param, min, min_inclusive: false, max }
    }

    const fn closed(param: &'static str, min: f64, max: f64) -> Self {
        Self { param, min, min_inclusive: true, max }
    }

    /// The same limit under another field name (`north_m` for [`HORIZONTAL_M`]).
    pub const fn named(self, param: &'static str) -> Self {
        Self { param, ..self }
    }

    /// `value` if it is finite and inside the limit, otherwise an error naming the range.
    pub fn check(&self, value: f64) -> Result<f64, ParamError> {
        let above_min = if self.min_inclusive { value >= self.min } else { value > self.min };
        if value.is_finite() && above_min && value <= self.max {
            Ok(value)
        } else {
            let open = if self.min_inclusive { "[" } else { "(" };
            Err(ParamError::new(
                self.param,
                format!("must be a finite number in {open}{}, {}], got {value}", self.min, self.max),
            ))
        }
    }
}

/// Checks every `(limit, value)` pair and returns all failures at once.
pub fn check_all(checks: &[(Limit, f64)]) -> Result<(), Vec<ParamError>> {
    let errors: Vec<ParamError> = checks.iter().filter_map(|(limit, value)| limit.check(*value).err()).collect();
    if errors.is_empty() { Ok(()) } else { Err(errors) }
}

/// Cargo mass.
pub const MASS_KG: Limit = Limit::closed("mass_kg", 0.001, 100_000.0);
/// Drag coefficient of the cargo, referred to its reference area.
pub const DRAG_COEFFICIENT: Limit = Limit::closed("drag_coefficient", 0.01, 10.0);
/// Reference (frontal, midsection) area of the cargo.
pub const REFERENCE_AREA_M2: Limit = Limit::closed("reference_area_m2", 1e-6, 1_000.0);
/// Ballistic coefficient m / (Cd S).
pub const BALLISTIC_COEFFICIENT_KG_M2: Limit = Limit::closed("ballistic_coefficient_kg_m2", 0.01, 1.0e6);
/// Gravitational acceleration.
pub const GRAVITY_MPS2: Limit = Limit::closed("gravity_mps2", 0.1, 30.0);
/// Constant air density.
pub const DENSITY_KG_M3: Limit = Limit::closed("density_kg_m3", 0.0, 2.0);
/// ISA temperature deviation.
pub const TEMPERATURE_DEVIATION_K: Limit = Limit::closed("temperature_deviation_k", -80.0, 60.0);
/// Elevation of the ground plane above mean sea level.
pub const GROUND_ELEVATION_M: Limit = Limit::closed("ground_elevation_m", -1_000.0, 9_000.0);
/// Release height above the ground plane.
/// (At least a millimetre: below it the paper's t0 = sqrt(2 h / g) underflows.)
pub const RELEASE_UP_M: Limit = Limit::closed("up_m", 0.001, 11_000.0);
/// Horizontal position component in the local frame (±1000 km).
pub const HORIZONTAL_M: Limit = Limit::closed("east_m", -1.0e6, 1.0e6);
/// Any one velocity component or speed of the aircraft at release: the model keeps Cd
/// constant, which holds in the incompressible subsonic range (below about Mach 0.3 to 0.4).
pub const RELEASE_SPEED_MPS: Limit = Limit::closed("speed_mps", 0.0, 100.0);
/// Wind speed.
pub const WIND_SPEED_MPS: Limit = Limit::closed("speed_mps", 0.0, 50.0);
/// Height of a wind layer or of a wind measurement above the ground plane.
pub const WIND_UP_M: Limit = Limit::closed("up_m", 0.0, 11_000.0);
/// Power-law shear exponent.
pub const POWER_LAW_EXPONENT: Limit = Limit::closed("power_law_exponent", 0.0, 1.0);
/// Aerodynamic roughness length of the terrain.
pub const ROUGHNESS_LENGTH_M: Limit = Limit::open("roughness_length_m", 0.0, 10.0);
/// Most layers a wind profile may have.
pub const MAX_WIND_LAYERS: usize = 100;
/// Highest altitude above mean sea level the ISA troposphere model covers.
pub const ISA_MAX_ALTITUDE_M: f64 = 11_000.0;

/// A bearing in degrees true, `[0, 360)`.
pub fn check_bearing(param: &'static str, value: f64) -> Result<f64, ParamError> {
    if value.is_finite() && (0.0..360.0).contains(&value) {
        Ok(value)
    } else {
        Err(ParamError::new(param, format!("must be an angle in degrees in [0, 360), got {value}")))
    }
}

/// A signed speed component: its magnitude within `limit`.
pub fn check_component(param: &'static str, limit: Limit, value: f64) -> Result<f64, ParamError> {
    if value.is_finite() && value.abs() <= limit.max {
        Ok(value)
    } else {
        Err(ParamError::new(param, format!("must be a finite number in [-{0}, {0}], got {value}", limit.max)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn open_limit_refuses_its_minimum_and_non_finite_values() {
        assert!(MASS_KG.check(0.0).is_err());
        assert!(MASS_KG.check(f64::NAN).is_err());
        assert!(MASS_KG.check(f64::INFINITY).is_err());
        assert_eq!(MASS_KG.check(1.0), Ok(1.0));
        assert!(DENSITY_KG_M3.check(0.0).is_ok());
    }

    #[test]
    fn bearings_are_half_open() {
        assert!(check_bearing("from_deg", 360.0).is_err());
        assert!(check_bearing("from_deg", -0.5).is_err());
        assert!(check_bearing("from_deg", 359.9).is_ok());
    }

    #[test]
    fn within_prefixes_the_parameter() {
        let error = ParamError::new("up_m", "bad").within("layers/2");
        assert_eq!(error.param, "layers/2/up_m");
    }
}
