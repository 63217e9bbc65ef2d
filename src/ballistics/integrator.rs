//! Adaptive Dormand-Prince 5(4) with dense output and zero-crossing location.
//!
//! The method of Dormand and Prince (1980) with Hairer's PI step-size control and his
//! fourth-order continuous extension (Hairer, Norsett, Wanner, *Solving ODEs I*, II.6 and the
//! code `dopri5`). States are fixed-size vectors on the stack: a step allocates nothing.

use nalgebra::SVector;

/// A system of first-order ODEs y' = f(t, y).
pub trait System<const N: usize> {
    /// The derivative f(t, y).
    fn derivative(&self, t: f64, y: &SVector<f64, N>) -> SVector<f64, N>;
}

/// Error tolerances and the work limit of one integration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerances {
    /// Relative tolerance per component.
    pub relative: f64,
    /// Absolute tolerance per component (in the component's unit).
    pub absolute: f64,
    /// Accepted plus rejected steps before the integration gives up.
    pub max_steps: usize,
}

impl Default for Tolerances {
    fn default() -> Self {
        Self { relative: 1e-9, absolute: 1e-9, max_steps: 100_000 }
    }
}

/// Work done by one integration.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Stats {
    /// Accepted steps.
    pub steps: usize,
    /// Rejected steps.
    pub rejected: usize,
    /// Evaluations of the derivative.
    pub evaluations: usize,
}

/// Why an integration stopped without an answer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum IntegrationError {
    /// The step limit was reached at time `t`.
    StepLimit { steps: usize, t: f64 },
    /// The step size fell below what the time's precision can represent.
    StepSizeUnderflow { t: f64 },
    /// The state or its derivative stopped being finite.
    NonFinite { t: f64 },
}

/// The continuous extension of one accepted step over `[t, t + h]`.
#[derive(Debug, Clone, Copy)]
pub struct DenseStep<const N: usize> {
    t: f64,
    h: f64,
    coefficients: [SVector<f64, N>; 5],
}

impl<const N: usize> DenseStep<N> {
    /// Start of the step.
    pub fn start(&self) -> f64 {
        self.t
    }

    /// End of the step.
    pub fn end(&self) -> f64 {
        self.t + self.h
    }

    /// The interpolated state at `t` (meant for `t` inside the step).
    pub fn state_at(&self, t: f64) -> SVector<f64, N> {
        let theta = (t - self.t) / self.h;
        let theta1 = 1.0 - theta;
        let [r1, r2, r3, r4, r5] = &self.coefficients;
        r1 + (r2 + (r3 + (r4 + r5 * theta1) * theta) * theta1) * theta
    }

    fn component_at_fraction(&self, i: usize, theta: f64) -> f64 {
        let theta1 = 1.0 - theta;
        let [r1, r2, r3, r4, r5] = &self.coefficients;
        r1[i] + theta * (r2[i] + theta1 * (r3[i] + theta * (r4[i] + theta1 * r5[i])))
    }
}

/// Where and when the watched component reached zero.
#[derive(Debug, Clone, Copy)]
pub struct Crossing<const N: usize> {
    /// Time of the crossing.
    pub t: f64,
    /// State at the crossing (the watched component is zero to rounding).
    pub state: SVector<f64, N>,
    /// Work done.
    pub stats: Stats,
}

// Dormand-Prince 5(4) coefficients.
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// Dense output coefficients.
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;
// Step-size control (Hairer's defaults).
const SAFETY: f64 = 0.9;
const BETA: f64 = 0.04;
const EXPONENT: f64 = 0.2 - BETA * 0.75;
const MAX_SHRINK: f64 = 5.0;
const MAX_GROWTH: f64 = 10.0;

/// One Dormand-Prince step's stages.
struct Stages<const N: usize> {
    y1: SVector<f64, N>,
    k: [SVector<f64, N>; 7],
}

fn stages<S: System<N>, const N: usize>(
    system: &S,
    t: f64,
    y: &SVector<f64, N>,
    k1: &SVector<f64, N>,
    h: f64,
) -> Stages<N> {
    let k2 = system.derivative(t + C2 * h, &(y + k1 * (h * A21)));
    let k3 = system.derivative(t + C3 * h, &(y + (k1 * A31 + k2 * A32) * h));
    let k4 = system.derivative(t + C4 * h, &(y + (k1 * A41 + k2 * A42 + k3 * A43) * h));
    let k5 = system.derivative(t + C5 * h, &(y + (k1 * A51 + k2 * A52 + k3 * A53 + k4 * A54) * h));
    let k6 = system.derivative(t + h, &(y + (k1 * A61 + k2 * A62 + k3 * A63 + k4 * A64 + k5 * A65) * h));
    let y1 = y + (k1 * A71 + k3 * A73 + k4 * A74 + k5 * A75 + k6 * A76) * h;
    let k7 = system.derivative(t + h, &y1);
    Stages { y1, k: [*k1, k2, k3, k4, k5, k6, k7] }
}

impl<const N: usize> Stages<N> {
    /// Scaled RMS norm of the embedded error estimate.
    fn error_norm(&self, y: &SVector<f64, N>, h: f64, tolerances: &Tolerances) -> f64 {
        let [k1, _, k3, k4, k5, k6, k7] = &self.k;
        let error = (k1 * E1 + k3 * E3 + k4 * E4 + k5 * E5 + k6 * E6 + k7 * E7) * h;
        let sum: f64 = (0..N)
            .map(|i| {
                let scale = tolerances.absolute + tolerances.relative * y[i].abs().max(self.y1[i].abs());
                (error[i] / scale).powi(2)
            })
            .sum();
        (sum / N as f64).sqrt()
    }

