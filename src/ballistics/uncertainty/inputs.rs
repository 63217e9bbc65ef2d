//! How well the inputs of a drop are known, and how an error in each one changes the drop.
//!
//! An [`Uncertainty`] holds one standard deviation per kind of input error (zero means exact).
//! An [`Errors`] value is one realisation of those errors, in the inputs' own units, and
//! [`perturb`] applies it to a [`Scenario`]. The Monte Carlo method draws `Errors` at random;
//! the linearized method perturbs one input at a time by a small step. Both go through the same
//! [`perturb`], so they describe the same model of the errors:
//!
//! | input | unit | how the error changes the scenario |
//! | --- | --- | --- |
//! | [`Input::WindEast`], [`Input::WindNorth`] | m/s | added to the wind vector at every height (a fully correlated error of the wind estimate); for a shear law, added to its reference measurement, so it scales with the law |
//! | [`Input::WindDirection`] | deg | the whole wind profile is turned by this angle, clockwise (the wind comes from a larger bearing), before the component error is added |
//! | [`Input::ReleaseTiming`] | s | the release happens this much later, so the release point moves by the release ground velocity times the delay (height included, for a climbing or descending aircraft) |
//! | [`Input::ReleaseEast`], [`Input::ReleaseNorth`], [`Input::ReleaseUp`] | m | added to the release position |
//! | [`Input::VelocityEast`], [`Input::VelocityNorth`], [`Input::VelocityUp`] | m/s | added to the release ground velocity |
//! | [`Input::DragCoefficient`], [`Input::Mass`] | 1 (relative) | the cargo's own drag area and the mass are multiplied by one plus the error |
//! | [`Input::DeploymentDelay`] (one per parachute stage) | s | the stage's trigger instant moves by the error, never before release nor before the ordering rule allows |
//! | [`Input::StageDragArea`] (one per parachute stage) | 1 (relative) | the stage's full drag area is multiplied by one plus the error |
//!
//! The wind error changes the air the cargo falls through, not the aircraft's velocity over the
//! ground: the release velocity is what navigation measures, the wind is what the forecast says.
//!
//! Random draws are truncated at [`TRUNCATION_SIGMAS`] standard deviations (which lowers each
//! variance by about 0.01 %), so that a draw always describes a physical drop: a relative error
//! of at most 0.2 keeps mass and drag area above 0.2 times their nominal values, and
//! [`Uncertainty::check_against`] refuses a vertical or timing error whose truncated extreme
//! would put the release on or below the ground. A perturbed position or velocity component is
//! clamped into the model's range (±1000 km, ±100 m/s), and so are a perturbed mass and ballistic
//! coefficient; this matters only at the edge of the range.

use chacha20::rand_core::Rng;
use nalgebra::{Vector2, Vector3};
use rand_distr::{Distribution, StandardNormal};

use crate::ballistics::model::cargo::Cargo;
use crate::ballistics::model::limits::{self, Limit, Param, ParamError, Sigma};
use crate::ballistics::model::parachute::{MAX_STAGES, Stage};
use crate::ballistics::model::scenario::{Environment, ReleaseVelocity, Scenario};
use crate::ballistics::model::wind::{Layer, Wind};

/// Random draws are truncated (clamped) at this many standard deviations.
pub const TRUNCATION_SIGMAS: f64 = 4.0;

const fn sigma_limit(sigma: Sigma, max: f64) -> Limit {
    Limit { param: Param::Sigma(sigma), min: 0.0, min_inclusive: true, max }
}

