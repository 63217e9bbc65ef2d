//! The first contact of a path with a terrain surface, found so that no crossing hides between
//! two checks.
//!
//! Over an interval of a step the path is a polynomial (the dense output, or the parabola), so
//! the Bernstein coefficients of any combination of its coordinates bound that combination
//! there. Where the surface is one smooth piece over the rectangle the interval's path spans
//! (one cell of a model: bilinear), it is a plane plus a small remainder, so the clearance
//! `up - height` is bounded below by a bound of `up - slope . (east, north)` minus the plane's
//! offset and the remainder: a bound that tightens quadratically as the interval shrinks, even
//! where the path grazes the surface. Where the rectangle spans pieces, the highest the surface
//! gets there serves. Before its dense output is built, a step of the full model may be cleared
//! from a rectangle and a lowest height its two ends bound ([`Search::clears`]; why they bound
//! it, in `numerical`): most steps of a fall pass so high above the surface there. A step that
//! is not is first bounded by its powers alone (every power of the fraction lies in [0, 1] over
//! the step). An interval whose bound excludes a contact is dropped; any other is
//! halved, earliest half first, until the bound is within [`TOUCH_M`] (plus the remainder the
//! patch states, which the earth's curvature keeps from vanishing) of the clearance at its
//! middle: then either the clearance there is above that (no contact: the bound proves it
//! positive) or there is a contact, located exactly on the path (a crossing by regula falsi on
//! the clearance, a touch at the point nearest the surface). Touching counts as contact.

use nalgebra::Vector3;

use super::dynamics::{EAST, NORTH, STATE_LEN, UP};
use super::integrator::{DENSE_DEGREE, DenseStep};
use super::outcome::SolveError;
use crate::ballistics::model::ground::{OffSurface, Patch, Rectangle, Surface};

/// A clearance within this of the surface counts as contact, m.
pub const TOUCH_M: f64 = 1e-6;

/// Coefficients of a polynomial in powers of its variable, the constant first.
pub(crate) type Powers = [f64; DENSE_DEGREE + 1];

/// A path over an interval of time as polynomials of a fraction `(t - origin) / scale`.
pub(crate) trait Curve {
    /// `origin` and `scale` of the fraction.
    fn fraction(&self) -> (f64, f64);
    /// The coefficients, in the fraction, of east, north and up.
    fn coordinates(&self) -> [Powers; 3];
    /// The position (east, north, up) at `t`, m.
    fn position(&self, t: f64) -> Vector3<f64>;
}

impl Curve for DenseStep<STATE_LEN> {
    fn fraction(&self) -> (f64, f64) {
        (self.start(), self.size())
    }

    fn coordinates(&self) -> [Powers; 3] {
        [self.component(EAST), self.component(NORTH), self.component(UP)]
    }

    fn position(&self, t: f64) -> Vector3<f64> {
        let state = self.state_at(t);
        Vector3::new(state[EAST], state[NORTH], state[UP])
    }
}

/// `C(k, j) / C(n, j)` for the dense output's degree `n`: the weight of the power coefficient `j`
/// in the Bernstein coefficient `k`.
const BERNSTEIN: [[f64; DENSE_DEGREE + 1]; DENSE_DEGREE + 1] = {
    let n = DENSE_DEGREE;
    let mut table = [[0.0; DENSE_DEGREE + 1]; DENSE_DEGREE + 1];
    let mut k = 0;
    while k <= n {
        let mut ratio = 1.0;
        let mut j = 0;
        while j <= k {
            if j > 0 {
                ratio *= (k + 1 - j) as f64 / (n + 1 - j) as f64;
            }
            table[k][j] = ratio;
            j += 1;
        }
        k += 1;
    }
    table
};

/// The Bernstein coefficients of a polynomial over an interval, which bound it there (and, being
/// linear in it, bound any combination of such polynomials through the same combination of
/// theirs), with the rounding their sums may carry.
#[derive(Debug, Clone, Copy)]
struct Bernstein {
    coefficients: Powers,
    rounding: f64,
}

impl Bernstein {
    /// The coefficients of `powers` (in the fraction of a curve, `(origin, scale)`) over `[a, b]`
    /// in time.
    fn new(powers: &Powers, (origin, scale): (f64, f64), a: f64, b: f64) -> Self {
        let (from, width) = ((a - origin) / scale, (b - a) / scale);
        // Taylor shift to the fraction's value at `a`, then scale to s in [0, 1] (neither needed
        // over a whole step, the search's first interval).
        let mut shifted = *powers;
        if from != 0.0 {
            for i in 0..DENSE_DEGREE {
                for j in (i..DENSE_DEGREE).rev() {
                    shifted[j] += from * shifted[j + 1];
                }
            }
        }
        if width != 1.0 {
            let mut scaled = 1.0;
            for coefficient in shifted.iter_mut() {
                *coefficient *= scaled;
                scaled *= width;
            }
        }
        // b_k = sum_{j <= k} C(k, j) / C(n, j) a_j; each term is at most |a_j| (the weights
        // are at most 1), which bounds the sums' rounding.
        let mut coefficients = [0.0; DENSE_DEGREE + 1];
        for k in 0..=DENSE_DEGREE {
            let mut sum = 0.0;
            for j in 0..=k {
                sum += BERNSTEIN[k][j] * shifted[j];
            }
            coefficients[k] = sum;
        }
        let magnitude = shifted.iter().fold(0.0_f64, |most, a| most.max(a.abs()));
        Self { coefficients, rounding: 64.0 * f64::EPSILON * magnitude }
    }

