//! The bivariate normal distribution of an impact point: error ellipses, the probability of
//! landing inside a circle, and the circular error probable (CEP).
//!
//! The probability inside a circle is computed exactly (to about 1e-12) rather than with the
//! rule of thumb `CEP50 ~ 0.59 (sx + sy)`, which is off by up to 15 % for an elongated ellipse
//! and ignores an offset between the mean and the circle's centre. In the ellipse's principal
//! axes, with standard deviations `s1 >= s2` and the mean at `(m1, m2)` from the centre,
//!
//! ```text
//! P(r) = E over y2 of [ Phi((rho - m1) / s1) - Phi((-rho - m1) / s1) ],  rho = sqrt(r^2 - y2^2)
//! ```
//!
//! is integrated over the narrower axis, restricted to 9 of its standard deviations around the
//! mean, with the substitution `y2 = r sin(b)` (which removes the square-root singularity at the
//! circle's edge), by 64-point Gauss-Legendre quadrature: the integrand is then smooth, and the
//! rule is accurate to about 1e-14 from near-circular to 1:10,000 ellipses and for means from the
//! centre to far outside the circle (checked against 3200-point composite rules). A degenerate
//! ellipse (`s2 = 0`, a line, as a pure timing error gives) has a closed form. The CEP is the root
//! of `P(r) = p`, found by Brent's method from a bracket around an estimate.

use std::sync::OnceLock;

use nalgebra::{Matrix2, Vector2};

/// An error ellipse: the set of points within `k` standard deviations (Mahalanobis distance) of
/// the mean.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ellipse {
    /// Semi-major axis, m.
    pub semi_major_m: f64,
    /// Semi-minor axis, m.
    pub semi_minor_m: f64,
    /// Bearing of the major axis, degrees true in `[0, 180)`.
    pub orientation_deg: f64,
    /// Probability that a normally distributed impact falls inside: `1 - exp(-k^2 / 2)`.
    pub probability: f64,
}

/// The principal axes of a 2x2 covariance: standard deviations along the major and minor axes
/// and the unit vector of the major axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Principal {
    /// Standard deviation along the major axis, m.
    pub major_sigma_m: f64,
    /// Standard deviation along the minor axis, m.
    pub minor_sigma_m: f64,
    /// Unit vector (east, north) of the major axis.
    pub major_axis: Vector2<f64>,
}

impl Principal {
    /// The principal axes of the symmetric `covariance` (negative eigenvalues from rounding are
    /// taken as zero). A circular covariance has its major axis toward the east.
    pub fn of(covariance: &Matrix2<f64>) -> Self {
        let (a, b, c) = (covariance[(0, 0)], 0.5 * (covariance[(0, 1)] + covariance[(1, 0)]), covariance[(1, 1)]);
        let middle = 0.5 * (a + c);
        let radius = (0.5 * (a - c)).hypot(b);
        let angle = 0.5 * (2.0 * b).atan2(a - c);
        Self {
            major_sigma_m: (middle + radius).max(0.0).sqrt(),
            minor_sigma_m: (middle - radius).max(0.0).sqrt(),
            major_axis: Vector2::new(angle.cos(), angle.sin()),
        }
    }

    /// The `k`-sigma error ellipse.
    pub fn ellipse(&self, k: f64) -> Ellipse {
        let bearing = self.major_axis.x.atan2(self.major_axis.y).to_degrees().rem_euclid(180.0);
        Ellipse {
            semi_major_m: k * self.major_sigma_m,
            semi_minor_m: k * self.minor_sigma_m,
            orientation_deg: if bearing >= 180.0 { 0.0 } else { bearing },
            probability: -(-0.5 * k * k).exp_m1(),
        }
    }
}

/// The probability that a point distributed as N(`mean`, `covariance`) lies within `radius` of
/// `center`.
pub fn probability_in_circle(mean: Vector2<f64>, covariance: &Matrix2<f64>, center: Vector2<f64>, radius: f64) -> f64 {
    Circle::new(mean, covariance, center).probability(radius)
}

/// The radius of the circle around `center` that holds a point distributed as N(`mean`,
/// `covariance`) with probability `p` (in (0, 1)): the CEP for that probability. With a zero
/// covariance it is the distance from `center` to `mean`.
pub fn circular_error_probable(mean: Vector2<f64>, covariance: &Matrix2<f64>, center: Vector2<f64>, p: f64) -> f64 {
    Circle::new(mean, covariance, center).radius_for(p)
}

/// A normal distribution seen from a circle's centre, in its principal axes.
struct Circle {
    s1: f64,
    s2: f64,
    m1: f64,
    m2: f64,
}

