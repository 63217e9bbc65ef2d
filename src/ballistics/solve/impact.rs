//! Where the cargo lands: the one dispatch over the three models, for an impact alone and for a
//! path to sample alike.

use super::dynamics::STATE_LEN;
use super::integrator::{DenseStep, Tolerances};
use super::outcome::{Impact, Model, Sample, SolveError};
use super::{analytic, numerical, vacuum};
use crate::ballistics::model::scenario::Scenario;

/// The dense output of every step of a numerical fall.
pub(crate) type Steps = Vec<DenseStep<STATE_LEN>>;

/// A solved fall's path up to its impact: what the numerical model kept of its steps (`S`), or
/// a closed form.
pub(crate) enum Path<S> {
    /// The full model, integrated.
    Numerical(S),
    /// The seed paper's closed form (boxed: the largest variant by far).
    Analytic(Box<analytic::Fall>),
    /// The parabola.
    Vacuum(vacuum::Fall),
}

impl Path<Steps> {
    /// Samples of the path at increasing `times` inside the fall.
    pub(crate) fn sample_at(&self, times: &[f64]) -> Vec<Sample> {
        match self {
            Self::Numerical(steps) => numerical::sample_at(steps, times),
            Self::Analytic(fall) => times.iter().map(|&t| fall.sample(t)).collect(),
            Self::Vacuum(fall) => times.iter().map(|&t| fall.sample(t)).collect(),
        }
    }
}

/// Where `scenario` lands under `model`, with the default tolerances and no budget (a request's
/// solves go through [`super::work::Work::simulate`]).
pub fn simulate(scenario: &Scenario, model: Model) -> Result<Impact, SolveError> {
    simulate_with(scenario, model, &Tolerances::default())
}

/// Where `scenario` lands under `model`, the numerical model integrated with `tolerances`.
pub fn simulate_with(scenario: &Scenario, model: Model, tolerances: &Tolerances) -> Result<Impact, SolveError> {
    // On the plane a closed form's impact takes a few operations, and going through the
    // dispatch's path doubled a vacuum impact's time: the two are answered here, as `solve`
    // answers them.
    let on_plane = scenario.ground().surface().is_none();
    match model {
        Model::Vacuum if on_plane && scenario.cargo().stages().is_empty() => {
            finite(vacuum::Fall::new(scenario).impact(), model)
        }
        Model::Analytic if on_plane => finite(analytic::Fall::new(scenario)?.impact(), model),
        _ => {
            let integrate =
                |scenario: &Scenario, tolerances: &Tolerances| Ok((numerical::impact(scenario, tolerances)?, ()));
            solve(scenario, model, tolerances, integrate).map(|(impact, _)| impact)
        }
    }
}

/// The impact, when every number of it is finite.
fn finite(impact: Impact, model: Model) -> Result<Impact, SolveError> {
    if impact.is_finite() { Ok(impact) } else { Err(SolveError::NotFinite(model)) }
}

/// Where `scenario` lands under `model` and its path, the numerical model integrated with
/// `tolerances` keeping the dense output of every step.
pub(crate) fn simulate_path(
    scenario: &Scenario,
    model: Model,
    tolerances: &Tolerances,
) -> Result<(Impact, Path<Steps>), SolveError> {
    solve(scenario, model, tolerances, numerical::impact_with_steps)
}

/// The one dispatch over the models: the impact and the path of `scenario` under `model`, the
/// numerical model integrated by `integrate` with `tolerances` (which gives its impact and what
/// it kept of its steps).
fn solve<S>(
    scenario: &Scenario,
    model: Model,
    tolerances: &Tolerances,
    integrate: impl FnOnce(&Scenario, &Tolerances) -> Result<(Impact, S), SolveError>,
) -> Result<(Impact, Path<S>), SolveError> {
    if model == Model::Vacuum && !scenario.cargo().stages().is_empty() {
        return Err(SolveError::Unsupported(
            "the vacuum model has no air, so no parachute can open in it: use the numerical or the analytic model"
                .to_owned(),
        ));
    }
    let (impact, path) = match model {
        Model::Numerical => {
            let (impact, kept) = integrate(scenario, tolerances)?;
            (impact, Path::Numerical(kept))
        }
        Model::Analytic => {
            if scenario.ground().surface().is_none() {
                let fall = analytic::Fall::new(scenario)?;
                (fall.impact(), Path::Analytic(Box::new(fall)))
            } else {
                // The closed form assumes level ground: at the numerical model's impact, whose
                // work it reports.
                let numerical = numerical::impact(scenario, tolerances)?;
                let fall = analytic::Fall::onto_level(scenario, numerical.at.position.z)?;
                (Impact { stats: numerical.stats, ..fall.impact() }, Path::Analytic(Box::new(fall)))
            }
        }
        Model::Vacuum => {
            let fall = vacuum::Fall::new(scenario);
            let impact = match scenario.ground().surface() {
                None => fall.impact(),
                Some(surface) => fall.impact_on(surface, tolerances.max_checks)?,
            };
            (impact, Path::Vacuum(fall))
        }
    };
    Ok((finite(impact, model)?, path))
}

