//! The equations of motion of the full model.
//!
//! State (8 components): height (m); ground velocity east, north, up (m/s); position east,
//! north (m); and the wind drift so far, east and north (m), the integral of the wind along the
//! path. The derivative reads only the first four, so they come first (`System::COUPLED`).
//!
//! ```text
//! r' = v,    v' = g_vec - (k/m) |v - w| (v - w),    drift' = w,    k = rho Cd S / 2
//! ```

use nalgebra::{SVector, Vector2, Vector3};

use super::integrator::System;
use crate::ballistics::model::atmosphere::DensityProfile;
use crate::ballistics::model::scenario::Scenario;
use crate::ballistics::model::wind::Wind;

/// Number of state components.
pub const STATE_LEN: usize = 8;
/// Index of the height component, the one that reaches zero at impact.
pub const UP: usize = 0;

/// The state vector of the full model.
pub type State = SVector<f64, STATE_LEN>;

/// The full model of one scenario as an ODE system.
pub struct Dynamics<'a> {
    scenario: &'a Scenario,
    density: DensityProfile,
    wind: &'a Wind,
    gravity: f64,
    /// Cd S / (2 m): times the density, the drag factor k / m.
    drag_per_density: f64,
}

impl<'a> Dynamics<'a> {
    /// The equations of motion of `scenario`.
    pub fn new(scenario: &'a Scenario) -> Self {
        let environment = scenario.environment();
        // The heights the fall covers, with a margin for the integrator's overshoot of the
        // ground and of the apex; outside it the density is still exact, only slower.
        let (height, climb) = (scenario.height_m(), scenario.velocity().z.max(0.0));
        let apex = height + climb * climb / (2.0 * environment.gravity_mps2());
        let margin = (0.2 * apex).max(50.0);
        Self {
            scenario,
            density: environment.atmosphere().profile(-margin, apex + margin),
            wind: environment.wind(),
            gravity: environment.gravity_mps2(),
            drag_per_density: scenario.cargo().drag_per_mass(1.0),
        }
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
    fn derivative(&self, _t: f64, y: &State) -> State {
        let up = y[UP];
        let wind = self.wind.at(up);
        let relative = Vector3::new(y[1] - wind.x, y[2] - wind.y, y[3]);
        let drag = self.drag_per_density * self.density.density(up) * relative.norm();
        let acceleration = -relative * drag - Vector3::new(0.0, 0.0, self.gravity);
        State::from([y[3], acceleration.x, acceleration.y, acceleration.z, y[1], y[2], wind.x, wind.y])
    }
}