/// Standard deviation of the wind error per horizontal component.
pub const WIND_MPS: Limit = sigma_limit(Sigma::WindMps, 20.0);
/// Standard deviation of the wind direction error.
pub const WIND_DIRECTION_DEG: Limit = sigma_limit(Sigma::WindDirectionDeg, 45.0);
/// Standard deviation of the release timing error.
pub const RELEASE_TIMING_S: Limit = sigma_limit(Sigma::ReleaseTimingS, 10.0);
/// Standard deviation of the release position error per horizontal component.
pub const RELEASE_HORIZONTAL_M: Limit = sigma_limit(Sigma::ReleaseHorizontalM, 1_000.0);
/// Standard deviation of the release height error.
pub const RELEASE_VERTICAL_M: Limit = sigma_limit(Sigma::ReleaseVerticalM, 1_000.0);
/// Standard deviation of the release velocity error per component.
pub const RELEASE_VELOCITY_MPS: Limit = sigma_limit(Sigma::ReleaseVelocityMps, 20.0);
/// Relative standard deviation of the drag coefficient (0.05 = 5 %).
pub const DRAG_COEFFICIENT_RELATIVE: Limit = sigma_limit(Sigma::DragCoefficientRelative, 0.2);
/// Relative standard deviation of the mass (0.05 = 5 %).
pub const MASS_RELATIVE: Limit = sigma_limit(Sigma::MassRelative, 0.2);
/// Standard deviation of each parachute stage's deployment instant.
pub const DEPLOYMENT_DELAY_S: Limit = sigma_limit(Sigma::DeploymentDelayS, 10.0);
/// Relative standard deviation of each parachute stage's full drag area.
pub const DRAG_AREA_RELATIVE: Limit = sigma_limit(Sigma::DragAreaRelative, 0.2);

/// Every standard deviation's limit.
pub const SIGMA_LIMITS: [Limit; 10] = [
    WIND_MPS,
    WIND_DIRECTION_DEG,
    RELEASE_TIMING_S,
    RELEASE_HORIZONTAL_M,
    RELEASE_VERTICAL_M,
    RELEASE_VELOCITY_MPS,
    DRAG_COEFFICIENT_RELATIVE,
    MASS_RELATIVE,
    DEPLOYMENT_DELAY_S,
    DRAG_AREA_RELATIVE,
];

/// Standard deviations of the input errors, zero meaning exact; unchecked until it becomes an
/// [`Uncertainty`]. Errors name each field as a [`Sigma`].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Sigmas {
    /// Wind, per horizontal component (east and north independently), m/s.
    pub wind_mps: f64,
    /// Wind direction, deg.
    pub wind_direction_deg: f64,
    /// Release timing, s.
    pub release_timing_s: f64,
    /// Release position, per horizontal component, m.
    pub release_horizontal_m: f64,
    /// Release height, m.
    pub release_vertical_m: f64,
    /// Release ground velocity, per component (east, north, up), m/s.
    pub release_velocity_mps: f64,
    /// Drag coefficient, relative (0.05 = 5 %).
    pub drag_coefficient_relative: f64,
    /// Mass, relative (0.05 = 5 %).
    pub mass_relative: f64,
    /// Each parachute stage's deployment instant, s (one draw per stage).
    pub deployment_delay_s: f64,
    /// Each parachute stage's full drag area, relative (one draw per stage).
    pub drag_area_relative: f64,
}

/// Checked standard deviations of the input errors, all independent and normally distributed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Uncertainty {
    sigmas: Sigmas,
}

impl Default for Uncertainty {
    fn default() -> Self {
        Self::exact()
    }
}

impl Uncertainty {
    /// Checks every standard deviation against its limit; errors name the [`Sigmas`] field as a
    /// [`Sigma`].
    pub fn new(sigmas: Sigmas) -> Result<Self, Vec<ParamError>> {
        limits::check_all(&[
            (WIND_MPS, sigmas.wind_mps),
            (WIND_DIRECTION_DEG, sigmas.wind_direction_deg),
            (RELEASE_TIMING_S, sigmas.release_timing_s),
            (RELEASE_HORIZONTAL_M, sigmas.release_horizontal_m),
            (RELEASE_VERTICAL_M, sigmas.release_vertical_m),
            (RELEASE_VELOCITY_MPS, sigmas.release_velocity_mps),
            (DRAG_COEFFICIENT_RELATIVE, sigmas.drag_coefficient_relative),
            (MASS_RELATIVE, sigmas.mass_relative),
            (DEPLOYMENT_DELAY_S, sigmas.deployment_delay_s),
            (DRAG_AREA_RELATIVE, sigmas.drag_area_relative),
        ])?;
        Ok(Self { sigmas })
    }

