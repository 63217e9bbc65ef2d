//! Landing dispersion: where the cargo lands when the inputs are uncertain.
//!
//! Two methods describe the distribution of the impact point under an [`Uncertainty`], both with
//! the full numerical model:
//!
//! - [`monte_carlo`] simulates up to [`MAX_SAMPLES`] random draws of the input errors, in
//!   parallel on the current rayon thread pool. Sample `i` draws its errors from a ChaCha8
//!   generator keyed by the seed and set to stream `i` (counter-based), and the samples are
//!   reduced in index order, so a seed gives the same answer bit for bit on any number of
//!   threads. Statistics are the sample mean, the sample covariance (divisor `n - 1`) and the
//!   empirical quantiles of the distance to the mean and to the target.
//! - [`linearized`] differentiates the impact point with respect to each input by central
//!   differences of the numerical model ([`step`] gives the step of each input) and propagates
//!   the standard deviations to a covariance, `C = sum_i sigma_i^2 J_i J_i^T`. The mean is the
//!   nominal impact (with a forecast ensemble, the members' weighted mean impact, and their
//!   spread adds to the covariance), and the CEPs are those of the normal distribution with that
//!   covariance. The per-input terms are the error budget. It costs 2 simulations per input, per
//!   member of an ensemble, and one per member ([`linearized_solves`]).
//!
//! The `target` of a dispersion is the point the drop aims at; `None` means the nominal impact
//! point (the impact with exact inputs), which is the target when the scenario is a planned
//! release.

use std::fmt;

use chacha20::ChaCha8Rng;
use chacha20::rand_core::SeedableRng;
use nalgebra::{Matrix2, Vector2};
use rand_distr::{Distribution, StandardNormal, StandardUniform};
use rayon::prelude::*;

use super::inputs::{Errors, Input, TRUNCATION_SIGMAS, Uncertainty, perturb, pick};
use super::normal2d::{self, Ellipse, Principal};
use crate::ballistics::model::ground::OffSurface;
use crate::ballistics::model::limits::{self, Param, ParamError, Part};
use crate::ballistics::model::scenario::Scenario;
use crate::ballistics::solve::outcome::{Impact, Model, SolveError};
use crate::ballistics::solve::work::Work;

/// Most samples a Monte Carlo run may take.
pub const MAX_SAMPLES: usize = 100_000;
/// Fewest samples a Monte Carlo run may take.
pub const MIN_SAMPLES: usize = 10;
/// Most sampled impact points a Monte Carlo run keeps for plotting.
pub const MAX_KEPT_POINTS: usize = 10_000;
/// Solves of one linearization over `inputs` inputs in a wind of `members` forecast ensemble
/// members (0 without an ensemble): two per input and member, and each member's own impact.
pub fn linearization_solves(inputs: usize, members: usize) -> u64 {
    (2 * inputs * members.max(1) + members) as u64
}

/// Solves of a [`linearized`] dispersion of `scenario`: the nominal fall and a linearization over
/// every input (see [`Input::all`]).
pub fn linearized_solves(scenario: &Scenario) -> u64 {
    let inputs = Input::all(scenario.cargo().stages().len()).count();
    1 + linearization_solves(inputs, scenario.environment().wind().ensemble_size())
}

/// Why no dispersion came out.
#[derive(Debug, Clone, PartialEq)]
pub enum DispersionError {
    /// Inputs outside the model's range, or an uncertainty that does not fit the scenario.
    Invalid(Vec<ParamError>),
    /// The numerical model could not solve one of the falls.
    Solve(SolveError),
    /// Draws of a Monte Carlo run left the terrain surface before landing.
    OffTerrain {
        /// How many of the draws did.
        draws: usize,
        /// Of how many.
        samples: usize,
        /// The point farthest from the nominal impact where one left it.
        farthest: OffSurface,
        /// Its distance from the nominal impact, m.
        distance_m: f64,
    },
}

impl fmt::Display for DispersionError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Invalid(errors) => {
                let parts: Vec<String> = errors.iter().map(ToString::to_string).collect();
                f.write_str(&parts.join("; "))
            }
            Self::Solve(error) => error.fmt(f),
            Self::OffTerrain { draws, samples, farthest, distance_m } => write!(
                f,
                "{draws} of {samples} draws leave the loaded terrain before they land; the spread reaches {distance_m:.0} \
                 m from the nominal impact, to east {:.1} m, north {:.1} m ({}): load terrain that covers it, or \
                 narrow the uncertainty",
                farthest.east_m,
                farthest.north_m,
                if farthest.void { "a void of its elevation model" } else { "outside every elevation model" }
            ),
        }
    }
}

