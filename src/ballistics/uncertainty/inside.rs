//! The probability that a stick's bundles land inside a drop zone, each and all together: the
//! share of a Monte Carlo run's passes, or of draws from the linearized joint distribution of
//! the bundles' impacts (the errors common to a pass shared by all bundles; a normal
//! distribution per forecast ensemble member, a mixture over the members).

use chacha20::ChaCha8Rng;
use chacha20::rand_core::SeedableRng;
use nalgebra::Vector2;
use rand_distr::{Distribution, StandardNormal, StandardUniform};
use rayon::prelude::*;

use super::inputs::{Input, SHARED_INPUTS, pick};
use crate::ballistics::model::zone::{DropZone, Share};
use crate::ballistics::solve::outcome::SolveError;
use crate::ballistics::solve::work::Work;

/// Draws of the linearized distribution that a drop zone's probabilities are counted over.
pub const LINEARIZED_DRAWS: usize = 100_000;
/// The seed of those draws: the same request gives the same probabilities, bit for bit.
pub const LINEARIZED_SEED: u64 = 0;
/// Vertices of a zone whose edge tests take about as long as one evaluation of the equations of
/// motion. Measured in one run of the release binary (two cores): 100,000 linearized draws of
/// one cargo took 6.9 ms against a zone of 4 vertices and 35 ms against 200 (about 140 ns a draw
/// and 3 ns an edge, on-CPU), an evaluation 30 to 55 ns.
const VERTICES_PER_EVALUATION: usize = 10;
/// What one bundle's draw of the linearized distribution (its normal errors) costs, in
/// evaluations (measured with the vertices' figure above).
pub const LINEARIZED_DRAW_EVALUATIONS: u64 = 3;
/// Draws per random stream (each chunk of draws has its own, so the counts are the same on any
/// number of threads).
const CHUNK: usize = 1_000;

/// What testing one point against `zone` costs, in evaluations of the equations of motion: what
/// a request's work budget charges for each bundle of each draw (a linearized one also costs
/// [`LINEARIZED_DRAW_EVALUATIONS`]).
pub fn evaluations_per_test(zone: &DropZone) -> u64 {
    zone.vertices().len().div_ceil(VERTICES_PER_EVALUATION) as u64
}

/// Counts on `work` the evaluations that `tests` point tests against `zone` and `drawn` linearized
/// bundle draws stand for, as the budget charged them (their own work is not the solver's, so it
/// is counted here: the meter then agrees with the charge, and the pool's rate stays true).
pub fn spend_tests(work: &Work, zone: &DropZone, tests: u64, drawn: u64) -> Result<(), SolveError> {
    let evaluations =
        tests.saturating_mul(evaluations_per_test(zone)) + drawn.saturating_mul(LINEARIZED_DRAW_EVALUATIONS);
    work.spend(evaluations).map_err(SolveError::Stopped)
}

/// The bundles' impacts in each draw (east, north), m: draw `i`'s bundle `k` is
/// `impacts[i * bundles + k]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Draws {
    /// Bundles per draw.
    pub bundles: usize,
    /// The impacts, draw by draw.
    pub impacts: Vec<Vector2<f64>>,
}

impl Draws {
    /// How many draws there are.
    pub fn len(&self) -> usize {
        self.impacts.len().checked_div(self.bundles).unwrap_or(0)
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// What share of the passes lands inside a drop zone: each bundle, and every bundle of a pass.
#[derive(Debug, Clone, PartialEq)]
pub struct StickInside {
    /// Per bundle, in exit order, the share of the passes in which it lands inside (or on the
    /// edge), with its standard error.
    pub each: Vec<Share>,
    /// The share of the passes in which every bundle does.
    pub all: Share,
    /// How many passes they were counted over.
    pub draws: usize,
}

impl StickInside {
    /// The shares of passes inside `zone`: `deviations[k][i]` is bundle `k`'s impact in pass `i`
    /// less its nominal impact `nominals[k]` (a Monte Carlo run's).
    pub fn of_passes(zone: &DropZone, nominals: &[Vector2<f64>], deviations: &[Vec<Vector2<f64>>]) -> Self {
        let draws = deviations.first().map_or(0, Vec::len);
        let mut each = vec![0; nominals.len()];
        let mut all = 0;
        for pass in 0..draws {
            let mut every = true;
            for ((count, nominal), bundle) in each.iter_mut().zip(nominals).zip(deviations) {
                let inside = zone.contains(nominal + bundle[pass]);
                *count += usize::from(inside);
                every &= inside;
            }
            all += usize::from(every);
        }
        Self::counted(&each, all, draws)
    }

    /// The shares of [`LINEARIZED_DRAWS`] draws of `stick` inside `zone`.
    pub fn of_linear(zone: &DropZone, stick: &LinearStick) -> Self {
        let bundles = stick.bundles();
        let (each, all) = (0..LINEARIZED_DRAWS.div_ceil(CHUNK))
            .into_par_iter()
            .map(|chunk| {
                let mut rng = chunk_rng(LINEARIZED_SEED, chunk);
                let mut each = vec![0; bundles];
                let mut all = 0;
                for _ in 0..CHUNK.min(LINEARIZED_DRAWS - chunk * CHUNK) {
                    let mut every = true;
                    stick.draw(&mut rng, |k, at| {
                        let inside = zone.contains(at);
                        each[k] += usize::from(inside);
                        every &= inside;
                    });
                    all += usize::from(every);
                }
                (each, all)
            })
            .reduce(
                || (vec![0; bundles], 0),
                |(mut each, all), (more, more_all)| {
                    each.iter_mut().zip(more).for_each(|(sum, n)| *sum += n);
                    (each, all + more_all)
                },
            );
        Self::counted(&each, all, LINEARIZED_DRAWS)
    }

    fn counted(each: &[usize], all: usize, draws: usize) -> Self {
        Self { each: each.iter().map(|&inside| Share::of(inside, draws)).collect(), all: Share::of(all, draws), draws }
    }
}

/// The linearized joint distribution of a stick's impacts: per member of a forecast ensemble
/// (one without one) and per bundle, a normal distribution around the bundle's impact, the
/// errors common to the pass drawn once for all bundles.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearStick {
    /// The members' weights (summing to 1).
    pub weights: Vec<f64>,
    /// Per member, per bundle in exit order.
    pub members: Vec<Vec<LinearBundle>>,
}

/// One bundle's linearized impact under one member.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearBundle {
    /// Its impact with exact inputs (east, north), m.
    pub center: Vector2<f64>,
    /// The impact's displacement for a one-sigma error of each shared input that is uncertain,
    /// with the input, m.
    pub shared: Vec<(Input, Vector2<f64>)>,
    /// The same for each of its own errors (its mass, drag, stages and exit jitter), m.
    pub own: Vec<Vector2<f64>>,
}