    /// Every input exact.
    pub fn exact() -> Self {
        Self { sigmas: Sigmas::default() }
    }

    /// The uncertainty of a stick's bundle whose exit is `exit_jitter_s` early or late on top of
    /// the release timing's error (one standard deviation each, independent): the timing's
    /// standard deviation becomes their quadrature sum. Not checked against the timing's limit:
    /// the two are checked apart.
    pub fn with_exit_jitter(&self, exit_jitter_s: f64) -> Self {
        let release_timing_s = self.sigmas.release_timing_s.hypot(exit_jitter_s);
        Self { sigmas: Sigmas { release_timing_s, ..self.sigmas } }
    }

    /// The standard deviations.
    pub fn sigmas(&self) -> &Sigmas {
        &self.sigmas
    }

    /// The standard deviation of one input's error, in the input's unit.
    pub fn sigma(&self, input: Input) -> f64 {
        let s = &self.sigmas;
        match input {
            Input::WindEast | Input::WindNorth => s.wind_mps,
            Input::WindDirection => s.wind_direction_deg,
            Input::ReleaseTiming => s.release_timing_s,
            Input::ReleaseEast | Input::ReleaseNorth => s.release_horizontal_m,
            Input::ReleaseUp => s.release_vertical_m,
            Input::VelocityEast | Input::VelocityNorth | Input::VelocityUp => s.release_velocity_mps,
            Input::DragCoefficient => s.drag_coefficient_relative,
            Input::Mass => s.mass_relative,
            Input::DeploymentDelay(_) => s.deployment_delay_s,
            Input::StageDragArea(_) => s.drag_area_relative,
            Input::EnsembleSpread => 0.0,
        }
    }

    /// How many inputs of a drop with `stages` parachute stages are uncertain (a nonzero standard
    /// deviation): a linearized covariance differentiates those, two solves each.
    pub fn uncertain_inputs(&self, stages: usize) -> usize {
        Input::all(stages).filter(|&input| self.sigma(input) > 0.0).count()
    }

    /// Whether every standard deviation is zero.
    pub fn is_exact(&self) -> bool {
        Input::all(MAX_STAGES).all(|input| self.sigma(input) == 0.0)
    }

    /// Refuses this uncertainty for `scenario` when a draw at `TRUNCATION_SIGMAS` of the
    /// vertical and timing errors together could put the release on or below the ground. The
    /// error names the release height's standard deviation (or the timing's when only timing moves
    /// the height).
    pub fn check_against(&self, scenario: &Scenario) -> Result<(), ParamError> {
        let up_mps = scenario.velocity().z.abs();
        let vertical = self.sigmas.release_vertical_m;
        let reach_m = TRUNCATION_SIGMAS * (vertical + up_mps * self.sigmas.release_timing_s);
        let height_m = scenario.height_m();
        if reach_m < height_m {
            return Ok(());
        }
        let param = if vertical > 0.0 { RELEASE_VERTICAL_M.param } else { RELEASE_TIMING_S.param };
        Err(ParamError::new(
            param,
            format!(
                "{TRUNCATION_SIGMAS} standard deviations of the release height error (vertical error plus vertical speed \
                 times timing error) reach {reach_m} m, not less than the {height_m} m release height: draws would \
                 release the cargo on or below the ground"
            ),
        ))
    }

    /// One random draw of the errors of a drop with `stages` parachute stages: a standard normal
    /// per input, truncated at `TRUNCATION_SIGMAS`, times the input's standard deviation. It
    /// always takes one normal deviate per input of [`Input::all`], in that order (so a drop
    /// without parachutes draws what it drew before they existed).
    pub fn draw<R: Rng + ?Sized>(&self, rng: &mut R, stages: usize) -> Errors {
        let mut errors = Errors::zero();
        for input in Input::all(stages) {
            let z: f64 = StandardNormal.sample(rng);
            errors.values[input.index()] = self.sigma(input) * z.clamp(-TRUNCATION_SIGMAS, TRUNCATION_SIGMAS);
        }
        errors
    }
}

