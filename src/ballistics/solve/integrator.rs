//! Adaptive Runge-Kutta integration with dense output, ending at a time or where a component
//! falls to a level (located on the dense output).
//!
//! The method is Verner's "most efficient" 7(6) pair RKV766e: ten stages, a seventh-order
//! solution with a sixth-order error estimate, and a sixth-order continuous extension that
//! costs two more stages (its first extra stage is the next step's first). The coefficients
//! come from the tableau of the `differential-equations` crate. The step-size control is the PI
//! controller of Hairer, Norsett and Wanner (*Solving ODEs I*, II.4 and IV.2). States are
//! fixed-size vectors on the stack: a step allocates nothing.

use std::sync::LazyLock;

use differential_equations::tableau::ButcherTableau;
use nalgebra::SVector;

/// A system of first-order ODEs y' = f(t, y).
pub trait System<const N: usize> {
    /// The derivative reads only the components `..COUPLED` of the state. The integrator forms
    /// the others at the ends of steps only: in the stage states they hold the step's start.
    const COUPLED: usize = N;

    /// The derivative f(t, y).
    fn derivative(&self, t: f64, y: &SVector<f64, N>) -> SVector<f64, N>;

    /// For a derivative that is smooth only piecewise in one component (a wind or an air profile
    /// given at heights, whose slope jumps at each of them): selects the piece that holds `y` (on
    /// a boundary, the one it moves into) and gives its bounds. Until the next call the derivative
    /// is that piece's smooth formula at every state, beyond its bounds too. `None`, the
    /// default: the derivative is smooth everywhere.
    fn enter(&self, _y: &SVector<f64, N>) -> Option<Piece> {
        None
    }
}

/// The bounds of the piece a [`System`] entered: a step that ends outside them is cut where the
/// component reached the bound (located on its dense output), and the integration goes on from
/// there in the next piece, so that no step spans a kink of the derivative.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Piece {
    /// The component the pieces divide.
    pub component: usize,
    /// Its lowest value in the piece.
    pub below: f64,
    /// Its highest value in the piece.
    pub above: f64,
}

impl Piece {
    /// The bound that a step ending at `y` left the piece by, and whether the component rose to
    /// it; none for a lower bound at or under the level the integration ends at (that comes
    /// first).
    fn exit<const N: usize>(&self, y: &SVector<f64, N>, end: &End) -> Option<(f64, bool)> {
        let value = y[self.component];
        if value > self.above {
            Some((self.above, true))
        } else if value < self.below && !(self.component == end.watch && self.below <= end.level) {
            Some((self.below, false))
        } else {
            None
        }
    }
}

/// Error tolerances and the work limit of one integration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerances {
    /// Relative tolerance per component.
    pub relative: f64,
    /// Absolute tolerance per component (in the component's unit).
    pub absolute: f64,
    /// Accepted plus rejected steps before the integration gives up.
    pub max_steps: u32,
    /// Surface checks a search for the terrain contact may make over the whole fall before it
    /// gives up (no bound holds a search that the surface's patches keep undecided).
    pub max_checks: u32,
}

impl Default for Tolerances {
    fn default() -> Self {
        Self { relative: 1e-9, absolute: 1e-9, max_steps: 100_000, max_checks: 10_000_000 }
    }
}

/// Work done by one integration. The counts are 32-bit (a solve's limits keep them under 2e7),
/// which keeps an [`super::outcome::Impact`] within 128 bytes: larger, each move of one was a
/// call to `memmove`, half the time of a closed form's impact.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Stats {
    /// Accepted steps.
    pub steps: u32,
    /// Rejected steps.
    pub rejected: u32,
    /// Evaluations of the derivative.
    pub evaluations: u32,
}

/// Why an integration stopped without an answer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum IntegrationError {
    /// The step limit was reached at time `t`.
    StepLimit { steps: u32, t: f64 },
    /// The step size fell below what the time's precision can represent.
    StepSizeUnderflow { t: f64 },
    /// The state or its derivative stopped being finite.
    NonFinite { t: f64 },
}