#[cfg(test)]
mod tests {
    use nalgebra::{Vector2, Vector3};
    use proptest::prelude::*;

    use super::*;
    use crate::ballistics::testing::*;
    use crate::ballistics::*;

    #[test]
    fn an_impact_fits_in_128_bytes() {
        // Larger, every move of an impact (or of a solve's result) is a call to `memmove`: the
        // vacuum impact took 26 ns instead of 16.
        assert!(std::mem::size_of::<Impact>() <= 128, "{}", std::mem::size_of::<Impact>());
        assert!(std::mem::size_of::<Result<Impact, SolveError>>() <= 128);
    }

    /// Closed-form vertical fall with initial downward speed `v0 < V_T` (docs/models.md, section 3).
    fn vertical_closed_form(mass: f64, cd: f64, area: f64, rho: f64, h: f64, v0: f64) -> (f64, f64) {
        let k = 0.5 * rho * cd * area;
        let vt = (mass * G / k).sqrt();
        let tau = vt / G;
        let a = (v0 / vt).atanh();
        let t = tau * ((a.cosh() * (h * k / mass).exp()).acosh() - a);
        (t, vt * (a + t / tau).tanh())
    }

    #[test]
    fn a_closed_form_impact_alone_is_the_impact_of_its_path_on_either_ground() {
        // simulate_with answers a closed form on the plane itself: the same as the dispatch (the
        // numerical model's path costs the dense output of every step, so its work differs).
        use std::sync::Arc;

        use crate::ballistics::ground::Ground;
        use crate::ballistics::parachute::Trigger;

        let spec = stage("main", 30.0, Trigger::AfterRelease(1.0));
        let staged = calm(cargo(100.0, vec![spec]), 300.0, Vector3::new(40.0, 0.0, -2.0));
        let sloped = reference_drop()
            .on_ground(Ground::Terrain(Arc::new(TiltedPlane { slope: (0.05, -0.02), offset: -3.0 })))
            .unwrap();
        let climbing = calm(reference_cargo(), 200.0, Vector3::new(30.0, 0.0, 5.0));
        for scenario in [reference_drop(), staged, sloped, climbing] {
            for model in [Model::Analytic, Model::Vacuum] {
                let tolerances = Tolerances::default();
                let alone = simulate_with(&scenario, model, &tolerances);
                let with_path = simulate_path(&scenario, model, &tolerances).map(|(impact, _)| impact);
                assert_eq!(alone, with_path, "{model:?}");
            }
        }
    }

    #[test]
    fn vertical_fall_matches_the_closed_form_in_both_drag_models() {
        for (mass, cd, area, h) in
            [(10.0, 1.05, 0.09, 200.0), (2.0, 0.8, 0.05, 50.0), (50.0, 1.2, 0.5, 1000.0), (1.0, 1.0, 0.2, 120.0)]
        {
            let vt = Cargo::new(mass, cd, area).unwrap().terminal_speed_mps(1.225, G);
            for v0 in [0.0, 0.3 * vt, 0.8 * vt] {
                let (t, speed) = vertical_closed_form(mass, cd, area, 1.225, h, v0);
                let cargo = Cargo::new(mass, cd, area).unwrap();
                let velocity = Vector3::new(0.0, 0.0, -v0);
                let s = scenario(cargo.clone(), h, velocity, environment(1.225, Wind::Calm));
                for model in [Model::Numerical, Model::Analytic] {
                    let impact = simulate(&s, model).unwrap();
                    assert!(
                        relative(impact.time_of_fall_s(), t) < 1e-9,
                        "{model:?} m={mass} h={h} v0={v0}: t {} vs {t}",
                        impact.time_of_fall_s()
                    );
                    assert!(
                        relative(impact.speed_mps(), speed) < 1e-8,
                        "{model:?} m={mass} h={h} v0={v0}: v {} vs {speed}",
                        impact.speed_mps()
                    );
                    assert!(impact.at.position.xy().norm() < 1e-9);
                }
            }
        }
    }

