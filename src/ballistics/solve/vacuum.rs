//! The fall without air: the exact parabola. The wind plays no part.

use nalgebra::{Vector2, Vector3};

use super::contact::{Curve, Powers, Search};
use super::integrator::Stats;
use super::outcome::{Impact, Model, Sample, SolveError};
use crate::ballistics::model::ground::Surface;
use crate::ballistics::model::scenario::Scenario;

/// The parabola of one scenario.
pub struct Fall {
    position: Vector3<f64>,
    velocity: Vector3<f64>,
    gravity: f64,
    mass_kg: f64,
}

impl Fall {
    /// The vacuum fall of `scenario`.
    pub fn new(scenario: &Scenario) -> Self {
        Self {
            position: scenario.position(),
            velocity: scenario.velocity(),
            gravity: scenario.environment().gravity_mps2(),
            mass_kg: scenario.cargo().mass_kg(),
        }
    }

    /// The parabola from `position` with `velocity` in gravity `gravity` (its mass left at 0:
    /// a part of a longer fall, whose impact is not this one's).
    pub fn from_state(position: Vector3<f64>, velocity: Vector3<f64>, gravity: f64) -> Self {
        Self { position, velocity, gravity, mass_kg: 0.0 }
    }

    /// Time until the parabola meets the ground plane, s.
    pub fn time_of_fall_s(&self) -> f64 {
        self.time_to_descend(self.position.z)
    }

    /// Time until the parabola is `distance` below its start, s.
    pub fn time_to_descend(&self, distance: f64) -> f64 {
        let (h, vz, g) = (distance, self.velocity.z, self.gravity);
        // The positive root of h + vz t - g t^2 / 2 = 0, in the form without cancellation.
        let discriminant = (vz * vz + 2.0 * g * h).sqrt();
        if vz >= 0.0 { (vz + discriminant) / g } else { 2.0 * h / (discriminant - vz) }
    }

    /// Position and velocity `t` seconds after release.
    pub fn sample(&self, t: f64) -> Sample {
        let gravity = Vector3::new(0.0, 0.0, -self.gravity);
        Sample {
            t,
            position: self.position + self.velocity * t + gravity * (0.5 * t * t),
            velocity: self.velocity + gravity * t,
        }
    }

    /// The impact.
    pub fn impact(&self) -> Impact {
        let t = self.time_of_fall_s();
        let mut at = self.sample(t);
        at.position.z = 0.0;
        self.impact_at(at, Stats::default())
    }

    /// The impact on `surface`: the parabola's first contact with it, found on windows of the
    /// fall (each the time to fall to the reference plane, or 10 s) until the contact; its
    /// surface checks counted as evaluations, at most `max_checks` of them.
    pub fn impact_on(&self, surface: &dyn Surface, max_checks: u32) -> Result<Impact, SolveError> {
        let window = if self.position.z > 0.0 { self.time_of_fall_s() } else { 10.0 };
        let mut search = Search::new(surface, max_checks);
        let mut start = 0.0;
        for _ in 0..MAX_WINDOWS {
            let end = start + window;
            if let Some(t) = search.first_contact(self, (start, end), 0.0)? {
                let stats = Stats { evaluations: search.checks, ..Stats::default() };
                return Ok(self.impact_at(self.sample(t), stats));
            }
            start = end;
        }
        Err(SolveError::Unsupported("the vacuum fall found no ground within 1,000 windows of its fall".to_owned()))
    }

    fn impact_at(&self, at: Sample, stats: Stats) -> Impact {
        Impact {
            model: Model::Vacuum,
            at,
            drift: Vector2::zeros(),
            forward_throw: self.velocity.xy() * at.t,
            mass_kg: self.mass_kg,
            stats,
            stages: Box::default(),
        }
    }
}

/// Most windows a vacuum fall searches for its contact with terrain.
const MAX_WINDOWS: usize = 1000;

impl Curve for Fall {
    fn fraction(&self) -> (f64, f64) {
        (0.0, 1.0)
    }

    fn coordinates(&self) -> [Powers; 3] {
        std::array::from_fn(|i| {
            let mut powers = [0.0; 7];
            powers[0] = self.position[i];
            powers[1] = self.velocity[i];
            if i == 2 {
                powers[2] = -0.5 * self.gravity;
            }
            powers
        })
    }

    fn position(&self, t: f64) -> Vector3<f64> {
        self.sample(t).position
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::{Vector2, Vector3};

    use super::*;
    use crate::ballistics::testing::*;
    use crate::ballistics::*;

    #[test]
    fn vacuum_is_the_exact_parabola() {
        let v = Vector3::new(30.0, -10.0, 5.0);
        let s = scenario(
            Cargo::new(10.0, 1.05, 0.09).unwrap(),
            200.0,
            v,
            environment(1.225, Wind::constant_vector(5.0, 5.0).unwrap()),
        );
        let impact = simulate(&s, Model::Vacuum).unwrap();
        let t = (5.0 + (25.0 + 2.0 * G * 200.0_f64).sqrt()) / G;
        assert!(relative(impact.time_of_fall_s(), t) < 1e-15);
        assert!((impact.at.position - Vector3::new(30.0 * t, -10.0 * t, 0.0)).norm() < 1e-10);
        assert!((impact.at.velocity - Vector3::new(30.0, -10.0, 5.0 - G * t)).norm() < 1e-12);
        assert_eq!(impact.drift, Vector2::zeros());
        // Energy is conserved.
        let released = 0.5 * 10.0 * v.norm_squared() + 10.0 * G * 200.0;
        assert!(relative(impact.energy_j(), released) < 1e-13);
    }
}