/// Half-width of the integration range along the narrow axis, in its standard deviations.
const RANGE_SIGMAS: f64 = 9.0;
/// Below this ratio of minor to major standard deviation the ellipse counts as a line.
const LINE_RATIO: f64 = 1e-9;

impl Circle {
    fn new(mean: Vector2<f64>, covariance: &Matrix2<f64>, center: Vector2<f64>) -> Self {
        let principal = Principal::of(covariance);
        let u1 = principal.major_axis;
        let offset = mean - center;
        Self {
            s1: principal.major_sigma_m,
            s2: principal.minor_sigma_m,
            m1: offset.dot(&u1),
            m2: offset.x * -u1.y + offset.y * u1.x,
        }
    }

    fn distance(&self) -> f64 {
        self.m1.hypot(self.m2)
    }

    /// P(|X - center| <= r).
    fn probability(&self, r: f64) -> f64 {
        let Self { s1, s2, m1, m2 } = *self;
        if r.is_nan() || r <= 0.0 {
            return 0.0;
        }
        if s1 == 0.0 {
            return if self.distance() <= r { 1.0 } else { 0.0 };
        }
        // Given y2, the probability that |y1| <= rho.
        let across = |rho: f64| normal_interval((-rho - m1) / s1, (rho - m1) / s1);
        if s2 <= LINE_RATIO * s1 {
            return if m2.abs() < r { across((r * r - m2 * m2).sqrt()) } else { 0.0 };
        }
        let lo = ((m2 - RANGE_SIGMAS * s2) / r).clamp(-1.0, 1.0).asin();
        let hi = ((m2 + RANGE_SIGMAS * s2) / r).clamp(-1.0, 1.0).asin();
        if lo >= hi {
            return 0.0;
        }
        let integrand = |b: f64| {
            let (sin, cos) = b.sin_cos();
            let rho = r * cos;
            let z = (r * sin - m2) / s2;
            rho / s2 * normal_pdf(z) * across(rho)
        };
        gauss_legendre(&integrand, lo, hi).clamp(0.0, 1.0)
    }

    /// The radius with P(r) = p.
    fn radius_for(&self, p: f64) -> f64 {
        let distance = self.distance();
        if self.s1 == 0.0 {
            return distance;
        }
        let k = (-2.0 * (-p).ln_1p()).sqrt();
        // A circular normal with the larger standard deviation spreads at least as far, so the
        // circle of radius `hi` holds at least p.
        let hi = distance + self.s1 * k;
        let tolerance = 1e-10 * hi;
        let g = |r: f64| self.probability(r) - p;
        // An estimate (exact for a centred circular normal), bracketed by steps of 15 %.
        let rms = (0.5 * (self.s1 * self.s1 + self.s2 * self.s2)).sqrt();
        let guess = distance.hypot(rms * k).min(hi);
        let (mut a, mut fa) = (guess, g(guess));
        let upward = fa < 0.0;
        let (mut b, mut fb) = (a, fa);
        // P(0) = 0 < p below, P(hi) >= p above (forced, against rounding): the walk ends.
        for _ in 0..1000 {
            if fb == 0.0 || fb.signum() != fa.signum() {
                break;
            }
            (a, fa) = (b, fb);
            b = if upward { (b * 1.15).min(hi) } else { b / 1.15 };
            fb = if b == hi { g(hi).max(0.0) } else { g(b) };
        }
        brent(g, (a, fa), (b, fb), tolerance)
    }
}

/// The standard normal density.
fn normal_pdf(z: f64) -> f64 {
    const INV_SQRT_2PI: f64 = 0.398_942_280_401_432_7;
    INV_SQRT_2PI * (-0.5 * z * z).exp()
}

/// P(lo < Z < hi) for a standard normal Z, without cancellation in either tail.
pub(crate) fn normal_interval(lo: f64, hi: f64) -> f64 {
    if lo >= hi {
        return 0.0;
    }
    let upper_tail = |x: f64| 0.5 * libm::erfc(x * std::f64::consts::FRAC_1_SQRT_2);
    if lo >= 0.0 {
        upper_tail(lo) - upper_tail(hi)
    } else if hi <= 0.0 {
        upper_tail(-hi) - upper_tail(-lo)
    } else {
        1.0 - upper_tail(-lo) - upper_tail(hi)
    }
}

/// Number of Gauss-Legendre nodes.
const NODES: usize = 64;

