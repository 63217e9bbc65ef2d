//! Tests of landing dispersion, the optimal heading and the release window.
//!
//! Sample counts are chosen so that debug-mode tests stay fast; every seed is fixed, so every
//! result is deterministic, and tolerances leave room above the sampling error.

use chacha20::ChaCha8Rng;
use chacha20::rand_core::SeedableRng;
use nalgebra::{Matrix2, Vector2, Vector3};

use super::plan::optimal::heading_evaluations;
use super::uncertainty::dispersion::MAX_KEPT_POINTS;
use super::uncertainty::inputs::Errors;
use super::*;

fn isa_environment(wind: Wind) -> Environment {
    Environment::new(None, Atmosphere::isa(0.0, 0.0).unwrap(), wind).unwrap()
}

fn reference_cargo() -> Cargo {
    Cargo::new(10.0, 1.05, 0.09).unwrap()
}

/// The seed's reference cargo at 200 m and 50 m/s east, 5 m/s wind toward the north, ISA.
fn reference() -> Scenario {
    Scenario::new(
        reference_cargo(),
        Vector3::new(0.0, 0.0, 200.0),
        ReleaseVelocity::Vector(Vector3::new(50.0, 0.0, 0.0)),
        isa_environment(Wind::constant_vector(0.0, 5.0).unwrap()),
    )
    .unwrap()
}

/// Small errors in every input.
fn small() -> Uncertainty {
    Uncertainty::new(Sigmas {
        wind_mps: 0.4,
        wind_direction_deg: 3.0,
        release_timing_s: 0.1,
        release_horizontal_m: 2.0,
        release_vertical_m: 2.0,
        release_velocity_mps: 0.4,
        drag_coefficient_relative: 0.03,
        mass_relative: 0.02,
        ..Sigmas::default()
    })
    .unwrap()
}

