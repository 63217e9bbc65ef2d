//! A drop scenario: the cargo, its release state and the environment it falls through.

use nalgebra::{Vector2, Vector3};

use super::atmosphere::Atmosphere;
use super::cargo::Cargo;
use super::constants::{SEA_LEVEL_DENSITY, STANDARD_GRAVITY};
use super::ground::{Ground, OffSurface};
use super::limits::{self, Param, ParamError, Part};
use super::wind::{self, Wind};

/// Gravity, air and wind: everything the cargo falls through.
#[derive(Debug, Clone, PartialEq)]
pub struct Environment {
    gravity_mps2: f64,
    atmosphere: Atmosphere,
    wind: Wind,
}

impl Environment {
    /// An environment with `gravity_mps2` (standard gravity when `None`).
    pub fn new(gravity_mps2: Option<f64>, atmosphere: Atmosphere, wind: Wind) -> Result<Self, ParamError> {
        let gravity_mps2 = limits::GRAVITY_MPS2.check(gravity_mps2.unwrap_or(STANDARD_GRAVITY))?;
        Ok(Self { gravity_mps2, atmosphere, wind })
    }

    /// An environment without gravity, for tests of the drag alone (requests cannot ask for one).
    #[cfg(test)]
    pub(crate) fn weightless(atmosphere: Atmosphere, wind: Wind) -> Self {
        Self { gravity_mps2: 0.0, atmosphere, wind }
    }

    /// Gravitational acceleration, m/s^2.
    pub fn gravity_mps2(&self) -> f64 {
        self.gravity_mps2
    }

    /// The atmosphere.
    pub fn atmosphere(&self) -> &Atmosphere {
        &self.atmosphere
    }

    /// The wind field.
    pub fn wind(&self) -> &Wind {
        &self.wind
    }
}

/// How the velocity at release is given.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ReleaseVelocity {
    /// Ground velocity components (east, north, up), m/s.
    Vector(Vector3<f64>),
    /// Ground speed along a track (degrees true) and a vertical speed (positive up).
    Track { ground_speed_mps: f64, track_deg: f64, vertical_speed_mps: f64 },
    /// Airspeed along a heading (degrees true) and a vertical speed; the ground velocity adds the
    /// wind at release height.
    Heading { airspeed_mps: f64, heading_deg: f64, vertical_speed_mps: f64 },
}

impl ReleaseVelocity {
    /// The ground velocity this describes at a release height of `up_m` in `wind`, checked
    /// against the model's speed limits.
    pub fn ground_velocity(&self, wind: &Wind, up_m: f64) -> Result<Vector3<f64>, Vec<ParamError>> {
        let speed = limits::RELEASE_SPEED_MPS;
        let (horizontal, vertical, checks) = match *self {
            Self::Vector(v) => (
                v.xy(),
                v.z,
                vec![
                    limits::check_component(Param::EastMps, speed, v.x),
                    limits::check_component(Param::NorthMps, speed, v.y),
                    limits::check_component(Param::UpMps, speed, v.z),
                ],
            ),
            Self::Track { ground_speed_mps, track_deg, vertical_speed_mps } => (
                wind::unit_toward(track_deg) * ground_speed_mps,
                vertical_speed_mps,
                vec![
                    speed.named(Param::GroundSpeedMps).check(ground_speed_mps),
                    limits::check_bearing(Param::TrackDeg, track_deg),
                    limits::check_component(Param::VerticalSpeedMps, speed, vertical_speed_mps),
                ],
            ),
            Self::Heading { airspeed_mps, heading_deg, vertical_speed_mps } => (
                wind::unit_toward(heading_deg) * airspeed_mps + wind.at(up_m),
                vertical_speed_mps,
                vec![
                    speed.named(Param::AirspeedMps).check(airspeed_mps),
                    limits::check_bearing(Param::HeadingDeg, heading_deg),
                    limits::check_component(Param::VerticalSpeedMps, speed, vertical_speed_mps),
                ],
            ),
        };
        let errors: Vec<ParamError> = checks.into_iter().filter_map(Result::err).collect();
        if errors.is_empty() { Ok(Vector3::new(horizontal.x, horizontal.y, vertical)) } else { Err(errors) }
    }
}

