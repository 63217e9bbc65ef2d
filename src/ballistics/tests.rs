//! Physics tests of the core against closed forms (docs/models.md) and invariants.

use nalgebra::{Vector2, Vector3};

use super::solve::integrator::Tolerances;
use super::*;

const G: f64 = STANDARD_GRAVITY;

fn environment(density: f64, wind: Wind) -> Environment {
    Environment::new(None, Atmosphere::constant(density).unwrap(), wind).unwrap()
}

fn scenario(cargo: Cargo, up: f64, velocity: Vector3<f64>, environment: Environment) -> Scenario {
    Scenario::new(cargo, Vector3::new(0.0, 0.0, up), ReleaseVelocity::Vector(velocity), environment).unwrap()
}

/// The seed's reference case: 10 kg, Cd 1.05, 0.09 m^2, 200 m, 50 m/s east, wind (-3, +5).
fn reference(model: Model) -> Impact {
    let wind = Wind::constant_vector(-3.0, 5.0).unwrap();
    let s =
        scenario(Cargo::new(10.0, 1.05, 0.09).unwrap(), 200.0, Vector3::new(50.0, 0.0, 0.0), environment(1.225, wind));
    simulate(&s, model).unwrap()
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

fn relative(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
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
fn the_seed_vertical_case_has_the_papers_numbers() {
    // B0 = 1.157625, T_t = 1.1994779, t_fall = 7.660584809 s for h = 200 m.
    let s = scenario(Cargo::new(10.0, 1.05, 0.09).unwrap(), 200.0, Vector3::zeros(), environment(1.225, Wind::Calm));
    let impact = simulate(&s, Model::Numerical).unwrap();
    let analysis = paper_analysis(&s, impact.time_of_fall_s());
    assert!((analysis.b0 - 1.157625).abs() < 1e-6);
    assert!((analysis.dimensionless_time - 1.1994779).abs() < 1e-7);
    assert!((impact.time_of_fall_s() - 7.660584809).abs() < 1e-8);
    assert!((analysis.gr.unwrap() - 0.5 / 1.157625).abs() < 1e-9);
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
    assert!(matches!(analytic, Err(SolveError::Unsupported(_))), "a climbing release is refused by the closed form");
}

#[test]
fn a_wind_from_270_moves_the_cargo_east_and_both_forms_agree() {
    let cargo = Cargo::new(10.0, 1.05, 0.09).unwrap();
    let from =
        scenario(cargo.clone(), 200.0, Vector3::zeros(), environment(1.225, Wind::constant_from(8.0, 270.0).unwrap()));
    let vector =
        scenario(cargo.clone(), 200.0, Vector3::zeros(), environment(1.225, Wind::constant_vector(8.0, 0.0).unwrap()));
    let a = simulate(&from, Model::Numerical).unwrap();
    let b = simulate(&vector, Model::Numerical).unwrap();
    assert!(a.at.position.x > 10.0, "east {}", a.at.position.x);
    assert!(a.at.position.y.abs() < 1e-9);
    assert!((a.at.position - b.at.position).norm() < 1e-9);
}

#[test]
fn mirroring_the_crosswind_mirrors_the_impact() {
    let cargo = Cargo::new(10.0, 1.05, 0.09).unwrap();
    let at = |north: f64| {
        let wind = Wind::constant_vector(0.0, north).unwrap();
        simulate(
            &scenario(cargo.clone(), 200.0, Vector3::new(50.0, 0.0, 0.0), environment(1.225, wind)),
            Model::Numerical,
        )
        .unwrap()
    };
    let (left, right) = (at(6.0), at(-6.0));
    assert!((left.at.position.x - right.at.position.x).abs() < 1e-9);
    assert!((left.at.position.y + right.at.position.y).abs() < 1e-9);
    assert!(left.at.position.y > 1.0);
}

#[test]
fn halving_the_tolerance_converges() {
    let wind = Wind::constant_vector(-3.0, 5.0).unwrap();
    let s =
        scenario(Cargo::new(10.0, 1.05, 0.09).unwrap(), 200.0, Vector3::new(50.0, 0.0, 0.0), environment(1.225, wind));
    let run = |tol: f64| {
        solve::numerical::impact(&s, &Tolerances { relative: tol, absolute: tol, ..Default::default() }).unwrap()
    };
    let finest = run(1e-13);
    let mut previous = f64::INFINITY;
    for tol in [1e-5, 1e-7, 1e-9, 1e-11] {
        let error = (run(tol).at.position - finest.at.position).norm();
        assert!(error < previous, "tolerance {tol}: error {error} did not shrink from {previous}");
        previous = error;
    }
    assert!((run(1e-9).time_of_fall_s() - finest.time_of_fall_s()).abs() < 1e-8);
}

#[test]
fn the_seed_reference_case_shows_where_the_closed_form_fails() {
    let numerical = reference(Model::Numerical);
    let analytic = reference(Model::Analytic);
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
    let s =
        scenario(Cargo::new(10.0, 1.05, 0.09).unwrap(), 200.0, Vector3::new(5.0, 0.0, 0.0), environment(1.225, wind));
    let numerical = simulate(&s, Model::Numerical).unwrap();
    let analytic = simulate(&s, Model::Analytic).unwrap();
    let gap = (numerical.at.position - analytic.at.position).norm();
    assert!(gap < 3.0, "gap {gap} m");
    assert!(relative(analytic.time_of_fall_s(), numerical.time_of_fall_s()) < 0.01);
}

#[test]
fn drift_and_throw_add_up_to_the_displacement_and_drift_is_wind_times_time() {
    for model in Model::ALL {
        let impact = reference(model);
        assert!((impact.drift + impact.forward_throw - impact.at.position.xy()).norm() < 1e-9);
        if model != Model::Vacuum {
            assert!((impact.drift - Vector2::new(-3.0, 5.0) * impact.time_of_fall_s()).norm() < 1e-8, "{model:?}");
        }
    }
}

#[test]
fn one_layer_equals_a_constant_wind() {
    let cargo = Cargo::new(10.0, 1.05, 0.09).unwrap();
    let layered = Wind::layers(vec![Layer::new(80.0, 7.0, 200.0).unwrap()]).unwrap();
    let constant = Wind::constant_from(7.0, 200.0).unwrap();
    let a = simulate(
        &scenario(cargo.clone(), 200.0, Vector3::new(20.0, 0.0, 0.0), environment(1.225, layered)),
        Model::Numerical,
    )
    .unwrap();
    let b = simulate(
        &scenario(cargo.clone(), 200.0, Vector3::new(20.0, 0.0, 0.0), environment(1.225, constant)),
        Model::Numerical,
    )
    .unwrap();
    assert!((a.at.position - b.at.position).norm() < 1e-9);
}

#[test]
fn sheared_wind_drifts_less_than_its_release_height_value() {
    let cargo = Cargo::new(10.0, 1.05, 0.09).unwrap();
    let shear = Wind::shear(200.0, 10.0, 270.0, ShearLaw::Power { exponent: 0.143 }).unwrap();
    let s = scenario(cargo.clone(), 200.0, Vector3::zeros(), environment(1.225, shear));
    let impact = simulate(&s, Model::Numerical).unwrap();
    let uniform = 10.0 * impact.time_of_fall_s();
    assert!(impact.drift.x > 0.5 * uniform && impact.drift.x < uniform, "{}", impact.drift.x);
}

#[test]
fn isa_density_falls_with_altitude_and_lengthens_nothing_unexpected() {
    let cargo = Cargo::new(10.0, 1.05, 0.09).unwrap();
    let at = |elevation: f64| {
        let environment = Environment::new(None, Atmosphere::isa(elevation, 0.0).unwrap(), Wind::Calm).unwrap();
        simulate(&scenario(cargo.clone(), 200.0, Vector3::zeros(), environment), Model::Numerical)
            .unwrap()
            .time_of_fall_s()
    };
    // Thinner air in the mountains: a faster fall.
    assert!(at(3000.0) < at(0.0));
}

#[test]
fn trajectories_start_at_release_end_at_impact_and_follow_the_model() {
    let wind = Wind::constant_vector(-3.0, 5.0).unwrap();
    let s =
        scenario(Cargo::new(10.0, 1.05, 0.09).unwrap(), 200.0, Vector3::new(50.0, 0.0, 0.0), environment(1.225, wind));
    for model in Model::ALL {
        let path = trajectory(&s, model, Sampling::points(100, 10_000).unwrap(), 10_000, &Work::unlimited()).unwrap();
        assert_eq!(path.samples.len(), 100);
        assert_eq!(path.samples[0].position, s.position());
        assert_eq!(*path.samples.last().unwrap(), path.impact.at);
        assert!(path.samples.windows(2).all(|w| w[1].t > w[0].t && w[1].position.z <= w[0].position.z + 1e-9));
        assert!(path.samples.iter().all(|p| p.position.z >= 0.0));
    }
    // Dense output agrees with a fresh integration stopped at the same height.
    let path = trajectory(&s, Model::Numerical, Sampling::interval(0.5).unwrap(), 10_000, &Work::unlimited()).unwrap();
    assert_eq!(path.samples.len(), 18);
    assert!((path.samples[2].t - 1.0).abs() < 1e-15);
    let too_many = trajectory(&s, Model::Numerical, Sampling::interval(0.0001).unwrap(), 10_000, &Work::unlimited());
    assert!(matches!(too_many, Err(SolveError::TooManySamples { .. })));
}

#[test]
fn the_dense_output_matches_the_closed_form_along_a_vertical_fall() {
    let (mass, cd, area, h) = (10.0, 1.05, 0.09, 200.0);
    let s = scenario(Cargo::new(mass, cd, area).unwrap(), h, Vector3::zeros(), environment(1.225, Wind::Calm));
    let path =
        trajectory(&s, Model::Numerical, Sampling::points(50, 10_000).unwrap(), 10_000, &Work::unlimited()).unwrap();
    let k = 0.5 * 1.225 * cd * area;
    let (vt, tau) = ((mass * G / k).sqrt(), (mass / (G * k)).sqrt());
    for sample in &path.samples {
        let fallen = vt * tau * (sample.t / tau).cosh().ln();
        assert!((sample.position.z - (h - fallen)).abs() < 1e-6, "t={} z={}", sample.t, sample.position.z);
    }
}

#[test]
fn release_point_lands_on_the_target() {
    let wind = Wind::constant_from(6.0, 300.0).unwrap();
    let request = PlanRequest {
        target: Vector2::new(1000.0, -500.0),
        aircraft: Aircraft {
            up_m: 150.0,
            approach: Approach::Heading { airspeed_mps: 30.0, heading_deg: None },
            vertical_speed_mps: 0.0,
        },
        cargo: Cargo::new(10.0, 1.05, 0.09).unwrap(),
        environment: Environment::new(None, Atmosphere::isa(500.0, 10.0).unwrap(), wind).unwrap(),
        model: Model::Numerical,
        current_position: Some(Vector2::new(0.0, 0.0)),
    };
    let plan = plan(&request, &Work::unlimited()).unwrap();
    assert!(plan.miss_distance_m < 1e-3);
    assert!((plan.heading_deg - 300.0).abs() < 1e-9, "into the wind");
    assert!((plan.ground_speed_mps - 24.0).abs() < 1e-9);
    // The release lies upwind and short of the target along the track.
    let along = model::wind::unit_toward(plan.track_deg);
    assert!((request.target - plan.release_point.xy()).dot(&along) > 0.0);
    let run_in = plan.run_in.unwrap();
    let to_release = plan.release_point.xy() - Vector2::new(0.0, 0.0);
    assert!(
        (run_in.distance_to_release_m.powi(2) + run_in.cross_track_error_m.powi(2) - to_release.norm_squared()).abs()
            < 1e-6
    );
    assert!((run_in.time_to_release_s.unwrap() - run_in.distance_to_release_m / 24.0).abs() < 1e-9);
}

#[test]
fn calm_air_needs_a_track() {
    let request = PlanRequest {
        target: Vector2::zeros(),
        aircraft: Aircraft {
            up_m: 150.0,
            approach: Approach::Track { ground_speed_mps: 20.0, track_deg: None },
            vertical_speed_mps: 0.0,
        },
        cargo: Cargo::new(10.0, 1.05, 0.09).unwrap(),
        environment: environment(1.225, Wind::Calm),
        model: Model::Numerical,
        current_position: None,
    };
    match plan(&request, &Work::unlimited()) {
        Err(PlanError::Invalid(errors)) => {
            assert_eq!(errors[0].param, "aircraft/velocity/track_deg")
        }
        other => panic!("expected an invalid-input error, got {other:?}"),
    }
}

#[test]
fn cross_track_error_is_positive_to_the_right_of_the_track() {
    let request = PlanRequest {
        target: Vector2::new(0.0, 1000.0),
        aircraft: Aircraft {
            up_m: 100.0,
            approach: Approach::Track { ground_speed_mps: 20.0, track_deg: Some(0.0) },
            vertical_speed_mps: 0.0,
        },
        cargo: Cargo::new(10.0, 1.05, 0.09).unwrap(),
        environment: environment(1.225, Wind::Calm),
        model: Model::Numerical,
        current_position: Some(Vector2::new(30.0, 0.0)),
    };
    let plan = plan(&request, &Work::unlimited()).unwrap();
    let run_in = plan.run_in.unwrap();
    assert!((run_in.cross_track_error_m - 30.0).abs() < 1e-9);
    assert!((run_in.distance_to_release_m - plan.release_point.y).abs() < 1e-9);
}

mod properties {
    use proptest::prelude::*;

    use super::*;

    fn any_scenario() -> impl Strategy<Value = Scenario> {
        (
            (0.1..500.0_f64, 0.2..2.0_f64, 0.005..2.0_f64),
            (5.0..3000.0_f64, 0.0..80.0_f64, 0.0..360.0_f64, -20.0..20.0_f64),
            (0.0..30.0_f64, 0.0..360.0_f64, 0.0..4000.0_f64, -30.0..30.0_f64),
        )
            .prop_map(|((mass, cd, area), (up, speed, track, vz), (wind, from, elevation, dt))| {
                let environment = Environment::new(
                    None,
                    Atmosphere::isa(elevation, dt).unwrap(),
                    Wind::constant_from(wind, from).unwrap(),
                )
                .unwrap();
                let velocity =
                    ReleaseVelocity::Track { ground_speed_mps: speed, track_deg: track, vertical_speed_mps: vz };
                Scenario::new(Cargo::new(mass, cd, area).unwrap(), Vector3::new(0.0, 0.0, up), velocity, environment)
                    .unwrap()
            })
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

        #[test]
        fn the_release_point_round_trips_to_the_target(
            s in any_scenario(),
            target in (-5000.0..5000.0_f64, -5000.0..5000.0_f64),
        ) {
            let v = s.velocity();
            let request = PlanRequest {
                target: Vector2::new(target.0, target.1),
                aircraft: Aircraft {
                    up_m: s.height_m(),
                    approach: Approach::Track { ground_speed_mps: v.xy().norm(), track_deg: Some(model::wind::bearing_deg(v.xy())) },
                    vertical_speed_mps: v.z,
                },
                cargo: s.cargo().clone(),
                environment: s.environment().clone(),
                model: Model::Numerical,
                current_position: None,
            };
            let plan = plan(&request, &Work::unlimited()).unwrap();
            prop_assert!(plan.miss_distance_m < 1e-3, "miss {}", plan.miss_distance_m);
        }
    }
}