fn relative(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

fn frobenius(m: &Matrix2<f64>) -> f64 {
    m.iter().map(|x| x * x).sum::<f64>().sqrt()
}

fn heading_request(airspeed_mps: f64, wind: Wind) -> PlanRequest {
    PlanRequest {
        target: Vector2::new(1000.0, -500.0),
        aircraft: Aircraft {
            up_m: 150.0,
            approach: Approach::Heading { airspeed_mps, heading_deg: None },
            vertical_speed_mps: 0.0,
        },
        cargo: reference_cargo(),
        environment: isa_environment(wind),
        model: Model::Numerical,
        current_position: None,
    }
}

fn bearing_difference(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(360.0);
    d.min(360.0 - d)
}

#[test]
fn zero_uncertainty_gives_zero_spread() {
    let scenario = reference();
    let target = Vector2::new(150.0, 20.0);
    let exact = Uncertainty::exact();
    let options = MonteCarloOptions::new(50, 3, 10).unwrap();
    let mc = monte_carlo(&scenario, &exact, &options, Some(target), &Work::unlimited()).unwrap();
    let lin = linearized(&scenario, &exact, Some(target), &Work::unlimited()).unwrap();
    let miss = (mc.nominal.at.position.xy() - target).norm();
    for d in [&mc, &lin] {
        assert_eq!(d.covariance, Matrix2::zeros(), "{:?}", d.method);
        assert_eq!(d.mean, d.nominal.at.position.xy());
        assert_eq!((d.cep_around_mean.cep50_m, d.cep_around_mean.cep90_m), (0.0, 0.0));
        assert!((d.cep_around_target.cep50_m - miss).abs() < 1e-12);
        assert!((d.cep_around_target.cep90_m - miss).abs() < 1e-12);
        assert_eq!(d.ellipse_2sigma.semi_major_m, 0.0);
    }
    assert_eq!(mc.points.len(), 10);
    assert!(mc.points.iter().all(|p| *p == mc.nominal.at.position.xy()));
    assert!(lin.budget.iter().all(|c| c.variance_m2 == 0.0 && c.fraction == 0.0));
}

#[test]
fn monte_carlo_and_linearized_agree_for_small_uncertainties() {
    let scenario = reference();
    let uncertainty = small();
    let target = Vector2::new(180.0, 25.0);
    let lin = linearized(&scenario, &uncertainty, Some(target), &Work::unlimited()).unwrap();
    // 3000 samples: over seeds, the relative standard error of the covariance's trace is about
    // 2 % and that of a CEP about 1.2 % (measured over 200 seeds of 1000 samples).
    let options = MonteCarloOptions::new(3000, 1, 0).unwrap();
    let mc = monte_carlo(&scenario, &uncertainty, &options, Some(target), &Work::unlimited()).unwrap();
    let covariance_error = frobenius(&(mc.covariance - lin.covariance)) / frobenius(&lin.covariance);
    assert!(covariance_error < 0.05, "covariance {covariance_error}: {} vs {}", mc.covariance, lin.covariance);
    let pairs = [
        ("cep50 around mean", mc.cep_around_mean.cep50_m, lin.cep_around_mean.cep50_m),
        ("cep90 around mean", mc.cep_around_mean.cep90_m, lin.cep_around_mean.cep90_m),
        ("cep50 around target", mc.cep_around_target.cep50_m, lin.cep_around_target.cep50_m),
        ("cep90 around target", mc.cep_around_target.cep90_m, lin.cep_around_target.cep90_m),
        ("2-sigma major axis", mc.ellipse_2sigma.semi_major_m, lin.ellipse_2sigma.semi_major_m),
    ];
    for (name, a, b) in pairs {
        assert!(relative(a, b) < 0.05, "{name}: monte carlo {a} vs linearized {b}");
    }
    let sigma = lin.sigma_m();
    assert!((mc.mean - lin.mean).norm() < 0.1 * sigma.norm(), "{} vs {}", mc.mean, lin.mean);
}

#[test]
fn monte_carlo_samples_follow_the_linearization_draw_by_draw() {
    // The same draws pushed through the sensitivities: what is left is the model's curvature,
    // far below the spread for small errors.
    let scenario = reference();
    let uncertainty = small();
    let lin = linearized(&scenario, &uncertainty, None, &Work::unlimited()).unwrap();
    let (samples, seed) = (300, 99);
    let mc = monte_carlo(
        &scenario,
        &uncertainty,
        &MonteCarloOptions::new(samples, seed, samples).unwrap(),
        None,
        &Work::unlimited(),
    )
    .unwrap();
    let key = ChaCha8Rng::seed_from_u64(seed).get_seed();
    let spread = lin.sigma_m().norm();
    let mut squares = 0.0;
    for (index, point) in mc.points.iter().enumerate() {
        let mut rng = ChaCha8Rng::from_seed(key);
        rng.set_stream(index as u64);
        let errors = uncertainty.draw(&mut rng, 0);
        let predicted =
            lin.budget.iter().fold(lin.nominal.at.position.xy(), |sum, c| sum + c.sensitivity * errors.get(c.input));
        squares += (point - predicted).norm_squared();
    }
    let rms = (squares / samples as f64).sqrt();
    assert!(rms < 0.02 * spread, "rms residual {rms} m against a spread of {spread} m");
}

#[test]
fn the_linearized_covariance_is_the_covariance_of_the_draws() {
    // Many draws without simulation: the sample covariance of J e converges to sum sigma^2 J J^T.
    let lin = linearized(&reference(), &small(), None, &Work::unlimited()).unwrap();
    let key = ChaCha8Rng::seed_from_u64(5).get_seed();
    let n = 40_000;
    let mut covariance = Matrix2::zeros();
    for index in 0..n {
        let mut rng = ChaCha8Rng::from_seed(key);
        rng.set_stream(index);
        let errors = small().draw(&mut rng, 0);
        let d = lin.budget.iter().fold(Vector2::zeros(), |sum, c| sum + c.sensitivity * errors.get(c.input));
        covariance += d * d.transpose();
    }
    covariance /= n as f64;
    assert!(frobenius(&(covariance - lin.covariance)) / frobenius(&lin.covariance) < 0.02);
}

#[test]
fn a_wind_error_on_a_drag_dominated_cargo_spreads_by_sigma_times_the_time_of_fall() {
    // A parachute-like cargo: terminal speed about 5 m/s, so it moves with the air within a
    // second of a 39 s fall, and a wind error w shifts the impact by about w t.
    let cargo = Cargo::new(2.0, 1.2, 1.0).unwrap();
    let scenario = Scenario::new(
        cargo,
        Vector3::new(0.0, 0.0, 200.0),
        ReleaseVelocity::Vector(Vector3::new(20.0, 0.0, 0.0)),
        isa_environment(Wind::constant_vector(3.0, 0.0).unwrap()),
    )
    .unwrap();
    let sigma_w = 1.0;
    let uncertainty = Uncertainty::new(Sigmas { wind_mps: sigma_w, ..Sigmas::default() }).unwrap();
    let lin = linearized(&scenario, &uncertainty, None, &Work::unlimited()).unwrap();
    let expected = sigma_w * lin.nominal.time_of_fall_s();
    let sigma = lin.sigma_m();
    for s in [sigma.x, sigma.y] {
        assert!(relative(s, expected) < 0.02, "linearized {s} vs sigma_w t = {expected}");
    }
    assert!(lin.covariance[(0, 1)].abs() < 1e-3 * expected * expected);
    let budget: Vec<_> = lin.budget.iter().filter(|c| c.variance_m2 > 0.0).map(|c| c.input).collect();
    assert_eq!(budget, [Input::WindEast, Input::WindNorth]);
    // 600 samples: the standard error of a standard deviation is about 3 %.
    let mc =
        monte_carlo(&scenario, &uncertainty, &MonteCarloOptions::new(600, 11, 0).unwrap(), None, &Work::unlimited())
            .unwrap();
    let sigma = mc.sigma_m();
    for s in [sigma.x, sigma.y] {
        assert!(relative(s, expected) < 0.08, "monte carlo {s} vs sigma_w t = {expected}");
    }
}

#[test]
fn the_same_seed_gives_the_same_answer_bit_for_bit_on_any_number_of_threads() {
    let scenario = reference();
    let uncertainty = small();
    let options = MonteCarloOptions::new(200, 1234, MAX_KEPT_POINTS).unwrap();
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| monte_carlo(&scenario, &uncertainty, &options, None, &Work::unlimited()).unwrap())
    };
    let one = run(1);
    let bits = |d: &Dispersion| -> Vec<u64> {
        let mut bits: Vec<u64> = d.covariance.iter().chain(d.mean.iter()).map(|x| x.to_bits()).collect();
        bits.extend([d.cep_around_mean.cep50_m, d.cep_around_mean.cep90_m].map(f64::to_bits));
        bits.extend(d.points.iter().flat_map(|p| [p.x.to_bits(), p.y.to_bits()]));
        bits
    };
    for threads in [2, 3] {
        let many = run(threads);
        assert_eq!(bits(&one), bits(&many), "{threads} threads");
        assert_eq!(one, many);
    }
    assert_eq!(one.points.len(), 200);
    let other =
        monte_carlo(&scenario, &uncertainty, &MonteCarloOptions::new(200, 1235, 0).unwrap(), None, &Work::unlimited())
            .unwrap();
    assert_ne!(other.covariance, one.covariance);
}