/// The true airspeed of an indicated one, taken as equivalent airspeed (EAS): the speed at
/// sea-level density with the same dynamic pressure, so `TAS = EAS sqrt(1.225 / rho)` in air of
/// `density_kg_m3`. Both must be within the model's release speeds; errors name
/// [`Param::IndicatedAirspeedMps`].
pub fn true_airspeed_mps(indicated_airspeed_mps: f64, density_kg_m3: f64) -> Result<f64, ParamError> {
    let limit = limits::RELEASE_SPEED_MPS.named(Param::IndicatedAirspeedMps);
    let indicated = limit.check(indicated_airspeed_mps)?;
    let true_airspeed = indicated * (SEA_LEVEL_DENSITY / density_kg_m3).sqrt();
    if indicated == 0.0 || true_airspeed <= limit.max {
        Ok(if indicated == 0.0 { 0.0 } else { true_airspeed })
    } else {
        Err(ParamError::new(
            Param::IndicatedAirspeedMps,
            format!(
                "gives a true airspeed of {true_airspeed} m/s in the air of {density_kg_m3} kg/m^3 at release, above the \
                 model's {} m/s",
                limit.max
            ),
        ))
    }
}

/// A valid drop: release above the ground, inside the model's ranges.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    cargo: Cargo,
    position: Vector3<f64>,
    velocity: Vector3<f64>,
    environment: Environment,
    ground: Ground,
}

/// Why a release cannot fall onto a terrain surface.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GroundError {
    /// The surface has no height under the release.
    Off(OffSurface),
    /// The release is at or below the terrain under it, which is at `terrain_m` (above the
    /// reference plane).
    NotAbove {
        /// The terrain's height under the release, m.
        terrain_m: f64,
    },
}

impl GroundError {
    /// The error as one of the release's height (`Position` + `UpM`), in words.
    pub fn param_error(&self) -> ParamError {
        let message = match self {
            Self::Off(off) => format!(
                "the release at east {:.1} m, north {:.1} m is not over the terrain ({})",
                off.east_m,
                off.north_m,
                if off.void { "a void of its elevation model" } else { "outside every elevation model" }
            ),
            Self::NotAbove { terrain_m } => {
                format!("the release is at or below the terrain under it, {terrain_m:.2} m above the reference plane")
            }
        };
        ParamError::new(Param::UpM, message).within(Part::Position)
    }
}

impl Scenario {
    /// A scenario releasing `cargo` at `position` (east, north, up above the ground plane, m).
    /// Errors are within [`Part::Position`] and [`Part::Velocity`].
    pub fn new(
        cargo: Cargo,
        position: Vector3<f64>,
        velocity: ReleaseVelocity,
        environment: Environment,
    ) -> Result<Self, Vec<ParamError>> {
        let mut errors = limits::check_horizontal(position.x, position.y);
        errors.extend(check_release_height(position.z, &environment).err());
        errors.iter_mut().for_each(|e| *e = e.clone().within(Part::Position));
        let ground_velocity = velocity.ground_velocity(environment.wind(), position.z);
        match ground_velocity {
            Ok(v) if errors.is_empty() => {
                if let Some(error) = check_apex(position.z, v.z, &environment) {
                    errors.push(error.within(Part::Velocity));
                } else {
                    return Ok(Self { cargo, position, velocity: v, environment, ground: Ground::Plane });
                }
            }
            Ok(_) => {}
            Err(velocity_errors) => errors.extend(velocity_errors.into_iter().map(|e| e.within(Part::Velocity))),
        }
        Err(errors)
    }

    /// The cargo.
    pub fn cargo(&self) -> &Cargo {
        &self.cargo
    }

    /// Release position (east, north, up), m.
    pub fn position(&self) -> Vector3<f64> {
        self.position
    }

    /// Release ground velocity (east, north, up), m/s.
    pub fn velocity(&self) -> Vector3<f64> {
        self.velocity
    }

    /// The environment.
    pub fn environment(&self) -> &Environment {
        &self.environment
    }

    /// What the fall ends on.
    pub fn ground(&self) -> &Ground {
        &self.ground
    }