    /// Bounds of the polynomial over the interval.
    fn range(&self) -> (f64, f64) {
        let (low, high) = self
            .coefficients
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(low, high), &c| (low.min(c), high.max(c)));
        (low - self.rounding, high + self.rounding)
    }

    /// A lower bound of `self - slope . (east, north)` over the interval.
    fn lowest_above(&self, slope: (f64, f64), east: &Self, north: &Self) -> f64 {
        let lowest = (0..=DENSE_DEGREE)
            .map(|k| self.coefficients[k] - slope.0 * east.coefficients[k] - slope.1 * north.coefficients[k])
            .fold(f64::INFINITY, f64::min);
        let magnitude = (0..=DENSE_DEGREE)
            .map(|k| {
                self.coefficients[k].abs()
                    + (slope.0 * east.coefficients[k]).abs()
                    + (slope.1 * north.coefficients[k]).abs()
            })
            .fold(0.0, f64::max);
        lowest
            - self.rounding
            - slope.0.abs() * east.rounding
            - slope.1.abs() * north.rounding
            - 4.0 * f64::EPSILON * magnitude
    }
}

/// Bounds of the polynomial `powers` (in the fraction `(origin, scale)`) over `[a, b]` in time.
#[cfg(test)]
fn range(powers: &Powers, fraction: (f64, f64), a: f64, b: f64) -> (f64, f64) {
    Bernstein::new(powers, fraction, a, b).range()
}

/// Bounds of a polynomial in powers of a fraction over the fraction's `[0, 1]`, where every power
/// lies in `[0, 1]`: looser than the Bernstein bounds, but a few additions.
fn power_range(powers: &Powers) -> (f64, f64) {
    let (mut low, mut high, mut magnitude) = (powers[0], powers[0], powers[0].abs());
    for &c in &powers[1..] {
        if c < 0.0 {
            low += c;
        } else {
            high += c;
        }
        magnitude += c.abs();
    }
    let rounding = 8.0 * f64::EPSILON * magnitude;
    (low - rounding, high + rounding)
}

/// Whether a path whose coordinates (east, north, up) are `polynomials` (in `fraction`) surely
/// descends, over `[a, b]`, faster than a surface of gradient at most `steepest` can rise under
/// it: then its clearance only decreases there.
fn falls_through(polynomials: &[Powers; 3], fraction: (f64, f64), (a, b): (f64, f64), steepest: f64) -> bool {
    // Their rates, d/dt, in the same fraction.
    let rate = |p: &Powers| {
        let mut rate = [0.0; DENSE_DEGREE + 1];
        for j in 0..DENSE_DEGREE {
            rate[j] = (j + 1) as f64 * p[j + 1] / fraction.1;
        }
        Bernstein::new(&rate, fraction, a, b).range()
    };
    let [east, north, up] = [rate(&polynomials[0]), rate(&polynomials[1]), rate(&polynomials[2])];
    let sinking = up.1;
    if sinking >= 0.0 {
        return false;
    }
    let widest = |(low, high): (f64, f64)| low.abs().max(high.abs());
    let (east, north) = (widest(east), widest(north));
    sinking + steepest * (east * east + north * north).sqrt() < 0.0
}

/// Why a search gave no contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ContactError {
    /// The path left the surface before any contact.
    Off(OffSurface),
    /// The search made all the surface checks it may (`limit`) without deciding.
    TooManyChecks {
        /// The checks it may make.
        limit: u32,
    },
}

impl From<ContactError> for SolveError {
    fn from(error: ContactError) -> Self {
        match error {
            ContactError::Off(off) => Self::OffTerrain(off),
            ContactError::TooManyChecks { limit } => Self::TooManyChecks { limit },
        }
    }
}

/// The search for a path's first contact with one surface, counting its surface checks.
#[derive(Debug)]
pub struct Search<'a> {
    surface: &'a dyn Surface,
    /// Surface checks made so far (a height or a patch each).
    pub checks: u32,
    limit: u32,
    /// The height above the surface the current search looks for (0: the surface itself), m.
    above_m: f64,
    /// A rectangle around the path and a bound of the surface's height over it (infinite where
    /// the surface gave none): an interval inside it and above that height is clear without a
    /// patch of its own.
    ceiling: Ceiling,
    /// The same over a smaller rectangle, lower where the path passes over a valley with ridges
    /// around it: for the steps cleared from their ends ([`Search::clears`]).
    near: Ceiling,
}

/// How far around a path's interval the ceiling reaches, m: a few steps of a fall, a few cells
/// of a model.
const CEILING_MARGIN_M: f64 = 300.0;
/// How far around a step the near ceiling reaches, m: a step or two of a fall (60 m cleared the
/// seed's fall over the SRTM model fastest, against 30 and 120 m).
const NEAR_MARGIN_M: f64 = 60.0;

/// A bound of the surface's height over a rectangle around the path, taken when the path leaves
/// the last one.
#[derive(Debug)]
struct Ceiling {
    /// How far the rectangle reaches around the interval it is taken for, m.
    margin_m: f64,
    /// The rectangle and the bound (infinite where the surface gave none), m.
    over: Option<(Rectangle, f64)>,
}

impl Ceiling {
    /// A ceiling not taken yet, to reach `margin_m` around the intervals it is taken for.
    fn new(margin_m: f64) -> Self {
        Self { margin_m, over: None }
    }

    /// The bound over `rectangle`, taken anew over `rectangle` widened by the margin first when
    /// the last one does not cover it (one bound of `surface`, a check counted on `checks`).
    fn over(
        &mut self,
        surface: &dyn Surface,
        rectangle: &Rectangle,
        checks: &mut u32,
        limit: u32,
    ) -> Result<f64, ContactError> {
        match self.over {
            Some((area, height)) if area.holds(rectangle) => Ok(height),
            _ => {
                counted(checks, limit)?;
                let area = rectangle.widened(self.margin_m);
                let height = surface.highest_m(&area).unwrap_or(f64::INFINITY);
                self.over = Some((area, height));
                Ok(height)
            }
        }
    }
}

