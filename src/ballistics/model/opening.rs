//! Knacke's opening load, `F = Cx X1 q CdS` (Knacke, *Parachute Recovery Systems Design Manual*,
//! NWC TP 6575, 1991, chapter 5, section 5.5), with the force reduction factor X1 by Pflanz's
//! method.
//!
//! While a canopy fills, its drag area grows as `CdS (t / t_f)^j` and the load slows down. On a
//! horizontal path without gravity, `m dv/dt = -rho CdS (t / t_f)^j v^2 / 2` integrates to
//! `v / V = 1 / (1 + tau^(j+1) / (A (j+1)))` with `tau = t / t_f`, `V` the speed through the air at
//! the start of filling and the ballistic parameter `A = 2 m / (rho CdS V t_f)`. The drag force
//! over `q CdS` (q the dynamic pressure at the start of filling) is then
//! `tau^j / (1 + tau^(j+1) / (A (j+1)))^2`, and X1 is its largest value over `tau` in `[0, 1]`:
//! at `tau^(j+1) = A j (j+1) / (j+2)` when that is below 1, else at `tau = 1`. A heavy load or a
//! quick filling (`A` large) keeps its speed and X1 tends to 1; a light one (`A` small) has slowed
//! down by the time its canopy is large, and X1 is far below 1.

use super::parachute::Stage;

/// Knacke's ballistic parameter `A = 2 m / (rho CdS V t_f)` of a load of `mass_kg` whose canopy of
/// full drag area `drag_area_m2` starts to fill at `airspeed_mps` through air of `density_kg_m3`
/// and fills in `filling_time_s`; infinite when the denominator is zero (an instant filling, a
/// canopy at rest in the air, no air): the load then keeps its speed while the canopy fills.
pub fn ballistic_parameter(
    mass_kg: f64,
    density_kg_m3: f64,
    drag_area_m2: f64,
    airspeed_mps: f64,
    filling_time_s: f64,
) -> f64 {
    let denominator = density_kg_m3 * drag_area_m2 * airspeed_mps * filling_time_s;
    if denominator > 0.0 { 2.0 * mass_kg / denominator } else { f64::INFINITY }
}

/// Pflanz's force reduction factor X1 for the ballistic parameter `a` (positive, possibly
/// infinite) and the inflation exponent `j` (positive): the largest drag force of the filling over
/// `q CdS`, in `(0, 1]`.
pub fn force_reduction_factor(a: f64, j: f64) -> f64 {
    let c = a * (j + 1.0);
    // tau^(j+1) where the force is largest, when that is inside the filling.
    let interior = c * j / (j + 2.0);
    if interior < 1.0 {
        let slowing = (j + 2.0) / (2.0 * (j + 1.0));
        interior.powf(j / (j + 1.0)) * slowing * slowing
    } else {
        let slowing = 1.0 + 1.0 / c;
        1.0 / (slowing * slowing)
    }
}

/// A stage's opening load by Knacke's method, beside the simulated one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OpeningLoad {
    /// Knacke's ballistic parameter A (infinite for an instant filling or a canopy at rest).
    pub ballistic_parameter: f64,
    /// Pflanz's X1 for that A and the stage's inflation exponent.
    pub force_reduction_factor: f64,
    /// The simulated peak drag force over `q CdS`; `None` when `q CdS` is zero (a canopy that
    /// starts to fill at rest in the air, or no air).
    pub simulated_force_reduction_factor: Option<f64>,
    /// Knacke's opening force `Cx X1 q CdS`, N.
    pub estimate_n: f64,
}

