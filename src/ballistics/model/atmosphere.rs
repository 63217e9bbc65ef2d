//! Air density, temperature and pressure: constant density; a standard troposphere (the ISA /
//! US Standard Atmosphere 1976, or one anchored at observed surface conditions); or a measured
//! sounding ([`super::sounding`]).

use std::cell::Cell;
use std::sync::Arc;

use super::air;
use super::constants::{
    EPSILON, LAPSE_K_PER_M, R_DRY, SEA_LEVEL_PRESSURE_PA, SEA_LEVEL_TEMPERATURE_K, STANDARD_GRAVITY, ZERO_CELSIUS_K,
};
use super::limits::{self, Limit, Param, ParamError};
use super::sounding::Sounding;
use super::wind::ENTRY_NUDGE_M;

/// Most Chebyshev terms of a [`DensityProfile`] (bands wider than 2 km).
const PROFILE_TERMS: usize = 16;
/// Chebyshev terms of a band up to 2 km wide: the density varies by at most 20 % over it, and
/// the series converges to machine precision in fewer terms.
const NARROW_PROFILE_TERMS: usize = 10;
/// Chebyshev terms of a band up to 500 m wide, as a drop from a few hundred metres needs: its
/// series falls below 1e-14 of the density after five or six terms.
const SHORT_PROFILE_TERMS: usize = 7;

/// A surface pressure, hPa.
pub const SURFACE_PRESSURE_HPA: Limit =
    Limit { param: Param::SurfacePressureHpa, min: 300.0, min_inclusive: true, max: 1_100.0 };
/// A QNH, hPa.
pub const QNH_HPA: Limit = Limit { param: Param::QnhHpa, min: 800.0, min_inclusive: true, max: 1_100.0 };
/// A surface temperature, degrees C.
pub const SURFACE_TEMPERATURE_C: Limit =
    Limit { param: Param::SurfaceTemperatureC, min: -80.0, min_inclusive: true, max: 60.0 };

/// The density of the ISA (dry air, 288.15 K and 101,325 Pa at sea level) at a geometric
/// altitude above mean sea level, kg/m^3.
pub fn isa_density_kg_m3(altitude_msl_m: f64) -> f64 {
    Isa::anchored(0.0, 0.0, SEA_LEVEL_TEMPERATURE_K, SEA_LEVEL_PRESSURE_PA, 0.0).density(altitude_msl_m)
}

/// The air the cargo falls through.
#[derive(Debug, Clone, PartialEq)]
pub enum Atmosphere {
    /// The same density at every height, kg/m^3 (temperature and pressure unknown).
    Constant { density_kg_m3: f64 },
    /// A standard troposphere (the ISA, or one anchored at observed surface conditions); altitudes
    /// are geometric above mean sea level, up to 11 km.
    Isa(Isa),
    /// A measured sounding, with the standard lapse rate beyond its ends.
    Sounding(Arc<Sounding>),
}

/// A standard troposphere over one ground plane: the temperature falls by 6.5 K per km of
/// geopotential height from its anchor, the pressure is hydrostatic, and a vapour pressure ratio
/// e / p (zero for dry air) is held. Its constants are folded for fast evaluation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Isa {
    /// Elevation of the ground plane above mean sea level, m.
    pub ground_elevation_m: f64,
    /// Geopotential height of the anchor, m.
    anchor_geopotential_m: f64,
    /// Temperature at the anchor, K.
    anchor_temperature_k: f64,
    /// Pressure at the anchor, Pa.
    anchor_pressure_pa: f64,
    /// Density at the anchor, kg/m^3.
    anchor_density: f64,
    /// Lapse rate over the anchor's temperature, 1/m.
    relative_lapse_per_m: f64,
    /// The pressure's exponent of theta = T / T_anchor: g0 (1 - r (1 - 0.622)) / (R_d L).
    pressure_exponent: f64,
}

/// The state of the air at one height.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AirState {
    /// Density, kg/m^3.
    pub density_kg_m3: f64,
    /// Temperature, K (unknown for a constant density).
    pub temperature_k: Option<f64>,
    /// Pressure, Pa (unknown for a constant density).
    pub pressure_pa: Option<f64>,
}