impl std::error::Error for DispersionError {}

impl From<SolveError> for DispersionError {
    fn from(error: SolveError) -> Self {
        Self::Solve(error)
    }
}

impl From<ParamError> for DispersionError {
    fn from(error: ParamError) -> Self {
        Self::Invalid(vec![error])
    }
}

/// The size and seed of a Monte Carlo run, checked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MonteCarloOptions {
    samples: usize,
    seed: u64,
    keep_points: usize,
}

impl MonteCarloOptions {
    /// `samples` in [[`MIN_SAMPLES`], [`MAX_SAMPLES`]], any `seed`, and up to
    /// [`MAX_KEPT_POINTS`] impact points to keep (the first `keep_points` samples, which are a
    /// random subset like any other). Errors name the samples and the points to keep.
    pub fn new(samples: usize, seed: u64, keep_points: usize) -> Result<Self, Vec<ParamError>> {
        let mut errors = Vec::new();
        if !(MIN_SAMPLES..=MAX_SAMPLES).contains(&samples) {
            errors.push(ParamError::new(
                Param::Samples,
                format!("must be an integer in [{MIN_SAMPLES}, {MAX_SAMPLES}], got {samples}"),
            ));
        }
        if keep_points > MAX_KEPT_POINTS {
            errors.push(ParamError::new(
                Param::KeepPoints,
                format!("must be an integer in [0, {MAX_KEPT_POINTS}], got {keep_points}"),
            ));
        }
        if errors.is_empty() { Ok(Self { samples, seed, keep_points }) } else { Err(errors) }
    }

    /// Number of samples.
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// The seed.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// How many impact points to keep.
    pub fn keep_points(&self) -> usize {
        self.keep_points
    }
}

/// How a dispersion was computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Random sampling with the full model.
    MonteCarlo {
        /// Number of samples.
        samples: usize,
        /// The seed.
        seed: u64,
    },
    /// First-order propagation of the standard deviations through finite-difference
    /// sensitivities.
    Linearized,
}

/// Circular error probable: radii around a point that hold 50 % and 90 % of the impacts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cep {
    /// Radius holding half of the impacts, m.
    pub cep50_m: f64,
    /// Radius holding 90 % of the impacts, m.
    pub cep90_m: f64,
}

/// One input's share of the linearized error budget.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contribution {
    /// The input.
    pub input: Input,
    /// Its standard deviation, in its unit ([`Input::unit`]).
    pub sigma: f64,
    /// How far the impact moves (east, north) per unit of error in this input, m per unit
    /// (m per unit relative change for the drag coefficient and mass: divide by 100 for m per %).
    pub sensitivity: Vector2<f64>,
    /// The impact's displacement for a one-sigma error, `sigma * sensitivity`, m.
    pub one_sigma_m: Vector2<f64>,
    /// This input's contribution to the total variance (trace of the covariance), m^2.
    pub variance_m2: f64,
    /// That contribution as a fraction of the total variance (0 when there is none).
    pub fraction: f64,
}

/// The distribution of the impact point.
#[derive(Debug, Clone, PartialEq)]
pub struct Dispersion {
    /// How it was computed.
    pub method: Method,
    /// The impact with exact inputs (numerical model).
    pub nominal: Impact,
    /// The point aimed at (east, north), m.
    pub target: Vector2<f64>,
    /// Mean impact point (east, north), m.
    pub mean: Vector2<f64>,
    /// Covariance of the impact point, m^2, rows and columns (east, north).
    pub covariance: Matrix2<f64>,
    /// The 1-sigma error ellipse around the mean (39.3 % of a normal distribution).
    pub ellipse_1sigma: Ellipse,
    /// The 2-sigma error ellipse around the mean (86.5 % of a normal distribution).
    pub ellipse_2sigma: Ellipse,
    /// CEP around the mean impact point.
    pub cep_around_mean: Cep,
    /// CEP around the target.
    pub cep_around_target: Cep,
    /// Error budget (linearized only): one entry per input, in the order of [`Input::all`], and
    /// with a forecast ensemble a last one for its members' spread ([`Input::EnsembleSpread`]).
    pub budget: Vec<Contribution>,
    /// Sampled impact points (Monte Carlo only, as many as were asked to be kept).
    pub points: Vec<Vector2<f64>>,
    /// What the statistics mean when the distribution is not normal (a forecast ensemble's
    /// mixture), in words.
    pub notes: Vec<String>,
}

