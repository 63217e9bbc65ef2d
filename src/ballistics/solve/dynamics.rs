//! The equations of motion of the full model.
//!
//! State (8 components): height (m); ground velocity east, north, up (m/s); position east,
//! north (m); and the wind drift so far, east and north (m), the integral of the wind along the
//! path. The derivative reads only the first four, so they come first (`System::COUPLED`).
//!
//! ```text
//! r' = v,    v' = g_vec - (k/m) |v - w| (v - w),    drift' = w,    k = rho D / 2
//! ```
//!
//! The drag area D is the cargo's own, a parachute stage's, or one growing while a stage
//! inflates ([`DragLaw`]): the solver sets it phase by phase, and a phase never spans a change of law.

use nalgebra::{SVector, Vector2, Vector3};

use super::integrator::{Piece, System};
use crate::ballistics::model::atmosphere::DensityProfile;
use crate::ballistics::model::scenario::Scenario;
use crate::ballistics::model::wind::WindProfile;

/// Number of state components.
pub const STATE_LEN: usize = 8;
/// Index of the height component, the one that reaches zero at impact.
pub const UP: usize = 0;
/// Index of the east position component.
pub const EAST: usize = 4;
/// Index of the north position component.
pub const NORTH: usize = 5;

/// The state vector of the full model.
pub type State = SVector<f64, STATE_LEN>;

/// The drag area over one phase of the fall, as D / (2 m) (times the density, the drag factor
/// k / m): constant, or growing by Pflanz's law while a stage inflates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DragLaw {
    /// The same all phase.
    Constant(f64),
    /// From `from` at `start_s` to `to` at `start_s + 1 / inverse_duration`, as
    /// `from + (to - from) ((t - start_s) inverse_duration)^exponent`.
    Inflating { start_s: f64, inverse_duration: f64, from: f64, to: f64, exponent: f64 },
}

impl DragLaw {
    /// D / (2 m) at time `t`.
    #[inline(always)]
    pub fn at(&self, t: f64) -> f64 {
        match *self {
            Self::Constant(value) => value,
            Self::Inflating { start_s, inverse_duration, from, to, exponent } => {
                let x = ((t - start_s) * inverse_duration).clamp(0.0, 1.0);
                // Pflanz's exponents are mostly whole numbers, and powi is several times faster.
                let grown = if exponent.fract() == 0.0 && exponent <= 16.0 {
                    x.powi(exponent as i32)
                } else {
                    x.powf(exponent)
                };
                from + (to - from) * grown
            }
        }
    }
}

/// The full model of one scenario as an ODE system.
pub struct Dynamics<'a> {
    scenario: &'a Scenario,
    density: DensityProfile<'a>,
    wind: WindProfile<'a>,
    gravity: f64,
    drag: DragLaw,
}

impl<'a> Dynamics<'a> {
    /// The equations of motion of `scenario`.
    pub fn new(scenario: &'a Scenario) -> Self {
        let environment = scenario.environment();
        // The heights the fall covers, with a margin for the integrator's overshoot of the
        // ground and of the apex; outside it the density is still exact, only slower.
        let apex = scenario.apex_up_m();
        let margin = (0.2 * apex).max(50.0);
        Self {
            scenario,
            density: environment.atmosphere().profile(-margin, apex + margin),
            wind: environment.wind().profile(),
            gravity: environment.gravity_mps2(),
            drag: DragLaw::Constant(scenario.cargo().drag_per_mass(1.0)),
        }
    }

    /// The cargo's mass, kg.
    pub fn mass_kg(&self) -> f64 {
        self.scenario.cargo().mass_kg()
    }

    /// Sets the drag law of the next phase.
    pub fn set_drag(&mut self, drag: DragLaw) {
        self.drag = drag;
    }

    /// The drag law of this phase.
    pub fn drag(&self) -> DragLaw {
        self.drag
    }

    /// The air-relative velocity and the air density at a state.
    pub fn air(&self, y: &State) -> (Vector3<f64>, f64) {
        let wind = self.wind.at(y[UP]);
        (Vector3::new(y[1] - wind.x, y[2] - wind.y, y[3]), self.density.density(y[UP]))
    }

    /// The drag force on the cargo at time `t` in state `y`, N: 0.5 rho D |v - w|^2.
    pub fn drag_force_n(&self, t: f64, y: &State) -> f64 {
        let (relative, density) = self.air(y);
        self.drag.at(t) * self.scenario.cargo().mass_kg() * density * relative.norm_squared()
    }

    /// The state at release: zero drift.
    pub fn initial_state(&self) -> State {
        let (r, v) = (self.scenario.position(), self.scenario.velocity());
        State::from([r.z, v.x, v.y, v.z, r.x, r.y, 0.0, 0.0])
    }
}

/// Position, velocity and drift of a state.
pub fn split(state: &State) -> (Vector3<f64>, Vector3<f64>, Vector2<f64>) {
    let [up, east_v, north_v, up_v, east, north, drift_east, drift_north] = state.data.0[0];
    (Vector3::new(east, north, up), Vector3::new(east_v, north_v, up_v), Vector2::new(drift_east, drift_north))
}

impl System<STATE_LEN> for Dynamics<'_> {
    const COUPLED: usize = 4;

    #[inline(always)]
    fn derivative(&self, t: f64, y: &State) -> State {
        let up = y[UP];
        let wind = self.wind.in_piece(up);
        let relative = Vector3::new(y[1] - wind.x, y[2] - wind.y, y[3]);
        let drag = self.drag.at(t) * self.density.in_piece(up) * relative.norm();
        let acceleration = -relative * drag - Vector3::new(0.0, 0.0, self.gravity);
        State::from([y[3], acceleration.x, acceleration.y, acceleration.z, y[1], y[2], wind.x, wind.y])
    }

    /// The wind's layer and the sounding's piece of the height, each the one the cargo moves into
    /// when it is on a boundary (falling when it moves level: gravity turns it down).
    fn enter(&self, y: &State) -> Option<Piece> {
        let rising = y[3] > 0.0;
        let (below, above) = match (self.wind.enter(y[UP], rising), self.density.enter(y[UP], rising)) {
            (Some(wind), Some(air)) => (wind.0.max(air.0), wind.1.min(air.1)),
            (Some(one), None) | (None, Some(one)) => one,
            (None, None) => return None,
        };
        Some(Piece { component: UP, below, above })
    }
}