#[test]
fn the_error_budget_names_the_dominant_input() {
    let uncertainty = Uncertainty::new(Sigmas { release_timing_s: 1.0, wind_mps: 0.1, ..Sigmas::default() }).unwrap();
    let lin = linearized(&reference(), &uncertainty, None, &Work::unlimited()).unwrap();
    assert_eq!(lin.budget.len(), Input::COUNT);
    assert!(lin.budget.iter().map(|c| c.input).eq(Input::ALL));
    let top = lin.budget.iter().max_by(|a, b| a.variance_m2.total_cmp(&b.variance_m2)).unwrap();
    assert_eq!(top.input, Input::ReleaseTiming);
    // A second late at 50 m/s east lands 50 m further east.
    assert!((top.sensitivity - Vector2::new(50.0, 0.0)).norm() < 1e-5, "{}", top.sensitivity);
    let fractions: f64 = lin.budget.iter().map(|c| c.fraction).sum();
    assert!((fractions - 1.0).abs() < 1e-12);
    // The release position moves the impact one for one; exact inputs still report sensitivity.
    let east = lin.budget.iter().find(|c| c.input == Input::ReleaseEast).unwrap();
    assert!((east.sensitivity - Vector2::new(1.0, 0.0)).norm() < 1e-6);
    assert_eq!(east.variance_m2, 0.0);
    let mass = lin.budget.iter().find(|c| c.input == Input::Mass).unwrap();
    assert!(mass.sensitivity.x > 0.0, "a heavier cargo flies further: {}", mass.sensitivity);
}