/// Nodes in (0, 1) and weights of the Gauss-Legendre rule on [-1, 1] (the rule is symmetric),
/// computed once by Newton's iteration on the Legendre polynomial.
fn legendre_rule() -> &'static [(f64, f64); NODES / 2] {
    static RULE: OnceLock<[(f64, f64); NODES / 2]> = OnceLock::new();
    RULE.get_or_init(|| {
        let n = NODES as f64;
        let mut rule = [(0.0, 0.0); NODES / 2];
        for (i, node) in rule.iter_mut().enumerate() {
            let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n + 0.5)).cos();
            let mut derivative = 1.0;
            for _ in 0..100 {
                let (mut p0, mut p1) = (1.0, x);
                for k in 2..=NODES {
                    let k = k as f64;
                    (p0, p1) = (p1, ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k);
                }
                derivative = n * (x * p1 - p0) / (x * x - 1.0);
                let dx = p1 / derivative;
                x -= dx;
                if dx.abs() < 1e-16 {
                    break;
                }
            }
            *node = (x, 2.0 / ((1.0 - x * x) * derivative * derivative));
        }
        rule
    })
}

/// The integral of `f` over `[a, b]` by the 64-point Gauss-Legendre rule.
fn gauss_legendre(f: &dyn Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    let (center, half) = (0.5 * (a + b), 0.5 * (b - a));
    let sum: f64 = legendre_rule().iter().map(|&(x, w)| w * (f(center - half * x) + f(center + half * x))).sum();
    sum * half
}