impl Dispersion {
    /// Whether every number is finite.
    pub fn is_finite(&self) -> bool {
        let vectors = [self.target, self.mean];
        let ellipses = [self.ellipse_1sigma, self.ellipse_2sigma];
        let ceps = [self.cep_around_mean, self.cep_around_target];
        self.nominal.is_finite()
            && vectors.iter().chain(&self.points).all(|v| v.iter().all(|x| x.is_finite()))
            && self.covariance.iter().all(|x| x.is_finite())
            && ellipses
                .iter()
                .all(|e| [e.semi_major_m, e.semi_minor_m, e.orientation_deg].iter().all(|x| x.is_finite()))
            && ceps.iter().all(|c| c.cep50_m.is_finite() && c.cep90_m.is_finite())
            && self
                .budget
                .iter()
                .all(|c| [c.sigma, c.variance_m2, c.fraction].iter().chain(c.sensitivity.iter()).all(|x| x.is_finite()))
    }

    /// Standard deviations of the impact point east and north, m.
    pub fn sigma_m(&self) -> Vector2<f64> {
        Vector2::new(self.covariance[(0, 0)].max(0.0).sqrt(), self.covariance[(1, 1)].max(0.0).sqrt())
    }
}

/// The finite-difference step of `input` for `scenario`, in the input's unit: 0.1 m/s of wind or
/// velocity, 0.1 degree, 0.01 s, 1 m horizontally, 0.1 m vertically, 0.1 % of mass or drag. The
/// model is smooth, and its integration error (about 1e-9 relative) divided by these steps stays
/// far below the sensitivities. Steps that move the height are kept under a quarter of it.
pub fn step(input: Input, scenario: &Scenario) -> f64 {
    let quarter_height = 0.25 * scenario.height_m();
    match input {
        Input::WindEast | Input::WindNorth | Input::VelocityEast | Input::VelocityNorth | Input::VelocityUp => 0.1,
        Input::WindDirection => 0.1,
        Input::ReleaseTiming => {
            let up_mps = scenario.velocity().z.abs();
            if up_mps * 0.01 > quarter_height { quarter_height / up_mps } else { 0.01 }
        }
        Input::ReleaseEast | Input::ReleaseNorth => 1.0,
        Input::ReleaseUp => quarter_height.min(0.1),
        Input::DragCoefficient | Input::Mass | Input::StageDragArea(_) => 1e-3,
        Input::DeploymentDelay(_) => 0.01,
        // Not differentiated: the members' spread is taken as it is.
        Input::EnsembleSpread => 1.0,
    }
}

/// The dispersion of `scenario`'s impact under `uncertainty` by Monte Carlo sampling of the full
/// numerical model, around `target` (`None`: the nominal impact point).
pub fn monte_carlo(
    scenario: &Scenario,
    uncertainty: &Uncertainty,
    options: &MonteCarloOptions,
    target: Option<Vector2<f64>>,
    work: &Work,
) -> Result<Dispersion, DispersionError> {
    let (nominal, target) = monte_carlo_parts(scenario, uncertainty, target, work)?;
    let deviations =
        sample_passes(std::slice::from_ref(scenario), &[nominal.at.position.xy()], uncertainty, 0.0, options, work)?;
    sampled(scenario, options, nominal, target, &deviations[0])
}

/// What a Monte Carlo run of `scenario` starts from: the uncertainty checked against it, its
/// nominal impact, and the target checked (`None`: the nominal impact point).
pub(super) fn monte_carlo_parts(
    scenario: &Scenario,
    uncertainty: &Uncertainty,
    target: Option<Vector2<f64>>,
    work: &Work,
) -> Result<(Impact, Vector2<f64>), DispersionError> {
    uncertainty.check_against(scenario)?;
    let nominal = work.simulate(scenario, Model::Numerical)?;
    let target = checked_target(target, &nominal)?;
    Ok((nominal, target))
}

