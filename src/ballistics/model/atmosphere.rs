//! Air density: constant, or the ISA / US Standard Atmosphere 1976 troposphere.

use super::limits::{self, ParamError};

/// Sea-level standard temperature, K.
const T0_K: f64 = 288.15;
/// Sea-level standard pressure, Pa.
const P0_PA: f64 = 101_325.0;
/// Tropospheric temperature lapse rate, K/m.
const LAPSE_K_PER_M: f64 = 0.0065;
/// Specific gas constant of dry air in USSA 1976 (R* / M0 = 8.31432 / 0.0289644), J/(kg K).
const R_AIR: f64 = 8.314_32 / 0.028_964_4;
/// Standard gravity used to define geopotential altitude, m/s^2.
const G0: f64 = 9.806_65;
/// Effective Earth radius for geopotential altitude in USSA 1976, m.
const EARTH_RADIUS_M: f64 = 6_356_766.0;
/// Pressure exponent g0 / (R L) of the troposphere.
const PRESSURE_EXPONENT: f64 = G0 / (R_AIR * LAPSE_K_PER_M);

/// Most Chebyshev terms of a [`DensityProfile`] (bands wider than 2 km).
const PROFILE_TERMS: usize = 16;
/// Chebyshev terms of a band up to 2 km wide: the density varies by at most 20 % over it, and
/// the series converges to machine precision in fewer terms.
const NARROW_PROFILE_TERMS: usize = 10;
/// Chebyshev terms of a band up to 500 m wide, as a drop from a few hundred metres needs: its
/// series falls below 1e-14 of the density after five or six terms.
const SHORT_PROFILE_TERMS: usize = 7;

/// The air the cargo falls through: its density as a function of altitude.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Atmosphere {
    /// The same density at every height, kg/m^3.
    Constant { density_kg_m3: f64 },
    /// The ISA troposphere, shifted by a uniform temperature deviation and hydrostatically
    /// consistent with the standard sea-level pressure; altitudes are geometric above mean sea
    /// level, up to 11 km.
    Isa(Isa),
}

/// The ISA troposphere over one ground plane, its constants folded for fast evaluation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Isa {
    /// Elevation of the ground plane above mean sea level, m.
    pub ground_elevation_m: f64,
    /// Uniform temperature deviation from the standard profile, K.
    pub temperature_deviation_k: f64,
    /// Density at mean sea level with this deviation, kg/m^3.
    sea_level_density: f64,
    /// Lapse rate over the sea-level temperature, 1/m.
    relative_lapse_per_m: f64,
}

impl Isa {
    /// Density at a geometric altitude above mean sea level, kg/m^3:
    /// `rho = rho_sl theta^(n - 1)` with `theta = T / T_sl` and `n = g0 / (R L)`.
    #[inline]
    fn density(&self, altitude_msl_m: f64) -> f64 {
        let geopotential_m = EARTH_RADIUS_M * altitude_msl_m / (EARTH_RADIUS_M + altitude_msl_m);
        let theta = 1.0 - self.relative_lapse_per_m * geopotential_m;
        // theta^(n - 1) as exp((n - 1) ln theta): the same value, cheaper than powf.
        self.sea_level_density * ((PRESSURE_EXPONENT - 1.0) * theta.ln()).exp()
    }
}

impl Atmosphere {
    /// A constant density.
    pub fn constant(density_kg_m3: f64) -> Result<Self, ParamError> {
        Ok(Self::Constant { density_kg_m3: limits::DENSITY_KG_M3.check(density_kg_m3)? })
    }

    /// The ISA over a ground plane at `ground_elevation_m` above mean sea level.
    pub fn isa(ground_elevation_m: f64, temperature_deviation_k: f64) -> Result<Self, Vec<ParamError>> {
        limits::check_all(&[
            (limits::GROUND_ELEVATION_M, ground_elevation_m),
            (limits::TEMPERATURE_DEVIATION_K, temperature_deviation_k),
        ])?;
        let sea_level_k = T0_K + temperature_deviation_k;
        Ok(Self::Isa(Isa {
            ground_elevation_m,
            temperature_deviation_k,
            sea_level_density: P0_PA / (R_AIR * sea_level_k),
            relative_lapse_per_m: LAPSE_K_PER_M / sea_level_k,
        }))
    }