#[test]
fn a_vertical_error_that_reaches_the_ground_is_an_input_error() {
    let uncertainty = Uncertainty::new(Sigmas { release_vertical_m: 60.0, ..Sigmas::default() }).unwrap();
    let options = MonteCarloOptions::new(10, 1, 0).unwrap();
    for result in [
        linearized(&reference(), &uncertainty, None, &Work::unlimited()),
        monte_carlo(&reference(), &uncertainty, &options, None, &Work::unlimited()),
    ] {
        match result {
            Err(DispersionError::Invalid(errors)) => assert_eq!(errors[0].param, "release_vertical_m"),
            other => panic!("{other:?}"),
        }
    }
}

#[test]
fn with_timing_dominant_the_best_heading_is_into_the_wind() {
    // Wind 8 m/s from 240 degrees at every height; 1 s of timing error against a little wind.
    let wind = Wind::constant_from(8.0, 240.0).unwrap();
    let request = heading_request(30.0, wind);
    let uncertainty = Uncertainty::new(Sigmas { release_timing_s: 1.0, wind_mps: 0.2, ..Sigmas::default() }).unwrap();
    let best = optimal_heading(&request, &uncertainty, None, &Work::unlimited()).unwrap();
    assert!(bearing_difference(best.heading_deg, 240.0) < 1.0, "heading {}", best.heading_deg);
    let into_wind = best.into_wind.unwrap();
    assert!((into_wind.heading_deg - 240.0).abs() < 1e-9);
    assert!(best.dispersion.cep_around_target.cep90_m <= into_wind.cep90_m + 1e-9);
    assert!(relative(best.dispersion.cep_around_target.cep90_m, into_wind.cep90_m) < 1e-3);
    // The lowest ground speed: airspeed minus wind.
    assert!((best.plan.ground_speed_mps - 22.0).abs() < 0.01, "{}", best.plan.ground_speed_mps);
    assert!(best.plan.miss_distance_m < 1e-6);
    assert_eq!(best.dispersion.target, request.target);
    // The full circle: 36 coarse headings, 18 of the golden-section refinement, into the wind.
    assert_eq!(best.headings_evaluated, 55);
    assert_eq!(heading_evaluations(None), best.headings_evaluated);
    // Downwind is much worse: 38 m/s against 22 m/s of ground speed.
    let mut downwind = request.clone();
    downwind.aircraft.approach = Approach::Heading { airspeed_mps: 30.0, heading_deg: Some(60.0) };
    let downwind = plan(&downwind, &Work::unlimited()).unwrap();
    let downwind = linearized(&downwind.scenario, &uncertainty, Some(request.target), &Work::unlimited()).unwrap();
    assert!(downwind.cep_around_target.cep90_m > 1.5 * into_wind.cep90_m);
}