/// The Monte Carlo passes of the bundles `bundles` (one scenario each, in exit order, `nominals`
/// their nominal impacts): per bundle, the deviation of its impact from its nominal impact in
/// every pass, in pass order. Pass `i` draws from a ChaCha8 generator keyed by the seed and set to
/// stream `i`: first the errors of the first bundle and the forecast ensemble's member, then
/// for each later bundle its own errors and its exit's jitter (a standard normal, truncated,
/// times `exit_jitter_s`); what is common to the pass (the wind, the release timing, position
/// and velocity, the member) is the first bundle's for all (see [`Input::is_shared`]). A single
/// bundle draws what one cargo always drew.
pub(super) fn sample_passes(
    bundles: &[Scenario],
    nominals: &[Vector2<f64>],
    uncertainty: &Uncertainty,
    exit_jitter_s: f64,
    options: &MonteCarloOptions,
    work: &Work,
) -> Result<Vec<Vec<Vector2<f64>>>, DispersionError> {
    let ensemble = bundles[0].environment().wind().as_ensemble().map(|ensemble| ensemble.weights());
    // The ChaCha key of the seed (rand_core's portable expansion of a u64).
    let key = ChaCha8Rng::seed_from_u64(options.seed).get_seed();
    // Deviations from the nominal impacts, in index order whatever the scheduling.
    let results: Vec<Result<Vec<Vector2<f64>>, DispersionError>> = (0..options.samples)
        .into_par_iter()
        .map(|index| {
            let mut rng = ChaCha8Rng::from_seed(key);
            rng.set_stream(index as u64);
            let first = uncertainty.draw(&mut rng, bundles[0].cargo().stages().len());
            // A forecast ensemble's member, drawn by weight after the input errors.
            let first = match ensemble {
                Some(weights) => {
                    let u: f64 = StandardUniform.sample(&mut rng);
                    first.for_member(pick(weights, u))
                }
                None => first,
            };
            let mut deviations = Vec::with_capacity(bundles.len());
            deviations.push(sample_impact(&bundles[0], &first, work)? - nominals[0]);
            for (bundle, nominal) in bundles.iter().zip(nominals).skip(1) {
                let own = uncertainty.draw(&mut rng, bundle.cargo().stages().len());
                let z: f64 = StandardNormal.sample(&mut rng);
                let jitter = exit_jitter_s * z.clamp(-TRUNCATION_SIGMAS, TRUNCATION_SIGMAS);
                let errors = own.sharing(&first);
                let errors = errors.with(Input::ReleaseTiming, errors.get(Input::ReleaseTiming) + jitter);
                deviations.push(sample_impact(bundle, &errors, work)? - nominal);
            }
            Ok(deviations)
        })
        .collect();
    let mut per_bundle = vec![Vec::with_capacity(results.len()); bundles.len()];
    // Draws off the terrain: how many, and the farthest point from the first nominal impact.
    let mut off: Option<(usize, OffSurface, f64)> = None;
    for result in results {
        match result {
            Ok(deviations) => per_bundle.iter_mut().zip(deviations).for_each(|(list, d)| list.push(d)),
            Err(DispersionError::Solve(SolveError::OffTerrain(point))) => {
                let distance_m = (Vector2::new(point.east_m, point.north_m) - nominals[0]).norm();
                off = Some(match off {
                    Some((draws, farthest, far_m)) if far_m >= distance_m => (draws + 1, farthest, far_m),
                    Some((draws, _, _)) => (draws + 1, point, distance_m),
                    None => (1, point, distance_m),
                });
            }
            Err(error) => return Err(error),
        }
    }
    if let Some((draws, farthest, distance_m)) = off {
        return Err(DispersionError::OffTerrain { draws, samples: options.samples, farthest, distance_m });
    }
    Ok(per_bundle)
}