impl OpeningLoad {
    /// The opening load of `stage` on a load of `mass_kg` whose filling starts at `airspeed_mps`
    /// through air of `density_kg_m3`, beside the simulation's `peak_drag_force_n`. The filling
    /// time is the stage's at that airspeed; `CdS` is the stage's full drag area.
    pub fn of(stage: &Stage, mass_kg: f64, density_kg_m3: f64, airspeed_mps: f64, peak_drag_force_n: f64) -> Self {
        let drag_area_m2 = stage.drag_area_m2();
        let filling_time_s = stage.filling_time_s(airspeed_mps);
        let a = ballistic_parameter(mass_kg, density_kg_m3, drag_area_m2, airspeed_mps, filling_time_s);
        let x1 = force_reduction_factor(a, stage.exponent());
        let full_load_n = 0.5 * density_kg_m3 * airspeed_mps * airspeed_mps * drag_area_m2;
        let simulated = peak_drag_force_n / full_load_n;
        Self {
            ballistic_parameter: a,
            force_reduction_factor: x1,
            simulated_force_reduction_factor: (full_load_n > 0.0 && simulated.is_finite()).then_some(simulated),
            estimate_n: stage.opening_force_coefficient() * x1 * full_load_n,
        }
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::Vector3;

    use super::*;
    use crate::ballistics::model::parachute::{Filling, StageSpec, Trigger};
    use crate::ballistics::testing::{relative, stage};
    use crate::ballistics::{Atmosphere, Cargo, Environment, Model, ReleaseVelocity, Scenario, Wind, simulate};

    /// The largest `tau^j (v / V)^2` on a grid of `n` points of the filling.
    fn brute_force(a: f64, j: f64, n: usize) -> f64 {
        (0..=n)
            .map(|i| {
                let tau = i as f64 / n as f64;
                tau.powf(j) / (1.0 + tau.powf(j + 1.0) / (a * (j + 1.0))).powi(2)
            })
            .fold(0.0, f64::max)
    }

    #[test]
    fn x1_has_its_closed_form_for_exponents_one_and_two() {
        for a in [1e-3_f64, 0.01, 0.0732, 0.3, 0.6, 1.0, 1.4, 1.6, 3.0, 50.0] {
            // j = 1: interior maximum for A < 3/2, at tau^2 = 2A/3, X1 = (9/16) sqrt(2A/3).
            let one = if a < 1.5 { 9.0 / 16.0 * (2.0 * a / 3.0).sqrt() } else { 1.0 / (1.0 + 1.0 / (2.0 * a)).powi(2) };
            // j = 2: interior maximum for A < 2/3, at tau^3 = 3A/2, X1 = (4/9) (3A/2)^(2/3).
            let two = if a < 2.0 / 3.0 {
                4.0 / 9.0 * (1.5 * a).powf(2.0 / 3.0)
            } else {
                1.0 / (1.0 + 1.0 / (3.0 * a)).powi(2)
            };
            assert!((force_reduction_factor(a, 1.0) - one).abs() < 1e-14 * one, "A {a}, j 1");
            assert!((force_reduction_factor(a, 2.0) - two).abs() < 1e-14 * two, "A {a}, j 2");
        }
    }

    #[test]
    fn x1_is_the_largest_force_over_the_filling() {
        for j in [0.5, 1.0, 2.0, 3.0, 6.0, 12.0] {
            for a in [1e-4, 0.01, 0.1, 0.5, 1.0, 2.0, 10.0] {
                let x1 = force_reduction_factor(a, j);
                let grid = brute_force(a, j, 200_000);
                assert!(grid <= x1 * (1.0 + 1e-12) && grid > x1 * (1.0 - 1e-6), "A {a}, j {j}: {x1} vs {grid}");
            }
        }
    }

    #[test]
    fn x1_tends_to_one_for_a_heavy_load_and_is_continuous_where_the_maximum_leaves_the_filling() {
        assert_eq!(force_reduction_factor(f64::INFINITY, 2.0), 1.0);
        assert!(1.0 - force_reduction_factor(1e9, 6.0) < 1e-9);
        assert!(force_reduction_factor(1e-6, 2.0) < 1e-3);
        for j in [1.0, 2.0, 6.0] {
            // The maximum reaches tau = 1 at A = (j + 2) / (j (j + 1)).
            let edge = (j + 2.0) / (j * (j + 1.0));
            let (below, above) = (force_reduction_factor(edge * (1.0 - 1e-12), j), force_reduction_factor(edge, j));
            assert!((below - above).abs() < 1e-11, "j {j}");
        }
        let increasing = [1e-3, 0.01, 0.1, 1.0, 10.0]
            .windows(2)
            .all(|w| force_reduction_factor(w[0], 2.0) < force_reduction_factor(w[1], 2.0));
        assert!(increasing);
    }

    #[test]
    fn the_ballistic_parameter_is_infinite_without_a_filling() {
        assert_eq!(ballistic_parameter(100.0, 1.225, 30.0, 40.0, 0.0), f64::INFINITY);
        assert_eq!(ballistic_parameter(100.0, 1.225, 30.0, 0.0, 1.0), f64::INFINITY);
        let a = ballistic_parameter(100.0, 1.225, 32.0, 45.0, 1.5);
        assert!((a - 200.0 / (1.225 * 32.0 * 45.0 * 1.5)).abs() < 1e-15);
    }

    #[test]
    fn x1_is_the_simulated_peak_on_a_straight_path_without_gravity() {
        // Without gravity or wind a path is straight whatever its direction: a release straight
        // down is Pflanz's horizontal path, and it reaches the ground. The load's own drag area is
        // 1e-8 m^2 against the canopy's 30.
        let (mass, speed, area, density) = (100.0, 50.0, 30.0, 1.225);
        for (j, filling_s) in [(1.0, 1.0), (2.0, 1.5), (6.0, 2.0), (2.0, 0.05), (0.5, 3.0)] {
            let spec = StageSpec {
                filling: Some(Filling::Time(filling_s)),
                exponent: Some(j),
                ..stage("main", area, Trigger::AfterRelease(0.0))
            };
            let canopy = Stage::new(spec).unwrap();
            let a = ballistic_parameter(mass, density, area, speed, filling_s);
            // The distance covered while filling, by Simpson's rule on the closed form of v / V;
            // the ground is 5 m further.
            let n = 2_000;
            let v = |tau: f64| 1.0 / (1.0 + tau.powf(j + 1.0) / (a * (j + 1.0)));
            let simpson: f64 = (0..=n)
                .map(|i| {
                    let weight = if i == 0 || i == n {
                        1.0
                    } else if i % 2 == 1 {
                        4.0
                    } else {
                        2.0
                    };
                    weight * v(i as f64 / n as f64)
                })
                .sum();
            let filling_distance = speed * filling_s * simpson / (3.0 * n as f64);
            let cargo = Cargo::new(mass, 0.01, 1e-6).unwrap().with_stages(vec![canopy.clone()]).unwrap();
            let environment = Environment::weightless(Atmosphere::constant(density).unwrap(), Wind::Calm);
            let scenario = Scenario::new(
                cargo,
                Vector3::new(0.0, 0.0, filling_distance + 5.0),
                ReleaseVelocity::Vector(Vector3::new(0.0, 0.0, -speed)),
                environment,
            )
            .unwrap();
            let impact = simulate(&scenario, Model::Numerical).unwrap();
            let inflation = impact.stages[0].opening.as_ref().unwrap().inflation.as_ref().unwrap();
            assert!(inflation.full_open.is_some(), "j {j}: the canopy opens before the ground");
            let load = OpeningLoad::of(
                &canopy,
                mass,
                inflation.density_kg_m3,
                inflation.airspeed_mps,
                inflation.peak_drag_force_n,
            );
            let simulated = load.simulated_force_reduction_factor.unwrap();
            let x1 = force_reduction_factor(a, j);
            assert_eq!(load.force_reduction_factor, x1);
            assert!(relative(simulated, x1) < 1e-6, "j {j}, A {a}: simulated {simulated} vs X1 {x1}");
            assert!(relative(load.estimate_n, 1.5 * x1 * 0.5 * density * speed * speed * area) < 1e-12);
        }
    }
}
