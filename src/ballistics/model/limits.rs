//! The physical ranges the model accepts, and the error that names a value outside them: a
//! typed parameter ([`Param`]) inside the parts of the checked value that hold it ([`Part`]).
//!
//! Every core value is built through a constructor that checks its inputs against these limits,
//! so a value that exists is valid and the equations need no defensive checks. The lower bounds
//! are physical (a gram, a square millimetre, a drag coefficient of 0.01, a tenth of a m/s^2 of
//! gravity), not just "positive": a subnormal input would overflow the closed forms.

use std::fmt;

use unicode_properties::{GeneralCategory, UnicodeGeneralCategory};

/// A parameter of the core's constructors: what an error is about. The core names it; the API
/// decides how a request spells it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Param {
    /// The value checked, or the innermost [`Part`] holding the error, as a whole (a wind faster
    /// than the model accepts, a sounding level with neither a height nor a pressure).
    Whole,
    /// A cargo's mass.
    MassKg,
    /// A drag coefficient (of the cargo, or of a canopy).
    DragCoefficient,
    /// The cargo's reference area.
    ReferenceAreaM2,
    /// The cargo's ballistic coefficient.
    BallisticCoefficientKgM2,
    /// The cargo's list of parachute stages.
    Stages,
    /// A stage's name.
    StageName,
    /// A stage's full drag area.
    DragAreaM2,
    /// A canopy's nominal diameter.
    NominalDiameterM,
    /// A stage's steady rate of descent at sea level.
    RateOfDescentMps,
    /// The mass a stage's rate of descent is rated at.
    RatedMassKg,
    /// The air density a stage's rate of descent is rated at.
    RatedDensityKgM3,
    /// The ISA altitude a stage's rate of descent is rated at.
    RatedAltitudeMslM,
    /// How many canopies a stage's cluster has.
    CanopyCount,
    /// The drag efficiency of a stage's cluster.
    ClusterEfficiency,
    /// A stage's time trigger.
    DeployAfterS,
    /// A stage's height trigger.
    DeployAtUpM,
    /// A height trigger above the terrain under the cargo.
    DeployAtHeightAboveTerrainM,
    /// A stage's line stretch.
    LineStretchS,
    /// A stage's given filling time.
    InflationTimeS,
    /// A stage's fill constant.
    FillConstant,
    /// A stage's inflation exponent.
    InflationExponent,
    /// A stage's opening-force coefficient.
    OpeningForceCoefficient,
    /// Gravity.
    GravityMps2,
    /// A constant air density.
    DensityKgM3,
    /// The ISA's temperature deviation.
    TemperatureDeviationK,
    /// The elevation of the ground plane.
    GroundElevationM,
    /// An observed surface pressure.
    SurfacePressureHpa,
    /// A QNH.
    QnhHpa,
    /// An observed surface temperature.
    SurfaceTemperatureC,
    /// An observed surface dewpoint.
    SurfaceDewpointC,
    /// The east coordinate of a position.
    EastM,
    /// The north coordinate of a position.
    NorthM,
    /// A height above the ground plane (of a release, an aircraft, a wind layer).
    UpM,
    /// The east component of a velocity.
    EastMps,
    /// The north component of a velocity.
    NorthMps,
    /// The up component of a velocity.
    UpMps,
    /// A wind speed.
    SpeedMps,
    /// A ground speed.
    GroundSpeedMps,
    /// An airspeed.
    AirspeedMps,
    /// An indicated (equivalent) airspeed.
    IndicatedAirspeedMps,
    /// A vertical speed.
    VerticalSpeedMps,
    /// A track.
    TrackDeg,
    /// A heading.
    HeadingDeg,
    /// The bearing a wind comes from, or where an arc of headings starts.
    FromDeg,
    /// Where an arc of headings ends.
    ToDeg,
    /// The height of a shear law's reference measurement.
    ReferenceUpM,
    /// A power law's shear exponent.
    PowerLawExponent,
    /// A log law's roughness length.
    RoughnessLengthM,
    /// A profile's list of wind layers.
    Layers,
    /// A forecast ensemble's list of members.
    Members,
    /// A forecast ensemble's list of weights.
    Weights,
    /// A sounding's list of levels.
    Levels,
    /// A level's altitude above mean sea level.
    AltitudeMslM,
    /// A level's pressure.
    PressureHpa,
    /// A level's temperature.
    TemperatureC,
    /// A level's dewpoint.
    DewpointC,
    /// A level's relative humidity.
    RelativeHumidityPercent,
    /// A level's wind speed.
    WindSpeedMps,
    /// The bearing a level's wind comes from.
    WindFromDeg,
    /// A trajectory's sampling interval.
    IntervalS,
    /// A trajectory's number of points.
    Points,
    /// A Monte Carlo run's number of samples.
    Samples,
    /// How many of a Monte Carlo run's impact points to keep.
    KeepPoints,
    /// The landing radius of a release window.
    TargetRadiusM,
    /// The probability of a release window.
    Probability,
    /// How many bundles a stick drops.
    BundleCount,
    /// The standard deviation of each of a stick's exits after the first.
    ExitJitterS,
    /// A standard deviation of the input errors.
    Sigma(Sigma),
}