/// The Monte Carlo dispersion of `scenario` from its `deviations` from the `nominal` impact.
pub(super) fn sampled(
    scenario: &Scenario,
    options: &MonteCarloOptions,
    nominal: Impact,
    target: Vector2<f64>,
    deviations: &[Vector2<f64>],
) -> Result<Dispersion, DispersionError> {
    let origin = nominal.at.position.xy();
    let n = deviations.len() as f64;
    let mean_deviation = deviations.iter().fold(Vector2::zeros(), |sum, d| sum + d) / n;
    let covariance = deviations.iter().fold(Matrix2::zeros(), |sum, d| {
        let c = d - mean_deviation;
        sum + c * c.transpose()
    }) / (n - 1.0);
    let target_deviation = target - origin;
    let cep_around_mean = empirical_cep(deviations.iter().map(|d| (d - mean_deviation).norm()).collect());
    let cep_around_target = empirical_cep(deviations.iter().map(|d| (d - target_deviation).norm()).collect());
    let points = deviations.iter().take(options.keep_points).map(|d| origin + d).collect();
    let principal = Principal::of(&covariance);
    finish(Dispersion {
        method: Method::MonteCarlo { samples: options.samples, seed: options.seed },
        mean: origin + mean_deviation,
        nominal,
        target,
        covariance,
        ellipse_1sigma: principal.ellipse(1.0),
        ellipse_2sigma: principal.ellipse(2.0),
        cep_around_mean,
        cep_around_target,
        budget: Vec::new(),
        points,
        notes: scenario
            .environment()
            .wind()
            .as_ensemble()
            .map(|_| {
                "the forecast ensemble makes the impacts a mixture of its members' distributions, not a normal one: the \
                 CEPs are the samples' empirical radii, and the ellipses are covariance ellipses (their 39.3 % and \
                 86.5 % hold for a normal distribution only)"
                    .to_owned()
            })
            .into_iter()
            .collect(),
    })
}

/// The dispersion of `scenario`'s impact under `uncertainty` by linearization of the full
/// numerical model, around `target` (`None`: the nominal impact point). The budget has every
/// input, the exact ones included (with their sensitivity and a zero contribution).
pub fn linearized(
    scenario: &Scenario,
    uncertainty: &Uncertainty,
    target: Option<Vector2<f64>>,
    work: &Work,
) -> Result<Dispersion, DispersionError> {
    linearized_parts(scenario, uncertainty, target, work).map(|(dispersion, _)| dispersion)
}

/// [`linearized`], and the linearization it came from.
pub(super) fn linearized_parts(
    scenario: &Scenario,
    uncertainty: &Uncertainty,
    target: Option<Vector2<f64>>,
    work: &Work,
) -> Result<(Dispersion, Linearization), DispersionError> {
    uncertainty.check_against(scenario)?;
    let nominal = work.simulate(scenario, Model::Numerical)?;
    let target = checked_target(target, &nominal)?;
    let linearization = linearize(scenario, uncertainty, true, work)?;
    let notes = linearization.notes();
    let mut budget = linearization.budget.clone();
    let covariance = linearization.within + linearization.between;
    let total: f64 = budget.iter().map(|c| c.variance_m2).sum();
    if total > 0.0 {
        budget.iter_mut().for_each(|c| c.fraction = c.variance_m2 / total);
    }
    let mean = linearization.mean.unwrap_or_else(|| nominal.at.position.xy());
    let principal = Principal::of(&covariance);
    let cep = |center: Vector2<f64>| Cep {
        cep50_m: normal2d::circular_error_probable(mean, &covariance, center, 0.5),
        cep90_m: normal2d::circular_error_probable(mean, &covariance, center, 0.9),
    };
    let dispersion = finish(Dispersion {
        method: Method::Linearized,
        cep_around_mean: cep(mean),
        cep_around_target: cep(target),
        nominal,
        target,
        mean,
        covariance,
        ellipse_1sigma: principal.ellipse(1.0),
        ellipse_2sigma: principal.ellipse(2.0),
        notes,
        budget,
        points: Vec::new(),
    })?;
    Ok((dispersion, linearization))
}

/// The linearization of a scenario's impact over the members of its forecast ensemble (the
/// scenario itself without one): per input the members' weighted covariance, and for an
/// ensemble the weighted mean of the members' own impacts and their weighted covariance about it
/// (the law of total covariance: within plus between).
pub(super) struct Linearization {
    /// One entry per input (every input, or only the uncertain ones), and for an ensemble its
    /// spread; fractions left at 0.
    budget: Vec<Contribution>,
    /// The weighted sum of the members' linearized covariances.
    within: Matrix2<f64>,
    /// The covariance of the members' impacts about their weighted mean (zero without an ensemble).
    between: Matrix2<f64>,
    /// The weighted mean of the members' impacts (`None` without an ensemble).
    mean: Option<Vector2<f64>>,
    /// The members' impacts (empty without an ensemble).
    pub(super) members: Vec<Vector2<f64>>,
    /// Per member (one without an ensemble): its weight and each uncertain input's sensitivity.
    pub(super) terms: Vec<(f64, Sensitivities)>,
}