/// Counts one surface check on `checks`; an error once `limit` is passed.
fn counted(checks: &mut u32, limit: u32) -> Result<(), ContactError> {
    *checks += 1;
    if *checks > limit { Err(ContactError::TooManyChecks { limit }) } else { Ok(()) }
}

/// Most intervals pending at once: a halving depth no step reaches (2^-60 of a step).
const DEPTH: usize = 60;

impl<'a> Search<'a> {
    /// A search over `surface` that makes at most `limit` surface checks.
    pub fn new(surface: &'a dyn Surface, limit: u32) -> Self {
        Self {
            surface,
            checks: 0,
            limit,
            above_m: 0.0,
            ceiling: Ceiling::new(CEILING_MARGIN_M),
            near: Ceiling::new(NEAR_MARGIN_M),
        }
    }

    /// The ceiling's height when it covers `rectangle`; else a new ceiling, over `rectangle`
    /// widened by [`CEILING_MARGIN_M`], is taken first (one bound of the surface).
    fn ceiling_over(&mut self, rectangle: &Rectangle) -> Result<f64, ContactError> {
        self.ceiling.over(self.surface, rectangle, &mut self.checks, self.limit)
    }

    /// Whether the surface surely stays below `lowest_m`, less the height the search looks for
    /// (`above_m`), over `rectangle`: by the ceiling, else the near ceiling, else the rectangle's
    /// own patch (a check each).
    pub(crate) fn clears(&mut self, rectangle: &Rectangle, lowest_m: f64, above_m: f64) -> Result<bool, ContactError> {
        let lowest = lowest_m - above_m;
        self.count()?;
        if lowest > self.ceiling_over(rectangle)? {
            return Ok(true);
        }
        if lowest > self.near.over(self.surface, rectangle, &mut self.checks, self.limit)? {
            return Ok(true);
        }
        self.count()?;
        Ok(self.surface.patch(rectangle).is_ok_and(|patch| lowest > patch.highest(rectangle)))
    }

    /// Counts one surface check; an error once the limit is passed.
    fn count(&mut self) -> Result<(), ContactError> {
        counted(&mut self.checks, self.limit)
    }

    /// The clearance of `curve` at `t`: its height above the surface, less the height the
    /// search looks for, m.
    fn clearance(&mut self, curve: &impl Curve, t: f64) -> Result<f64, ContactError> {
        let p = curve.position(t);
        self.count()?;
        Ok(p.z - self.surface.height_m(p.x, p.y).map_err(ContactError::Off)? - self.above_m)
    }

    /// The first time in `[t0, t1]` at which `curve` comes down to `above_m` above the surface
    /// (0: meets it), or none; at `t0` when it is that low already. An error where the path,
    /// before that, leaves the surface, or when the search makes more checks than it may.
    pub(crate) fn first_contact(
        &mut self,
        curve: &impl Curve,
        (t0, t1): (f64, f64),
        above_m: f64,
    ) -> Result<Option<f64>, ContactError> {
        self.above_m = above_m;
        let fraction = curve.fraction();
        let polynomials = curve.coordinates();
        // Most steps pass high above the ceiling: their powers' bounds over the whole fraction
        // (which holds the interval) clear them.
        if fraction.0 <= t0 && t1 <= fraction.0 + fraction.1 {
            let [east, north, up] = polynomials.each_ref().map(power_range);
            self.count()?;
            if up.0 - above_m > self.ceiling_over(&Rectangle { east, north })? {
                return Ok(None);
            }
        }
        let mut pending = [(0.0, 0.0); DEPTH + 1];
        pending[0] = (t0, t1);
        let mut count = 1;
        while count > 0 {
            count -= 1;
            let (a, b) = pending[count];
            let [east, north, up] = polynomials.map(|p| Bernstein::new(&p, fraction, a, b));
            let rectangle = Rectangle { east: east.range(), north: north.range() };
            self.count()?;
            if up.range().0 - above_m > self.ceiling_over(&rectangle)? {
                continue;
            }
            let divisible = count + 2 <= DEPTH && a < 0.5 * (a + b) && 0.5 * (a + b) < b;
            // The bound, and how near the surface counts as touching: TOUCH_M, plus a remainder
            // the patch states, which need not shrink with the rectangle (the earth's curvature
            // times the slope); else a path within it of the surface would be halved to the
            // last bit of time.
            let (lowest, touch, steepest) = match self.surface.patch(&rectangle) {
                Err(off) if !divisible => return Err(ContactError::Off(off)),
                Err(_) => (None, TOUCH_M, None),
                Ok(Patch::Highest(highest)) => (Some(up.range().0 - highest - above_m), TOUCH_M, None),
                Ok(Patch::Smooth { height_m, slope, remainder_m, steepest }) => {
                    let (centre_east, centre_north) = rectangle.centre();
                    let offset = height_m + above_m - slope.0 * centre_east - slope.1 * centre_north;
                    let lowest = up.lowest_above(slope, &east, &north) - offset - remainder_m;
                    (Some(lowest), TOUCH_M + remainder_m, Some(steepest))
                }
            };
            let verdict = match lowest {
                None => Verdict::Halve,
                Some(lowest) if lowest > 0.0 => Verdict::Clear,
                Some(_) if steepest.is_some_and(|steepest| falls_through(&polynomials, fraction, (a, b), steepest)) => {
                    // The clearance only decreases here: a contact is the one crossing of zero.
                    let at_b = self.clearance(curve, b)?;
                    if at_b > 0.0 {
                        Verdict::Clear
                    } else {
                        let at_a = self.clearance(curve, a)?;
                        return if at_a <= 0.0 {
                            Ok(Some(a))
                        } else {
                            self.falsi(curve, (a, at_a), (b, at_b)).map(Some)
                        };
                    }
                }
                Some(lowest) => {
                    let middle = 0.5 * (a + b);
                    let at_middle = self.clearance(curve, middle)?;
                    if at_middle - lowest > touch && divisible {
                        Verdict::Halve
                    } else if at_middle > touch {
                        // The bound is within `touch` of the clearance, which is above it.
                        Verdict::Clear
                    } else {
                        return self.locate(curve, (a, middle, b), at_middle, (t1, touch)).map(Some);
                    }
                }
            };
            if verdict == Verdict::Halve {
                let middle = 0.5 * (a + b);
                pending[count] = (middle, b);
                pending[count + 1] = (a, middle);
                count += 2;
            }
        }
        Ok(None)
    }

