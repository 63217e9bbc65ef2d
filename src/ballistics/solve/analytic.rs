//! The seed paper's closed-form approximation, in its corrected, air-relative form
//! (docs/models.md, section 3).
//!
//! Vertically the fall is exact for quadratic drag (the Riccati equation, eq. 18): with the
//! downward speed s, `s' = g (1 - s^2 / V_T^2)`. Horizontally the paper assumes the speed
//! through the air is mostly vertical, so the drag on the air-relative horizontal velocity u
//! is linear with the vertical speed as coefficient: `u' = -(k/m) s u`, which decays as
//! `u0 cosh(a) / cosh(a + t / tau)`. Wind and density are held at their release-height values.
//! The result is exact for a vertical drop from rest in calm air and drifts away from the full
//! model as the release speed through the air grows against the terminal speed.
//!
//! With parachutes the fall is a chain of such phases, stage by stage: each stage opens in full
//! at the end of its line stretch (no inflation), and its phase starts from the state where the
//! previous one ended (a downward speed above the new terminal speed decelerates, the coth
//! branch). Triggers, line stretch and the ordering rule are the numerical model's, for planned
//! stages: an uncertainty's deployment delay is left to the numerical model, which every
//! dispersion uses.

use nalgebra::{Vector2, Vector3};

use super::integrator::Stats;
use super::outcome::{Impact, Inflation, Model, Opening, Sample, SolveError, StageOutcome};
use super::vacuum;
use crate::ballistics::model::parachute::Trigger;
use crate::ballistics::model::scenario::Scenario;

/// How the downward speed at release compares with the terminal speed, with the functions of
/// `a` that every time in the phase uses, computed once.
#[derive(Debug, Clone, Copy)]
enum Regime {
    /// Slower than terminal: `s = V_T tanh(a + t / tau)`, `a = artanh(s0 / V_T)`.
    Accelerating { a: f64, ln_cosh_a: f64, cosh_a: f64, gd_a: f64 },
    /// Faster than terminal: `s = V_T coth(a + t / tau)`, `a = arcoth(s0 / V_T)`.
    Decelerating { a: f64, ln_sinh_a: f64, sinh_a: f64, ln_tanh_half_a: f64 },
    /// Exactly terminal: `s = V_T`.
    Terminal,
}

impl Regime {
    /// Slower than terminal, from `a = artanh(s0 / V_T)`.
    fn accelerating(a: f64) -> Self {
        if a == 0.0 {
            // A level release: the functions' exact values, as the library gives them.
            return Self::Accelerating { a, ln_cosh_a: 0.0, cosh_a: 1.0, gd_a: 0.0 };
        }
        Self::Accelerating { a, ln_cosh_a: ln_cosh(a), cosh_a: a.cosh(), gd_a: gudermannian(a) }
    }

    /// Faster than terminal, from `a = arcoth(s0 / V_T)`.
    fn decelerating(a: f64) -> Self {
        Self::Decelerating { a, ln_sinh_a: ln_sinh(a), sinh_a: a.sinh(), ln_tanh_half_a: (a / 2.0).tanh().ln() }
    }
}

/// The closed form over one phase of constant drag, from the state at its start.
struct Phase {
    regime: Regime,
    /// Terminal speed at release density, m/s.
    terminal_speed: f64,
    /// Characteristic time V_T / g, s.
    tau: f64,
    /// Position at the phase's start.
    position: Vector3<f64>,
    /// Wind at release height, m/s.
    wind: Vector2<f64>,
    /// Horizontal velocity through the air at the phase's start, m/s.
    relative: Vector2<f64>,
    /// Drag-free fall, used when the drag is negligible (no air, or next to none).
    vacuum: Option<vacuum::Fall>,
}

impl Phase {
    /// The phase that starts at `position` with `velocity` (descending or level), with a drag
    /// factor k / m of `drag`, in gravity `gravity` and wind `wind`.
    fn new(position: Vector3<f64>, velocity: Vector3<f64>, drag: f64, gravity: f64, wind: Vector2<f64>) -> Self {
        let terminal_speed = (gravity / drag).sqrt();
        let ratio = -velocity.z / terminal_speed;
        let regime = if ratio < 1.0 {
            Regime::accelerating(ratio.atanh())
        } else if ratio > 1.0 {
            Regime::decelerating((1.0 / ratio).atanh())
        } else {
            Regime::Terminal
        };
        Self {
            regime,
            terminal_speed,
            tau: terminal_speed / gravity,
            position,
            wind,
            relative: velocity.xy() - wind,
            // With B0 = h k / m below 1e-15 the drag changes the fall by less than the last bit
            // of a double, and the closed form's V_T and tau would overflow.
            vacuum: (position.z * drag < 1e-15 * gravity)
                .then(|| vacuum::Fall::from_state(position, velocity, gravity)),
        }
    }

