//! What a solve gives back, shared by the three models and everything that solves: the model,
//! the samples of a path, the impact with what each parachute stage did (when and where it
//! deployed, filled and was fully open, and the load of its opening), and why a solve gave no
//! answer. A leaf of the solver: the models import it, it imports none of them.

use std::fmt;

use nalgebra::{Vector2, Vector3};

use super::integrator::{IntegrationError, Stats};
use crate::ballistics::model::ground::OffSurface;

/// Which equations produce an answer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Model {
    /// The full coupled model, integrated numerically (the default, and the reference).
    Numerical,
    /// The seed paper's closed-form approximation, in its corrected air-relative form.
    Analytic,
    /// No air at all: the exact parabola.
    Vacuum,
}

impl Model {
    /// All models, the reference first.
    pub const ALL: [Model; 3] = [Model::Numerical, Model::Analytic, Model::Vacuum];
}

/// Why a model gave no answer for a valid scenario.
#[derive(Debug, Clone, PartialEq)]
pub enum SolveError {
    /// The model cannot describe this scenario (the closed form and a climbing release, say).
    Unsupported(String),
    /// The integration did not reach the ground within its work limit.
    Integration(IntegrationError),
    /// A sampling would produce more points than allowed.
    TooManySamples { needed: usize, limit: usize },
    /// The model produced a number that is not finite: a defect, never a property of the input.
    NotFinite(Model),
    /// The request's work stopped: cancelled, late or over its budget (see [`Work`](crate::ballistics::Work)).
    Stopped(Stop),
    /// The path left the terrain surface (over a void, or beyond every model) before landing.
    OffTerrain(OffSurface),
    /// The search for the terrain contact made all the surface checks it may (`limit`).
    TooManyChecks {
        /// The checks it may make.
        limit: u32,
    },
}

impl fmt::Display for SolveError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Unsupported(reason) => f.write_str(reason),
            Self::Integration(IntegrationError::StepLimit { steps, t }) => write!(
                f,
                "the integration took {steps} steps and reached only t = {t:.3} s; the cargo's terminal speed is too \
                 low for this height"
            ),
            Self::Integration(IntegrationError::StepSizeUnderflow { t }) => {
                write!(f, "the integration's step size vanished at t = {t:.6} s")
            }
            Self::Integration(IntegrationError::NonFinite { t }) => {
                write!(f, "the integration produced a non-finite state at t = {t:.6} s")
            }
            Self::TooManySamples { needed, limit } => {
                write!(f, "the sampling needs {needed} points, more than the limit of {limit}")
            }
            Self::NotFinite(model) => write!(f, "the {model:?} model produced a non-finite result"),
            Self::Stopped(Stop::Cancelled) => f.write_str("the request was cancelled"),
            Self::Stopped(Stop::DeadlinePassed) => f.write_str("the request's deadline passed before its answer"),
            Self::OffTerrain(off) => write!(
                f,
                "the path leaves the terrain at east {:.1} m, north {:.1} m ({}) before it lands",
                off.east_m,
                off.north_m,
                if off.void { "a void in the elevation model" } else { "beyond every elevation model loaded" }
            ),
            Self::TooManyChecks { limit } => write!(
                f,
                "the search for where the path meets the terrain made {limit} surface checks without deciding"
            ),
            Self::Stopped(Stop::OverBudget { limit }) => {
                write!(f, "the request needed more than the {limit} evaluations of the equations of motion it may do")
            }
        }
    }
}

impl From<IntegrationError> for SolveError {
    fn from(error: IntegrationError) -> Self {
        Self::Integration(error)
    }
}

/// Position and ground velocity at one time after release.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Time since release, s.
    pub t: f64,
    /// Position (east, north, up), m.
    pub position: Vector3<f64>,
    /// Ground velocity (east, north, up), m/s.
    pub velocity: Vector3<f64>,
}

/// The answer to "where will it land".
#[derive(Debug, Clone, PartialEq)]
pub struct Impact {
    /// The model that produced it.
    pub model: Model,
    /// Time, position (on the ground plane) and velocity at impact.
    pub at: Sample,
    /// Horizontal displacement carried by the wind: the wind integrated along the fall, m.
    pub drift: Vector2<f64>,
    /// Horizontal displacement through the air, due to the release velocity relative to the
    /// air (total displacement minus drift), m.
    pub forward_throw: Vector2<f64>,
    /// Mass of the cargo, kg (for the impact energy).
    pub mass_kg: f64,
    /// Work the solver did (zero for the closed forms).
    pub stats: Stats,
    /// What each parachute stage did, in the cargo's order (empty without parachutes).
    pub stages: Box<[StageOutcome]>,
}