/// The continuous extension of one accepted step over `[t, t + h]`, valid up to its end (the
/// step's, or an event's inside it after which the equations change).
#[derive(Debug, Clone, Copy)]
pub struct DenseStep<const N: usize> {
    t: f64,
    h: f64,
    end: f64,
    start: SVector<f64, N>,
    /// `y(t + theta h) = start + sum_j coefficients[j] theta^(j + 1)`.
    coefficients: [SVector<f64, N>; DENSE_DEGREE],
}

impl<const N: usize> DenseStep<N> {
    /// Start of the step.
    pub fn start(&self) -> f64 {
        self.t
    }

    /// End of the step's validity.
    pub fn end(&self) -> f64 {
        self.end
    }

    /// The same step, valid only up to `end` (an event inside it).
    pub fn until(self, end: f64) -> Self {
        Self { end: end.min(self.end), ..self }
    }

    /// The interpolated state at `t` (meant for `t` inside the step).
    pub fn state_at(&self, t: f64) -> SVector<f64, N> {
        let theta = (t - self.t) / self.h;
        let (last, rest) = self.coefficients.split_last().expect("the extension has a degree");
        let polynomial = rest.iter().rev().fold(*last, |sum, coefficient| coefficient + sum * theta);
        self.start + polynomial * theta
    }

    /// The step's size `h` (its fraction `theta` is `(t - start) / h`).
    pub fn size(&self) -> f64 {
        self.h
    }

    /// The coefficients of component `i` in powers of the step fraction, the constant first: for
    /// bounds of it over part of the step.
    pub fn component(&self, i: usize) -> [f64; DENSE_DEGREE + 1] {
        let mut powers = [self.start[i]; DENSE_DEGREE + 1];
        for (power, coefficient) in powers[1..].iter_mut().zip(&self.coefficients) {
            *power = coefficient[i];
        }
        powers
    }

    fn component_at_fraction(&self, i: usize, theta: f64) -> f64 {
        let polynomial = self.coefficients.iter().rev().fold(0.0, |sum, coefficient| coefficient[i] + sum * theta);
        self.start[i] + polynomial * theta
    }
}

/// Where an integration ends: where component `watch` falls to `level` (from above), or at
/// `time` if that comes first.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct End {
    /// The watched component.
    pub watch: usize,
    /// The level it must fall to.
    pub level: f64,
    /// The time to stop at otherwise (`f64::INFINITY`: none).
    pub time: f64,
}

impl End {
    /// When component `watch` falls to zero.
    pub fn at_zero(watch: usize) -> Self {
        Self { watch, level: 0.0, time: f64::INFINITY }
    }
}

/// Where an integration ended.
#[derive(Debug, Clone, Copy)]
pub struct Ending<const N: usize> {
    /// Whether the watched component reached its level (else the end time came first).
    pub at_level: bool,
    /// The time it ended.
    pub t: f64,
    /// The state then (at the level, the watched component equals it exactly).
    pub state: SVector<f64, N>,
    /// Work done.
    pub stats: Stats,
}

/// Stages of one step (the last feeds only the error estimate).
const STAGES: usize = 10;
/// The stages with the continuous extension's three more; the first of those is the derivative
/// at the step's end, the next step's first stage.
const DENSE_STAGES: usize = 13;
/// Degree of the continuous extension in the step fraction.
pub const DENSE_DEGREE: usize = 6;
/// The error estimate is of order 6, so it scales as h^7.
const ERROR_ORDER: f64 = 7.0;
// PI step-size control: the next step is h / (err^ALPHA / err_previous^BETA / SAFETY), within
// the bounds. The small BETA keeps the error well inside the tolerance: the closed-form falls of
// the tests come out at most 4.4e-10 off in time (relative), where pure I control (BETA = 0)
// reaches 9.8e-10, for 6 % more evaluations.
const SAFETY: f64 = 0.9;
const BETA: f64 = 0.02;
const ALPHA: f64 = 1.0 / ERROR_ORDER - 0.75 * BETA;
const MAX_SHRINK: f64 = 5.0;
const MAX_GROWTH: f64 = 10.0;