    /// Time to descend `distance` from the phase's start, s: the paper's eq. 30, corrected, in
    /// an overflow-safe form.
    fn time_to_descend(&self, distance: f64) -> f64 {
        if let Some(vacuum) = &self.vacuum {
            return vacuum.time_to_descend(distance);
        }
        // d k / m = d g / V_T^2: the distance in units of V_T * tau.
        let b = distance / (self.terminal_speed * self.tau);
        let x = match self.regime {
            Regime::Accelerating { a, ln_cosh_a, .. } => {
                // cosh(a + x) = cosh(a) e^b, solved with logarithms.
                let l = ln_cosh_a + b;
                l + (1.0 + (-(-2.0 * l).exp_m1()).sqrt()).ln() - a
            }
            Regime::Decelerating { a, ln_sinh_a, .. } => {
                let l = ln_sinh_a + b;
                l + (1.0 + (1.0 + (-2.0 * l).exp()).sqrt()).ln() - a
            }
            Regime::Terminal => b,
        };
        x * self.tau
    }

    /// Position and velocity `t` seconds after the phase's start (`t` stamped with `at`).
    fn sample(&self, t: f64, at: f64) -> Sample {
        if let Some(vacuum) = &self.vacuum {
            return Sample { t: at, ..vacuum.sample(t) };
        }
        let (tau, x) = (self.tau, t / self.tau);
        // Downward speed, distance fallen, air-relative speed factor and its time integral.
        let (speed, fallen, decay, throw_time) = match self.regime {
            Regime::Accelerating { a, ln_cosh_a, cosh_a, gd_a } => (
                (a + x).tanh(),
                ln_cosh(a + x) - ln_cosh_a,
                cosh_a / (a + x).cosh(),
                tau * cosh_a * (gudermannian(a + x) - gd_a),
            ),
            Regime::Decelerating { a, ln_sinh_a, sinh_a, ln_tanh_half_a } => (
                1.0 / (a + x).tanh(),
                ln_sinh(a + x) - ln_sinh_a,
                sinh_a / (a + x).sinh(),
                tau * sinh_a * (((a + x) / 2.0).tanh().ln() - ln_tanh_half_a),
            ),
            Regime::Terminal => (1.0, x, (-x).exp(), -tau * (-x).exp_m1()),
        };
        let drift = self.wind * t;
        let throw = self.relative * throw_time;
        let horizontal = self.wind + self.relative * decay;
        Sample {
            t: at,
            position: self.position
                + Vector3::new(drift.x + throw.x, drift.y + throw.y, -fallen * self.terminal_speed * tau),
            velocity: Vector3::new(horizontal.x, horizontal.y, -speed * self.terminal_speed),
        }
    }
}

/// The closed-form fall of one scenario: one phase, or one per parachute stage that opens, each
/// stage opening in full at the end of its line stretch.
pub struct Fall {
    /// The phase from release.
    first: Phase,
    /// The phases after it, one per stage that opens, and the times they start at (a fall
    /// without parachutes allocates nothing).
    later: Vec<(f64, Phase)>,
    /// When the cargo reaches the ground, s.
    time_of_fall_s: f64,
    stages: Box<[StageOutcome]>,
    release: Vector3<f64>,
    wind: Vector2<f64>,
    mass_kg: f64,
    /// The level ground's height above the reference plane, m.
    ground_up_m: f64,
}

impl Fall {
    /// The closed form for `scenario`; it covers level and descending releases only.
    pub fn new(scenario: &Scenario) -> Result<Self, SolveError> {
        Self::onto_level(scenario, 0.0)
    }

    /// The closed form for `scenario` falling onto level ground `ground_up_m` above the
    /// reference plane (over terrain: the height of the numerical model's impact).
    pub fn onto_level(scenario: &Scenario, ground_up_m: f64) -> Result<Self, SolveError> {
        let velocity = scenario.velocity();
        if velocity.z > 0.0 {
            return Err(SolveError::Unsupported(format!(
                "the analytic model covers level and descending releases only, and this release climbs at {} m/s; use \
                 the numerical model",
                velocity.z
            )));
        }
        let gravity = scenario.environment().gravity_mps2();
        let density = scenario.release_density_kg_m3();
        let cargo = scenario.cargo();
        let mass_kg = cargo.mass_kg();
        let wind = scenario.release_wind();
        let first = Phase::new(scenario.position(), velocity, cargo.drag_per_mass(density), gravity, wind);
        let mut ground_s = first.time_to_descend(scenario.height_m() - ground_up_m);
        let mut later: Vec<(f64, Phase)> = Vec::new();
        let mut stages = vec![StageOutcome::default(); cargo.stages().len()];
        for (outcome, stage) in stages.iter_mut().zip(cargo.stages()) {
            let (start_s, phase) = later.last().map_or((0.0, &first), |(start_s, phase)| (*start_s, phase));
            let armed_at = start_s;
            let deploy_s = match stage.trigger() {
                Trigger::AfterRelease(seconds) => seconds.max(armed_at),
                Trigger::AtHeight(up_m) if phase.position.z <= up_m => armed_at,
                Trigger::AtHeight(up_m) => armed_at + phase.time_to_descend(phase.position.z - up_m),
                // The ground is level at `ground_up_m`.
                Trigger::AboveGround(height_m) if phase.position.z <= ground_up_m + height_m => armed_at,
                Trigger::AboveGround(height_m) => {
                    armed_at + phase.time_to_descend(phase.position.z - ground_up_m - height_m)
                }
            };
            if deploy_s >= ground_s {
                break;
            }
            let deploy = phase.sample(deploy_s - start_s, deploy_s);
            let airspeed = (deploy.velocity - Vector3::new(wind.x, wind.y, 0.0)).norm();
            let open_s = deploy_s + stage.line_stretch_s();
            *outcome =
                StageOutcome { opening: Some(Opening { deploy, deploy_airspeed_mps: airspeed, inflation: None }) };
            if open_s >= ground_s {
                break;
            }
            let open = phase.sample(open_s - start_s, open_s);
            let relative = open.velocity - Vector3::new(wind.x, wind.y, 0.0);
            let dynamic_pressure_pa = 0.5 * density * relative.norm_squared();
            if let Some(opening) = outcome.opening.as_mut() {
                opening.inflation = Some(Inflation {
                    start: open,
                    dynamic_pressure_pa,
                    airspeed_mps: relative.norm(),
                    density_kg_m3: density,
                    peak_drag_force_n: dynamic_pressure_pa * stage.drag_area_m2(),
                    full_open: Some(open),
                    drift_at_full_open: wind * open_s,
                });
            }
            let drag = 0.5 * density * stage.drag_area_m2() / mass_kg;
            let next = Phase::new(open.position, open.velocity, drag, gravity, wind);
            ground_s = open_s + next.time_to_descend(open.position.z - ground_up_m);
            later.push((open_s, next));
        }
        Ok(Self {
            first,
            later,
            time_of_fall_s: ground_s,
            stages: stages.into_boxed_slice(),
            release: scenario.position(),
            wind,
            mass_kg,
            ground_up_m,
        })
    }