impl Isa {
    /// A troposphere through `temperature_k` and `pressure_pa` at the geometric altitude
    /// `anchor_msl_m`, its air holding the vapour pressure ratio `vapour_ratio` at every height.
    fn anchored(
        ground_elevation_m: f64,
        anchor_msl_m: f64,
        temperature_k: f64,
        pressure_pa: f64,
        vapour_ratio: f64,
    ) -> Self {
        let dryness = 1.0 - vapour_ratio * (1.0 - EPSILON);
        Self {
            ground_elevation_m,
            anchor_geopotential_m: air::geopotential_m(anchor_msl_m),
            anchor_temperature_k: temperature_k,
            anchor_pressure_pa: pressure_pa,
            anchor_density: pressure_pa * dryness / (R_DRY * temperature_k),
            relative_lapse_per_m: LAPSE_K_PER_M / temperature_k,
            pressure_exponent: STANDARD_GRAVITY * dryness / (R_DRY * LAPSE_K_PER_M),
        }
    }

    /// T / T_anchor at a geometric altitude above mean sea level.
    #[inline]
    fn theta(&self, altitude_msl_m: f64) -> f64 {
        1.0 - self.relative_lapse_per_m * (air::geopotential_m(altitude_msl_m) - self.anchor_geopotential_m)
    }

    /// Density at a geometric altitude above mean sea level, kg/m^3: `rho_a theta^(n - 1)`.
    #[inline]
    fn density(&self, altitude_msl_m: f64) -> f64 {
        // theta^(n - 1) as exp((n - 1) ln theta): the same value, cheaper than powf.
        self.anchor_density * ((self.pressure_exponent - 1.0) * self.theta(altitude_msl_m).ln()).exp()
    }

    /// Temperature, K, and pressure, Pa, at a geometric altitude above mean sea level.
    fn temperature_and_pressure(&self, altitude_msl_m: f64) -> (f64, f64) {
        let theta = self.theta(altitude_msl_m);
        (self.anchor_temperature_k * theta, self.anchor_pressure_pa * theta.powf(self.pressure_exponent))
    }
}

impl Atmosphere {
    /// A constant density.
    pub fn constant(density_kg_m3: f64) -> Result<Self, ParamError> {
        Ok(Self::Constant { density_kg_m3: limits::DENSITY_KG_M3.check(density_kg_m3)? })
    }

    /// The ISA over a ground plane at `ground_elevation_m` above mean sea level, its temperature
    /// shifted by `temperature_deviation_k` at every height with the sea-level pressure held
    /// (101,325 Pa): the sea-level temperature is 288.15 K plus the deviation, dry air.
    pub fn isa(ground_elevation_m: f64, temperature_deviation_k: f64) -> Result<Self, Vec<ParamError>> {
        limits::check_all(&[
            (limits::GROUND_ELEVATION_M, ground_elevation_m),
            (limits::TEMPERATURE_DEVIATION_K, temperature_deviation_k),
        ])?;
        Ok(Self::Isa(Isa::anchored(
            ground_elevation_m,
            0.0,
            SEA_LEVEL_TEMPERATURE_K + temperature_deviation_k,
            SEA_LEVEL_PRESSURE_PA,
            0.0,
        )))
    }

    /// The ISA anchored at observed surface conditions at the ground plane (`ground_elevation_m`
    /// above mean sea level): its pressure `surface_pressure_pa` and temperature
    /// `surface_temperature_k`, the standard lapse rate above and below, and with a dewpoint its
    /// vapour pressure ratio e / p held at every height. Errors name the surface pressure (in
    /// hPa), temperature and dewpoint (in degrees C) and the ground elevation.
    pub fn surface(
        ground_elevation_m: f64,
        surface_pressure_pa: f64,
        surface_temperature_k: f64,
        surface_dewpoint_k: Option<f64>,
    ) -> Result<Self, Vec<ParamError>> {
        limits::check_all(&[
            (limits::GROUND_ELEVATION_M, ground_elevation_m),
            (SURFACE_PRESSURE_HPA, surface_pressure_pa / 100.0),
            (SURFACE_TEMPERATURE_C, surface_temperature_k - ZERO_CELSIUS_K),
        ])?;
        let vapour_ratio = match surface_dewpoint_k {
            None => 0.0,
            Some(dewpoint) if dewpoint.is_finite() && dewpoint > 173.15 && dewpoint <= surface_temperature_k + 1e-9 => {
                air::saturation_vapour_pressure_pa(dewpoint) / surface_pressure_pa
            }
            Some(dewpoint) => {
                return Err(vec![ParamError::new(
                    Param::SurfaceDewpointC,
                    format!(
                        "must be a finite number in [-100, surface_temperature_c] C, got {}",
                        dewpoint - ZERO_CELSIUS_K
                    ),
                )]);
            }
        };
        Ok(Self::Isa(Isa::anchored(
            ground_elevation_m,
            ground_elevation_m,
            surface_temperature_k,
            surface_pressure_pa,
            vapour_ratio,
        )))
    }