    fn dense(&self, t: f64, y: &SVector<f64, N>, h: f64) -> DenseStep<N> {
        let [k1, _, k3, k4, k5, k6, k7] = &self.k;
        let difference = self.y1 - y;
        let spline = k1 * h - difference;
        DenseStep {
            t,
            h,
            coefficients: [
                *y,
                difference,
                spline,
                difference - k7 * h - spline,
                (k1 * D1 + k3 * D3 + k4 * D4 + k5 * D5 + k6 * D6 + k7 * D7) * h,
            ],
        }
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
    let h1 = if d1.max(d2) <= 1e-15 { (h0 * 1e-3).max(1e-6) } else { (0.01 / d1.max(d2)).powf(0.2) };
    (100.0 * h0).min(h1)
}

/// Integrates `system` from `(t0, y0)` until component `watch` of the state reaches zero from
/// above. When there is an `observer`, it is called with the dense output of every accepted
/// step (the last one extends past the crossing). `y0[watch]` must be positive.
pub fn integrate_to_zero<S: System<N>, const N: usize>(
    system: &S,
    t0: f64,
    y0: SVector<f64, N>,
    watch: usize,
    tolerances: &Tolerances,
    mut observer: Option<&mut dyn FnMut(&DenseStep<N>)>,
) -> Result<Crossing<N>, IntegrationError> {
    let mut stats = Stats::default();
    let (mut t, mut y) = (t0, y0);
    let mut k1 = system.derivative(t, &y);
    let mut h = initial_step(system, t, &y, &k1, tolerances);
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
        let stage = stages(system, t, &y, &k1, h);
        stats.evaluations += 6;
        let error = stage.error_norm(&y, h, tolerances);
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
            h /= MAX_SHRINK.min((EXPONENT * ln_error).exp() / SAFETY);
            continue;
        }
        stats.steps += 1;
        let crossed = stage.y1[watch] <= 0.0;
        if crossed || observer.is_some() {
            let dense = stage.dense(t, &y, h);
            if let Some(observe) = observer.as_mut() {
                observe(&dense);
            }
            if crossed {
                return locate_crossing(system, &dense, &y, &k1, watch, stats);
            }
        }
        let factor =
            ((EXPONENT * ln_error - BETA * previous_ln_error).exp() / SAFETY).clamp(1.0 / MAX_GROWTH, MAX_SHRINK);
        let mut next = h / factor;
        if rejected_last {
            next = next.min(h);
        }
        previous_ln_error = ln_error.max(1e-4_f64.ln());
        rejected_last = false;
        t += h;
        y = stage.y1;
        k1 = stage.k[6];
        h = next;
    }
}

/// Finds the zero of component `watch` inside `step` by regula falsi (Illinois) on the dense
/// output, then recomputes the state there with a full-order partial step and one Newton
/// correction in time.
fn locate_crossing<S: System<N>, const N: usize>(
    system: &S,
    step: &DenseStep<N>,
    y: &SVector<f64, N>,
    k1: &SVector<f64, N>,
    watch: usize,
    mut stats: Stats,
) -> Result<Crossing<N>, IntegrationError> {
    let (mut a, mut b) = (0.0_f64, 1.0_f64);
    let (mut fa, mut fb) = (step.component_at_fraction(watch, a), step.component_at_fraction(watch, b));
    let mut side = 0;
    for _ in 0..100 {
        if fb == 0.0 || (b - a) <= 1e-15 {
            break;
        }
        let c = (a * fb - b * fa) / (fb - fa);
        let fc = step.component_at_fraction(watch, c);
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
        if fc.abs() <= f64::EPSILON * (y[watch].abs() + 1.0) * 1e-3 {
            break;
        }
    }
    let h = b * step.h;
    let state = stages(system, step.t, y, k1, h).y1;
    let derivative = system.derivative(step.t + h, &state);
    stats.evaluations += 7;
    let correction = if derivative[watch] != 0.0 { -state[watch] / derivative[watch] } else { 0.0 };
    let t = step.t + h + correction;
    let mut state = state + derivative * correction;
    state[watch] = 0.0;
    if state.iter().all(|v| v.is_finite()) && t.is_finite() {
        Ok(Crossing { t, state, stats })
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

    #[test]
    fn finds_the_zero_of_cosine_at_half_pi() {
        let crossing =
            integrate_to_zero(&Oscillator, 0.0, Vector2::new(1.0, 0.0), 0, &Tolerances::default(), None).unwrap();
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
            integrate_to_zero(&Decay, 0.0, Vector2::new(1.0, 3.0), 1, &Tolerances::default(), Some(&mut check))
                .unwrap();
        assert!((crossing.t - 3.0).abs() < 1e-12);
        assert!(worst < 1e-8, "dense output error {worst}");
    }

    #[test]
    fn tightening_the_tolerance_converges() {
        let error = |relative: f64| {
            let tolerances = Tolerances { relative, absolute: relative, ..Tolerances::default() };
            let crossing = integrate_to_zero(&Oscillator, 0.0, Vector2::new(1.0, 0.0), 0, &tolerances, None).unwrap();
            (crossing.state[1] + 1.0).abs()
        };
        assert!(error(1e-10) < error(1e-6));
        assert!(error(1e-6) < error(1e-3));
    }

    #[test]
    fn the_step_limit_turns_a_runaway_into_an_error() {
        let tolerances = Tolerances { max_steps: 3, ..Tolerances::default() };
        let result = integrate_to_zero(&Oscillator, 0.0, Vector2::new(1.0, 0.0), 0, &tolerances, None);
        assert!(matches!(result, Err(IntegrationError::StepLimit { .. })));
    }
}