#[test]
fn a_heading_range_bounds_the_search() {
    let wind = Wind::constant_from(8.0, 240.0).unwrap();
    let request = heading_request(30.0, wind);
    let uncertainty = Uncertainty::new(Sigmas { release_timing_s: 1.0, ..Sigmas::default() }).unwrap();
    // Into the wind is excluded: the best allowed heading is the end nearer to it.
    let range = HeadingRange::new(300.0, 30.0).unwrap();
    let best = optimal_heading(&request, &uncertainty, Some(range), &Work::unlimited()).unwrap();
    assert!(range.contains(best.heading_deg));
    assert!(bearing_difference(best.heading_deg, 300.0) < 0.05, "heading {}", best.heading_deg);
    // The refinement's bracket is clipped at the arc's end, so the count is an upper bound here.
    assert!(best.headings_evaluated <= heading_evaluations(Some(range)));
    assert!(best.into_wind.unwrap().cep90_m < best.dispersion.cep_around_target.cep90_m);
    // A single allowed heading.
    let only =
        optimal_heading(&request, &uncertainty, Some(HeadingRange::new(90.0, 90.0).unwrap()), &Work::unlimited())
            .unwrap();
    assert_eq!(only.heading_deg, 90.0);
    // A track approach cannot be optimized.
    let mut track = request;
    track.aircraft.approach = Approach::Track { ground_speed_mps: 20.0, track_deg: None };
    assert!(matches!(
        optimal_heading(&track, &uncertainty, None, &Work::unlimited()),
        Err(DispersionError::Invalid(_))
    ));
}

#[test]
fn with_an_ensemble_the_heading_search_weighs_the_cep90_it_reports() {
    let members = vec![
        Wind::constant_from(4.0, 240.0).unwrap(),
        Wind::constant_from(9.0, 260.0).unwrap(),
        Wind::constant_from(6.0, 200.0).unwrap(),
    ];
    let request = heading_request(30.0, Wind::ensemble(members, None).unwrap());
    let uncertainty = Uncertainty::new(Sigmas { release_timing_s: 0.5, ..Sigmas::default() }).unwrap();
    let best = optimal_heading(&request, &uncertainty, None, &Work::unlimited()).unwrap();
    // The objective at the heading into the wind, against the dispersion answered for it.
    let into_wind = best.into_wind.unwrap();
    let mut heading = request.clone();
    heading.aircraft.approach = Approach::Heading { airspeed_mps: 30.0, heading_deg: Some(into_wind.heading_deg) };
    let release = planned(&heading);
    let reported = linearized(&release.scenario, &uncertainty, Some(request.target), &Work::unlimited()).unwrap();
    assert!(
        relative(into_wind.cep90_m, reported.cep_around_target.cep90_m) < 1e-9,
        "{} searched, {} reported",
        into_wind.cep90_m,
        reported.cep_around_target.cep90_m
    );
}

fn planned(request: &PlanRequest) -> ReleasePlan {
    plan(request, &Work::unlimited()).unwrap()
}

#[test]
fn the_exact_window_of_a_level_release_is_the_radius_either_side() {
    let mut request = heading_request(25.0, Wind::constant_from(5.0, 300.0).unwrap());
    request.aircraft.approach = Approach::Heading { airspeed_mps: 25.0, heading_deg: Some(100.0) };
    let release = planned(&request);
    let radius = LandingRadius::new(40.0).unwrap();
    let window = release_window(&release, request.target, radius, &Work::unlimited()).unwrap().unwrap();
    assert!((window.start_m + 40.0).abs() < 1e-6 && (window.end_m - 40.0).abs() < 1e-6, "{window:?}");
    let speed = release.ground_speed_mps;
    assert!((window.duration_s().unwrap() - 80.0 / speed).abs() < 1e-6);
    assert!((window.start_s.unwrap() + 40.0 / speed).abs() < 1e-6);
    // A target 30 m across the track: the window shrinks to sqrt(40^2 - 30^2) = sqrt(700) either side.
    let across = Vector2::new(-release.velocity.y, release.velocity.x).normalize() * 30.0;
    let off = release_window(&release, request.target + across, radius, &Work::unlimited()).unwrap().unwrap();
    assert!((off.length_m() - 2.0 * 700f64.sqrt()).abs() < 1e-6, "{off:?}");
    // Too far across: no window.
    assert_eq!(release_window(&release, request.target + across * 2.0, radius, &Work::unlimited()).unwrap(), None);
}