    /// Position and velocity `t` seconds after release.
    pub fn sample(&self, t: f64) -> Sample {
        match self.later.partition_point(|(start, _)| *start <= t).checked_sub(1) {
            Some(index) => {
                let (start, phase) = &self.later[index];
                phase.sample(t - start, t)
            }
            None => self.first.sample(t, t),
        }
    }

    /// The impact.
    pub fn impact(&self) -> Impact {
        let mut at = self.sample(self.time_of_fall_s);
        at.position.z = self.ground_up_m;
        let drift = self.wind * self.time_of_fall_s;
        Impact {
            model: Model::Analytic,
            at,
            drift,
            forward_throw: (at.position - self.release).xy() - drift,
            mass_kg: self.mass_kg,
            stats: Stats::default(),
            stages: self.stages.clone(),
        }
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

#[cfg(test)]
mod tests {
    use nalgebra::Vector3;

    use super::*;
    use crate::ballistics::testing::*;
    use crate::ballistics::*;

    #[test]
    fn a_level_release_takes_the_exact_values_at_zero() {
        let Regime::Accelerating { ln_cosh_a, cosh_a, gd_a, .. } = Regime::accelerating(0.0) else {
            panic!("a level release accelerates");
        };
        assert_eq!((ln_cosh_a, cosh_a, gd_a), (ln_cosh(0.0), 0.0_f64.cosh(), gudermannian(0.0)));
    }

    #[test]
    fn the_seed_reference_case_shows_where_the_closed_form_fails() {
        let numerical = reference_impact(Model::Numerical);
        let analytic = reference_impact(Model::Analytic);
        // docs/models.md, section 3.9: closed form 7.6606 s, (255.35, 12.05) m; full model about 8.19 s, (172, 22) m.
        assert!((analytic.time_of_fall_s() - 7.6606).abs() < 1e-4);
        assert!((analytic.at.position.x - 255.35).abs() < 0.01, "{}", analytic.at.position.x);
        assert!((analytic.at.position.y - 12.05).abs() < 0.01, "{}", analytic.at.position.y);
        assert!((numerical.time_of_fall_s() - 8.19).abs() < 0.01, "{}", numerical.time_of_fall_s());
        assert!((numerical.at.position.x - 172.0).abs() < 1.0, "{}", numerical.at.position.x);
        assert!((numerical.at.position.y - 22.0).abs() < 1.0, "{}", numerical.at.position.y);
        let gap = (numerical.at.position - analytic.at.position).norm();
        assert!(gap > 75.0 && gap < 90.0, "the closed form is off by about 80 m here, got {gap}");
    }

    #[test]
    fn a_slow_release_keeps_the_closed_form_close() {
        let wind = Wind::constant_vector(-3.0, 5.0).unwrap();
        let s = scenario(
            Cargo::new(10.0, 1.05, 0.09).unwrap(),
            200.0,
            Vector3::new(5.0, 0.0, 0.0),
            environment(1.225, wind),
        );
        let numerical = simulate(&s, Model::Numerical).unwrap();
        let analytic = simulate(&s, Model::Analytic).unwrap();
        let gap = (numerical.at.position - analytic.at.position).norm();
        assert!(gap < 3.0, "gap {gap} m");
        assert!(relative(analytic.time_of_fall_s(), numerical.time_of_fall_s()) < 0.01);
    }
}
