//! The probability that the cargo lands inside a drop zone: the share of a Monte Carlo run's
//! impacts inside it, or of draws from the linearized distribution of the impact (a normal
//! distribution per forecast ensemble member, a mixture over the members).

use chacha20::ChaCha8Rng;
use chacha20::rand_core::SeedableRng;
use nalgebra::Vector2;
use rand_distr::{Distribution, StandardNormal, StandardUniform};
use rayon::prelude::*;

use super::inputs::pick;
use crate::ballistics::model::zone::{DropZone, Share};

/// Draws of the linearized distribution that a drop zone's probability is counted over.
pub const LINEARIZED_DRAWS: usize = 100_000;
/// The seed of those draws: the same request gives the same probability, bit for bit.
pub const LINEARIZED_SEED: u64 = 0;
/// Vertices of a zone whose edge tests take about as long as one evaluation of the equations of
/// motion, and what one draw of the linearized distribution (its normal errors) costs, in
/// evaluations. Measured in one run of the release binary (two cores): 100,000 linearized draws
/// took 6.9 ms against a zone of 4 vertices and 35 ms against 200 (about 140 ns a draw and 3 ns
/// an edge, on-CPU), an evaluation 30 to 55 ns.
const VERTICES_PER_EVALUATION: usize = 10;
/// What one draw of the linearized distribution costs, in evaluations (measured with the
/// vertices' figure above).
pub const LINEARIZED_DRAW_EVALUATIONS: u64 = 3;

/// What testing one point against `zone` costs, in evaluations of the equations of motion: what
/// a request's work budget charges for each draw (a linearized one also costs
/// [`LINEARIZED_DRAW_EVALUATIONS`]).
pub fn evaluations_per_test(zone: &DropZone) -> u64 {
    zone.vertices().len().div_ceil(VERTICES_PER_EVALUATION) as u64
}

/// Draws per random stream (each chunk of draws has its own, so the count is the same on any
/// number of threads).
const CHUNK: usize = 1_000;

/// What share of the impacts lands inside a drop zone.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inside {
    /// The share of the draws inside the zone (or on its edge), with its standard error.
    pub share: Share,
    /// How many draws it was counted over.
    pub draws: usize,
}

impl Inside {
    /// The share of `points` (a Monte Carlo run's impacts) inside `zone`.
    pub fn of_points(zone: &DropZone, points: &[Vector2<f64>]) -> Self {
        Self { share: zone.share_inside(points), draws: points.len() }
    }

    /// The share of [`LINEARIZED_DRAWS`] draws of `impact` inside `zone`.
    pub fn of_linear(zone: &DropZone, impact: &LinearImpact) -> Self {
        let key = ChaCha8Rng::seed_from_u64(LINEARIZED_SEED).get_seed();
        let weights: Vec<f64> = impact.members.iter().map(|member| member.weight).collect();
        let inside: usize = (0..LINEARIZED_DRAWS.div_ceil(CHUNK))
            .into_par_iter()
            .map(|chunk| {
                let mut rng = ChaCha8Rng::from_seed(key);
                rng.set_stream(chunk as u64);
                let draws = CHUNK.min(LINEARIZED_DRAWS - chunk * CHUNK);
                (0..draws).filter(|_| zone.contains(impact.draw(&weights, &mut rng))).count()
            })
            .sum();
        Self { share: Share::of(inside, LINEARIZED_DRAWS), draws: LINEARIZED_DRAWS }
    }
}

/// The linearized distribution of the impact point: per member of a forecast ensemble (one
/// member without one), a normal distribution around the member's impact.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearImpact {
    /// The members (their weights sum to 1).
    pub members: Vec<Member>,
}

/// One member's normal distribution of the impact point.
#[derive(Debug, Clone, PartialEq)]
pub struct Member {
    /// Its weight in the mixture.
    pub weight: f64,
    /// Its impact with exact inputs (east, north), m.
    pub center: Vector2<f64>,
    /// The impact's displacement for a one-sigma error of each uncertain input, m: the errors
    /// are independent, so the covariance is the sum of their outer products.
    pub one_sigma_m: Vec<Vector2<f64>>,
}

