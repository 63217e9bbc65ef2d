//! A stick's landing dispersion: each bundle's, and the probability that each and all of them
//! land inside a drop zone.
//!
//! Bundle `k` exits `k` intervals after the first (the green light), from where the aircraft is
//! then (the release moved along its velocity: a release timing error of `k` intervals), with its
//! own cargo. In a pass the bundles share the errors of the wind, its direction, the release
//! timing, position and velocity and a forecast ensemble's member; each bundle draws its own mass,
//! drag and parachute errors, and each exit after the first its own jitter (added to the shared
//! timing error). So the bundles' impacts are correlated, and the probability that all land
//! inside is not the product of theirs.

use nalgebra::Vector2;

use super::dispersion::{
    Dispersion, DispersionError, MonteCarloOptions, linearized_parts, monte_carlo_parts, sample_passes, sampled,
};
use super::inputs::{Errors, Input, Uncertainty, perturb};
use super::inside::{LINEARIZED_DRAWS, LinearBundle, LinearStick, StickInside, spend_tests};
use crate::ballistics::model::limits::{ParamError, Part};
use crate::ballistics::model::scenario::Scenario;
use crate::ballistics::model::stick::Stick;
use crate::ballistics::model::zone::DropZone;
use crate::ballistics::solve::work::Work;

/// One bundle of a stick and where it lands.
#[derive(Debug, Clone, PartialEq)]
pub struct Bundle {
    /// Its exit after the green light, s.
    pub exit_s: f64,
    /// Its release: its cargo, where and how fast it leaves the aircraft.
    pub scenario: Scenario,
    /// Its landing dispersion (its nominal impact in it).
    pub dispersion: Dispersion,
}

/// A stick's dispersion.
#[derive(Debug, Clone, PartialEq)]
pub struct StickDispersion {
    /// The bundles in exit order.
    pub bundles: Vec<Bundle>,
    /// With a drop zone: the probability that each and every bundle lands inside it.
    pub inside: Option<StickInside>,
    /// Linearized: the joint distribution of the bundles' impacts.
    pub linear: Option<LinearStick>,
}

/// The release of each bundle of `stick` from `scenario` (whose cargo the stick replaces): the
/// release moved along the velocity by each exit's time.
pub fn releases(scenario: &Scenario, stick: &Stick) -> Result<Vec<Scenario>, DispersionError> {
    stick
        .bundles()
        .iter()
        .enumerate()
        .map(|(k, cargo)| {
            let moved = Errors::only(Input::ReleaseTiming, stick.exit_s(k));
            perturb(&scenario.with_cargo(cargo.clone()), &moved).map_err(|errors| {
                let named = |e: ParamError| {
                    let message = format!("bundle {k}, released {} s after the first: {}", stick.exit_s(k), e.message);
                    ParamError { message, ..e }.within(Part::Bundle(k))
                };
                DispersionError::Invalid(errors.into_iter().map(named).collect())
            })
        })
        .collect()
}