/// The coefficients of RKV766e.
struct Method {
    c: [f64; DENSE_STAGES],
    a: [[f64; DENSE_STAGES]; DENSE_STAGES],
    /// Weights of the seventh-order solution.
    b: [f64; STAGES],
    /// Weights of the error estimate: the seventh-order minus the sixth-order weights.
    e: [f64; STAGES],
    /// Weights of the continuous extension: stage i, power j + 1 of the step fraction.
    dense: [[f64; DENSE_DEGREE]; DENSE_STAGES],
}

static METHOD: LazyLock<Method> = LazyLock::new(|| {
    let tableau = ButcherTableau::<f64, STAGES, DENSE_STAGES>::rkv766e();
    let lower = tableau.bh.expect("RKV766e has an embedded pair");
    let dense = tableau.bi.expect("RKV766e has a continuous extension");
    Method {
        c: tableau.c,
        a: tableau.a,
        b: tableau.b,
        e: std::array::from_fn(|i| tableau.b[i] - lower[i]),
        dense: std::array::from_fn(|i| std::array::from_fn(|j| dense[i][j])),
    }
});

/// One step: its stages, its seventh-order solution `y1` and the error estimate.
struct Step<const N: usize> {
    k: [SVector<f64, N>; DENSE_STAGES],
    y1: SVector<f64, N>,
    error: SVector<f64, N>,
}

/// The state of stage `I`: `y + h sum_j a_Ij k_j` in the first `coupled` components. The
/// stage is a constant so that the sums unroll, and the newest stage is added last: the next
/// derivative waits only for that one product.
#[inline(always)]
fn stage_state<const N: usize, const I: usize>(
    coupled: usize,
    y: &SVector<f64, N>,
    k: &[SVector<f64, N>; DENSE_STAGES],
    weights: &[f64; DENSE_STAGES],
    h: f64,
) -> SVector<f64, N> {
    let mut older = [0.0; N];
    for j in 0..I - 1 {
        // RKV766e's tableau has zeros: skipping them leaves the same sums.
        let weight = weights[j];
        if weight == 0.0 {
            continue;
        }
        for (c, sum) in older.iter_mut().enumerate().take(coupled) {
            *sum += weight * k[j][c];
        }
    }
    let newest = h * weights[I - 1];
    let mut state = *y;
    for (c, sum) in older.iter().enumerate().take(coupled) {
        state[c] = (y[c] + h * sum) + newest * k[I - 1][c];
    }
    state
}

impl<const N: usize> Step<N> {
    fn new() -> Self {
        Self { k: [SVector::zeros(); DENSE_STAGES], y1: SVector::zeros(), error: SVector::zeros() }
    }

    /// The stages of a step of size `h` from `(t, y)`, where `k[0]` already holds `f(t, y)`.
    fn take<S: System<N>>(&mut self, system: &S, method: &Method, t: f64, y: &SVector<f64, N>, h: f64) {
        macro_rules! stages {
            ($($i:literal)*) => {$(
                let state = stage_state::<N, $i>(S::COUPLED, y, &self.k, &method.a[$i], h);
                self.k[$i] = system.derivative(t + method.c[$i] * h, &state);
            )*};
        }
        const _: () = assert!(STAGES == 10);
        stages!(1 2 3 4 5 6 7 8 9);
        let (mut solution, mut error) = ([0.0; N], [0.0; N]);
        for ((kj, bj), ej) in self.k[..STAGES].iter().zip(&method.b).zip(&method.e) {
            if *bj == 0.0 && *ej == 0.0 {
                continue;
            }
            for c in 0..N {
                solution[c] += bj * kj[c];
                error[c] += ej * kj[c];
            }
        }
        for c in 0..N {
            self.y1[c] = y[c] + h * solution[c];
            self.error[c] = h * error[c];
        }
    }

    /// Scaled RMS norm of the error estimate.
    fn error_norm(&self, y: &SVector<f64, N>, tolerances: &Tolerances) -> f64 {
        let sum: f64 = (0..N)
            .map(|i| {
                let scale = tolerances.absolute + tolerances.relative * y[i].abs().max(self.y1[i].abs());
                (self.error[i] / scale).powi(2)
            })
            .sum();
        (sum / N as f64).sqrt()
    }