/// How many inputs a stick's bundles share in a pass ([`Input::is_shared`]): the first of
/// [`Input::ALL`], through the release velocity.
pub const SHARED_INPUTS: usize = 10;

/// One uncertain input of a drop.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Input {
    /// East component of the wind, m/s.
    WindEast,
    /// North component of the wind, m/s.
    WindNorth,
    /// Wind direction, deg clockwise.
    WindDirection,
    /// Release time, s (positive = later).
    ReleaseTiming,
    /// Release position east, m.
    ReleaseEast,
    /// Release position north, m.
    ReleaseNorth,
    /// Release height, m.
    ReleaseUp,
    /// Release ground velocity east, m/s.
    VelocityEast,
    /// Release ground velocity north, m/s.
    VelocityNorth,
    /// Release ground velocity up, m/s.
    VelocityUp,
    /// Drag coefficient (so drag area), relative.
    DragCoefficient,
    /// Mass, relative.
    Mass,
    /// The deployment instant of parachute stage `i` (from 0), s (positive = later).
    DeploymentDelay(u8),
    /// The full drag area of parachute stage `i`, relative.
    StageDragArea(u8),
    /// The spread of a forecast ensemble's members (an error budget's entry, not a drawn error).
    EnsembleSpread,
}

impl Input {
    /// Number of inputs of every drop.
    pub const COUNT: usize = 12;
    /// Number of inputs of a drop with the most parachute stages, and the ensemble's spread.
    pub const MAX: usize = Self::COUNT + 2 * MAX_STAGES + 1;

    /// The inputs of every drop, in a fixed order (the order of an error budget and of random draws).
    pub const ALL: [Input; Input::COUNT] = [
        Input::WindEast,
        Input::WindNorth,
        Input::WindDirection,
        Input::ReleaseTiming,
        Input::ReleaseEast,
        Input::ReleaseNorth,
        Input::ReleaseUp,
        Input::VelocityEast,
        Input::VelocityNorth,
        Input::VelocityUp,
        Input::DragCoefficient,
        Input::Mass,
    ];

    /// The inputs of a drop with `stages` parachute stages: [`Input::ALL`], then each stage's
    /// deployment delay and drag area.
    pub fn all(stages: usize) -> impl Iterator<Item = Input> {
        let stages =
            (0..stages.min(MAX_STAGES) as u8).flat_map(|i| [Input::DeploymentDelay(i), Input::StageDragArea(i)]);
        Input::ALL.into_iter().chain(stages)
    }

    /// The place of this input's error in [`Errors`]: its place in [`Input::ALL`], then the
    /// stages' inputs in the order of [`Input::all`], the ensemble's spread last.
    fn index(self) -> usize {
        match self {
            Self::WindEast => 0,
            Self::WindNorth => 1,
            Self::WindDirection => 2,
            Self::ReleaseTiming => 3,
            Self::ReleaseEast => 4,
            Self::ReleaseNorth => 5,
            Self::ReleaseUp => 6,
            Self::VelocityEast => 7,
            Self::VelocityNorth => 8,
            Self::VelocityUp => 9,
            Self::DragCoefficient => 10,
            Self::Mass => 11,
            Self::DeploymentDelay(i) => Self::COUNT + 2 * usize::from(i),
            Self::StageDragArea(i) => Self::COUNT + 2 * usize::from(i) + 1,
            Self::EnsembleSpread => Self::MAX - 1,
        }
    }

    /// Whether a stick's bundles share this input's error in a pass: the wind and its direction,
    /// the release timing, position and velocity are the aircraft's and the air's, common to the
    /// pass; the mass, drag and parachute stages are each bundle's own.
    pub fn is_shared(self) -> bool {
        self.shared_slot().is_some()
    }

    /// A shared input's place among the inputs a pass shares (the first `SHARED_INPUTS` of
    /// [`Input::ALL`]).
    pub fn shared_slot(self) -> Option<usize> {
        let index = self.index();
        (index < SHARED_INPUTS).then_some(index)
    }