/// Each uncertain input's sensitivity: the impact's displacement per unit of its error, m.
pub(super) type Sensitivities = Vec<(Input, Vector2<f64>)>;

impl Linearization {
    /// With an ensemble, what its CEPs are, and a warning when a member's impact lies beyond
    /// twice the major standard deviation of the other inputs from the mean (the mixture then has
    /// separate clusters that a normal distribution misdescribes).
    fn notes(&self) -> Vec<String> {
        let Some(mean) = self.mean else {
            return Vec::new();
        };
        let mut notes = vec![
            "with a forecast ensemble the CEPs are those of the normal distribution with the total covariance (the \
             members' own covariances plus the spread of their impacts)"
                .to_owned(),
        ];
        let sigma = Principal::of(&self.within).ellipse(1.0).semi_major_m;
        let farthest = self.members.iter().map(|at| (at - mean).norm()).fold(0.0, f64::max);
        if farthest > 2.0 * sigma {
            notes.push(format!(
                "the members' impacts are far apart (one lies {farthest:.1} m from their mean, beyond twice the {sigma:.1} \
                 m major standard deviation of the other inputs): the impacts form separate clusters that the normal \
                 CEPs misdescribe; see ensemble_impacts, or use monte_carlo for empirical CEPs"
            ));
        }
        notes
    }
}

fn linearize(
    scenario: &Scenario,
    uncertainty: &Uncertainty,
    every_input: bool,
    work: &Work,
) -> Result<Linearization, DispersionError> {
    let members: Vec<(f64, Option<usize>)> = match scenario.environment().wind().as_ensemble() {
        Some(ensemble) => ensemble.weights().iter().enumerate().map(|(i, w)| (*w, Some(i))).collect(),
        None => vec![(1.0, None)],
    };
    let errors = |member: Option<usize>, input: Input, value: f64| {
        let errors = Errors::only(input, value);
        member.map_or(errors, |m| errors.for_member(m))
    };
    let mut budget = Vec::with_capacity(Input::MAX + 1);
    let mut within = Matrix2::zeros();
    let mut terms: Vec<(f64, Sensitivities)> = members.iter().map(|&(weight, _)| (weight, Vec::new())).collect();
    for input in Input::all(scenario.cargo().stages().len()) {
        let sigma = uncertainty.sigma(input);
        if !every_input && sigma == 0.0 {
            continue;
        }
        let h = step(input, scenario);
        let (mut mean_sensitivity, mut variance_m2) = (Vector2::zeros(), 0.0);
        for (&(weight, member), (_, sensitivities)) in members.iter().zip(&mut terms) {
            let plus = sample_impact(scenario, &errors(member, input, h), work)?;
            let minus = sample_impact(scenario, &errors(member, input, -h), work)?;
            let sensitivity = (plus - minus) / (2.0 * h);
            let one_sigma = sensitivity * sigma;
            if sigma > 0.0 {
                sensitivities.push((input, sensitivity));
            }
            within += one_sigma * one_sigma.transpose() * weight;
            mean_sensitivity += sensitivity * weight;
            variance_m2 += one_sigma.norm_squared() * weight;
        }
        budget.push(Contribution {
            input,
            sigma,
            sensitivity: mean_sensitivity,
            one_sigma_m: mean_sensitivity * sigma,
            variance_m2,
            fraction: 0.0,
        });
    }
    let (mut between, mut mean, mut member_impacts) = (Matrix2::zeros(), None, Vec::new());
    if members.len() > 1 {
        let impacts = members
            .iter()
            .map(|&(weight, member)| {
                let at =
                    sample_impact(scenario, &member.map_or(Errors::zero(), |m| Errors::zero().for_member(m)), work)?;
                Ok((weight, at))
            })
            .collect::<Result<Vec<_>, DispersionError>>()?;
        let average: Vector2<f64> = impacts.iter().map(|(w, at)| at * *w).sum();
        between = impacts.iter().fold(Matrix2::zeros(), |sum, (w, at)| {
            let d = at - average;
            sum + d * d.transpose() * *w
        });
        mean = Some(average);
        member_impacts = impacts.iter().map(|(_, at)| *at).collect();
        budget.push(Contribution {
            input: Input::EnsembleSpread,
            sigma: 0.0,
            sensitivity: Vector2::zeros(),
            one_sigma_m: Vector2::zeros(),
            variance_m2: between.trace(),
            fraction: 0.0,
        });
    }
    Ok(Linearization { budget, within, between, mean, members: member_impacts, terms })
}