    /// The surface pressure at `elevation_m` above mean sea level for a QNH, Pa: the standard
    /// atmosphere's pressure there with the QNH at sea level, QNH (1 - 0.0065 h / 288.15)^n,
    /// h the geopotential height of the elevation and n = g0 / (R_d 0.0065) = 5.25593 (the same
    /// relation and gas constant as the ISA profile).
    pub fn surface_pressure_from_qnh_pa(qnh_pa: f64, elevation_m: f64) -> f64 {
        Isa::anchored(elevation_m, 0.0, SEA_LEVEL_TEMPERATURE_K, qnh_pa, 0.0).temperature_and_pressure(elevation_m).1
    }

    /// Density at `up_m` above the ground plane, kg/m^3.
    #[inline]
    pub fn density(&self, up_m: f64) -> f64 {
        match self {
            Self::Constant { density_kg_m3 } => *density_kg_m3,
            Self::Isa(isa) => isa.density(isa.ground_elevation_m + up_m),
            Self::Sounding(sounding) => sounding.density(sounding.ground_elevation_m() + up_m),
        }
    }

    /// Density, temperature and pressure at `up_m` above the ground plane.
    pub fn state(&self, up_m: f64) -> AirState {
        let (temperature_k, pressure_pa) = match self {
            Self::Constant { .. } => (None, None),
            Self::Isa(isa) => {
                let (t, p) = isa.temperature_and_pressure(isa.ground_elevation_m + up_m);
                (Some(t), Some(p))
            }
            Self::Sounding(sounding) => {
                let (t, p) = sounding.temperature_and_pressure(sounding.ground_elevation_m() + up_m);
                (Some(t), Some(p))
            }
        };
        AirState { density_kg_m3: self.density(up_m), temperature_k, pressure_pa }
    }