    /// The parachute stage this input belongs to, if it does.
    pub fn stage(self) -> Option<usize> {
        match self {
            Self::DeploymentDelay(i) | Self::StageDragArea(i) => Some(usize::from(i)),
            _ => None,
        }
    }

    /// A snake_case name for the input, for reports (`wind_east`, `release_timing`, ...); a
    /// stage's inputs are named without their stage (see [`Input::stage`]).
    pub fn name(self) -> &'static str {
        match self {
            Self::DeploymentDelay(_) => "deployment_delay",
            Self::StageDragArea(_) => "drag_area",
            Self::EnsembleSpread => "ensemble_spread",
            Self::WindEast => "wind_east",
            Self::WindNorth => "wind_north",
            Self::WindDirection => "wind_direction",
            Self::ReleaseTiming => "release_timing",
            Self::ReleaseEast => "release_east",
            Self::ReleaseNorth => "release_north",
            Self::ReleaseUp => "release_up",
            Self::VelocityEast => "velocity_east",
            Self::VelocityNorth => "velocity_north",
            Self::VelocityUp => "velocity_up",
            Self::DragCoefficient => "drag_coefficient",
            Self::Mass => "mass",
        }
    }

    /// The input's unit (`"1"` for a relative quantity).
    pub fn unit(self) -> &'static str {
        match self {
            Self::WindEast | Self::WindNorth | Self::VelocityEast | Self::VelocityNorth | Self::VelocityUp => "m/s",
            Self::WindDirection => "deg",
            Self::ReleaseTiming | Self::DeploymentDelay(_) => "s",
            Self::ReleaseEast | Self::ReleaseNorth | Self::ReleaseUp | Self::EnsembleSpread => "m",
            Self::DragCoefficient | Self::Mass | Self::StageDragArea(_) => "1",
        }
    }
}

/// One realisation of the input errors, in each input's unit, and for a forecast ensemble the
/// member drawn (`None`: the ensemble's mean).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Errors {
    values: [f64; Input::MAX],
    member: Option<usize>,
}

impl Default for Errors {
    fn default() -> Self {
        Self { values: [0.0; Input::MAX], member: None }
    }
}

impl Errors {
    /// No error at all.
    pub fn zero() -> Self {
        Self::default()
    }

    /// An error of `value` in `input` alone.
    pub fn only(input: Input, value: f64) -> Self {
        Self::zero().with(input, value)
    }

    /// The same errors with `value` in `input`.
    pub fn with(mut self, input: Input, value: f64) -> Self {
        self.values[input.index()] = value;
        self
    }

    /// The same errors, for ensemble member `member`.
    pub fn for_member(self, member: usize) -> Self {
        Self { member: Some(member), ..self }
    }

    /// The error of one input.
    pub fn get(&self, input: Input) -> f64 {
        self.values[input.index()]
    }

    /// These errors with the shared inputs' errors and the member of `pass` (a stick's first
    /// bundle's draw; see [`Input::is_shared`]).
    pub fn sharing(mut self, pass: &Errors) -> Self {
        for input in Input::ALL.into_iter().filter(|input| input.is_shared()) {
            self.values[input.index()] = pass.values[input.index()];
        }
        Self { member: pass.member, ..self }
    }
}