    /// The derivative at the end of the step (the first extra stage, the next step's first).
    fn finish<S: System<N>>(&mut self, system: &S, t: f64, h: f64) {
        self.k[STAGES] = system.derivative(t + h, &self.y1);
    }

    /// The continuous extension: two more stages after `finish`.
    fn dense<S: System<N>>(
        &mut self,
        system: &S,
        method: &Method,
        t: f64,
        y: &SVector<f64, N>,
        h: f64,
    ) -> DenseStep<N> {
        let state = stage_state::<N, 11>(S::COUPLED, y, &self.k, &method.a[11], h);
        self.k[11] = system.derivative(t + method.c[11] * h, &state);
        let state = stage_state::<N, 12>(S::COUPLED, y, &self.k, &method.a[12], h);
        self.k[12] = system.derivative(t + method.c[12] * h, &state);
        // Stage by stage, each coefficient's sum in the stages' order, then scaled by h.
        let mut coefficients = [SVector::<f64, N>::zeros(); DENSE_DEGREE];
        for (weights, k) in method.dense.iter().zip(&self.k) {
            if weights.iter().all(|weight| *weight == 0.0) {
                continue;
            }
            for (coefficient, weight) in coefficients.iter_mut().zip(weights) {
                for c in 0..N {
                    coefficient[c] += weight * k[c];
                }
            }
        }
        for coefficient in &mut coefficients {
            *coefficient *= h;
        }
        DenseStep { t, h, end: t + h, start: *y, coefficients }
    }
}

/// Hairer's starting step size: one extra evaluation.
fn initial_step<S: System<N>, const N: usize>(
    system: &S,
    t: f64,
    y: &SVector<f64, N>,
    f: &SVector<f64, N>,
    tolerances: &Tolerances,
) -> f64 {
    let scale = y.map(|yi| tolerances.absolute + tolerances.relative * yi.abs());
    let rms = |v: &SVector<f64, N>| (v.component_div(&scale).norm_squared() / N as f64).sqrt();
    let (d0, d1) = (rms(y), rms(f));
    let h0 = if d0 < 1e-10 || d1 < 1e-10 { 1e-6 } else { 0.01 * d0 / d1 };
    let f1 = system.derivative(t + h0, &(y + f * h0));
    let d2 = rms(&(f1 - f)) / h0;
    let h1 = if d1.max(d2) <= 1e-15 { (h0 * 1e-3).max(1e-6) } else { (0.01 / d1.max(d2)).powf(1.0 / ERROR_ORDER) };
    (100.0 * h0).min(h1)
}

/// Integrates `system` from `(t0, y0)` to `end`: until component `end.watch` of the state falls to
/// `end.level` from above, or to `end.time`, whichever comes first; a step never crosses
/// `end.time`. When there is an `observer`, it is called with the dense output of every accepted
/// step (the last one may extend past the level's crossing). `y0[end.watch]` must be above the level.
pub fn integrate<S: System<N>, const N: usize>(
    system: &S,
    t0: f64,
    y0: SVector<f64, N>,
    end: End,
    tolerances: &Tolerances,
    observer: Option<&mut dyn FnMut(&DenseStep<N>)>,
) -> Result<Ending<N>, IntegrationError> {
    integrate_to_contact(system, t0, y0, end, tolerances, observer, None)
}

/// A contact event (a ground contact found on the extension), asked of each accepted step in
/// turn.
pub trait Contact<const N: usize> {
    /// Whether the step from `y0` at `t0` to `y1` at `t1` surely holds no contact, from its ends
    /// alone: then its dense output is not built for this event.
    fn clear(&mut self, t0: f64, y0: &SVector<f64, N>, t1: f64, y1: &SVector<f64, N>) -> bool;

    /// The first time in the step whose dense output is `step` at which the integration is to
    /// end, if any.
    fn first(&mut self, step: &DenseStep<N>) -> Option<f64>;
}