    /// The same release falling onto `ground`: it must be above the ground under it.
    pub fn on_ground(self, ground: Ground) -> Result<Self, GroundError> {
        let terrain_m = ground.height_m(self.position.x, self.position.y).map_err(GroundError::Off)?;
        if self.position.z <= terrain_m {
            return Err(GroundError::NotAbove { terrain_m });
        }
        Ok(Self { ground, ..self })
    }

    /// A scenario like [`Scenario::new`]'s falling onto this scenario's ground (the same surface),
    /// its release checked against it.
    pub fn on_same_ground(
        &self,
        cargo: Cargo,
        position: Vector3<f64>,
        velocity: ReleaseVelocity,
        environment: Environment,
    ) -> Result<Self, Vec<ParamError>> {
        let scenario = Self::new(cargo, position, velocity, environment)?;
        match self.ground {
            Ground::Plane => Ok(scenario),
            ref ground => scenario.on_ground(ground.clone()).map_err(|error| vec![error.param_error()]),
        }
    }

    /// The height of the ground under the release above the reference plane, m (0 on the plane).
    pub fn ground_under_release_m(&self) -> f64 {
        self.ground.height_m(self.position.x, self.position.y).unwrap_or(0.0)
    }

    /// Release height above the ground plane, m.
    pub fn height_m(&self) -> f64 {
        self.position.z
    }

    /// Air density at the release height, kg/m^3.
    pub fn release_density_kg_m3(&self) -> f64 {
        self.environment.atmosphere.density(self.position.z)
    }

    /// Wind at the release height, m/s.
    pub fn release_wind(&self) -> Vector2<f64> {
        self.environment.wind.at(self.position.z)
    }

    /// The highest the cargo can rise above the ground plane: the release height plus the
    /// climb a release going up would coast through without drag, m.
    pub fn apex_up_m(&self) -> f64 {
        apex_up_m(self.position.z, self.velocity.z, self.environment.gravity_mps2)
    }

    /// The same release of another cargo (a stage left out, or drawn with errors).
    pub fn with_cargo(&self, cargo: Cargo) -> Self {
        Self { cargo, ..self.clone() }
    }

    /// The same scenario released at another horizontal position (same height and velocity).
    pub fn moved_to(&self, east_m: f64, north_m: f64) -> Self {
        Self { position: Vector3::new(east_m, north_m, self.position.z), ..self.clone() }
    }
}

/// The highest a release at `up_m` climbing at `vertical_speed_mps` coasts to without drag, m.
pub fn apex_up_m(up_m: f64, vertical_speed_mps: f64, gravity_mps2: f64) -> f64 {
    if vertical_speed_mps > 0.0 { up_m + vertical_speed_mps * vertical_speed_mps / (2.0 * gravity_mps2) } else { up_m }
}

/// The release must be above the ground and, with the ISA, below its ceiling.
fn check_release_height(up_m: f64, environment: &Environment) -> Result<f64, ParamError> {
    let up_m = limits::RELEASE_UP_M.check(up_m).map_err(|_| {
        ParamError::new(
            Param::UpM,
            format!(
                "the release must be above the ground plane, in [{}, {}] m, got {up_m}",
                limits::RELEASE_UP_M.min,
                limits::RELEASE_UP_M.max
            ),
        )
    })?;
    let atmosphere = environment.atmosphere();
    if let (Some(ceiling), Some(elevation)) = (atmosphere.ceiling_msl_m(), atmosphere.ground_elevation_m())
        && elevation + up_m > ceiling
    {
        return Err(ParamError::new(
            Param::UpM,
            format!(
                "the release at {} m above mean sea level is above the {ceiling} m ceiling of the ISA troposphere model",
                elevation + up_m
            ),
        ));
    }
    Ok(up_m)
}