impl LinearImpact {
    /// One draw: a member picked by weight (when there are several), then one standard normal
    /// error per input.
    fn draw(&self, weights: &[f64], rng: &mut ChaCha8Rng) -> Vector2<f64> {
        let member = match self.members.as_slice() {
            [only] => only,
            members => &members[pick(weights, StandardUniform.sample(rng))],
        };
        member.one_sigma_m.iter().fold(member.center, |at, one_sigma| {
            let z: f64 = StandardNormal.sample(rng);
            at + one_sigma * z
        })
    }
}

#[cfg(test)]
mod tests {
    use std::f64::consts::{FRAC_1_SQRT_2, TAU};

    use super::*;

    fn normal_cdf(x: f64) -> f64 {
        0.5 * libm::erfc(-x * FRAC_1_SQRT_2)
    }

    fn rectangle(west: f64, south: f64, east: f64, north: f64) -> DropZone {
        let corners = [(west, south), (east, south), (east, north), (west, north)];
        DropZone::new(&corners.map(|(x, y)| Vector2::new(x, y))).unwrap()
    }

    fn single(center: Vector2<f64>, one_sigma_m: Vec<Vector2<f64>>) -> LinearImpact {
        LinearImpact { members: vec![Member { weight: 1.0, center, one_sigma_m }] }
    }

    #[test]
    fn a_rectangle_holds_the_bivariate_normal_mass_over_it() {
        // Sigmas 20 m east and 8 m north around (5, -3); the rectangle off centre.
        let impact = single(Vector2::new(5.0, -3.0), vec![Vector2::new(20.0, 0.0), Vector2::new(0.0, 8.0)]);
        let (west, south, east, north) = (-10.0, -12.0, 40.0, 6.0);
        let inside = Inside::of_linear(&rectangle(west, south, east, north), &impact);
        let mass = (normal_cdf((east - 5.0) / 20.0) - normal_cdf((west - 5.0) / 20.0))
            * (normal_cdf((north + 3.0) / 8.0) - normal_cdf((south + 3.0) / 8.0));
        let share = inside.share;
        assert_eq!(inside.draws, LINEARIZED_DRAWS);
        assert!((share.standard_error - (mass * (1.0 - mass) / LINEARIZED_DRAWS as f64).sqrt()).abs() < 1e-4);
        assert!((share.fraction - mass).abs() < 3.0 * share.standard_error, "{share:?} against {mass}");
    }

    #[test]
    fn a_polygon_close_to_a_circle_holds_the_rayleigh_mass() {
        // Two inputs along the diagonals, 7.07 m each: together an isotropic 10 m in each axis.
        let s = 10.0 * FRAC_1_SQRT_2;
        let impact = single(Vector2::zeros(), vec![Vector2::new(s, s), Vector2::new(s, -s)]);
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
        let share = Inside::of_linear(&zone, &impact).share;
        assert!((share.fraction - mass).abs() < 3.0 * share.standard_error, "{share:?} against {mass}");
    }

    #[test]
    fn a_zone_six_sigmas_wide_holds_every_draw_and_a_mixture_weighs_its_members() {
        let impact = single(Vector2::new(100.0, 50.0), vec![Vector2::new(3.0, 1.0), Vector2::new(-1.0, 2.0)]);
        let zone = rectangle(100.0 - 30.0, 50.0 - 20.0, 100.0 + 30.0, 50.0 + 20.0);
        assert_eq!(Inside::of_linear(&zone, &impact).share.fraction, 1.0);
        // Two members 1 km apart, one inside the zone with weight 0.3: 30 % of the draws.
        let member = |weight: f64, east: f64| Member {
            weight,
            center: Vector2::new(east, 50.0),
            one_sigma_m: vec![Vector2::new(1.0, 0.0), Vector2::new(0.0, 1.0)],
        };
        let mixture = LinearImpact { members: vec![member(0.3, 100.0), member(0.7, 1100.0)] };
        let share = Inside::of_linear(&zone, &mixture).share;
        assert!((share.fraction - 0.3).abs() < 3.0 * share.standard_error, "{share:?}");
        // Seeded: the same draws every time.
        assert_eq!(Inside::of_linear(&zone, &mixture), Inside::of_linear(&zone, &mixture));
    }
}