/// Brent's method for a root of `f` between `a` and `b`, given with their values `f(a)` and
/// `f(b)` of opposite signs (or one of them zero); if they do not bracket a root, the end nearer
/// to one in value is returned.
pub(crate) fn brent(mut f: impl FnMut(f64) -> f64, a: (f64, f64), b: (f64, f64), tolerance: f64) -> f64 {
    let ((mut a, mut fa), (mut b, mut fb)) = (a, b);
    if fa == 0.0 {
        return a;
    }
    if fb == 0.0 || fa.signum() == fb.signum() {
        return if fa.abs() < fb.abs() { a } else { b };
    }
    let (mut c, mut fc) = (b, fb);
    let (mut d, mut e) = (b - a, b - a);
    for _ in 0..200 {
        if fb.signum() == fc.signum() {
            (c, fc) = (a, fa);
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            (a, fa) = (b, fb);
            (b, fb) = (c, fc);
            (c, fc) = (a, fa);
        }
        let tol = 2.0 * f64::EPSILON * b.abs() + 0.5 * tolerance;
        let half = 0.5 * (c - b);
        if half.abs() <= tol || fb == 0.0 {
            return b;
        }
        if e.abs() >= tol && fa.abs() > fb.abs() {
            let s = fb / fa;
            let (mut p, mut q) = if a == c {
                (2.0 * half * s, 1.0 - s)
            } else {
                let (q0, r) = (fa / fc, fb / fc);
                (s * (2.0 * half * q0 * (q0 - r) - (b - a) * (r - 1.0)), (q0 - 1.0) * (r - 1.0) * (s - 1.0))
            };
            if p > 0.0 {
                q = -q;
            }
            p = p.abs();
            if 2.0 * p < (3.0 * half * q - (tol * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = half;
                e = d;
            }
        } else {
            d = half;
            e = d;
        }
        (a, fa) = (b, fb);
        b += if d.abs() > tol { d } else { tol.copysign(half) };
        fb = f(b);
    }
    b
}

#[cfg(test)]
mod tests {
    use super::*;

    fn diagonal(sx: f64, sy: f64) -> Matrix2<f64> {
        Matrix2::new(sx * sx, 0.0, 0.0, sy * sy)
    }

    /// P(|X| <= r) by direct 2D quadrature in polar coordinates, for checking: Simpson's rule
    /// in the radius, the trapezoidal rule (spectrally accurate for a periodic integrand) in
    /// the angle.
    fn brute_force(mean: Vector2<f64>, covariance: &Matrix2<f64>, r: f64) -> f64 {
        let inverse = covariance.try_inverse().unwrap();
        let norm = 1.0 / (2.0 * std::f64::consts::PI * covariance.determinant().sqrt());
        let (nr, nt) = (400, 400);
        let (dr, dt) = (r / f64::from(nr), 2.0 * std::f64::consts::PI / f64::from(nt));
        let mut sum = 0.0;
        for i in 0..=nr {
            let rho = dr * f64::from(i);
            let simpson = if i == 0 || i == nr {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            let ring: f64 = (0..nt)
                .map(|j| {
                    let theta = dt * f64::from(j);
                    let d = Vector2::new(rho * theta.cos(), rho * theta.sin()) - mean;
                    (-0.5 * d.dot(&(inverse * d))).exp()
                })
                .sum();
            sum += simpson * ring * rho;
        }
        norm * sum * dr / 3.0 * dt
    }

    #[test]
    fn a_circular_normal_has_the_rayleigh_cep() {
        let zero = Vector2::zeros();
        for s in [0.01, 1.0, 250.0] {
            let cov = diagonal(s, s);
            let cep50 = circular_error_probable(zero, &cov, zero, 0.5);
            let cep90 = circular_error_probable(zero, &cov, zero, 0.9);
            assert!((cep50 / (s * (2.0 * 2.0_f64.ln()).sqrt()) - 1.0).abs() < 1e-9, "{cep50}");
            assert!((cep90 / (s * (2.0 * 10.0_f64.ln()).sqrt()) - 1.0).abs() < 1e-9, "{cep90}");
            let r = 1.3 * s;
            assert!((probability_in_circle(zero, &cov, zero, r) - (1.0 - (-0.5 * 1.69_f64).exp())).abs() < 1e-12);
        }
    }

    #[test]
    fn a_line_has_the_one_dimensional_quantiles() {
        let zero = Vector2::zeros();
        // All spread along a bearing of 30 degrees.
        let u = Vector2::new(30f64.to_radians().sin(), 30f64.to_radians().cos());
        let cov = u * u.transpose() * 4.0;
        assert!((circular_error_probable(zero, &cov, zero, 0.5) - 2.0 * 0.674_489_750_196_081_7).abs() < 1e-9);
        assert!((circular_error_probable(zero, &cov, zero, 0.9) - 2.0 * 1.644_853_626_951_472_2).abs() < 1e-9);
        let ellipse = Principal::of(&cov).ellipse(1.0);
        assert!((ellipse.orientation_deg - 30.0).abs() < 1e-9 && ellipse.semi_minor_m < 1e-7);
        // A nearly degenerate ellipse is continuous with the line.
        let thin = cov + diagonal(1e-4, 1e-4);
        assert!((circular_error_probable(zero, &thin, zero, 0.9) - 2.0 * 1.644_853_626_951_472_2).abs() < 1e-6);
    }

    #[test]
    fn elongated_and_offset_normals_match_brute_force() {
        let cases = [
            (Vector2::new(0.0, 0.0), Matrix2::new(9.0, 2.0, 2.0, 1.0), 2.5),
            (Vector2::new(3.0, -1.0), Matrix2::new(4.0, -1.5, -1.5, 2.0), 4.0),
            (Vector2::new(0.0, 6.0), diagonal(3.0, 0.3), 6.5),
            (Vector2::new(10.0, 0.0), diagonal(0.5, 2.0), 10.0),
        ];
        for (mean, cov, r) in cases {
            let exact = probability_in_circle(mean, &cov, Vector2::zeros(), r);
            let brute = brute_force(mean, &cov, r);
            assert!((exact - brute).abs() < 1e-8, "{mean:?} {cov:?} {r}: {exact} vs {brute}");
        }
    }

    #[test]
    fn the_cep_inverts_the_probability() {
        let (mean, cov, center) = (Vector2::new(5.0, 3.0), Matrix2::new(30.0, 8.0, 8.0, 6.0), Vector2::new(1.0, 1.0));
        for p in [0.1, 0.5, 0.9, 0.99] {
            let r = circular_error_probable(mean, &cov, center, p);
            assert!((probability_in_circle(mean, &cov, center, r) - p).abs() < 1e-10);
        }
        // No spread: the distance to the mean.
        assert_eq!(circular_error_probable(mean, &Matrix2::zeros(), center, 0.9), (mean - center).norm());
    }

    #[test]
    fn ellipses_follow_the_principal_axes() {
        // Variance 9 along a bearing of 135 degrees (south-east), 1 across it.
        let major = Vector2::new(1.0, -1.0) / 2f64.sqrt();
        let minor = Vector2::new(1.0, 1.0) / 2f64.sqrt();
        let cov = major * major.transpose() * 9.0 + minor * minor.transpose();
        let two = Principal::of(&cov).ellipse(2.0);
        assert!((two.semi_major_m - 6.0).abs() < 1e-12 && (two.semi_minor_m - 2.0).abs() < 1e-12);
        assert!((two.orientation_deg - 135.0).abs() < 1e-9, "{}", two.orientation_deg);
        assert!((two.probability - (1.0 - (-2.0_f64).exp())).abs() < 1e-15);
        assert_eq!(Principal::of(&diagonal(2.0, 2.0)).ellipse(1.0).orientation_deg, 90.0);
    }

    #[test]
    fn normal_intervals_keep_their_tails() {
        assert!((normal_interval(-1.0, 1.0) - 0.682_689_492_137_085_9).abs() < 1e-15);
        // Q(8) - Q(9), by an independent erfc.
        assert!((normal_interval(8.0, 9.0) / 6.219_831_985_865_866e-16 - 1.0).abs() < 1e-12);
        assert_eq!(normal_interval(2.0, 1.0), 0.0);
    }
}
