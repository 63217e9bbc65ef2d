//! Parachute stages against closed forms and invariants: a canopy open from release falls as the
//! seed's closed form, a canopy's rate of descent scales with the density, a filling of zero and
//! of a microsecond agree, events land where they are due, and the ordering rule holds.

use nalgebra::Vector3;

use super::model::parachute::{Filling, Stage, StageSpec, Trigger, drag_area_for_rate_of_descent_m2};
use super::*;

const G: f64 = STANDARD_GRAVITY;

fn relative(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

fn stage(name: &str, drag_area_m2: f64, trigger: Trigger) -> StageSpec {
    StageSpec {
        name: name.into(),
        drag_area_m2,
        trigger,
        line_stretch_s: None,
        filling: None,
        exponent: None,
        opening_force_coefficient: None,
    }
}

fn cargo(mass_kg: f64, specs: Vec<StageSpec>) -> Cargo {
    let stages = specs.into_iter().map(|spec| Stage::new(spec).unwrap()).collect();
    Cargo::new(mass_kg, 1.05, 0.09).unwrap().with_stages(stages).unwrap()
}

fn drop(cargo: Cargo, up_m: f64, velocity: Vector3<f64>, atmosphere: Atmosphere, wind: Wind) -> Scenario {
    let environment = Environment::new(None, atmosphere, wind).unwrap();
    Scenario::new(cargo, Vector3::new(0.0, 0.0, up_m), ReleaseVelocity::Vector(velocity), environment).unwrap()
}

fn calm(cargo: Cargo, up_m: f64, velocity: Vector3<f64>) -> Scenario {
    drop(cargo, up_m, velocity, Atmosphere::constant(1.225).unwrap(), Wind::Calm)
}

#[test]
fn a_canopy_open_from_release_falls_as_the_seed_closed_form() {
    // 100 kg under 30 m^2 from 300 m at rest: t = tau arccosh(exp(h k / m)), k = rho D / 2.
    let s = calm(cargo(100.0, vec![stage("main", 30.0, Trigger::AfterRelease(0.0))]), 300.0, Vector3::zeros());
    let impact = simulate(&s, Model::Numerical).unwrap();
    let k = 0.5 * 1.225 * 30.0;
    let terminal = (100.0 * G / k).sqrt();
    let tau = terminal / G;
    let time = tau * (300.0 * k / 100.0).exp().acosh();
    let speed = terminal * (1.0 - (-2.0 * G * 300.0 / (terminal * terminal)).exp()).sqrt();
    assert!(relative(impact.time_of_fall_s(), time) < 1e-9, "{} vs {time}", impact.time_of_fall_s());
    assert!(relative(impact.speed_mps(), speed) < 1e-9, "{} vs {speed}", impact.speed_mps());
    // The closed form of the analytic model is exact here too.
    let analytic = simulate(&s, Model::Analytic).unwrap();
    assert!(relative(analytic.time_of_fall_s(), time) < 1e-12);
    let opening = impact.stages[0].opening.as_ref().unwrap();
    assert_eq!(opening.deploy.t, 0.0);
    assert_eq!(impact.stages[0].full_open().unwrap().t, 0.0);
}

#[test]
fn a_canopy_quoted_at_sea_level_descends_faster_in_thin_air() {
    // 4.36 m/s at 1.225 kg/m^3; at 2,500 m of the ISA (0.9569 kg/m^3) v sqrt(rho0 / rho) = 4.93 m/s.
    let area = drag_area_for_rate_of_descent_m2(2.0, 4.36);
    let s = drop(
        cargo(2.0, vec![stage("canopy", area, Trigger::AfterRelease(0.0))]),
        3500.0,
        Vector3::zeros(),
        Atmosphere::isa(0.0, 0.0).unwrap(),
        Wind::Calm,
    );
    let path = trajectory(&s, Model::Numerical, Sampling::Interval(1.0), 10_000, &Work::unlimited()).unwrap();
    let at_2500 = path.samples.windows(2).find(|pair| pair[1].position.z <= 2500.0).unwrap()[1];
    let rate = -at_2500.velocity.z;
    assert!((rate - 4.93).abs() / 4.93 < 0.005, "{rate} m/s at {} m", at_2500.position.z);
    // The local terminal speed at the sample's height; the canopy lags it slightly as the air
    // thickens on the way down (6e-5 here), so the descent is steady to 1e-4, not exactly.
    let expected = 4.36 * (1.225 / Atmosphere::isa(0.0, 0.0).unwrap().density(at_2500.position.z)).sqrt();
    assert!(relative(rate, expected) < 1e-4, "{rate} vs {expected}");
}

#[test]
fn a_filling_of_zero_and_of_a_microsecond_agree() {
    let with = |filling: f64| {
        let spec = StageSpec {
            filling: Some(Filling::Time(filling)),
            line_stretch_s: Some(0.3),
            ..stage("main", 40.0, Trigger::AfterRelease(1.0))
        };
        let s = drop(
            cargo(100.0, vec![spec]),
            150.0,
            Vector3::new(60.0, 0.0, 0.0),
            Atmosphere::isa(0.0, 0.0).unwrap(),
            Wind::constant_from(5.0, 250.0).unwrap(),
        );
        simulate(&s, Model::Numerical).unwrap()
    };
    let (instant, micro) = (with(0.0), with(1e-6));
    assert!((instant.time_of_fall_s() - micro.time_of_fall_s()).abs() < 1e-6);
    assert!((instant.at.position - micro.at.position).norm() < 1e-4);
    let peak =
        |impact: &Impact| impact.stages[0].opening.as_ref().unwrap().inflation.as_ref().unwrap().peak_drag_force_n;
    assert!(relative(peak(&micro), peak(&instant)) < 1e-4, "{} vs {}", peak(&micro), peak(&instant));
}

#[test]
fn events_land_where_they_are_due_and_a_static_line_drop_slows_to_its_canopy_rate() {
    // The humanitarian bundle: 100 kg, static line 1 s after release at 60 m/s from 150 m, a 7 m/s
    // cargo canopy, 0.5 s line stretch, 1.5 s filling.
    let area = drag_area_for_rate_of_descent_m2(100.0, 7.0);
    let spec = StageSpec {
        line_stretch_s: Some(0.5),
        filling: Some(Filling::Time(1.5)),
        exponent: Some(2.0),
        ..stage("cargo canopy", area, Trigger::AfterRelease(1.0))
    };
    let s = calm(cargo(100.0, vec![spec]), 150.0, Vector3::new(60.0, 0.0, 0.0));
    let impact = simulate(&s, Model::Numerical).unwrap();
    let opening = impact.stages[0].opening.as_ref().unwrap();
    let inflation = opening.inflation.as_ref().unwrap();
    assert_eq!(opening.deploy.t, 1.0);
    assert_eq!(inflation.start.t, 1.5);
    assert_eq!(inflation.full_open.unwrap().t, 3.0);
    // Near the ground the bundle descends at the canopy's rate.
    assert!((impact.at.velocity.z + 7.0).abs() < 0.1, "{}", impact.at.velocity.z);
    // The opening load: at least the drag at full open, far above the weight.
    let full = inflation.full_open.unwrap();
    let at_full = 0.5 * 1.225 * area * full.velocity.norm_squared();
    assert!(inflation.peak_drag_force_n >= at_full * (1.0 - 1e-12));
    assert!(inflation.peak_drag_force_n > 5.0 * 100.0 * G);
    // A monotone growth of the drag area never exceeds q D at the start of inflation.
    assert!(inflation.peak_drag_force_n <= inflation.dynamic_pressure_pa * area);
}

#[test]
fn a_height_trigger_fires_at_its_height_and_the_ordering_rule_holds() {
    // A drogue at release (filling 2 s), then a main at 400 m whose timer, 0.5 s, comes before
    // the drogue is open: the timer waits for the drogue.
    let drogue = StageSpec { filling: Some(Filling::Time(2.0)), ..stage("drogue", 2.0, Trigger::AfterRelease(0.0)) };
    let main = StageSpec { filling: Some(Filling::Time(1.0)), ..stage("main", 60.0, Trigger::AtHeight(400.0)) };
    let timed =
        StageSpec { filling: Some(Filling::Time(1.0)), ..stage("timed main", 60.0, Trigger::AfterRelease(0.5)) };
    let by_height =
        simulate(&calm(cargo(150.0, vec![drogue.clone(), main]), 1200.0, Vector3::zeros()), Model::Numerical).unwrap();
    let deploy = &by_height.stages[1].opening.as_ref().unwrap().deploy;
    assert!((deploy.position.z - 400.0).abs() < 1e-9, "deployed at {} m", deploy.position.z);
    let by_timer =
        simulate(&calm(cargo(150.0, vec![drogue, timed]), 1200.0, Vector3::zeros()), Model::Numerical).unwrap();
    let drogue_open = by_timer.stages[0].full_open().unwrap().t;
    assert_eq!(drogue_open, 2.0);
    assert_eq!(by_timer.stages[1].opening.as_ref().unwrap().deploy.t, drogue_open);
}

#[test]
fn a_trigger_after_the_impact_never_fires_and_a_failed_stage_is_left_out() {
    let late = stage("late", 30.0, Trigger::AfterRelease(100.0));
    let s = calm(cargo(10.0, vec![late]), 100.0, Vector3::new(20.0, 0.0, 0.0));
    let impact = simulate(&s, Model::Numerical).unwrap();
    assert!(impact.stages[0].opening.is_none());
    let free =
        simulate(&calm(Cargo::new(10.0, 1.05, 0.09).unwrap(), 100.0, Vector3::new(20.0, 0.0, 0.0)), Model::Numerical)
            .unwrap();
    assert!((impact.at.position - free.at.position).norm() < 1e-9, "it fell as without a parachute");
    // Left out, the first stage of two makes the second follow the release.
    let two = cargo(
        80.0,
        vec![stage("first", 5.0, Trigger::AfterRelease(1.0)), stage("second", 40.0, Trigger::AfterRelease(2.0))],
    );
    let failed = two.without_stage(0);
    let only_second = simulate(&calm(failed, 500.0, Vector3::zeros()), Model::Numerical).unwrap();
    assert_eq!(only_second.stages.len(), 1);
    assert_eq!(only_second.stages[0].opening.as_ref().unwrap().deploy.t, 2.0);
}

#[test]
fn samples_include_every_event_and_the_analytic_model_follows_the_stages() {
    let spec = StageSpec {
        line_stretch_s: Some(0.4),
        filling: Some(Filling::Time(1.2)),
        ..stage("main", 25.0, Trigger::AfterRelease(0.7))
    };
    let s = calm(cargo(50.0, vec![spec]), 400.0, Vector3::new(30.0, 0.0, 0.0));
    let path = trajectory(&s, Model::Numerical, Sampling::Points(5), 10_000, &Work::unlimited()).unwrap();
    let times: Vec<f64> = path.samples.iter().map(|sample| sample.t).collect();
    for event in [0.7, 1.1, 2.3] {
        assert!(times.contains(&event), "{event} missing from {times:?}");
    }
    assert!(times.windows(2).all(|pair| pair[0] < pair[1]));
    // The samples agree with the impact's own account of the events.
    let at = |t: f64| path.samples.iter().find(|sample| sample.t == t).unwrap().position;
    let full = path.impact.stages[0].full_open().unwrap();
    assert!((at(2.3) - full.position).norm() < 1e-9);
    // The closed form opens the canopy at once at the end of its line stretch; with a slow release
    // through calm air it is close to the full model.
    let analytic = simulate(&s, Model::Analytic).unwrap();
    assert_eq!(analytic.stages[0].opening.as_ref().unwrap().deploy.t, 0.7);
    assert_eq!(analytic.stages[0].full_open().unwrap().t, 1.1);
    assert!(relative(analytic.time_of_fall_s(), path.impact.time_of_fall_s()) < 0.02);
    assert!(matches!(simulate(&s, Model::Vacuum), Err(SolveError::Unsupported(_))));
}

#[test]
fn a_perturbed_release_below_a_height_trigger_deploys_at_release() {
    let main = stage("main", 30.0, Trigger::AtHeight(300.0));
    let s = calm(cargo(100.0, vec![main]), 250.0, Vector3::zeros());
    let impact = simulate(&s, Model::Numerical).unwrap();
    assert_eq!(impact.stages[0].opening.as_ref().unwrap().deploy.t, 0.0);
}

#[test]
fn a_deployment_delay_moves_a_height_trigger_later_or_earlier_along_the_path() {
    let main = stage("main", 40.0, Trigger::AtHeight(600.0));
    let s = calm(cargo(120.0, vec![main]), 1500.0, Vector3::new(30.0, 0.0, 0.0));
    let on_time = simulate(&s, Model::Numerical).unwrap();
    let crossing = on_time.stages[0].opening.as_ref().unwrap().deploy.t;
    for delay in [0.8, -0.8] {
        let errors = uncertainty::inputs::Errors::only(Input::DeploymentDelay(0), delay);
        let late = uncertainty::inputs::perturb(&s, &errors).unwrap();
        let impact = simulate(&late, Model::Numerical).unwrap();
        let deploy = &impact.stages[0].opening.as_ref().unwrap().deploy;
        assert!((deploy.t - (crossing + delay)).abs() < 1e-9, "{delay}: {} vs {}", deploy.t, crossing + delay);
        // Before the deployment the cargo falls free: its state then is the free fall's (for an
        // early deployment, read back on the dense output of the phase it ended).
        let free = calm(Cargo::new(120.0, 1.05, 0.09).unwrap(), 1500.0, Vector3::new(30.0, 0.0, 0.0));
        let path =
            trajectory(&free, Model::Numerical, Sampling::Interval(deploy.t), 10_000, &Work::unlimited()).unwrap();
        assert!((path.samples[1].position - deploy.position).norm() < 1e-6, "{delay}");
        assert!((path.samples[1].velocity - deploy.velocity).norm() < 1e-6, "{delay}");
        if delay > 0.0 {
            assert!(deploy.position.z < 600.0);
        } else {
            assert!(deploy.position.z > 600.0);
        }
        // A later deployment lands later and further along the throw.
        let (t, east) = (impact.time_of_fall_s(), impact.at.position.x);
        let (t0, east0) = (on_time.time_of_fall_s(), on_time.at.position.x);
        assert_eq!(t < t0, delay > 0.0, "{delay}: {t} vs {t0}");
        assert_eq!(east > east0, delay > 0.0, "{delay}: {east} vs {east0}");
    }
}