/// The random stream of chunk `chunk` of the draws seeded with `seed`.
fn chunk_rng(seed: u64, chunk: usize) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::from_seed(ChaCha8Rng::seed_from_u64(seed).get_seed());
    rng.set_stream(chunk as u64);
    rng
}

impl LinearStick {
    /// Bundles per draw.
    pub fn bundles(&self) -> usize {
        self.members.first().map_or(0, Vec::len)
    }

    /// `count` draws of every bundle's impact, seeded with `seed` (chunked as the probabilities'
    /// draws are: the same on any number of threads).
    pub fn sample(&self, count: usize, seed: u64) -> Draws {
        let impacts = (0..count.div_ceil(CHUNK))
            .into_par_iter()
            .flat_map_iter(|chunk| {
                let mut rng = chunk_rng(seed, chunk);
                let mut impacts = Vec::with_capacity(CHUNK * self.bundles());
                for _ in 0..CHUNK.min(count - chunk * CHUNK) {
                    self.draw(&mut rng, |_, at| impacts.push(at));
                }
                impacts
            })
            .collect();
        Draws { bundles: self.bundles(), impacts }
    }

    /// One draw: a member picked by weight (when there are several), a standard normal error per
    /// shared input, and per bundle one per own error; `visit` sees each bundle's impact.
    fn draw(&self, rng: &mut ChaCha8Rng, mut visit: impl FnMut(usize, Vector2<f64>)) {
        let member = match self.members.as_slice() {
            [only] => only,
            members => &members[pick(&self.weights, StandardUniform.sample(rng))],
        };
        let mut shared = [0.0; SHARED_INPUTS];
        for z in &mut shared {
            *z = StandardNormal.sample(rng);
        }
        for (k, bundle) in member.iter().enumerate() {
            let at = bundle.shared.iter().fold(bundle.center, |at, (input, one_sigma)| {
                at + one_sigma * input.shared_slot().map_or(0.0, |slot| shared[slot])
            });
            let at = bundle.own.iter().fold(at, |at, one_sigma| {
                let z: f64 = StandardNormal.sample(rng);
                at + one_sigma * z
            });
            visit(k, at);
        }
    }
}

#[cfg(test)]
mod tests {
    use std::f64::consts::{FRAC_1_SQRT_2, TAU};

    use super::*;
    use crate::ballistics::testing::{normal_cdf, rectangle};

    fn bundle(center: Vector2<f64>, shared: Vec<(Input, Vector2<f64>)>, own: Vec<Vector2<f64>>) -> LinearBundle {
        LinearBundle { center, shared, own }
    }

    fn one(bundles: Vec<LinearBundle>) -> LinearStick {
        LinearStick { weights: vec![1.0], members: vec![bundles] }
    }