    /// Density at `up_m` above the ground plane, kg/m^3.
    #[inline]
    pub fn density(&self, up_m: f64) -> f64 {
        match *self {
            Self::Constant { density_kg_m3 } => density_kg_m3,
            Self::Isa(isa) => isa.density(isa.ground_elevation_m + up_m),
        }
    }

    /// The density from `lo_m` to `hi_m` above the ground plane, prepared for fast evaluation.
    pub fn profile(&self, lo_m: f64, hi_m: f64) -> DensityProfile {
        match *self {
            Self::Constant { density_kg_m3 } => DensityProfile::Constant(density_kg_m3),
            Self::Isa(isa) => DensityProfile::interpolate(isa, lo_m, hi_m),
        }
    }

    /// Whether the density changes with height.
    pub fn varies_with_height(&self) -> bool {
        matches!(self, Self::Isa(_))
    }

    /// The highest altitude above mean sea level this atmosphere covers, if it has a limit.
    pub fn ceiling_msl_m(&self) -> Option<f64> {
        match self {
            Self::Constant { .. } => None,
            Self::Isa(_) => Some(limits::ISA_MAX_ALTITUDE_M),
        }
    }

    /// Elevation of the ground plane above mean sea level, where the atmosphere knows it.
    pub fn ground_elevation_m(&self) -> Option<f64> {
        match self {
            Self::Constant { .. } => None,
            Self::Isa(isa) => Some(isa.ground_elevation_m),
        }
    }
}

/// The density over a band of heights, fast to evaluate inside the integrator: a constant, or a
/// Chebyshev interpolant of the ISA on the band with the exact formula outside it. The
/// interpolant has 7, 10 or 16 nodes by the band's width; its series is cut where the terms fall
/// below 1e-14 of the density (smaller ones are the rounding of their own sums) and kept in
/// powers of the band coordinate for Estrin's evaluation, whose products run in parallel.
/// Relative error is below 1e-13 even over the whole troposphere (tested). It saves the
/// logarithm and exponential of every evaluation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DensityProfile {
    /// The same density everywhere, kg/m^3.
    Constant(f64),
    /// The ISA on `[center - half_width, center + half_width]` above the ground: a polynomial in
    /// `x = (up - center) / half_width` with `powers[j]` the coefficient of `x^j`.
    Interpolated { isa: Isa, center: f64, inverse_half_width: f64, powers: [f64; PROFILE_TERMS], terms: usize },
}

impl DensityProfile {
    /// The Chebyshev interpolant of `isa` on `[lo_m, hi_m]` above the ground plane.
    fn interpolate(isa: Isa, lo_m: f64, hi_m: f64) -> Self {
        let (center, half_width) = (0.5 * (lo_m + hi_m), (0.5 * (hi_m - lo_m)).max(1.0));
        let nodes = match half_width {
            ..=250.0 => SHORT_PROFILE_TERMS,
            ..=1000.0 => NARROW_PROFILE_TERMS,
            _ => PROFILE_TERMS,
        };
        let n = nodes as f64;
        let mut coefficients = [0.0; PROFILE_TERMS];
        for k in 0..nodes {
            let x = (std::f64::consts::PI * (k as f64 + 0.5) / n).cos();
            let value = isa.density(isa.ground_elevation_m + center + half_width * x);
            // T_j(x) by the three-term recurrence.
            let (mut previous, mut current) = (1.0, x);
            coefficients[0] += value / n;
            for coefficient in coefficients[1..nodes].iter_mut() {
                *coefficient += 2.0 * value * current / n;
                (previous, current) = (current, 2.0 * x * current - previous);
            }
        }
        let negligible = 1e-14 * coefficients[0].abs();
        let terms = coefficients[..nodes].iter().rposition(|c| c.abs() > negligible).map_or(1, |last| last + 1);
        // Powers of x from T_0 = 1, T_1 = x, T_(j+1) = 2x T_j - T_(j-1).
        let mut powers = [0.0; PROFILE_TERMS];
        let (mut previous, mut current) = ([0.0; PROFILE_TERMS], [0.0; PROFILE_TERMS]);
        (previous[0], current[1]) = (1.0, 1.0);
        powers[0] = coefficients[0];
        for (j, coefficient) in coefficients.iter().enumerate().take(terms).skip(1) {
            for (power, t) in powers.iter_mut().zip(&current) {
                *power += coefficient * t;
            }
            if j + 1 < terms {
                let mut next = [0.0; PROFILE_TERMS];
                for i in 0..PROFILE_TERMS {
                    next[i] = if i > 0 { 2.0 * current[i - 1] } else { 0.0 } - previous[i];
                }
                (previous, current) = (current, next);
            }
        }
        Self::Interpolated { isa, center, inverse_half_width: 1.0 / half_width, powers, terms }
    }