/// [`integrate`], ending also at the first time `contact` finds in a step (before the level's
/// crossing in the same step, if that comes later); the state there is the dense output's, and
/// the ending counts as at the level.
pub fn integrate_to_contact<S: System<N>, const N: usize>(
    system: &S,
    t0: f64,
    y0: SVector<f64, N>,
    end: End,
    tolerances: &Tolerances,
    mut observer: Option<&mut dyn FnMut(&DenseStep<N>)>,
    mut contact: Option<&mut dyn Contact<N>>,
) -> Result<Ending<N>, IntegrationError> {
    let method = &*METHOD;
    let mut stats = Stats::default();
    let (mut t, mut y) = (t0, y0);
    if t >= end.time {
        return Ok(Ending { at_level: false, t, state: y, stats });
    }
    let watch = end.watch;
    let mut step = Step::new();
    let mut piece = system.enter(&y);
    step.k[0] = system.derivative(t, &y);
    let mut h = initial_step(system, t, &y, &step.k[0], tolerances);
    stats.evaluations += 2;
    // ln of the previous accepted error, for the PI controller.
    let mut previous_ln_error: f64 = 1e-4_f64.ln();
    let mut rejected_last = false;
    loop {
        if stats.steps + stats.rejected >= tolerances.max_steps {
            return Err(IntegrationError::StepLimit { steps: stats.steps + stats.rejected, t });
        }
        if t + h <= t || h.is_nan() {
            return Err(IntegrationError::StepSizeUnderflow { t });
        }
        let last = t + h >= end.time;
        if last {
            h = end.time - t;
        }
        step.take(system, method, t, &y, h);
        stats.evaluations += STAGES as u32 - 1;
        let error = step.error_norm(&y, tolerances);
        if !error.is_finite() {
            stats.rejected += 1;
            rejected_last = true;
            h *= 0.1;
            continue;
        }
        let ln_error = error.ln();
        if error > 1.0 {
            stats.rejected += 1;
            rejected_last = true;
            h /= MAX_SHRINK.min((ALPHA * ln_error).exp() / SAFETY);
            continue;
        }
        step.finish(system, t, h);
        stats.evaluations += 1;
        let factor = ((ALPHA * ln_error - BETA * previous_ln_error).exp() / SAFETY).clamp(1.0 / MAX_GROWTH, MAX_SHRINK);
        let mut next = h / factor;
        if rejected_last {
            next = next.min(h);
        }
        previous_ln_error = ln_error.max(1e-4_f64.ln());
        rejected_last = false;
        let exit = piece.and_then(|piece| Some((piece.component, piece.exit(&step.y1, &end)?)));
        let crossed = step.y1[watch] <= end.level;
        let clear = contact.as_mut().is_none_or(|contact| contact.clear(t, &y, t + h, &step.y1));
        if crossed || exit.is_some() || observer.is_some() || !clear {
            let mut dense = step.dense(system, method, t, &y, h);
            stats.evaluations += (DENSE_STAGES - STAGES) as u32 - 1;
            // Where the step left its piece: it is valid only up to there.
            let (reach, exit) = match exit {
                Some((component, (bound, rising))) => {
                    let theta = crossing_fraction(&dense, component, bound, rising, 1.0);
                    (theta, Some((component, bound, t + theta * h)))
                }
                None => (1.0, None),
            };
            if let Some((_, _, at)) = exit {
                if at <= t {
                    // It turned back to the bound it started on (an apex there): a shorter step.
                    stats.rejected += 1;
                    rejected_last = true;
                    h *= 0.5;
                    continue;
                }
                dense = dense.until(at);
            }
            stats.steps += 1;
            let crossed = if exit.is_some() { dense.component_at_fraction(watch, reach) <= end.level } else { crossed };
            if let Some(observe) = observer.as_mut() {
                observe(&dense);
            }
            let touched = if clear { None } else { contact.as_mut().and_then(|contact| contact.first(&dense)) };
            let level =
                if crossed { Some(locate_crossing(system, &dense, watch, end.level, reach, stats)?) } else { None };
            match (touched, level) {
                (Some(at), level) if level.is_none_or(|level| at < level.t) => {
                    return contact_ending(&dense, at, stats);
                }
                (_, Some(level)) => return Ok(level),
                _ => {}
            }
            if let Some((component, bound, at)) = exit {
                // On to the next piece from the bound, with the step size the controller proposed.
                let mut state = dense.state_at(at);
                state[component] = bound;
                piece = system.enter(&state);
                step.k[0] = system.derivative(at, &state);
                stats.evaluations += 1;
                (t, y, h) = (at, state, next);
                continue;
            }
        } else {
            stats.steps += 1;
        }
        if last {
            return Ok(Ending { at_level: false, t: end.time, state: step.y1, stats });
        }
        t += h;
        y = step.y1;
        step.k[0] = step.k[STAGES];
        h = next;
    }
}