    /// The density from `lo_m` to `hi_m` above the ground plane, prepared for fast evaluation.
    pub fn profile(&self, lo_m: f64, hi_m: f64) -> DensityProfile<'_> {
        match self {
            Self::Constant { density_kg_m3 } => DensityProfile::Constant(*density_kg_m3),
            Self::Isa(isa) => DensityProfile::interpolate(*isa, lo_m, hi_m),
            Self::Sounding(sounding) => DensityProfile::Sounding { sounding, piece: Cell::new(0) },
        }
    }

    /// Whether the density changes with height.
    pub fn varies_with_height(&self) -> bool {
        !matches!(self, Self::Constant { .. })
    }

    /// The highest altitude above mean sea level this atmosphere covers, if it has a limit.
    pub fn ceiling_msl_m(&self) -> Option<f64> {
        match self {
            Self::Constant { .. } => None,
            Self::Isa(_) | Self::Sounding(_) => Some(limits::ISA_MAX_ALTITUDE_M),
        }
    }

    /// Elevation of the ground plane above mean sea level, where the atmosphere knows it.
    pub fn ground_elevation_m(&self) -> Option<f64> {
        match self {
            Self::Constant { .. } => None,
            Self::Isa(isa) => Some(isa.ground_elevation_m),
            Self::Sounding(sounding) => Some(sounding.ground_elevation_m()),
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
#[derive(Debug, Clone, PartialEq)]
pub enum DensityProfile<'a> {
    /// The same density everywhere, kg/m^3.
    Constant(f64),
    /// A sounding's own piecewise table, and the index of its piece entered last.
    Sounding { sounding: &'a Sounding, piece: Cell<usize> },
    /// The ISA on `[center - half_width, center + half_width]` above the ground: a polynomial in
    /// `x = (up - center) / half_width` with `powers[j]` the coefficient of `x^j`.
    Interpolated { isa: Isa, center: f64, inverse_half_width: f64, powers: [f64; PROFILE_TERMS], terms: usize },
}

impl DensityProfile<'_> {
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
    pub fn density(&self, up_m: f64) -> f64 {
        match self {
            Self::Sounding { sounding, .. } => sounding.density_above_ground(up_m),
            _ => self.in_piece(up_m),
        }
    }

    /// Enters the piece of a sounding's table that holds `up_m` above the ground plane, or on
    /// the boundary of two the one above it when `rising` (the one below otherwise), and gives
    /// its lowest and highest heights above the ground plane; `None` for a smooth profile.
    pub fn enter(&self, up_m: f64, rising: bool) -> Option<(f64, f64)> {
        let Self::Sounding { sounding, piece } = self else {
            return None;
        };
        let ground = sounding.ground_elevation_m();
        let toward = if rising { up_m + ENTRY_NUDGE_M } else { up_m - ENTRY_NUDGE_M };
        let (index, bottom, top) = sounding.piece_at(ground + toward);
        piece.set(index);
        Some((bottom - ground, top - ground))
    }

    /// Density at `up_m` above the ground plane by the piece entered last, kg/m^3.
    #[inline(always)]
    pub fn in_piece(&self, up_m: f64) -> f64 {
        match self {
            Self::Constant(density) => *density,
            Self::Sounding { sounding, piece } => {
                sounding.density_in_piece(piece.get(), sounding.ground_elevation_m() + up_m)
            }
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
    fn qnh_1013_25_and_30_c_at_sea_level_is_the_isa_15_k_warmer() {
        let surface =
            Atmosphere::surface(0.0, Atmosphere::surface_pressure_from_qnh_pa(101_325.0, 0.0), 303.15, None).unwrap();
        let warm = Atmosphere::isa(0.0, 15.0).unwrap();
        for up in [0.0, 150.0, 2000.0, 9000.0] {
            assert_eq!(surface.state(up), warm.state(up), "at {up} m");
        }
        // At an elevation the surface pressure follows QNH by the standard atmosphere: QNH
        // 1013.25 hPa gives the ISA's own pressure there.
        let high = Atmosphere::surface_pressure_from_qnh_pa(101_325.0, 1000.0);
        let h = air::geopotential_m(1000.0);
        let n = STANDARD_GRAVITY / (R_DRY * LAPSE_K_PER_M);
        assert!((high - 101_325.0 * (1.0 - 0.0065 * h / 288.15_f64).powf(n)).abs() < 1e-9);
        assert!((high - Atmosphere::isa(0.0, 0.0).unwrap().state(1000.0).pressure_pa.unwrap()).abs() < 1e-9);
        assert!((high - 89_876.3).abs() < 1.0, "{high}");
    }

    #[test]
    fn a_humid_surface_atmosphere_is_thinner_and_holds_its_vapour_ratio() {
        let dry = Atmosphere::surface(100.0, 100_000.0, 297.15, None).unwrap();
        let humid = Atmosphere::surface(100.0, 100_000.0, 297.15, Some(291.15)).unwrap();
        let thinner = 1.0 - humid.density(0.0) / dry.density(0.0);
        assert!((thinner - 0.0078).abs() < 0.0005, "{thinner}");
        // Hydrostatic with the virtual temperature: the humid column's pressure falls more slowly.
        assert!(humid.state(1000.0).pressure_pa > dry.state(1000.0).pressure_pa);
        assert!(Atmosphere::surface(100.0, 100_000.0, 297.15, Some(299.0)).is_err(), "dewpoint above temperature");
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
        assert!((sea_level_warm - SEA_LEVEL_PRESSURE_PA / (R_DRY * (SEA_LEVEL_TEMPERATURE_K + 20.0))).abs() < 1e-12);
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