/// A climbing release must not carry the cargo above the atmosphere's ceiling.
fn check_apex(up_m: f64, up_mps: f64, environment: &Environment) -> Option<ParamError> {
    check_release_height(apex_up_m(up_m, up_mps, environment.gravity_mps2()), environment).err().map(|_| {
        ParamError::new(Param::UpMps, format!("a climb at {up_mps} m/s carries the cargo above the model's ceiling"))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ballistics::testing::named;

    fn environment(wind: Wind) -> Environment {
        Environment::new(None, Atmosphere::isa(0.0, 0.0).unwrap(), wind).unwrap()
    }

    fn cargo() -> Cargo {
        Cargo::new(10.0, 1.05, 0.09).unwrap()
    }

    #[test]
    fn airspeed_and_heading_add_the_wind_at_release_height() {
        let wind = Wind::constant_from(10.0, 90.0).unwrap();
        let velocity = ReleaseVelocity::Heading { airspeed_mps: 30.0, heading_deg: 90.0, vertical_speed_mps: -1.0 };
        let v = velocity.ground_velocity(&wind, 100.0).unwrap();
        assert!((v - Vector3::new(20.0, 0.0, -1.0)).norm() < 1e-12);
    }

    #[test]
    fn an_indicated_airspeed_is_the_true_one_at_sea_level_and_faster_in_thin_air() {
        assert_eq!(true_airspeed_mps(40.0, SEA_LEVEL_DENSITY), Ok(40.0));
        // At 3,000 m of the ISA (0.9093 kg/m^3) 40 m/s EAS is 46.43 m/s TAS.
        assert!((true_airspeed_mps(40.0, 0.9093).unwrap() - 40.0 * (1.225f64 / 0.9093).sqrt()).abs() < 1e-12);
        assert_eq!(true_airspeed_mps(0.0, 0.0), Ok(0.0));
        assert_eq!(true_airspeed_mps(90.0, 0.5).unwrap_err().param, Param::IndicatedAirspeedMps);
        assert_eq!(true_airspeed_mps(40.0, 0.0).unwrap_err().param, Param::IndicatedAirspeedMps);
        assert_eq!(true_airspeed_mps(-1.0, 1.0).unwrap_err().param, Param::IndicatedAirspeedMps);
    }

    #[test]
    fn track_form_points_along_the_track() {
        let velocity = ReleaseVelocity::Track { ground_speed_mps: 20.0, track_deg: 180.0, vertical_speed_mps: 0.0 };
        let v = velocity.ground_velocity(&Wind::Calm, 100.0).unwrap();
        assert!((v - Vector3::new(0.0, -20.0, 0.0)).norm() < 1e-12);
    }

    #[test]
    fn a_release_on_or_below_the_ground_is_refused() {
        let error = Scenario::new(
            cargo(),
            Vector3::new(0.0, 0.0, 0.0),
            ReleaseVelocity::Vector(Vector3::zeros()),
            environment(Wind::Calm),
        )
        .unwrap_err();
        assert_eq!(named(&error[0]), (vec![Part::Position], Param::UpM));
    }

    #[test]
    fn the_isa_ceiling_is_enforced_for_the_release_and_its_climb() {
        let high = Environment::new(None, Atmosphere::isa(9000.0, 0.0).unwrap(), Wind::Calm).unwrap();
        let at = |up: f64, vz: f64| {
            Scenario::new(
                cargo(),
                Vector3::new(0.0, 0.0, up),
                ReleaseVelocity::Vector(Vector3::new(0.0, 0.0, vz)),
                high.clone(),
            )
        };
        assert!(at(1999.0, 0.0).is_ok());
        assert_eq!(named(&at(2001.0, 0.0).unwrap_err()[0]), (vec![Part::Position], Param::UpM));
        assert_eq!(named(&at(1990.0, 50.0).unwrap_err()[0]), (vec![Part::Velocity], Param::UpMps));
    }

    #[test]
    fn every_bad_velocity_component_is_named() {
        let velocity = ReleaseVelocity::Vector(Vector3::new(500.0, f64::NAN, 0.0));
        let errors =
            Scenario::new(cargo(), Vector3::new(0.0, 0.0, 10.0), velocity, environment(Wind::Calm)).unwrap_err();
        let params: Vec<_> = errors.iter().map(named).collect();
        assert_eq!(params, [(vec![Part::Velocity], Param::EastMps), (vec![Part::Velocity], Param::NorthMps)]);
    }
}