    #[test]
    fn a_rectangle_holds_the_bivariate_normal_mass_over_it() {
        // Sigmas 20 m east (a shared input) and 8 m north (an own one) around (5, -3).
        let single = bundle(
            Vector2::new(5.0, -3.0),
            vec![(Input::WindEast, Vector2::new(20.0, 0.0))],
            vec![Vector2::new(0.0, 8.0)],
        );
        let (west, south, east, north) = (-10.0, -12.0, 40.0, 6.0);
        let inside = StickInside::of_linear(&rectangle(west, south, east, north), &one(vec![single]));
        let mass = (normal_cdf((east - 5.0) / 20.0) - normal_cdf((west - 5.0) / 20.0))
            * (normal_cdf((north + 3.0) / 8.0) - normal_cdf((south + 3.0) / 8.0));
        assert_eq!(inside.draws, LINEARIZED_DRAWS);
        assert_eq!(inside.each, [inside.all]);
        let share = inside.all;
        assert!((share.standard_error - (mass * (1.0 - mass) / LINEARIZED_DRAWS as f64).sqrt()).abs() < 1e-4);
        assert!((share.fraction - mass).abs() < 3.0 * share.standard_error, "{share:?} against {mass}");
    }

    #[test]
    fn a_polygon_close_to_a_circle_holds_the_rayleigh_mass() {
        // Two inputs along the diagonals, 7.07 m each: together an isotropic 10 m in each axis.
        let s = 10.0 * FRAC_1_SQRT_2;
        let single = bundle(Vector2::zeros(), Vec::new(), vec![Vector2::new(s, s), Vector2::new(s, -s)]);
        let radius = 15.0;
        let ring: Vec<Vector2<f64>> = (0..200)
            .map(|i| {
                let angle = TAU * f64::from(i) / 200.0;
                Vector2::new(radius * angle.cos(), radius * angle.sin())
            })
            .collect();
        let zone = DropZone::new(&ring).unwrap();
        // The polygon's area equals a circle of radius r_eq; Rayleigh's mass inside that circle.
        let r_eq = (zone.area_m2() / std::f64::consts::PI).sqrt();
        let mass = 1.0 - (-r_eq * r_eq / (2.0 * 100.0)).exp();
        let share = StickInside::of_linear(&zone, &one(vec![single])).all;
        assert!((share.fraction - mass).abs() < 3.0 * share.standard_error, "{share:?} against {mass}");
    }

    #[test]
    fn a_zone_six_sigmas_wide_holds_every_draw_and_a_mixture_weighs_its_members() {
        let single = bundle(
            Vector2::new(100.0, 50.0),
            vec![(Input::ReleaseEast, Vector2::new(3.0, 1.0))],
            vec![Vector2::new(-1.0, 2.0)],
        );
        let zone = rectangle(100.0 - 30.0, 50.0 - 20.0, 100.0 + 30.0, 50.0 + 20.0);
        assert_eq!(StickInside::of_linear(&zone, &one(vec![single])).all.fraction, 1.0);
        // Two members 1 km apart, one inside the zone with weight 0.3: 30 % of the draws.
        let member = |east: f64| vec![bundle(Vector2::new(east, 50.0), Vec::new(), vec![Vector2::new(1.0, 1.0)])];
        let mixture = LinearStick { weights: vec![0.3, 0.7], members: vec![member(100.0), member(1100.0)] };
        let share = StickInside::of_linear(&zone, &mixture).all;
        assert!((share.fraction - 0.3).abs() < 3.0 * share.standard_error, "{share:?}");
        // Seeded: the same draws every time.
        assert_eq!(StickInside::of_linear(&zone, &mixture), StickInside::of_linear(&zone, &mixture));
    }

    #[test]
    fn shared_errors_move_the_bundles_together_and_own_errors_apart() {
        // Two bundles 10 m apart on an 80 m strip, each with a 30 m error along it.
        let zone = rectangle(-40.0, -10.0, 40.0, 10.0);
        let pair = |shared: bool| {
            let error = Vector2::new(30.0, 0.0);
            let make = |east: f64| {
                if shared {
                    bundle(Vector2::new(east, 0.0), vec![(Input::WindEast, error)], Vec::new())
                } else {
                    bundle(Vector2::new(east, 0.0), Vec::new(), vec![error])
                }
            };
            StickInside::of_linear(&zone, &one(vec![make(-5.0), make(5.0)]))
        };
        let (together, apart) = (pair(true), pair(false));
        // Each bundle alone: the mass of [-35, 45] (or [-45, 35]) under N(0, 30).
        let each = normal_cdf(45.0 / 30.0) - normal_cdf(-35.0 / 30.0);
        for inside in [&together, &apart] {
            for share in &inside.each {
                assert!((share.fraction - each).abs() < 3.0 * share.standard_error, "{share:?} against {each}");
            }
        }
        // Moving together, both are inside when the shift is within [-35, 35]: 0.757.
        let both = normal_cdf(35.0 / 30.0) - normal_cdf(-35.0 / 30.0);
        assert!((together.all.fraction - both).abs() < 3.0 * together.all.standard_error, "{together:?}");
        // Apart, independent: the product, 0.659.
        assert!((apart.all.fraction - each * each).abs() < 3.0 * apart.all.standard_error, "{apart:?}");
        assert!(apart.all.fraction < together.all.fraction - 0.05);
        // Never more than the least of the bundles.
        for inside in [&together, &apart] {
            assert!(inside.each.iter().all(|share| inside.all.fraction <= share.fraction));
        }
    }
}