/// The dispersion of `stick` released from `scenario` under `uncertainty`: by Monte Carlo with
/// `options`, else linearized; each bundle's around `target` (`None`: its own nominal impact),
/// and with a `zone` the probability that each and all land inside.
pub fn stick_dispersion(
    scenario: &Scenario,
    uncertainty: &Uncertainty,
    stick: &Stick,
    options: Option<&MonteCarloOptions>,
    target: Option<Vector2<f64>>,
    zone: Option<&DropZone>,
    work: &Work,
) -> Result<StickDispersion, DispersionError> {
    let releases = releases(scenario, stick)?;
    // A later exit's timing error: the pass's and its own jitter together.
    let uncertainties: Vec<Uncertainty> = (0..releases.len())
        .map(|k| if k == 0 { *uncertainty } else { uncertainty.with_exit_jitter(stick.exit_jitter_s()) })
        .collect();
    let (dispersions, inside, linear) = match options {
        Some(options) => {
            let mut nominals = Vec::with_capacity(releases.len());
            for (release, uncertainty) in releases.iter().zip(&uncertainties) {
                nominals.push(monte_carlo_parts(release, uncertainty, target, work)?);
            }
            let centers: Vec<Vector2<f64>> = nominals.iter().map(|(nominal, _)| nominal.at.position.xy()).collect();
            let deviations = sample_passes(&releases, &centers, uncertainty, stick.exit_jitter_s(), options, work)?;
            let inside = zone.map(|zone| StickInside::of_passes(zone, &centers, &deviations));
            if let Some(zone) = zone {
                let tests = (options.samples() * releases.len()) as u64;
                spend_tests(work, zone, tests, 0)?;
            }
            let dispersions = releases
                .iter()
                .zip(nominals)
                .zip(&deviations)
                .map(|((release, (nominal, target)), deviations)| {
                    sampled(release, options, nominal, target, deviations)
                })
                .collect::<Result<Vec<_>, _>>()?;
            (dispersions, inside, None)
        }
        None => {
            let mut dispersions = Vec::with_capacity(releases.len());
            let mut linear = LinearStick { weights: Vec::new(), members: Vec::new() };
            for (k, (release, bundle_uncertainty)) in releases.iter().zip(&uncertainties).enumerate() {
                let (dispersion, linearization) = linearized_parts(release, bundle_uncertainty, target, work)?;
                let centers = if linearization.members.is_empty() {
                    vec![dispersion.nominal.at.position.xy()]
                } else {
                    linearization.members.clone()
                };
                for (m, ((weight, sensitivities), center)) in linearization.terms.iter().zip(centers).enumerate() {
                    if k == 0 {
                        linear.weights.push(*weight);
                        linear.members.push(Vec::new());
                    }
                    let jitter_s = if k == 0 { 0.0 } else { stick.exit_jitter_s() };
                    linear.members[m].push(linear_bundle(center, sensitivities, uncertainty, jitter_s));
                }
                dispersions.push(dispersion);
            }
            let inside = zone.map(|zone| StickInside::of_linear(zone, &linear));
            if let Some(zone) = zone {
                let tests = (LINEARIZED_DRAWS * releases.len()) as u64;
                spend_tests(work, zone, tests, tests)?;
            }
            (dispersions, inside, Some(linear))
        }
    };
    let bundles = releases
        .into_iter()
        .zip(dispersions)
        .enumerate()
        .map(|(k, (scenario, dispersion))| Bundle { exit_s: stick.exit_s(k), scenario, dispersion })
        .collect();
    Ok(StickDispersion { bundles, inside, linear })
}

/// A bundle's linearized impact around `center` from its `sensitivities` (per unit of each
/// uncertain input's error): the shared inputs' terms at the pass's standard deviations, its own
/// at its own, and its exit's jitter `jitter_s` through the timing's sensitivity.
fn linear_bundle(
    center: Vector2<f64>,
    sensitivities: &[(Input, Vector2<f64>)],
    uncertainty: &Uncertainty,
    jitter_s: f64,
) -> LinearBundle {
    let mut bundle = LinearBundle { center, shared: Vec::new(), own: Vec::new() };
    for &(input, sensitivity) in sensitivities {
        if input.is_shared() {
            bundle.shared.push((input, sensitivity * uncertainty.sigma(input)));
        } else {
            bundle.own.push(sensitivity * uncertainty.sigma(input));
        }
        if input == Input::ReleaseTiming && jitter_s > 0.0 {
            bundle.own.push(sensitivity * jitter_s);
        }
    }
    bundle
}

#[cfg(test)]
mod tests {
    use nalgebra::Vector3;

    use super::*;
    use crate::ballistics::testing::*;
    use crate::ballistics::*;

    fn cargo() -> Cargo {
        Cargo::new(10.0, 1.05, 0.09).unwrap()
    }

    /// 10 kg from 200 m at 50 m/s east, in a constant wind over constant air.
    fn level() -> Scenario {
        let wind = Wind::constant_vector(-3.0, 5.0).unwrap();
        scenario(cargo(), 200.0, Vector3::new(50.0, 0.0, 0.0), environment(1.225, wind))
    }

    #[test]
    fn a_stick_of_one_is_the_single_cargo_bit_for_bit() {
        let (s, u, work) = (level(), small(), Work::unlimited());
        let options = MonteCarloOptions::new(300, 4, 10).unwrap();
        let single = Stick::single(cargo());
        let sampled = stick_dispersion(&s, &u, &single, Some(&options), None, None, &work).unwrap();
        assert_eq!(sampled.bundles[0].dispersion, monte_carlo(&s, &u, &options, None, &work).unwrap());
        let linear = stick_dispersion(&s, &u, &single, None, None, None, &work).unwrap();
        assert_eq!(linear.bundles[0].dispersion, linearized(&s, &u, None, &work).unwrap());
        assert_eq!((sampled.inside, linear.inside, sampled.linear), (None, None, None));
    }