    /// From `t`, with a clearance `at_t` within `touch` above the surface, steps of growing
    /// size (from `step`, not beyond `end`) along the path: the crossing they find while the
    /// clearance falls, or a touch at the lowest point where it rises again.
    fn ahead(
        &mut self,
        curve: &impl Curve,
        (t, at_t): (f64, f64),
        step: f64,
        (end, touch): (f64, f64),
    ) -> Result<Ahead, ContactError> {
        let (mut low, mut f_low, mut step) = (t, at_t, step);
        for _ in 0..64 {
            let high = (low + step).min(end);
            if high <= low {
                break;
            }
            let f = self.clearance(curve, high)?;
            if f <= 0.0 {
                return Ok(Ahead::Crossing(low, high, f_low, f));
            }
            if f >= f_low || f > touch {
                break;
            }
            (low, f_low, step) = (high, f, 2.0 * step);
        }
        Ok(Ahead::Touch(low))
    }

    /// The contact in `[a, b]`, whose clearance at `middle` is `at_middle` (at most `touch`):
    /// the first crossing of zero, or where it touches; the search ends at `end`.
    fn locate(
        &mut self,
        curve: &impl Curve,
        (a, middle, b): (f64, f64, f64),
        at_middle: f64,
        (end, touch): (f64, f64),
    ) -> Result<f64, ContactError> {
        let at_a = self.clearance(curve, a)?;
        if at_a <= 0.0 {
            return Ok(a);
        }
        let (low, high, f_low, f_high) = if at_middle <= 0.0 {
            (a, middle, at_a, at_middle)
        } else {
            match self.ahead(curve, (middle, at_middle), b - a, (end, touch))? {
                Ahead::Touch(t) => return Ok(t),
                Ahead::Crossing(low, high, f_low, f_high) => (low, high, f_low, f_high),
            }
        };
        self.falsi(curve, (low, f_low), (high, f_high))
    }

    /// The crossing of zero between `low`, where the clearance is positive, and `high`, where it
    /// is not (with the clearances there), when it is the only one: regula falsi (Illinois) on
    /// the clearance, to the time's precision.
    fn falsi(
        &mut self,
        curve: &impl Curve,
        (mut low, mut f_low): (f64, f64),
        (mut high, mut f_high): (f64, f64),
    ) -> Result<f64, ContactError> {
        let mut side = 0;
        for _ in 0..100 {
            if high - low <= 4.0 * f64::EPSILON * high.abs().max(1.0) {
                break;
            }
            let mut t = (low * f_high - high * f_low) / (f_high - f_low);
            if !(t > low && t < high) {
                t = 0.5 * (low + high);
            }
            let f = self.clearance(curve, t)?;
            if f.abs() <= 1e-12 {
                return Ok(t);
            }
            if f > 0.0 {
                (low, f_low) = (t, f);
                if side == -1 {
                    f_high *= 0.5;
                }
                side = -1;
            } else {
                (high, f_high) = (t, f);
                if side == 1 {
                    f_low *= 0.5;
                }
                side = 1;
            }
        }
        Ok(high)
    }
}

/// What follows a point within [`TOUCH_M`] of the surface.
enum Ahead {
    /// The clearance rises again (or the search's end comes): a touch at this time.
    Touch(f64),
    /// It falls through zero between two times (with the clearances there).
    Crossing(f64, f64, f64, f64),
}