/// The fraction of `step`, up to `reach`, at which component `watch` falls to `level` (rises to it
/// when `rising`): regula falsi (Illinois) on the dense output.
fn crossing_fraction<const N: usize>(step: &DenseStep<N>, watch: usize, level: f64, rising: bool, reach: f64) -> f64 {
    let sign = if rising { -1.0 } else { 1.0 };
    let above = |theta: f64| sign * (step.component_at_fraction(watch, theta) - level);
    let (mut a, mut b) = (0.0_f64, reach);
    let (mut fa, mut fb) = (above(a), above(b));
    let mut side = 0;
    for _ in 0..100 {
        if fb == 0.0 || (b - a) <= 1e-15 {
            break;
        }
        let c = (a * fb - b * fa) / (fb - fa);
        let fc = above(c);
        if fc > 0.0 {
            (a, fa) = (c, fc);
            if side == -1 {
                fb *= 0.5;
            }
            side = -1;
        } else {
            (b, fb) = (c, fc);
            if side == 1 {
                fa *= 0.5;
            }
            side = 1;
        }
        if fc.abs() <= f64::EPSILON * ((step.start[watch] - level).abs() + 1.0) * 1e-3 {
            break;
        }
    }
    b
}

/// Finds where component `watch` falls to `level` inside `step`, up to the fraction `reach` of it
/// ([`crossing_fraction`]), then refines it with one Newton correction in time from the
/// derivative there. (A full-order partial step to the root, tried, changed the result by under
/// 1e-12 s: the extension is as accurate as the steps are.)
fn locate_crossing<S: System<N>, const N: usize>(
    system: &S,
    step: &DenseStep<N>,
    watch: usize,
    level: f64,
    reach: f64,
    mut stats: Stats,
) -> Result<Ending<N>, IntegrationError> {
    let h = crossing_fraction(step, watch, level, false, reach) * step.h;
    let state = step.state_at(step.t + h);
    let derivative = system.derivative(step.t + h, &state);
    stats.evaluations += 1;
    let correction = if derivative[watch] != 0.0 { -(state[watch] - level) / derivative[watch] } else { 0.0 };
    let t = step.t + h + correction;
    let mut state = state + derivative * correction;
    state[watch] = level;
    if state.iter().all(|v| v.is_finite()) && t.is_finite() {
        Ok(Ending { at_level: true, t, state, stats })
    } else {
        Err(IntegrationError::NonFinite { t })
    }
}