    #[test]
    fn identical_bundles_without_error_land_a_ground_speed_times_the_interval_apart() {
        let stick = Stick::new(vec![cargo(); 4], 1.2, 0.0).unwrap();
        let result =
            stick_dispersion(&level(), &Uncertainty::exact(), &stick, None, None, None, &Work::unlimited()).unwrap();
        let impacts: Vec<Vector2<f64>> = result.bundles.iter().map(|b| b.dispersion.nominal.at.position.xy()).collect();
        for (k, pair) in impacts.windows(2).enumerate() {
            let step = pair[1] - pair[0];
            assert!((step - Vector2::new(60.0, 0.0)).norm() < 1e-3, "bundle {k}: {step}");
            assert_eq!(result.bundles[k + 1].exit_s, 1.2 * (k + 1) as f64);
        }
        for (k, bundle) in result.bundles.iter().enumerate() {
            assert!((bundle.scenario.position() - Vector3::new(60.0 * k as f64, 0.0, 200.0)).norm() < 1e-12);
        }
    }

    #[test]
    fn with_only_a_shared_shift_all_land_inside_exactly_when_the_pattern_fits() {
        // The release position's error moves every impact of a pass by the same vector.
        let shift = Uncertainty::new(Sigmas { release_horizontal_m: 30.0, ..Sigmas::default() }).unwrap();
        let stick = Stick::new(vec![cargo(); 3], 1.0, 0.0).unwrap();
        let work = Work::unlimited();
        let nominal = stick_dispersion(&level(), &Uncertainty::exact(), &stick, None, None, None, &work).unwrap();
        let first = nominal.bundles[0].dispersion.nominal.at.position.xy();
        let zone = rectangle(first.x - 40.0, first.y - 30.0, first.x + 140.0, first.y + 30.0);
        let samples = 4000;
        let options = MonteCarloOptions::new(samples, 9, samples).unwrap();
        let result = stick_dispersion(&level(), &shift, &stick, Some(&options), None, Some(&zone), &work).unwrap();
        let inside = result.inside.unwrap();
        // The pattern is 100 m long: the first impact must lie in the zone shortened by it.
        let fits = result.bundles[0]
            .dispersion
            .points
            .iter()
            .filter(|p| {
                (first.x - 40.0..=first.x + 40.0).contains(&p.x) && (first.y - 30.0..=first.y + 30.0).contains(&p.y)
            })
            .count();
        assert_eq!(inside.all.fraction, fits as f64 / samples as f64);
        // Not the product of the bundles' probabilities: they move together.
        let product: f64 = inside.each.iter().map(|share| share.fraction).product();
        assert!(inside.all.fraction > product + 0.1, "{inside:?}");
    }

    #[test]
    fn sampled_and_linearized_probabilities_agree_and_own_errors_spread_the_bundles() {
        let work = Work::unlimited();
        let stick = Stick::new(vec![cargo(); 3], 0.8, 0.3).unwrap();
        let first = stick_dispersion(&level(), &Uncertainty::exact(), &stick, None, None, None, &work).unwrap();
        let at = first.bundles[0].dispersion.nominal.at.position.xy();
        let zone = rectangle(at.x - 25.0, at.y - 12.0, at.x + 105.0, at.y + 12.0);
        let options = MonteCarloOptions::new(3000, 2, 0).unwrap();
        let sampled = stick_dispersion(&level(), &small(), &stick, Some(&options), None, Some(&zone), &work).unwrap();
        let linear = stick_dispersion(&level(), &small(), &stick, None, None, Some(&zone), &work).unwrap();
        let (a, b) = (sampled.inside.unwrap(), linear.inside.unwrap());
        assert_eq!(b.draws, LINEARIZED_DRAWS);
        for (x, y) in a.each.iter().chain([&a.all]).zip(b.each.iter().chain([&b.all])) {
            let bound = 3.0 * x.standard_error.hypot(y.standard_error) + 0.01;
            assert!((x.fraction - y.fraction).abs() < bound, "{x:?} against {y:?}");
        }
        assert!(a.all.fraction > 0.05 && a.all.fraction < 0.95, "a zone that splits the passes: {a:?}");
        for inside in [&a, &b] {
            assert!(inside.each.iter().all(|share| inside.all.fraction <= share.fraction));
        }
        // The later bundles' exit jitter widens their spread along the track.
        let sigma_east = |k: usize| linear.bundles[k].dispersion.sigma_m().x;
        assert!(sigma_east(1) > sigma_east(0) * 1.2, "{} against {}", sigma_east(1), sigma_east(0));
    }
}