/// What a bound says of an interval.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Verdict {
    /// No contact in it.
    Clear,
    /// Undecided: look at its halves.
    Halve,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `t^3 - t` on the fraction `t`.
    struct Cubic;

    impl Curve for Cubic {
        fn fraction(&self) -> (f64, f64) {
            (0.0, 1.0)
        }

        fn coordinates(&self) -> [Powers; 3] {
            [[0.0; 7], [0.0; 7], [0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0]]
        }

        fn position(&self, t: f64) -> Vector3<f64> {
            Vector3::new(0.0, 0.0, t * t * t - t)
        }
    }

    #[test]
    fn bernstein_bounds_hold_the_polynomial_and_tighten() {
        let powers = Cubic.coordinates()[2];
        for (a, b) in [(0.0, 1.0), (-1.0, 2.0), (0.5, 0.6), (0.57, 0.58)] {
            let (low, high) = range(&powers, (0.0, 1.0), a, b);
            for i in 0..=100 {
                let t = a + (b - a) * f64::from(i) / 100.0;
                let value = t * t * t - t;
                assert!(low <= value && value <= high, "[{a}, {b}] at {t}: {value} outside [{low}, {high}]");
            }
        }
        // Near the minimum at 1/sqrt(3) the bound's width shrinks with the square of the interval.
        let minimum = 1.0 / 3f64.sqrt();
        let width = |half: f64| {
            let (low, _) = range(&powers, (0.0, 1.0), minimum - half, minimum + half);
            (minimum.powi(3) - minimum) - low
        };
        assert!(width(1e-3) < 1e-5, "{}", width(1e-3));
        assert!(width(1e-2) / width(1e-3) > 50.0);
    }

    use std::sync::Arc;

    use crate::ballistics::model::ground::Ground;
    use crate::ballistics::solve::impact::simulate_path;
    use crate::ballistics::solve::integrator::Tolerances;
    use crate::ballistics::testing::*;
    use crate::ballistics::*;

    /// A 200 m release at 50 m/s east, in air of `density`, onto `surface`.
    fn onto(surface: impl Surface + 'static, density: f64) -> Scenario {
        let s = scenario(
            Cargo::new(10.0, 1.05, 0.09).unwrap(),
            200.0,
            Vector3::new(50.0, 0.0, 0.0),
            environment(density, Wind::Calm),
        );
        s.on_ground(Ground::Terrain(Arc::new(surface))).unwrap()
    }

    #[test]
    fn a_vacuum_drop_onto_a_tilted_plane_lands_where_the_closed_form_says() {
        // up = a east + c: 200 - g t^2 / 2 = a 50 t + c.
        for (a, c) in [(0.3, 20.0), (-0.2, -35.0), (1.5, 0.0), (0.0, 80.0)] {
            let s = onto(TiltedPlane { slope: (a, 0.0), offset: c }, 0.0);
            let t = (-a * 50.0 + ((a * 50.0_f64).powi(2) + 2.0 * G * (200.0 - c)).sqrt()) / G;
            let vacuum = simulate(&s, Model::Vacuum).unwrap();
            assert!(relative(vacuum.time_of_fall_s(), t) < 1e-12, "{a}, {c}: {} vs {t}", vacuum.time_of_fall_s());
            assert!((vacuum.at.position - Vector3::new(50.0 * t, 0.0, a * 50.0 * t + c)).norm() < 1e-9);
            // Without air the full model is the parabola too.
            let numerical = simulate(&s, Model::Numerical).unwrap();
            assert!(relative(numerical.time_of_fall_s(), t) < 1e-9, "{a}, {c}: {} vs {t}", numerical.time_of_fall_s());
            assert!((numerical.at.position - vacuum.at.position).norm() < 1e-6);
            assert!(numerical.stats.evaluations > numerical.stats.steps * 9, "the surface checks are counted");
        }
    }

    #[test]
    fn a_flat_surface_at_the_reference_plane_gives_the_planes_answers() {
        let plane = reference_drop();
        let flat =
            plane.clone().on_ground(Ground::Terrain(Arc::new(TiltedPlane { slope: (0.0, 0.0), offset: 0.0 }))).unwrap();
        for model in Model::ALL {
            let (a, b) = (simulate(&plane, model).unwrap(), simulate(&flat, model).unwrap());
            assert!(relative(b.time_of_fall_s(), a.time_of_fall_s()) < 1e-9, "{model:?}");
            assert!((b.at.position - a.at.position).norm() < 1e-9, "{model:?}");
            assert!((b.at.velocity - a.at.velocity).norm() < 1e-9, "{model:?}");
        }
    }

    #[test]
    fn a_staged_fall_onto_a_flat_surface_gives_the_planes_answer() {
        let main = stage("main", 30.0, parachute::Trigger::AtHeight(120.0));
        let plane = calm(cargo(100.0, vec![main]), 300.0, Vector3::new(40.0, 0.0, 0.0));
        let flat =
            plane.clone().on_ground(Ground::Terrain(Arc::new(TiltedPlane { slope: (0.0, 0.0), offset: 0.0 }))).unwrap();
        for model in [Model::Numerical, Model::Analytic] {
            let (a, b) = (simulate(&plane, model).unwrap(), simulate(&flat, model).unwrap());
            assert!(relative(b.time_of_fall_s(), a.time_of_fall_s()) < 1e-9, "{model:?}");
            assert!((b.at.position - a.at.position).norm() < 1e-9, "{model:?}");
            assert_eq!(b.stages, a.stages, "{model:?}");
        }
        // On a slope rising under it, it lands earlier and higher, the canopy open.
        let slope = plane.on_ground(Ground::Terrain(Arc::new(TiltedPlane { slope: (0.5, 0.0), offset: 0.0 }))).unwrap();
        let on_slope = simulate(&slope, Model::Numerical).unwrap();
        assert!(on_slope.at.position.z > 10.0 && on_slope.stages[0].opening.is_some());
        assert!((on_slope.at.position.z - 0.5 * on_slope.at.position.x).abs() < 1e-6);
    }

    #[test]
    fn a_trigger_above_the_ground_reads_the_terrain_under_the_cargo() {
        let staged = |trigger, delay_s| {
            let main = parachute::Stage::new(stage("main", 30.0, trigger)).unwrap().perturbed(delay_s, 1.0);
            let cargo = Cargo::new(100.0, 1.05, 0.09).unwrap().with_stages(vec![main]).unwrap();
            calm(cargo, 300.0, Vector3::new(40.0, 0.0, 0.0))
        };
        let above = |delay_s| staged(parachute::Trigger::AboveGround(120.0), delay_s);
        let at = |delay_s| staged(parachute::Trigger::AtHeight(120.0), delay_s);
        let deploy = |impact: &Impact| impact.stages[0].opening.as_ref().unwrap().deploy;
        // On the plane, and on a flat surface at it, the ground under the cargo is the plane.
        let flat = || Ground::Terrain(Arc::new(TiltedPlane { slope: (0.0, 0.0), offset: 0.0 }));
        for model in [Model::Numerical, Model::Analytic] {
            let reference = simulate(&at(0.0), model).unwrap();
            for s in [above(0.0), above(0.0).on_ground(flat()).unwrap()] {
                let impact = simulate(&s, model).unwrap();
                assert!(relative(impact.time_of_fall_s(), reference.time_of_fall_s()) < 1e-9, "{model:?}");
                assert!((deploy(&impact).position - deploy(&reference).position).norm() < 1e-6, "{model:?}");
            }
        }
        // On a slope rising under it the altimeter reads the slope: it fires 120 m above it,
        // earlier than the barometric trigger, and a delay counts from there.
        let slope = || Ground::Terrain(Arc::new(TiltedPlane { slope: (0.5, 0.0), offset: 0.0 }));
        let on_slope = simulate(&above(0.0).on_ground(slope()).unwrap(), Model::Numerical).unwrap();
        let fired = deploy(&on_slope);
        assert!((fired.position.z - 0.5 * fired.position.x - 120.0).abs() < 1e-6, "{fired:?}");
        let barometric = simulate(&at(0.0).on_ground(slope()).unwrap(), Model::Numerical).unwrap();
        assert!(fired.t < deploy(&barometric).t - 1.0, "{fired:?} vs {:?}", deploy(&barometric));
        let delayed = simulate(&above(1.5).on_ground(slope()).unwrap(), Model::Numerical).unwrap();
        assert!((deploy(&delayed).t - fired.t - 1.5).abs() < 1e-6, "{:?}", deploy(&delayed));
        // A release that low already deploys at once.
        let raised = Ground::Terrain(Arc::new(TiltedPlane { slope: (0.5, 0.0), offset: 20.0 }));
        let low = staged(parachute::Trigger::AboveGround(290.0), 0.0).on_ground(raised).unwrap();
        let low = simulate(&low, Model::Numerical).unwrap();
        assert!(deploy(&low).t < 1e-9, "{:?}", deploy(&low));
    }

    #[test]
    fn the_analytic_model_falls_to_the_height_of_the_numerical_impact() {
        let s = onto(TiltedPlane { slope: (0.1, 0.0), offset: 60.0 }, 1.225);
        let numerical = simulate(&s, Model::Numerical).unwrap();
        let analytic = simulate(&s, Model::Analytic).unwrap();
        assert_eq!(analytic.at.position.z, numerical.at.position.z);
        assert!(numerical.at.position.z > 60.0);
        let level = reference_drop();
        assert!(analytic.time_of_fall_s() < simulate(&level, Model::Analytic).unwrap().time_of_fall_s());
    }

    /// Where the path of `s` (calm, from the origin east) is at `east_m`: its time and height.
    fn over(s: &Scenario, model: Model, east_m: f64) -> (f64, f64) {
        let plane = Scenario::clone(s).on_ground(Ground::Plane).unwrap();
        let (_, path) = simulate_path(&plane, model, &Tolerances::default()).unwrap();
        let (mut low, mut high) = (0.0, 20.0);
        for _ in 0..200 {
            let t = 0.5 * (low + high);
            if path.sample_at(&[t])[0].position.x < east_m { low = t } else { high = t }
        }
        (high, path.sample_at(&[high])[0].position.z)
    }

    #[test]
    fn a_path_that_grazes_a_narrow_ridge_within_one_step_finds_it() {
        // A ridge 1 m wide at its foot, 120 m east: the path crosses it in about 0.03 s, inside
        // one step of the integration (several seconds long).
        for model in [Model::Vacuum, Model::Numerical] {
            let at_east_m = 120.0;
            let base = onto(Ridge { at_east_m, peak_m: 1.0, half_width_m: 0.5 }, 1.225);
            let (crossing, height) = over(&base, model, at_east_m);
            for (miss, lands_on_ridge) in [(0.01, false), (1e-4, false), (-1e-4, true), (-0.01, true)] {
                let ridge = Ridge { at_east_m, peak_m: height - miss, half_width_m: 0.5 };
                let s = onto(ridge, 1.225);
                let (impact, path) = simulate_path(&s, model, &Tolerances::default()).unwrap();
                let on_ridge = (impact.at.position.x - at_east_m).abs() < 0.5;
                assert_eq!(on_ridge, lands_on_ridge, "{model:?}, {miss} m: lands at {}", impact.at.position.x);
                if lands_on_ridge {
                    assert!(impact.time_of_fall_s() <= crossing + 1e-9);
                    let surface = Ridge { at_east_m, peak_m: height - miss, half_width_m: 0.5 };
                    let ground = surface.height_m(impact.at.position.x, 0.0).unwrap();
                    assert!(
                        (impact.at.position.z - ground).abs() < 1e-6,
                        "{model:?}: {} vs {ground}",
                        impact.at.position.z
                    );
                    if let crate::ballistics::solve::impact::Path::Numerical(steps) = &path {
                        let step = steps.iter().find(|step| step.end() >= impact.time_of_fall_s()).unwrap();
                        assert!(step.start() < crossing - 0.1, "the ridge is inside one step");
                    }
                } else {
                    assert!(impact.at.position.z.abs() < 1e-6, "beyond the ridge on the flat");
                    assert!(impact.time_of_fall_s() > crossing + 1.0);
                }
            }
        }
    }

    #[test]
    fn a_load_dropped_at_rest_is_carried_by_the_wind_onto_a_narrow_ridge() {
        // Released with no speed of its own in a 25 m/s wind, the load picks up the wind's speed
        // step by step: within a step it goes further than its speed at the step's start would
        // take it. A ridge 4 cm wide in that stretch of a step must be met. (A step cleared from
        // its ends that bounded the motion by the start's speed alone would pass it by.)
        let windy = |ground: Ground| {
            let s = scenario(
                Cargo::new(10.0, 1.05, 0.5).unwrap(),
                200.0,
                Vector3::zeros(),
                environment(1.225, Wind::constant_vector(25.0, 0.0).unwrap()),
            );
            s.on_ground(ground).unwrap()
        };
        let (_, path) = simulate_path(&windy(Ground::Plane), Model::Numerical, &Tolerances::default()).unwrap();
        let crate::ballistics::solve::impact::Path::Numerical(steps) = &path else { panic!("the numerical path") };
        // The first step that outruns its start's speed by 20 cm (at most 24 cm here), and a ridge 4 cm
        // wide 10 cm beyond that reach.
        let (step, at_east_m) = steps
            .iter()
            .find_map(|step| {
                let (start, end) = (step.state_at(step.start()), step.state_at(step.end()));
                let reach = start[EAST] + start[1] * (step.end() - step.start());
                (end[EAST] - reach > 0.2 && end[UP] > 20.0).then_some((step, reach + 0.1))
            })
            .expect("a step that picks up speed");
        let (crossing, height) = over(&windy(Ground::Plane), Model::Numerical, at_east_m);
        assert!(step.start() < crossing && crossing < step.end(), "the ridge is crossed inside that step");
        for (miss, lands_on_ridge) in [(0.01, false), (-0.01, true)] {
            let ridge = Ridge { at_east_m, peak_m: height - miss, half_width_m: 0.02 };
            let impact = simulate(&windy(Ground::Terrain(Arc::new(ridge))), Model::Numerical).unwrap();
            let on_ridge = (impact.at.position.x - at_east_m).abs() < 0.02;
            assert_eq!(on_ridge, lands_on_ridge, "{miss} m: lands at {} m east", impact.at.position.x);
            if lands_on_ridge {
                assert!(impact.time_of_fall_s() <= crossing + 1e-9);
            }
        }
    }

    #[test]
    fn a_path_that_dips_into_a_slope_and_out_again_within_a_step_stops_at_the_dip() {
        // Thrown down at 60 m/s and east at 40 m/s, in a wind of 15 m/s east, over ground
        // falling 1.3 m a metre east: the height above the slope first falls (-60 + 1.3 x 40
        // m/s), then rises once the drag has braked the fall and the wind carries the load
        // downhill, then falls again. Its dip is convex: a bound that took a sinking path on
        // trust would pass it by.
        let onto = |offset: f64| {
            let wind = Wind::constant_vector(15.0, 0.0).unwrap();
            let s = scenario(
                Cargo::new(10.0, 1.0, 0.4).unwrap(),
                300.0,
                Vector3::new(40.0, 0.0, -60.0),
                environment(1.225, wind),
            );
            s.on_ground(Ground::Terrain(Arc::new(TiltedPlane { slope: (-1.3, 0.0), offset }))).unwrap()
        };
        let (_, path) = simulate_path(&onto(-5000.0), Model::Numerical, &Tolerances::default()).unwrap();
        let times: Vec<f64> = (0..=4000).map(|k| 3.0 * f64::from(k) / 4000.0).collect();
        let samples = path.sample_at(&times);
        let (k, lowest) = samples
            .iter()
            .map(|sample| sample.position.z + 1.3 * sample.position.x)
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        assert!(k > 10 && k < 3900, "a dip inside the first 3 s: {k}, {lowest}");
        let dip_at = times[k];
        for (depth, stops) in [(0.01, true), (1e-4, true), (-1e-4, false), (-0.01, false)] {
            let at_dip = simulate(&onto(lowest + depth), Model::Numerical)
                .is_ok_and(|impact| (impact.time_of_fall_s() - dip_at).abs() < 0.1);
            assert_eq!(at_dip, stops, "{depth} m: (the dip at {dip_at} s)");
        }
    }

    #[test]
    fn touching_the_crest_counts_as_contact() {
        let at_east_m = 120.0;
        let base = onto(Ridge { at_east_m, peak_m: 1.0, half_width_m: 0.5 }, 0.0);
        let (crossing, height) = over(&base, Model::Vacuum, at_east_m);
        let s = onto(Ridge { at_east_m, peak_m: height, half_width_m: 0.5 }, 0.0);
        let impact = simulate(&s, Model::Vacuum).unwrap();
        assert!((impact.time_of_fall_s() - crossing).abs() < 1e-6, "{} vs {crossing}", impact.time_of_fall_s());
    }

    /// Flat ground at 0 whose patches never bound it: each says the surface may reach 1 km.
    #[derive(Debug)]
    struct Unbounded;

    impl Surface for Unbounded {
        fn height_m(&self, _: f64, _: f64) -> Result<f64, OffSurface> {
            Ok(0.0)
        }

        fn patch(&self, _: &Rectangle) -> Result<Patch, OffSurface> {
            Ok(Patch::Highest(1000.0))
        }
    }

    #[test]
    fn a_search_the_surface_never_decides_stops_at_its_limit_and_at_the_budget() {
        // Every interval stays undecided down to 2^-60 of a step: without a limit, 2^60 checks.
        let s = onto(Unbounded, 1.225);
        for model in [Model::Vacuum, Model::Numerical] {
            let tolerances = Tolerances { max_checks: 20_000, ..Tolerances::default() };
            let stopped = simulate_path(&s, model, &tolerances).map(|_| ());
            assert_eq!(stopped, Err(SolveError::TooManyChecks { limit: 20_000 }), "{model:?}");
            let work = Work::new(50_000, None, None);
            let over = work.simulate(&s, model).map(|_| ());
            assert_eq!(over, Err(SolveError::Stopped(Stop::OverBudget { limit: 50_000 })), "{model:?}");
            assert!(work.spent() <= 50_001, "{model:?}: {}", work.spent());
        }
    }

    /// A bilinear surface on a square grid of `cell_m` from the origin, its node heights from a
    /// seeded generator: one smooth piece a cell, as an elevation model is.
    #[derive(Debug)]
    struct Bumpy {
        cell_m: f64,
        heights: Vec<f64>,
    }

    /// Nodes each way of a [`Bumpy`] grid, which starts `HALF_NODES` cells west and south.
    const NODES: usize = 64;
    const HALF_NODES: f64 = 16.0;

    impl Bumpy {
        fn new(seed: u64, cell_m: f64, relief_m: f64) -> Self {
            let mut state = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
            let heights = (0..NODES * NODES)
                .map(|_| {
                    state = state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
                    relief_m * ((state >> 11) as f64 / (1u64 << 53) as f64)
                })
                .collect();
            Self { cell_m, heights }
        }

        /// The cell holding a point and the fractions within it; none outside the grid.
        fn cell(&self, east_m: f64, north_m: f64) -> Result<(usize, usize, f64, f64), OffSurface> {
            let (x, y) = (east_m / self.cell_m + HALF_NODES, north_m / self.cell_m + HALF_NODES);
            let (i, j) = (x.floor(), y.floor());
            if !(0.0..(NODES - 1) as f64).contains(&i) || !(0.0..(NODES - 1) as f64).contains(&j) {
                return Err(OffSurface { east_m, north_m, void: false });
            }
            Ok((i as usize, j as usize, x - i, y - j))
        }

        fn node(&self, i: usize, j: usize) -> f64 {
            self.heights[j * NODES + i]
        }

        fn corners(&self, i: usize, j: usize) -> [f64; 4] {
            [self.node(i, j), self.node(i + 1, j), self.node(i, j + 1), self.node(i + 1, j + 1)]
        }
    }

    impl Surface for Bumpy {
        fn height_m(&self, east_m: f64, north_m: f64) -> Result<f64, OffSurface> {
            let (i, j, fx, fy) = self.cell(east_m, north_m)?;
            let [z00, z10, z01, z11] = self.corners(i, j);
            Ok(z00 * (1.0 - fx) * (1.0 - fy) + z10 * fx * (1.0 - fy) + z01 * (1.0 - fx) * fy + z11 * fx * fy)
        }

        fn patch(&self, rectangle: &Rectangle) -> Result<Patch, OffSurface> {
            let (low, high) =
                (self.cell(rectangle.east.0, rectangle.north.0)?, self.cell(rectangle.east.1, rectangle.north.1)?);
            if (low.0, low.1) == (high.0, high.1) {
                let (centre_east, centre_north) = rectangle.centre();
                let (i, j, fx, fy) = self.cell(centre_east, centre_north)?;
                let [z00, z10, z01, z11] = self.corners(i, j);
                let per_x = ((z10 - z00) * (1.0 - fy) + (z11 - z01) * fy) / self.cell_m;
                let per_y = ((z01 - z00) * (1.0 - fx) + (z11 - z10) * fx) / self.cell_m;
                let (half_x, half_y) =
                    (0.5 * (rectangle.east.1 - rectangle.east.0), 0.5 * (rectangle.north.1 - rectangle.north.0));
                let remainder_m = (z00 - z10 - z01 + z11).abs() * half_x * half_y / (self.cell_m * self.cell_m);
                let most_x = (z10 - z00).abs().max((z11 - z01).abs()) / self.cell_m;
                let most_y = (z01 - z00).abs().max((z11 - z10).abs()) / self.cell_m;
                return Ok(Patch::Smooth {
                    height_m: self.height_m(centre_east, centre_north)?,
                    slope: (per_x, per_y),
                    remainder_m,
                    steepest: most_x.hypot(most_y),
                });
            }
            let mut highest = f64::NEG_INFINITY;
            for j in low.1..=high.1 + 1 {
                for i in low.0..=high.0 + 1 {
                    highest = highest.max(self.node(i, j));
                }
            }
            Ok(Patch::Highest(highest))
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(48))]

        /// No crossing hides: along the whole path, sampled densely, the cargo never goes below
        /// the bumpy terrain before the contact the search found, and it is on it there.
        #[test]
        fn the_contact_found_is_the_first_on_a_bumpy_surface(
            seed in 0u64..1_000_000,
            cell_m in 5.0..60.0_f64,
            relief_m in 1.0..80.0_f64,
            up_m in 90.0..400.0_f64,
            east_mps in -40.0..40.0_f64,
            north_mps in -40.0..40.0_f64,
            up_mps in -10.0..15.0_f64,
            density in proptest::prop_oneof![proptest::strategy::Just(0.0), 0.3..1.3_f64],
            wind_mps in 0.0..30.0_f64,
            from_deg in 0.0..360.0_f64,
        ) {
            let surface = Bumpy::new(seed, cell_m, relief_m);
            // A wind that turns and weakens with height, faster than the cargo's own speed at
            // times: what carries it sideways between a step's ends.
            let wind = Wind::layers(vec![
                Layer::new(0.0, wind_mps, from_deg).unwrap(),
                Layer::new(400.0, 0.5 * wind_mps, (from_deg + 120.0) % 360.0).unwrap(),
            ])
            .unwrap();
            let s = scenario(
                Cargo::new(10.0, 1.05, 0.09).unwrap(),
                up_m,
                Vector3::new(east_mps, north_mps, up_mps),
                environment(density, wind),
            )
            .on_ground(Ground::Terrain(Arc::new(Bumpy { cell_m, heights: surface.heights.clone() })))
            .unwrap();
            for model in [Model::Vacuum, Model::Numerical] {
                let (impact, path) = match simulate_path(&s, model, &Tolerances::default()) {
                    Ok(found) => found,
                    Err(SolveError::OffTerrain(_)) => continue,
                    Err(other) => panic!("{model:?}: {other}"),
                };
                let end = impact.time_of_fall_s();
                let times: Vec<f64> = (0..20_000).map(|k| end * f64::from(k) / 20_000.0).collect();
                for sample in path.sample_at(&times) {
                    let ground = surface.height_m(sample.position.x, sample.position.y).unwrap();
                    proptest::prop_assert!(
                        sample.position.z - ground > -1e-7,
                        "{model:?}: below the terrain by {} m at t = {} before the contact at {end}",
                        ground - sample.position.z,
                        sample.t
                    );
                }
                let ground = surface.height_m(impact.at.position.x, impact.at.position.y).unwrap();
                proptest::prop_assert!((impact.at.position.z - ground).abs() < 1e-5, "{model:?}: {} vs {ground}", impact.at.position.z);
            }
        }
    }

    #[test]
    fn a_release_at_or_below_the_terrain_is_refused() {
        let s = reference_drop();
        let high = Ground::Terrain(Arc::new(TiltedPlane { slope: (0.0, 0.0), offset: 200.0 }));
        assert_eq!(s.on_ground(high), Err(GroundError::NotAbove { terrain_m: 200.0 }));
    }
}