/// CEP90 around `target` of the linearized dispersion, differentiating only the uncertain
/// inputs, centred where [`linearized`] centres it (the nominal impact, or with a forecast
/// ensemble its members' weighted mean): the objective of the heading search.
pub(crate) fn linearized_cep90(
    scenario: &Scenario,
    nominal: &Impact,
    uncertainty: &Uncertainty,
    target: Vector2<f64>,
    work: &Work,
) -> Result<f64, DispersionError> {
    uncertainty.check_against(scenario)?;
    let linearization = linearize(scenario, uncertainty, false, work)?;
    let mean = linearization.mean.unwrap_or_else(|| nominal.at.position.xy());
    let covariance = linearization.within + linearization.between;
    Ok(normal2d::circular_error_probable(mean, &covariance, target, 0.9))
}

/// The linearized covariance of the impact point, from the uncertain inputs only.
pub(crate) fn linearized_covariance(
    scenario: &Scenario,
    uncertainty: &Uncertainty,
    work: &Work,
) -> Result<Matrix2<f64>, DispersionError> {
    uncertainty.check_against(scenario)?;
    let linearization = linearize(scenario, uncertainty, false, work)?;
    Ok(linearization.within + linearization.between)
}

/// The impact point (east, north) of `scenario` with `errors` applied.
fn sample_impact(scenario: &Scenario, errors: &Errors, work: &Work) -> Result<Vector2<f64>, DispersionError> {
    let perturbed = perturb(scenario, errors)
        .map_err(|errors| DispersionError::Invalid(errors.into_iter().map(|e| e.within(Part::Draw)).collect()))?;
    Ok(work.simulate(&perturbed, Model::Numerical)?.at.position.xy())
}

/// The target, checked, or the nominal impact point.
pub(crate) fn checked_target(target: Option<Vector2<f64>>, nominal: &Impact) -> Result<Vector2<f64>, DispersionError> {
    let Some(target) = target else {
        return Ok(nominal.at.position.xy());
    };
    let errors: Vec<ParamError> =
        limits::check_horizontal(target.x, target.y).into_iter().map(|e| e.within(Part::Target)).collect();
    if errors.is_empty() { Ok(target) } else { Err(DispersionError::Invalid(errors)) }
}

/// CEP50 and CEP90 as empirical quantiles of the distances.
fn empirical_cep(mut distances: Vec<f64>) -> Cep {
    distances.sort_unstable_by(f64::total_cmp);
    Cep { cep50_m: quantile(&distances, 0.5), cep90_m: quantile(&distances, 0.9) }
}

/// The `p` quantile of sorted, non-empty `values`, interpolating linearly between order
/// statistics (Hyndman and Fan type 7, the default of R and NumPy).
fn quantile(sorted: &[f64], p: f64) -> f64 {
    let position = p * (sorted.len() - 1) as f64;
    let below = position.floor() as usize;
    let above = (below + 1).min(sorted.len() - 1);
    sorted[below] + (position - below as f64) * (sorted[above] - sorted[below])
}

fn finish(dispersion: Dispersion) -> Result<Dispersion, DispersionError> {
    if dispersion.is_finite() { Ok(dispersion) } else { Err(SolveError::NotFinite(Model::Numerical).into()) }
}

#[cfg(test)]
mod tests {
    use nalgebra::Vector3;

    use super::*;
    use crate::ballistics::testing::*;
    use crate::ballistics::*;

    #[test]
    fn quantiles_interpolate_between_order_statistics() {
        let values = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(quantile(&values, 0.5), 3.0);
        assert!((quantile(&values, 0.9) - 4.6).abs() < 1e-12);
        assert_eq!(quantile(&[7.0], 0.9), 7.0);
    }