/// The ending at a contact found at `t` inside `step`.
fn contact_ending<const N: usize>(step: &DenseStep<N>, t: f64, stats: Stats) -> Result<Ending<N>, IntegrationError> {
    let state = step.state_at(t);
    if state.iter().all(|v| v.is_finite()) && t.is_finite() {
        Ok(Ending { at_level: true, t, state, stats })
    } else {
        Err(IntegrationError::NonFinite { t })
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::Vector2;

    use super::*;

    /// y'' = -y: y = cos t, crossing zero at pi / 2.
    struct Oscillator;

    impl System<2> for Oscillator {
        fn derivative(&self, _t: f64, y: &SVector<f64, 2>) -> SVector<f64, 2> {
            Vector2::new(y[1], -y[0])
        }
    }

    /// y' = -y + t: y = t - 1 + 2 e^{-t}, crossing ... never; used for dense output accuracy.
    struct Decay;

    impl System<2> for Decay {
        fn derivative(&self, t: f64, y: &SVector<f64, 2>) -> SVector<f64, 2> {
            Vector2::new(-y[0] + t, -1.0)
        }
    }

    /// A clock `y0` running at `rate` and `y1' = max(0, 1/2 - y0)`, whose slope jumps at
    /// `y0 = 1/2`: from 1 down to 0 or from 0 up to 1, `y1` ends at 1/8. With `pieces` the system
    /// tells the integrator about the kink.
    struct Kink {
        rate: f64,
        pieces: bool,
        below: std::cell::Cell<bool>,
    }

    impl System<2> for Kink {
        fn derivative(&self, _t: f64, y: &SVector<f64, 2>) -> SVector<f64, 2> {
            let below = if self.pieces { self.below.get() } else { y[0] < 0.5 };
            Vector2::new(self.rate, if below { 0.5 - y[0] } else { 0.0 })
        }

        fn enter(&self, y: &SVector<f64, 2>) -> Option<Piece> {
            if !self.pieces {
                return None;
            }
            let below = y[0] < 0.5 || (y[0] == 0.5 && self.rate < 0.0);
            self.below.set(below);
            let (below, above) = if below { (f64::NEG_INFINITY, 0.5) } else { (0.5, f64::INFINITY) };
            Some(Piece { component: 0, below, above })
        }
    }

    #[test]
    fn a_kink_of_a_piecewise_derivative_ends_a_step_instead_of_rejecting_steps_around_it() {
        for (rate, start, end) in [(-1.0, 1.0, End::at_zero(0)), (1.0, 0.0, End { watch: 0, level: -1.0, time: 1.0 })] {
            let solve = |pieces: bool| {
                let system = Kink { rate, pieces, below: std::cell::Cell::new(false) };
                let mut ends = Vec::new();
                let ending = integrate(
                    &system,
                    0.0,
                    Vector2::new(start, 0.0),
                    end,
                    &Tolerances::default(),
                    Some(&mut |step: &DenseStep<2>| ends.push(step.end())),
                )
                .unwrap();
                (ending, ends)
            };
            let ((pieces, ends), (smooth, _)) = (solve(true), solve(false));
            // The dense output's weights reach 2e4, so the restart holds to about 1e-12.
            assert!((pieces.state[1] - 0.125).abs() < 1e-11, "{rate}: {}", pieces.state[1]);
            assert!((pieces.t - 1.0).abs() < 1e-13, "{rate}: {}", pieces.t);
            assert_eq!(pieces.stats.rejected, 0, "{rate}");
            assert!(ends.iter().any(|&t| (t - 0.5).abs() < 1e-13), "{rate}: a step ends at the kink: {ends:?}");
            assert!(smooth.stats.rejected > 0 && smooth.stats.evaluations > pieces.stats.evaluations, "{rate}");
        }
    }

    /// `sum_i weights[i] c_i^(k - 1)`, which is `1 / k` up to the order of the weights.
    fn quadrature(weights: &[f64], k: i32) -> f64 {
        weights.iter().zip(&METHOD.c).map(|(w, c)| w * c.powi(k - 1)).sum()
    }

    #[test]
    fn the_tableau_has_the_orders_it_claims() {
        let method = &*METHOD;
        for (row, c) in method.a.iter().zip(&method.c) {
            assert!((row.iter().sum::<f64>() - c).abs() < 1e-13);
        }
        let lower: Vec<f64> = method.b.iter().zip(&method.e).map(|(b, e)| b - e).collect();
        for k in 1..=7 {
            assert!((quadrature(&method.b, k) - 1.0 / f64::from(k)).abs() < 1e-13, "order 7, k = {k}");
        }
        for k in 1..=6 {
            assert!((quadrature(&lower, k) - 1.0 / f64::from(k)).abs() < 1e-13, "order 6, k = {k}");
        }
        assert!((quadrature(&method.b, 8) - 1.0 / 8.0).abs() > 1e-7, "the pair is not of order 8");
        // The first extra stage is the derivative at the step's end: the next step's first.
        assert_eq!(method.c[STAGES], 1.0);
        assert_eq!(&method.a[STAGES][..STAGES], &method.b[..]);
        // The continuous extension is of order 6 and ends at the solution.
        for theta in [0.25, 0.5, 0.8, 1.0] {
            let weights: Vec<f64> = method
                .dense
                .iter()
                .map(|powers| powers.iter().rev().fold(0.0, |sum, p| p + sum * theta) * theta)
                .collect();
            for k in 1..=6 {
                let expected = theta.powi(k) / f64::from(k);
                // Its weights reach 2e4 in size, so their sums hold to about 1e-12 only.
                assert!((quadrature(&weights, k) - expected).abs() < 1e-11, "theta {theta}, k = {k}");
            }
            if theta == 1.0 {
                for (w, b) in weights.iter().zip(method.b.iter().chain([0.0; 3].iter())) {
                    assert!((w - b).abs() < 1e-11);
                }
            }
        }
    }

    #[test]
    fn finds_the_zero_of_cosine_at_half_pi() {
        let crossing =
            integrate(&Oscillator, 0.0, Vector2::new(1.0, 0.0), End::at_zero(0), &Tolerances::default(), None).unwrap();
        assert!((crossing.t - std::f64::consts::FRAC_PI_2).abs() < 1e-10, "{}", crossing.t);
        assert!((crossing.state[1] + 1.0).abs() < 1e-9);
        assert!(crossing.stats.steps > 3);
    }

    #[test]
    fn the_dense_output_follows_the_exact_solution() {
        // The second component runs from 3 down to zero at t = 3.
        let mut worst: f64 = 0.0;
        let mut check = |step: &DenseStep<2>| {
            for i in 0..=10 {
                let t = step.start() + (step.end() - step.start()) * f64::from(i) / 10.0;
                let exact = t - 1.0 + 2.0 * (-t).exp();
                worst = worst.max((step.state_at(t)[0] - exact).abs());
            }
        };
        let crossing =
            integrate(&Decay, 0.0, Vector2::new(1.0, 3.0), End::at_zero(1), &Tolerances::default(), Some(&mut check))
                .unwrap();
        assert!((crossing.t - 3.0).abs() < 1e-12);
        assert!(worst < 1e-8, "dense output error {worst}");
    }

    #[test]
    fn tightening_the_tolerance_converges() {
        let error = |relative: f64| {
            let tolerances = Tolerances { relative, absolute: relative, ..Tolerances::default() };
            let crossing =
                integrate(&Oscillator, 0.0, Vector2::new(1.0, 0.0), End::at_zero(0), &tolerances, None).unwrap();
            (crossing.state[1] + 1.0).abs()
        };
        assert!(error(1e-10) < error(1e-6));
        assert!(error(1e-6) < error(1e-3));
    }

    #[test]
    fn an_integration_ends_exactly_at_its_end_time_or_where_the_level_is_reached() {
        let tolerances = Tolerances::default();
        let to_time = End { watch: 0, level: -2.0, time: 1.0 };
        let ending = integrate(&Oscillator, 0.0, Vector2::new(1.0, 0.0), to_time, &tolerances, None).unwrap();
        assert!(!ending.at_level);
        assert_eq!(ending.t, 1.0);
        assert!((ending.state[0] - 1f64.cos()).abs() < 1e-10);
        // cos t falls to 0.5 at pi / 3, before the end time.
        let to_level = End { watch: 0, level: 0.5, time: 2.0 };
        let ending = integrate(&Oscillator, 0.0, Vector2::new(1.0, 0.0), to_level, &tolerances, None).unwrap();
        assert!(ending.at_level);
        assert!((ending.t - std::f64::consts::FRAC_PI_3).abs() < 1e-10, "{}", ending.t);
        assert_eq!(ending.state[0], 0.5);
        // Nothing to do when the start is the end.
        let ending = integrate(&Oscillator, 2.0, Vector2::new(1.0, 0.0), to_level, &tolerances, None).unwrap();
        assert_eq!((ending.at_level, ending.t, ending.stats.steps), (false, 2.0, 0));
    }

    #[test]
    fn the_step_limit_turns_a_runaway_into_an_error() {
        let tolerances = Tolerances { max_steps: 3, ..Tolerances::default() };
        let result = integrate(&Oscillator, 0.0, Vector2::new(1.0, 0.0), End::at_zero(0), &tolerances, None);
        assert!(matches!(result, Err(IntegrationError::StepLimit { .. })));
    }
}