/// `scenario` with the input errors `errors` applied, as the module documentation describes.
/// With zero errors the result is the scenario itself, bit for bit. Fails only when the
/// perturbed release leaves the model's range in a way clamping cannot fix (the release on or
/// below the ground, above the atmosphere's ceiling, a non-positive mass or drag area); errors
/// name `position/...`, `velocity/...` or the cargo's fields.
pub fn perturb(scenario: &Scenario, errors: &Errors) -> Result<Scenario, Vec<ParamError>> {
    let e = |input| errors.get(input);
    let velocity = scenario.velocity();
    let position = scenario.position()
        + velocity * e(Input::ReleaseTiming)
        + Vector3::new(e(Input::ReleaseEast), e(Input::ReleaseNorth), e(Input::ReleaseUp));
    let horizontal = limits::HORIZONTAL_M.max;
    let position =
        Vector3::new(position.x.clamp(-horizontal, horizontal), position.y.clamp(-horizontal, horizontal), position.z);
    let speed = limits::RELEASE_SPEED_MPS.max;
    let velocity = (velocity + Vector3::new(e(Input::VelocityEast), e(Input::VelocityNorth), e(Input::VelocityUp)))
        .map(|v| v.clamp(-speed, speed));
    let environment = scenario.environment();
    // A forecast ensemble's member drawn, or the ensemble's mean.
    let drawn = match (environment.wind().as_ensemble(), errors.member) {
        (Some(ensemble), Some(member)) => ensemble.members().get(member).unwrap_or(environment.wind()),
        _ => environment.wind(),
    };
    let wind = perturb_wind(drawn, e(Input::WindDirection), Vector2::new(e(Input::WindEast), e(Input::WindNorth)));
    let environment = Environment::new(Some(environment.gravity_mps2()), environment.atmosphere().clone(), wind)
        .map_err(|e| vec![e])?;
    let cargo = scenario.cargo();
    let stages: Vec<Stage> = cargo
        .stages()
        .iter()
        .zip(0u8..)
        .map(|(stage, i)| stage.perturbed(e(Input::DeploymentDelay(i)), 1.0 + e(Input::StageDragArea(i))))
        .collect();
    let cargo = perturb_cargo(cargo, e(Input::Mass), e(Input::DragCoefficient))?.with_stages_unchecked(stages);
    scenario.on_same_ground(cargo, position, ReleaseVelocity::Vector(velocity), environment)
}

/// `scenario` with the wind of its forecast ensemble's member `member` in place of the
/// ensemble's mean, its ground velocity at release held as in every draw of `perturb`.
pub fn with_member(scenario: &Scenario, member: usize) -> Result<Scenario, Vec<ParamError>> {
    perturb(scenario, &Errors::zero().for_member(member))
}

/// The wind turned clockwise by `rotation_deg`, then shifted by `offset`.
fn perturb_wind(wind: &Wind, rotation_deg: f64, offset: Vector2<f64>) -> Wind {
    let (sin, cos) = rotation_deg.to_radians().sin_cos();
    let change = |v: Vector2<f64>| Vector2::new(v.x * cos + v.y * sin, v.y * cos - v.x * sin) + offset;
    match wind {
        Wind::Calm if offset == Vector2::zeros() => Wind::Calm,
        Wind::Calm => Wind::Constant(offset),
        Wind::Constant(v) => Wind::Constant(change(*v)),
        Wind::Layers(layers) => Wind::Layers(
            layers.iter().map(|layer| Layer { up_m: layer.up_m, velocity: change(layer.velocity) }).collect(),
        ),
        Wind::Shear { reference_up_m, reference, law } => {
            Wind::Shear { reference_up_m: *reference_up_m, reference: change(*reference), law: *law }
        }
        Wind::Ensemble(ensemble) => ensemble.map(|member| perturb_wind(member, rotation_deg, offset)),
    }
}

/// The cargo without its stages (the caller draws them), its mass and drag area scaled by one
/// plus the relative errors, clamped into the model's range; a factor that is not positive is
/// refused.
fn perturb_cargo(cargo: &Cargo, mass_error: f64, drag_error: f64) -> Result<Cargo, Vec<ParamError>> {
    if mass_error == 0.0 && drag_error == 0.0 {
        return Ok(cargo.with_stages_unchecked(Vec::new()));
    }
    let errors: Vec<ParamError> = [(MASS_RELATIVE.param, mass_error), (DRAG_COEFFICIENT_RELATIVE.param, drag_error)]
        .into_iter()
        .filter(|(_, error)| (1.0 + error).is_nan() || 1.0 + error <= 0.0)
        .map(|(param, error)| ParamError::new(param, format!("a relative error of {error} leaves nothing to scale")))
        .collect();
    if !errors.is_empty() {
        return Err(errors);
    }
    let (mass, ballistic) = (limits::MASS_KG, limits::BALLISTIC_COEFFICIENT_KG_M2);
    let mass_kg = (cargo.mass_kg() * (1.0 + mass_error)).clamp(mass.min, mass.max);
    let ballistic_kg_m2 = (mass_kg / (cargo.drag_area_m2() * (1.0 + drag_error))).clamp(ballistic.min, ballistic.max);
    Cargo::from_ballistic_coefficient(mass_kg, ballistic_kg_m2)
}