#[test]
fn the_exact_window_of_a_descending_release_is_verified_by_simulation() {
    let mut request = heading_request(30.0, Wind::constant_from(6.0, 200.0).unwrap());
    request.aircraft.vertical_speed_mps = -3.0;
    let release = planned(&request);
    let radius = LandingRadius::new(25.0).unwrap();
    let window = release_window(&release, request.target, radius, &Work::unlimited()).unwrap().unwrap();
    let along = model::wind::unit_toward(release.track_deg);
    let climb = release.velocity.z / release.ground_speed_mps;
    for s in [window.start_m, window.end_m] {
        let position = release.release_point + Vector3::new(along.x * s, along.y * s, climb * s);
        let scenario = Scenario::new(
            reference_cargo(),
            position,
            ReleaseVelocity::Vector(release.velocity),
            request.environment.clone(),
        )
        .unwrap();
        let miss = (simulate(&scenario, Model::Numerical).unwrap().at.position.xy() - request.target).norm();
        assert!((miss - 25.0).abs() < 1e-6, "miss {miss} at {s}");
    }
    // Releasing lower shortens the fall: the window is no longer symmetric.
    assert!((window.start_m + window.end_m).abs() > 1e-3, "{window:?}");
}

#[test]
fn the_probable_window_narrows_by_the_timing_spread() {
    // Timing alone spreads the impact along the track by v sigma_t; with the radius far above
    // that, a release at offset s lands within the radius with probability Phi((R - |s|) / (v sigma_t)).
    let mut request = heading_request(25.0, Wind::Calm);
    request.aircraft.approach = Approach::Heading { airspeed_mps: 25.0, heading_deg: Some(45.0) };
    let release = planned(&request);
    let sigma_t = 0.2;
    let uncertainty = Uncertainty::new(Sigmas { release_timing_s: sigma_t, ..Sigmas::default() }).unwrap();
    let radius = LandingRadius::new(50.0).unwrap();
    let p = Probability::new(0.9).unwrap();
    let probable =
        probable_release_window(&release, request.target, radius, &uncertainty, p, &Work::unlimited()).unwrap();
    let spread = 25.0 * sigma_t;
    let half = 50.0 - spread * 1.281_551_565_544_6;
    let window = probable.window.unwrap();
    assert!((window.end_m - half).abs() < 1e-5 && (window.start_m + half).abs() < 1e-5, "{window:?} vs {half}");
    assert!((window.duration_s().unwrap() - 2.0 * half / 25.0).abs() < 1e-6);
    assert!(probable.best_offset_m.abs() < 1e-6);
    assert!(probable.best_probability > 0.999_999);
    // Wider spread than the radius allows at 90 %: no window, and the best probability says so.
    let loose = Uncertainty::new(Sigmas { release_timing_s: 3.0, ..Sigmas::default() }).unwrap();
    let none = probable_release_window(&release, request.target, radius, &loose, p, &Work::unlimited()).unwrap();
    assert_eq!(none.window, None);
    let best = super::uncertainty::normal2d::normal_interval(-50.0 / 75.0, 50.0 / 75.0);
    assert!((none.best_probability - best).abs() < 1e-9, "{} vs {best}", none.best_probability);
}

#[test]
fn a_hovering_release_has_a_window_in_metres_only() {
    let mut request = heading_request(0.0, Wind::Calm);
    request.aircraft.approach = Approach::Track { ground_speed_mps: 0.0, track_deg: Some(90.0) };
    let release = planned(&request);
    let window = release_window(&release, request.target, LandingRadius::new(10.0).unwrap(), &Work::unlimited())
        .unwrap()
        .unwrap();
    assert!((window.length_m() - 20.0).abs() < 1e-6);
    assert_eq!((window.start_s, window.duration_s()), (None, None));
}