    #[test]
    fn options_are_checked() {
        let errors = MonteCarloOptions::new(MAX_SAMPLES + 1, 1, MAX_KEPT_POINTS + 1).unwrap_err();
        let params: Vec<_> = errors.iter().map(named).collect();
        assert_eq!(params, [(vec![], Param::Samples), (vec![], Param::KeepPoints)]);
        assert!(MonteCarloOptions::new(5, 1, 0).is_err());
        assert!(MonteCarloOptions::new(MAX_SAMPLES, u64::MAX, MAX_KEPT_POINTS).is_ok());
    }

    fn frobenius(m: &Matrix2<f64>) -> f64 {
        m.iter().map(|x| x * x).sum::<f64>().sqrt()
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
    fn zero_uncertainty_gives_zero_spread() {
        let scenario = reference_scenario();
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
        let scenario = reference_scenario();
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
        let scenario = reference_scenario();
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
            let predicted = lin
                .budget
                .iter()
                .fold(lin.nominal.at.position.xy(), |sum, c| sum + c.sensitivity * errors.get(c.input));
            squares += (point - predicted).norm_squared();
        }
        let rms = (squares / samples as f64).sqrt();
        assert!(rms < 0.02 * spread, "rms residual {rms} m against a spread of {spread} m");
    }

    #[test]
    fn the_linearized_covariance_is_the_covariance_of_the_draws() {
        // Many draws without simulation: the sample covariance of J e converges to sum sigma^2 J J^T.
        let lin = linearized(&reference_scenario(), &small(), None, &Work::unlimited()).unwrap();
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
        let mc = monte_carlo(
            &scenario,
            &uncertainty,
            &MonteCarloOptions::new(600, 11, 0).unwrap(),
            None,
            &Work::unlimited(),
        )
        .unwrap();
        let sigma = mc.sigma_m();
        for s in [sigma.x, sigma.y] {
            assert!(relative(s, expected) < 0.08, "monte carlo {s} vs sigma_w t = {expected}");
        }
    }

    #[test]
    fn the_same_seed_gives_the_same_answer_bit_for_bit_on_any_number_of_threads() {
        let scenario = reference_scenario();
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
        let other = monte_carlo(
            &scenario,
            &uncertainty,
            &MonteCarloOptions::new(200, 1235, 0).unwrap(),
            None,
            &Work::unlimited(),
        )
        .unwrap();
        assert_ne!(other.covariance, one.covariance);
    }

    #[test]
    fn the_error_budget_names_the_dominant_input() {
        let uncertainty =
            Uncertainty::new(Sigmas { release_timing_s: 1.0, wind_mps: 0.1, ..Sigmas::default() }).unwrap();
        let lin = linearized(&reference_scenario(), &uncertainty, None, &Work::unlimited()).unwrap();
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
            linearized(&reference_scenario(), &uncertainty, None, &Work::unlimited()),
            monte_carlo(&reference_scenario(), &uncertainty, &options, None, &Work::unlimited()),
        ] {
            match result {
                Err(DispersionError::Invalid(errors)) => {
                    assert_eq!(named(&errors[0]), (vec![], Param::Sigma(Sigma::ReleaseVerticalM)))
                }
                other => panic!("{other:?}"),
            }
        }
    }

    #[test]
    fn a_draw_that_leaves_the_range_names_the_drawn_parameter() {
        // 10 m under the ISA's ceiling: a velocity error of a little over 14 m/s up climbs past it.
        let environment = Environment::new(None, Atmosphere::isa(9000.0, 0.0).unwrap(), Wind::Calm).unwrap();
        let velocity = ReleaseVelocity::Vector(Vector3::new(20.0, 0.0, 0.0));
        let scenario = Scenario::new(reference_cargo(), Vector3::new(0.0, 0.0, 1990.0), velocity, environment).unwrap();
        let uncertainty = Uncertainty::new(Sigmas { release_velocity_mps: 20.0, ..Sigmas::default() }).unwrap();
        let options = MonteCarloOptions::new(100, 1, 0).unwrap();
        match monte_carlo(&scenario, &uncertainty, &options, None, &Work::unlimited()) {
            Err(DispersionError::Invalid(errors)) => {
                assert_eq!(named(&errors[0]), (vec![Part::Draw, Part::Velocity], Param::UpMps))
            }
            other => panic!("{other:?}"),
        }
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
        let impacts: Vec<Vector2<f64>> = members
            .iter()
            .map(|m| simulate(&with_wind(m.clone()), Model::Numerical).unwrap().at.position.xy())
            .collect();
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
}