/// The member that a uniform draw `u` in [0, 1) picks among `weights` (normalized).
pub(super) fn pick(weights: &[f64], u: f64) -> usize {
    let mut cumulative = 0.0;
    for (i, weight) in weights.iter().enumerate() {
        cumulative += weight;
        if u < cumulative {
            return i;
        }
    }
    weights.len() - 1
}

#[cfg(test)]
mod tests {
    use chacha20::ChaCha8Rng;
    use chacha20::rand_core::SeedableRng;

    use super::*;
    use crate::ballistics::testing::*;
    use crate::ballistics::*;
    use crate::ballistics::{Atmosphere, ShearLaw};

    #[test]
    fn each_input_has_its_own_place_in_the_errors() {
        for (place, input) in Input::ALL.into_iter().enumerate() {
            assert_eq!(input.index(), place, "{input:?}");
        }
        let mut places: Vec<usize> = Input::all(MAX_STAGES).chain([Input::EnsembleSpread]).map(Input::index).collect();
        assert!(places.iter().all(|&place| place < Input::MAX));
        places.sort_unstable();
        places.dedup();
        assert_eq!(places.len(), Input::MAX);
    }

    fn scenario(wind: Wind, velocity: Vector3<f64>) -> Scenario {
        let environment = Environment::new(None, Atmosphere::constant(1.225).unwrap(), wind).unwrap();
        Scenario::new(
            Cargo::new(10.0, 1.05, 0.09).unwrap(),
            Vector3::new(100.0, 200.0, 150.0),
            ReleaseVelocity::Vector(velocity),
            environment,
        )
        .unwrap()
    }

    #[test]
    fn limits_name_the_fields() {
        let errors = Uncertainty::new(Sigmas { wind_mps: -1.0, mass_relative: 0.5, ..Sigmas::default() }).unwrap_err();
        let params: Vec<_> = errors.iter().map(named).collect();
        assert_eq!(params, [(vec![], Param::Sigma(Sigma::WindMps)), (vec![], Param::Sigma(Sigma::MassRelative))]);
        assert!(Uncertainty::new(Sigmas { release_timing_s: f64::NAN, ..Sigmas::default() }).is_err());
        assert!(Uncertainty::new(Sigmas::default()).unwrap().is_exact());
    }

    #[test]
    fn zero_errors_leave_the_scenario_unchanged() {
        for wind in [Wind::Calm, Wind::constant_vector(3.0, -4.0).unwrap()] {
            let s = scenario(wind, Vector3::new(30.0, 5.0, -2.0));
            assert_eq!(perturb(&s, &Errors::zero()).unwrap(), s);
        }
    }

    #[test]
    fn timing_moves_the_release_along_the_ground_velocity() {
        let s = scenario(Wind::Calm, Vector3::new(30.0, -10.0, 2.0));
        let late = perturb(&s, &Errors::only(Input::ReleaseTiming, 0.5)).unwrap();
        assert!((late.position() - (s.position() + Vector3::new(15.0, -5.0, 1.0))).norm() < 1e-12);
        assert_eq!(late.velocity(), s.velocity());
    }

    #[test]
    fn a_positive_direction_error_turns_the_wind_clockwise() {
        // A wind toward the north, turned 90 degrees clockwise, blows toward the east.
        let s = scenario(Wind::constant_vector(0.0, 10.0).unwrap(), Vector3::zeros());
        let turned = perturb(&s, &Errors::only(Input::WindDirection, 90.0)).unwrap();
        assert!((turned.environment().wind().at(0.0) - Vector2::new(10.0, 0.0)).norm() < 1e-12);
        let shifted = perturb(&s, &Errors::only(Input::WindEast, 2.0)).unwrap();
        assert!((shifted.environment().wind().at(50.0) - Vector2::new(2.0, 10.0)).norm() < 1e-12);
    }