/// A standard deviation of the input errors, as the fields of
/// [`Sigmas`](crate::ballistics::Sigmas) name them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sigma {
    /// Of the wind, per horizontal component.
    WindMps,
    /// Of the wind direction.
    WindDirectionDeg,
    /// Of the release timing.
    ReleaseTimingS,
    /// Of the release position, per horizontal component.
    ReleaseHorizontalM,
    /// Of the release height.
    ReleaseVerticalM,
    /// Of the release velocity, per component.
    ReleaseVelocityMps,
    /// Of the drag coefficient, relative.
    DragCoefficientRelative,
    /// Of the mass, relative.
    MassRelative,
    /// Of each stage's deployment instant.
    DeploymentDelayS,
    /// Of each stage's full drag area, relative.
    DragAreaRelative,
}

/// A part of a checked value that holds the parameter an error is about: a value inside it, or
/// an element of one of its lists.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Part {
    /// A scenario's release position.
    Position,
    /// A scenario's release velocity, or a plan's aircraft's.
    Velocity,
    /// A plan's aircraft.
    Aircraft,
    /// The target of a plan or a dispersion.
    Target,
    /// A plan's current position of the aircraft.
    CurrentPosition,
    /// Level `i` of a sounding, in the order given.
    Level(usize),
    /// Weight `i` of a forecast ensemble.
    Weight(usize),
    /// A random draw of the uncertain inputs: the drawn scenario holds the parameter.
    Draw,
    /// Bundle `k` of a stick (from 0), released its exit's time after the first.
    Bundle(usize),
}

/// An input value that is outside the range the model accepts.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamError {
    /// The parts that hold the parameter, outermost first (empty: the value checked holds it).
    pub parts: Vec<Part>,
    /// The parameter.
    pub param: Param,
    /// What is wrong with it, in words a person can act on.
    pub message: String,
}

impl ParamError {
    /// An error about `param`.
    pub fn new(param: Param, message: impl Into<String>) -> Self {
        Self { parts: Vec::new(), param, message: message.into() }
    }

    /// The same error, inside `part` (a scenario's `Position` + `UpM`).
    pub fn within(mut self, part: Part) -> Self {
        self.parts.insert(0, part);
        self
    }
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for part in &self.parts {
            write!(f, "{part:?}/")?;
        }
        write!(f, "{:?}: {}", self.param, self.message)
    }
}

/// A closed or half-open interval of accepted values for one parameter.
#[derive(Debug, Clone, Copy)]
pub struct Limit {
    /// The parameter it bounds.
    pub param: Param,
    /// Smallest accepted value.
    pub min: f64,
    /// Whether `min` itself is accepted.
    pub min_inclusive: bool,
    /// Largest accepted value (inclusive).
    pub max: f64,
}

impl Limit {
    const fn open(param: Param, min: f64, max: f64) -> Self {
        Self { param, min, min_inclusive: false, max }
    }

    const fn closed(param: Param, min: f64, max: f64) -> Self {
        Self { param, min, min_inclusive: true, max }
    }

