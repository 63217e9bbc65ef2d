//! The seed paper's closed-form approximation, in its corrected, air-relative form
//! (seed/NOTES.md).
//!
//! Vertically the fall is exact for quadratic drag (the Riccati equation, eq. 18): with the
//! downward speed s, `s' = g (1 - s^2 / V_T^2)`. Horizontally the paper assumes the speed
//! through the air is mostly vertical, so the drag on the air-relative horizontal velocity u
//! is linear with the vertical speed as coefficient: `u' = -(k/m) s u`, which decays as
//! `u0 cosh(a) / cosh(a + t / tau)`. Wind and density are held at their release-height values.
//! The result is exact for a vertical drop from rest in calm air and drifts away from the full
//! model as the release speed through the air grows against the terminal speed.

use nalgebra::{Vector2, Vector3};

use super::impact::{Impact, Model, Sample, SolveError};
use super::integrator::Stats;
use super::vacuum;
use crate::ballistics::model::scenario::Scenario;

/// How the downward speed at release compares with the terminal speed.
#[derive(Debug, Clone, Copy)]
enum Regime {
    /// Slower than terminal: `s = V_T tanh(a + t / tau)`, `a = artanh(s0 / V_T)`.
    Accelerating { a: f64 },
    /// Faster than terminal: `s = V_T coth(a + t / tau)`, `a = arcoth(s0 / V_T)`.
    Decelerating { a: f64 },
    /// Exactly terminal: `s = V_T`.
    Terminal,
}

/// The closed-form fall of one scenario.
pub struct Fall {
    regime: Regime,
    /// Terminal speed at release density, m/s.
    terminal_speed: f64,
    /// Characteristic time V_T / g, s.
    tau: f64,
    position: Vector3<f64>,
    /// Wind at release height, m/s.
    wind: Vector2<f64>,
    /// Horizontal velocity through the air at release, m/s.
    relative: Vector2<f64>,
    /// Drag-free fall, used when the drag is negligible (no air, or next to none).
    vacuum: Option<vacuum::Fall>,
    height: f64,
    mass_kg: f64,
}

impl Fall {
    /// The closed form for `scenario`; it covers level and descending releases only.
    pub fn new(scenario: &Scenario) -> Result<Self, SolveError> {
        let velocity = scenario.velocity();
        if velocity.z > 0.0 {
            return Err(SolveError::Unsupported(format!(
                "the analytic model covers level and descending releases only, and this release climbs at {} m/s; use \
                 the numerical model",
                velocity.z
            )));
        }
        let gravity = scenario.environment().gravity_mps2();
        let drag = scenario.cargo().drag_per_mass(scenario.release_density_kg_m3());
        let terminal_speed = (gravity / drag).sqrt();
        let ratio = -velocity.z / terminal_speed;
        let regime = if ratio < 1.0 {
            Regime::Accelerating { a: ratio.atanh() }
        } else if ratio > 1.0 {
            Regime::Decelerating { a: (1.0 / ratio).atanh() }
        } else {
            Regime::Terminal
        };
        let wind = scenario.release_wind();
        Ok(Self {
            regime,
            terminal_speed,
            tau: terminal_speed / gravity,
            position: scenario.position(),
            wind,
            relative: velocity.xy() - wind,
            // With B0 = h k / m below 1e-15 the drag changes the fall by less than the last bit
            // of a double, and the closed form's V_T and tau would overflow.
            vacuum: (scenario.height_m() * drag < 1e-15 * gravity).then(|| vacuum::Fall::new(scenario)),
            height: scenario.height_m(),
            mass_kg: scenario.cargo().mass_kg(),
        })
    }

    /// Time of fall, s: the paper's eq. 30, corrected, in an overflow-safe form.
    pub fn time_of_fall_s(&self) -> f64 {
        if let Some(vacuum) = &self.vacuum {
            return vacuum.time_of_fall_s();
        }
        // h k / m = h g / V_T^2: the height in units of V_T * tau.
        let b = self.height / (self.terminal_speed * self.tau);
        let x = match self.regime {
            Regime::Accelerating { a } => {
                // cosh(a + x) = cosh(a) e^b, solved with logarithms.
                let l = ln_cosh(a) + b;
                l + (1.0 + (-(-2.0 * l).exp_m1()).sqrt()).ln() - a
            }
            Regime::Decelerating { a } => {
                let l = ln_sinh(a) + b;
                l + (1.0 + (1.0 + (-2.0 * l).exp()).sqrt()).ln() - a
            }
            Regime::Terminal => b,
        };
        x * self.tau
    }

    /// Position and velocity `t` seconds after release, with the drift and throw so far.
    fn state(&self, t: f64) -> (Sample, Vector2<f64>, Vector2<f64>) {
        if let Some(vacuum) = &self.vacuum {
            let sample = vacuum.sample(t);
            return (sample, Vector2::zeros(), (sample.position - self.position).xy());
        }
        let (tau, x) = (self.tau, t / self.tau);
        // Downward speed, distance fallen, air-relative speed factor and its time integral.
        let (speed, fallen, decay, throw_time) = match self.regime {
            Regime::Accelerating { a } => (
                (a + x).tanh(),
                ln_cosh(a + x) - ln_cosh(a),
                a.cosh() / (a + x).cosh(),
                tau * a.cosh() * (gudermannian(a + x) - gudermannian(a)),
            ),
            Regime::Decelerating { a } => (
                1.0 / (a + x).tanh(),
                ln_sinh(a + x) - ln_sinh(a),
                a.sinh() / (a + x).sinh(),
                tau * a.sinh() * (((a + x) / 2.0).tanh().ln() - (a / 2.0).tanh().ln()),
            ),
            Regime::Terminal => (1.0, x, (-x).exp(), -tau * (-x).exp_m1()),
        };
        let drift = self.wind * t;
        let throw = self.relative * throw_time;
        let horizontal = self.wind + self.relative * decay;
        let sample = Sample {
            t,
            position: self.position
                + Vector3::new(drift.x + throw.x, drift.y + throw.y, -fallen * self.terminal_speed * tau),
            velocity: Vector3::new(horizontal.x, horizontal.y, -speed * self.terminal_speed),
        };
        (sample, drift, throw)
    }

    /// Position and velocity `t` seconds after release.
    pub fn sample(&self, t: f64) -> Sample {
        self.state(t).0
    }

    /// The impact.
    pub fn impact(&self) -> Impact {
        let (mut at, drift, forward_throw) = self.state(self.time_of_fall_s());
        at.position.z = 0.0;
        Impact { model: Model::Analytic, at, drift, forward_throw, mass_kg: self.mass_kg, stats: Stats::default() }
    }
}

/// ln(cosh x) for x >= 0 without overflow.
fn ln_cosh(x: f64) -> f64 {
    x + (-2.0 * x).exp().ln_1p() - std::f64::consts::LN_2
}

/// ln(sinh x) for x > 0 without overflow.
fn ln_sinh(x: f64) -> f64 {
    x + (-(-2.0 * x).exp_m1()).ln() - std::f64::consts::LN_2
}

/// The Gudermannian function gd(x) = atan(sinh x).
fn gudermannian(x: f64) -> f64 {
    2.0 * (x / 2.0).tanh().atan()
}