    #[test]
    fn a_shear_law_takes_the_error_on_its_reference() {
        let wind = Wind::shear(10.0, 8.0, 270.0, ShearLaw::Power { exponent: 1.0 / 7.0 }).unwrap();
        let s = scenario(wind, Vector3::zeros());
        let shifted = perturb(&s, &Errors::only(Input::WindNorth, 1.0)).unwrap();
        assert!((shifted.environment().wind().at(10.0) - Vector2::new(8.0, 1.0)).norm() < 1e-12);
        assert_eq!(shifted.environment().wind().at(0.0), Vector2::zeros());
    }

    #[test]
    fn relative_errors_scale_mass_and_drag_area() {
        let s = scenario(Wind::Calm, Vector3::zeros());
        let heavier = perturb(&s, &Errors::only(Input::Mass, 0.1)).unwrap();
        assert!((heavier.cargo().mass_kg() - 11.0).abs() < 1e-12);
        assert!((heavier.cargo().drag_area_m2() - s.cargo().drag_area_m2()).abs() < 1e-15);
        let draggier = perturb(&s, &Errors::only(Input::DragCoefficient, -0.1)).unwrap();
        assert!((draggier.cargo().drag_area_m2() - 0.9 * s.cargo().drag_area_m2()).abs() < 1e-15);
        let mass = perturb(&s, &Errors::only(Input::Mass, -1.0)).unwrap_err();
        assert_eq!(named(&mass[0]), (vec![], Param::Sigma(Sigma::MassRelative)));
        assert!(perturb(&s, &Errors::only(Input::DragCoefficient, f64::NAN)).is_err());
    }

    #[test]
    fn a_release_height_error_that_reaches_the_ground_is_refused() {
        let s = scenario(Wind::Calm, Vector3::new(0.0, 0.0, -5.0));
        let vertical = Uncertainty::new(Sigmas { release_vertical_m: 40.0, ..Sigmas::default() }).unwrap();
        assert_eq!(named(&vertical.check_against(&s).unwrap_err()), (vec![], Param::Sigma(Sigma::ReleaseVerticalM)));
        let timing = Uncertainty::new(Sigmas { release_timing_s: 8.0, ..Sigmas::default() }).unwrap();
        assert_eq!(named(&timing.check_against(&s).unwrap_err()), (vec![], Param::Sigma(Sigma::ReleaseTimingS)));
        let fine = Uncertainty::new(Sigmas { release_vertical_m: 10.0, release_timing_s: 1.0, ..Sigmas::default() });
        assert!(fine.unwrap().check_against(&s).is_ok());
    }

    #[test]
    fn draws_are_truncated_and_scaled() {
        let uncertainty = Uncertainty::new(Sigmas { wind_mps: 2.0, mass_relative: 0.1, ..Sigmas::default() }).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut sum_squares = 0.0;
        let n = 4000;
        for _ in 0..n {
            let errors = uncertainty.draw(&mut rng, 0);
            assert!(errors.get(Input::WindEast).abs() <= 8.0);
            assert!(errors.get(Input::Mass).abs() <= 0.4 + 1e-15);
            assert_eq!(errors.get(Input::ReleaseTiming), 0.0);
            sum_squares += errors.get(Input::WindNorth).powi(2);
        }
        let sigma = (sum_squares / f64::from(n)).sqrt();
        assert!((sigma - 2.0).abs() < 0.1, "{sigma}");
    }

    #[test]
    fn perturbing_with_no_error_keeps_the_impact() {
        let scenario = reference_scenario();
        let perturbed = uncertainty::inputs::perturb(&scenario, &Errors::zero()).unwrap();
        assert_eq!(simulate(&perturbed, Model::Numerical).unwrap(), simulate(&scenario, Model::Numerical).unwrap());
    }
}