    /// The same limit of another parameter (`NorthM` for [`HORIZONTAL_M`]).
    pub const fn named(self, param: Param) -> Self {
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

/// Whether `text` is plain text, fit for a name that is shown: no control characters (Unicode
/// category Cc) and no format characters (Cf: bidirectional overrides and isolates, zero-width
/// spaces and joiners, soft hyphens), which make a name show as another.
pub fn is_plain_text(text: &str) -> bool {
    text.chars().all(|c| !matches!(c.general_category(), GeneralCategory::Control | GeneralCategory::Format))
}

/// Checks every `(limit, value)` pair and returns all failures at once.
pub fn check_all(checks: &[(Limit, f64)]) -> Result<(), Vec<ParamError>> {
    let errors: Vec<ParamError> = checks.iter().filter_map(|(limit, value)| limit.check(*value).err()).collect();
    if errors.is_empty() { Ok(()) } else { Err(errors) }
}

/// Cargo mass.
pub const MASS_KG: Limit = Limit::closed(Param::MassKg, 0.001, 100_000.0);
/// Drag coefficient of the cargo, referred to its reference area.
pub const DRAG_COEFFICIENT: Limit = Limit::closed(Param::DragCoefficient, 0.01, 10.0);
/// Reference (frontal, midsection) area of the cargo.
pub const REFERENCE_AREA_M2: Limit = Limit::closed(Param::ReferenceAreaM2, 1e-6, 1_000.0);
/// Ballistic coefficient m / (Cd S).
pub const BALLISTIC_COEFFICIENT_KG_M2: Limit = Limit::closed(Param::BallisticCoefficientKgM2, 0.01, 1.0e6);
/// Gravitational acceleration.
pub const GRAVITY_MPS2: Limit = Limit::closed(Param::GravityMps2, 0.1, 30.0);
/// Constant air density.
pub const DENSITY_KG_M3: Limit = Limit::closed(Param::DensityKgM3, 0.0, 2.0);
/// ISA temperature deviation.
pub const TEMPERATURE_DEVIATION_K: Limit = Limit::closed(Param::TemperatureDeviationK, -80.0, 60.0);
/// Elevation of the ground plane above mean sea level.
pub const GROUND_ELEVATION_M: Limit = Limit::closed(Param::GroundElevationM, -1_000.0, 9_000.0);
/// Release height above the ground plane.
/// (At least a millimetre: below it the paper's t0 = sqrt(2 h / g) underflows.)
pub const RELEASE_UP_M: Limit = Limit::closed(Param::UpM, 0.001, 11_000.0);
/// Horizontal position component in the local frame (±1000 km).
pub const HORIZONTAL_M: Limit = Limit::closed(Param::EastM, -1.0e6, 1.0e6);
/// Any one velocity component or speed of the aircraft at release: the model keeps Cd
/// constant, which holds in the incompressible subsonic range (below about Mach 0.3 to 0.4).
pub const RELEASE_SPEED_MPS: Limit = Limit::closed(Param::SpeedMps, 0.0, 100.0);
/// Wind speed.
pub const WIND_SPEED_MPS: Limit = Limit::closed(Param::SpeedMps, 0.0, 50.0);
/// Height of a wind layer or of a wind measurement above the ground plane.
pub const WIND_UP_M: Limit = Limit::closed(Param::UpM, 0.0, 11_000.0);
/// Power-law shear exponent.
pub const POWER_LAW_EXPONENT: Limit = Limit::closed(Param::PowerLawExponent, 0.0, 1.0);
/// Aerodynamic roughness length of the terrain.
pub const ROUGHNESS_LENGTH_M: Limit = Limit::open(Param::RoughnessLengthM, 0.0, 10.0);
/// Most layers a wind profile may have.
pub const MAX_WIND_LAYERS: usize = 100;
/// Highest altitude above mean sea level the ISA troposphere model covers.
pub const ISA_MAX_ALTITUDE_M: f64 = 11_000.0;

/// A bearing in degrees true, `[0, 360)`.
pub fn check_bearing(param: Param, value: f64) -> Result<f64, ParamError> {
    if value.is_finite() && (0.0..360.0).contains(&value) {
        Ok(value)
    } else {
        Err(ParamError::new(param, format!("must be an angle in degrees in [0, 360), got {value}")))
    }
}

/// A signed speed component: its magnitude within `limit`.
pub fn check_component(param: Param, limit: Limit, value: f64) -> Result<f64, ParamError> {
    if value.is_finite() && value.abs() <= limit.max {
        Ok(value)
    } else {
        Err(ParamError::new(param, format!("must be a finite number in [-{0}, {0}], got {value}", limit.max)))
    }
}

/// A horizontal position (east, north) in the local frame: each component within
/// [`HORIZONTAL_M`].
pub fn check_horizontal(east_m: f64, north_m: f64) -> Vec<ParamError> {
    [(Param::EastM, east_m), (Param::NorthM, north_m)]
        .into_iter()
        .filter_map(|(param, value)| HORIZONTAL_M.named(param).check(value).err())
        .collect()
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
        assert!(check_bearing(Param::FromDeg, 360.0).is_err());
        assert!(check_bearing(Param::FromDeg, -0.5).is_err());
        assert!(check_bearing(Param::FromDeg, 359.9).is_ok());
    }

    #[test]
    fn plain_text_has_no_control_or_format_characters() {
        assert!(is_plain_text("main 2 (G-12) \u{e9}\u{4e2d}"));
        for hidden in
            ['\u{0}', '\t', '\u{85}', '\u{ad}', '\u{200b}', '\u{200d}', '\u{202e}', '\u{2066}', '\u{feff}', '\u{e0041}']
        {
            assert!(!is_plain_text(&format!("safe{hidden}exe.fdp")), "{:?}", hidden);
        }
    }

    #[test]
    fn within_prefixes_the_parameter() {
        let error = ParamError::new(Param::UpM, "bad").within(Part::Level(2)).within(Part::Draw);
        assert_eq!((error.parts, error.param), (vec![Part::Draw, Part::Level(2)], Param::UpM));
    }
}