impl Sample {
    /// Whether every number is finite.
    pub fn is_finite(&self) -> bool {
        self.t.is_finite() && self.position.iter().chain(self.velocity.iter()).all(|v| v.is_finite())
    }
}

impl Impact {
    /// Whether every number is finite, the impact energy included.
    pub fn is_finite(&self) -> bool {
        self.at.is_finite()
            && self.drift.iter().chain(self.forward_throw.iter()).all(|v| v.is_finite())
            && self.energy_j().is_finite()
            && self.stages.iter().all(StageOutcome::is_finite)
    }

    /// Time of fall, s.
    pub fn time_of_fall_s(&self) -> f64 {
        self.at.t
    }

    /// Impact speed, m/s.
    pub fn speed_mps(&self) -> f64 {
        self.at.velocity.norm()
    }

    /// Kinetic energy at impact, J.
    pub fn energy_j(&self) -> f64 {
        0.5 * self.mass_kg * self.at.velocity.norm_squared()
    }
}

/// Why a request's work stopped before its answer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stop {
    /// The request was cancelled (its client went away, or it was given up).
    Cancelled,
    /// Its deadline passed.
    DeadlinePassed,
    /// It did more work than it may: `limit` evaluations.
    OverBudget {
        /// The evaluations it may do.
        limit: u64,
    },
}

/// What one stage did during a fall.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StageOutcome {
    /// Its opening; `None` when it never deployed (its trigger came after the impact, or the
    /// stage before it never opened fully).
    pub opening: Option<Opening>,
}

/// A stage's deployment and, when it got that far, its inflation.
#[derive(Debug, Clone, PartialEq)]
pub struct Opening {
    /// Time, position and velocity when the trigger fired.
    pub deploy: Sample,
    /// Speed through the air then, m/s.
    pub deploy_airspeed_mps: f64,
    /// The inflation, when the line stretch ended before the impact.
    pub inflation: Option<Inflation>,
}

/// A stage's inflation: from the end of its line stretch until it is fully open.
#[derive(Debug, Clone, PartialEq)]
pub struct Inflation {
    /// Time, position and velocity at the start of inflation.
    pub start: Sample,
    /// Dynamic pressure of the air-relative velocity at the start of inflation, 0.5 rho V^2, Pa.
    pub dynamic_pressure_pa: f64,
    /// Speed through the air at the start of inflation, V, m/s.
    pub airspeed_mps: f64,
    /// Air density at the start of inflation, kg/m^3.
    pub density_kg_m3: f64,
    /// The largest drag force over the inflation, 0.5 rho D(t) |v - w|^2, N.
    pub peak_drag_force_n: f64,
    /// Time, position and velocity when fully open; `None` when the impact came first.
    pub full_open: Option<Sample>,
    /// The wind's drift from release until fully open (east, north), m: the rest of the
    /// horizontal displacement then is the travel through the air.
    pub drift_at_full_open: Vector2<f64>,
}

impl StageOutcome {
    /// Whether every number is finite.
    pub fn is_finite(&self) -> bool {
        let Some(opening) = &self.opening else {
            return true;
        };
        opening.deploy.is_finite()
            && opening.deploy_airspeed_mps.is_finite()
            && opening.inflation.as_ref().is_none_or(|inflation| {
                inflation.start.is_finite()
                    && inflation.dynamic_pressure_pa.is_finite()
                    && inflation.airspeed_mps.is_finite()
                    && inflation.density_kg_m3.is_finite()
                    && inflation.peak_drag_force_n.is_finite()
                    && inflation.full_open.as_ref().is_none_or(Sample::is_finite)
                    && inflation.drift_at_full_open.iter().all(|v| v.is_finite())
            })
    }

    /// When the stage was fully open, if it was.
    pub fn full_open(&self) -> Option<&Sample> {
        self.opening.as_ref().and_then(|o| o.inflation.as_ref()).and_then(|i| i.full_open.as_ref())
    }
}