#[test]
fn perturbing_with_no_error_keeps_the_impact() {
    let scenario = reference();
    let perturbed = uncertainty::inputs::perturb(&scenario, &Errors::zero()).unwrap();
    assert_eq!(simulate(&perturbed, Model::Numerical).unwrap(), simulate(&scenario, Model::Numerical).unwrap());
}

fn with_wind(wind: Wind) -> Scenario {
    Scenario::new(
        reference_cargo(),
        Vector3::new(0.0, 0.0, 200.0),
        ReleaseVelocity::Vector(Vector3::new(50.0, 0.0, 0.0)),
        isa_environment(wind),
    )
    .unwrap()
}

#[test]
fn an_ensemble_of_identical_members_is_the_single_wind() {
    let member =
        Wind::layers(vec![Layer::new(0.0, 3.0, 250.0).unwrap(), Layer::new(200.0, 7.0, 260.0).unwrap()]).unwrap();
    let single = with_wind(member.clone());
    let ensemble =
        with_wind(Wind::ensemble(vec![member.clone(), member.clone(), member], Some(vec![1.0, 2.0, 3.0])).unwrap());
    let (a, b) = (simulate(&single, Model::Numerical).unwrap(), simulate(&ensemble, Model::Numerical).unwrap());
    assert!((a.at.position - b.at.position).norm() < 1e-9);
    let (la, lb) = (
        linearized(&single, &small(), None, &Work::unlimited()).unwrap(),
        linearized(&ensemble, &small(), None, &Work::unlimited()).unwrap(),
    );
    assert!(frobenius(&(la.covariance - lb.covariance)) < 1e-6 * frobenius(&la.covariance));
    let spread = lb.budget.iter().find(|c| c.input == Input::EnsembleSpread).unwrap();
    assert!(spread.variance_m2 < 1e-12);
}

#[test]
fn an_ensembles_spread_adds_to_the_covariance_and_monte_carlo_draws_its_members() {
    let members = vec![
        Wind::constant_from(2.0, 270.0).unwrap(),
        Wind::constant_from(8.0, 250.0).unwrap(),
        Wind::constant_from(5.0, 300.0).unwrap(),
    ];
    let weights = [0.5, 0.3, 0.2];
    let scenario = with_wind(Wind::ensemble(members.clone(), Some(weights.to_vec())).unwrap());
    let impacts: Vec<Vector2<f64>> =
        members.iter().map(|m| simulate(&with_wind(m.clone()), Model::Numerical).unwrap().at.position.xy()).collect();
    let expected: Vector2<f64> = impacts.iter().zip(weights).map(|(at, w)| at * w).sum();
    let between = impacts.iter().zip(weights).fold(Matrix2::zeros(), |sum, (at, w)| {
        let d = at - expected;
        sum + d * d.transpose() * w
    });
    let uncertainty = Uncertainty::new(Sigmas { wind_mps: 0.3, ..Sigmas::default() }).unwrap();
    let linear = linearized(&scenario, &uncertainty, None, &Work::unlimited()).unwrap();
    assert!((linear.mean - expected).norm() < 1e-9, "the mixture's mean is the members' weighted mean");
    assert!(linear.covariance.trace() > between.trace());
    let spread = linear.budget.iter().find(|c| c.input == Input::EnsembleSpread).unwrap();
    assert!(relative(spread.variance_m2, between.trace()) < 1e-9);
    let options = MonteCarloOptions::new(3000, 5, 0).unwrap();
    let sampled = monte_carlo(&scenario, &uncertainty, &options, None, &Work::unlimited()).unwrap();
    let sigma = linear.covariance.trace().sqrt();
    assert!((sampled.mean - expected).norm() < 0.1 * sigma, "{} vs {expected}", sampled.mean);
    assert!(relative(sampled.covariance.trace(), linear.covariance.trace()) < 0.1);
}