    #[test]
    fn a_release_faster_than_terminal_speed_slows_down_to_it() {
        let cargo = Cargo::new(1.0, 1.0, 0.2).unwrap();
        let vt = cargo.terminal_speed_mps(1.225, G);
        let s = scenario(cargo.clone(), 300.0, Vector3::new(0.0, 0.0, -2.0 * vt), environment(1.225, Wind::Calm));
        let numerical = simulate(&s, Model::Numerical).unwrap();
        let analytic = simulate(&s, Model::Analytic).unwrap();
        assert!(relative(analytic.time_of_fall_s(), numerical.time_of_fall_s()) < 1e-9);
        assert!(relative(analytic.speed_mps(), numerical.speed_mps()) < 1e-8);
        assert!(numerical.speed_mps() < 1.001 * vt);
    }

    #[test]
    fn next_to_no_air_is_a_vacuum_for_every_model_and_stays_finite() {
        let v = Vector3::new(30.0, 0.0, -1.0);
        for density in [1e-300, 5e-324, 1e-12] {
            let s = scenario(Cargo::new(0.001, 0.01, 1e-6).unwrap(), 100.0, v, environment(density, Wind::Calm));
            let vacuum = simulate(&s, Model::Vacuum).unwrap();
            for model in Model::ALL {
                let impact = simulate(&s, model).unwrap();
                assert!(relative(impact.time_of_fall_s(), vacuum.time_of_fall_s()) < 1e-9, "{model:?} at {density}");
                let analysis = paper_analysis(&s, impact.time_of_fall_s());
                assert!(analysis.gr.is_none_or(f64::is_finite) && analysis.b0.is_finite());
            }
        }
    }

    #[test]
    fn zero_drag_numerical_equals_vacuum_and_conserves_energy() {
        let v = Vector3::new(40.0, 10.0, 3.0);
        let s = scenario(
            Cargo::new(5.0, 1.0, 0.1).unwrap(),
            150.0,
            v,
            environment(0.0, Wind::constant_vector(-4.0, 2.0).unwrap()),
        );
        let numerical = simulate(&s, Model::Numerical).unwrap();
        let vacuum = simulate(&s, Model::Vacuum).unwrap();
        assert!(relative(numerical.time_of_fall_s(), vacuum.time_of_fall_s()) < 1e-10);
        assert!((numerical.at.position - vacuum.at.position).norm() < 1e-7);
        let released = 0.5 * 5.0 * v.norm_squared() + 5.0 * G * 150.0;
        assert!(relative(numerical.energy_j(), released) < 1e-10);
        let analytic = simulate(&s, Model::Analytic);
        assert!(
            matches!(analytic, Err(SolveError::Unsupported(_))),
            "a climbing release is refused by the closed form"
        );
    }

    #[test]
    fn drift_and_throw_add_up_to_the_displacement_and_drift_is_wind_times_time() {
        for model in Model::ALL {
            let impact = reference_impact(model);
            assert!((impact.drift + impact.forward_throw - impact.at.position.xy()).norm() < 1e-9);
            if model != Model::Vacuum {
                assert!((impact.drift - Vector2::new(-3.0, 5.0) * impact.time_of_fall_s()).norm() < 1e-8, "{model:?}");
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200))]

        #[test]
        fn every_valid_scenario_lands_with_finite_results(s in any_scenario()) {
            for model in Model::ALL {
                match simulate(&s, model) {
                    Ok(impact) => {
                        prop_assert!(impact.time_of_fall_s() > 0.0 && impact.time_of_fall_s().is_finite());
                        prop_assert!(impact.at.position.iter().chain(impact.at.velocity.iter()).all(|v| v.is_finite()));
                        prop_assert_eq!(impact.at.position.z, 0.0);
                        prop_assert!(impact.energy_j().is_finite());
                    }
                    Err(SolveError::Unsupported(_)) => prop_assert!(model == Model::Analytic && s.velocity().z > 0.0),
                    Err(error) => prop_assert!(false, "{model:?}: {error}"),
                }
            }
        }
    }
}