    /// Density at `up_m` above the ground plane, kg/m^3.
    #[inline(always)]
    pub fn density(&self, up_m: f64) -> f64 {
        match self {
            Self::Constant(density) => *density,
            Self::Interpolated { isa, center, inverse_half_width, powers, terms } => {
                let x = (up_m - center) * inverse_half_width;
                if x.abs() > 1.0 {
                    return isa.density(isa.ground_elevation_m + up_m);
                }
                let (low, high) = powers.split_at(8);
                let x8 = estrin_square(x, 3);
                let low = estrin(low, x);
                if *terms <= 8 { low } else { low + x8 * estrin(high, x) }
            }
        }
    }
}

/// `sum_j c[j] x^j` for eight coefficients by Estrin's scheme.
#[inline(always)]
fn estrin(c: &[f64], x: f64) -> f64 {
    let (x2, x4) = (x * x, estrin_square(x, 2));
    let pairs = [c[0] + c[1] * x, c[2] + c[3] * x, c[4] + c[5] * x, c[6] + c[7] * x];
    (pairs[0] + pairs[1] * x2) + (pairs[2] + pairs[3] * x2) * x4
}

/// `x^(2^n)` by squaring.
#[inline(always)]
fn estrin_square(x: f64, n: u32) -> f64 {
    (0..n).fold(x, |power, _| power * power)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn isa(elevation: f64) -> f64 {
        Atmosphere::isa(0.0, 0.0).unwrap().density(elevation)
    }

    #[test]
    fn isa_matches_the_us_standard_atmosphere_1976_tables() {
        // USSA 1976, Table I (geometric altitude): 1.2250, 1.1117, 0.73643 kg/m^3.
        assert!((isa(0.0) - 1.2250).abs() < 5e-5);
        assert!((isa(1000.0) - 1.1117).abs() < 5e-5);
        assert!((isa(5000.0) - 0.7364).abs() < 5e-5);
        assert!((isa(11000.0) - 0.36480).abs() < 5e-5);
    }

    #[test]
    fn ground_elevation_shifts_the_profile() {
        let high = Atmosphere::isa(1000.0, 0.0).unwrap();
        assert_eq!(high.density(0.0), isa(1000.0));
    }

    #[test]
    fn warmer_air_is_thinner() {
        let warm = Atmosphere::isa(0.0, 20.0).unwrap().density(500.0);
        assert!(warm < isa(500.0));
        let sea_level_warm = Atmosphere::isa(0.0, 20.0).unwrap().density(0.0);
        assert!((sea_level_warm - P0_PA / (R_AIR * (T0_K + 20.0))).abs() < 1e-12);
    }

    #[test]
    fn profiles_match_the_exact_density_inside_and_outside_their_band() {
        for (elevation, deviation, lo, hi) in [
            (0.0, 0.0, -40.0, 240.0),
            (3000.0, -30.0, -250.0, 250.0),
            (0.0, 40.0, -300.0, 1700.0),
            (-1000.0, -80.0, -2000.0, 12_000.0),
            (9000.0, 60.0, -500.0, 2000.0),
            (408.0, 5.0, 0.0, 1.0),
        ] {
            let atmosphere = Atmosphere::isa(elevation, deviation).unwrap();
            let profile = atmosphere.profile(lo, hi);
            for i in 0..=1000 {
                let up = lo - 0.1 * (hi - lo) + 1.2 * (hi - lo) * f64::from(i) / 1000.0;
                let (exact, fast) = (atmosphere.density(up), profile.density(up));
                assert!(
                    ((fast - exact) / exact).abs() < 1e-13,
                    "{elevation} {deviation} [{lo}, {hi}] at {up}: {fast} vs {exact}"
                );
            }
        }
        assert_eq!(Atmosphere::constant(1.1).unwrap().profile(0.0, 100.0).density(50.0), 1.1);
    }

    #[test]
    fn out_of_range_inputs_are_refused() {
        assert!(Atmosphere::constant(-1.0).is_err());
        assert_eq!(Atmosphere::isa(20_000.0, 200.0).unwrap_err().len(), 2);
    }
}
