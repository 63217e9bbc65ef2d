//! A measured sounding: temperature, humidity, pressure and wind at levels, and the air between.
//!
//! Between levels the temperature, the dewpoint and the wind's east and north components are
//! linear in geometric height (the vapour pressure is, where one end is dry). The pressure is
//! hydrostatic in geopotential height, dp/dh = -g0 p / (R_d T_v), integrated per layer by
//! Gauss-Legendre quadrature of 1 / T_v, and each layer's integral is scaled geometrically in
//! height to meet the pressures of both its ends (measured, or resolved as below), so measured
//! pressures are kept and the pressure is continuous at every level. A level with only
//! a pressure gets its height from the nearest level with both, through the hypsometric equation
//! with the log-mean virtual temperature of each layer; a level with only a height gets its
//! pressure the same way. Below the lowest level and above the highest the temperature follows
//! the standard lapse rate (6.5 K/km of geopotential height) from the end temperature, the
//! dewpoint depression and the wind are held, and the pressure is hydrostatic.
//!
//! For speed the density is tabulated at construction: pieces of at most `PIECE_M` inside
//! each layer, each a polynomial of degree 7 through Chebyshev nodes of the exact density.

use nalgebra::Vector2;

use super::air;
use super::constants::{EARTH_RADIUS_M, LAPSE_K_PER_M, R_DRY, STANDARD_GRAVITY, ZERO_CELSIUS_K};
use super::limits::{self, Limit, Param, ParamError, Part};

/// Fewest levels of a sounding.
pub const MIN_LEVELS: usize = 2;
/// Most levels of a sounding.
pub const MAX_LEVELS: usize = 500;
/// Thickest piece of the density table, m.
const PIECE_M: f64 = 500.0;
/// Chebyshev nodes (and polynomial terms) of a piece.
const NODES: usize = 8;
/// How far the table reaches below the lowest level and below the ground plane, m.
const BELOW_M: f64 = 1_000.0;

/// A level's altitude above mean sea level (geometric).
pub const ALTITUDE_MSL_M: Limit =
    Limit { param: Param::AltitudeMslM, min: -1_000.0, min_inclusive: true, max: 40_000.0 };
/// A level's pressure, hPa.
pub const PRESSURE_HPA: Limit = Limit { param: Param::PressureHpa, min: 1.0, min_inclusive: true, max: 1_100.0 };
/// A level's temperature (and dewpoint), degrees C.
pub const TEMPERATURE_C: Limit = Limit { param: Param::TemperatureC, min: -120.0, min_inclusive: true, max: 60.0 };
/// A level's wind speed, m/s (the levels a fall passes are held to the model's 50 m/s).
pub const LEVEL_WIND_SPEED_MPS: Limit = Limit { param: Param::WindSpeedMps, min: 0.0, min_inclusive: true, max: 200.0 };
/// A level's relative humidity, %.
pub const RELATIVE_HUMIDITY_PERCENT: Limit =
    Limit { param: Param::RelativeHumidityPercent, min: 0.0, min_inclusive: true, max: 100.0 };

/// How humid the air of a level is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Humidity {
    /// Dry air.
    Dry,
    /// Its dewpoint, K.
    Dewpoint(f64),
    /// Its relative humidity over water, a fraction in [0, 1].
    Relative(f64),
}

/// One level as measured; at least a height or a pressure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LevelSpec {
    /// Geometric altitude above mean sea level, m.
    pub altitude_msl_m: Option<f64>,
    /// Pressure, Pa.
    pub pressure_pa: Option<f64>,
    /// Temperature, K.
    pub temperature_k: f64,
    /// Humidity.
    pub humidity: Humidity,
    /// Wind speed, m/s, and the direction it comes from, degrees true.
    pub wind: Option<(f64, f64)>,
}

/// A level with everything resolved.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Level {
    /// Geometric altitude above mean sea level, m.
    pub altitude_msl_m: f64,
    /// Geopotential height, m.
    geopotential_m: f64,
    /// Pressure, Pa.
    pub pressure_pa: f64,
    /// Temperature, K.
    pub temperature_k: f64,
    /// Dewpoint, K (`None`: dry air).
    pub dewpoint_k: Option<f64>,
    /// The wind vector (east, north), when measured.
    pub wind: Option<Vector2<f64>>,
    /// Whether the height came from the hydrostatic relation (the level gave only a pressure).
    pub height_derived: bool,
    /// Whether the pressure came from the hydrostatic relation (the level gave only a height).
    pub pressure_derived: bool,
}

impl Level {
    /// Vapour pressure, Pa.
    fn vapour_pressure_pa(&self) -> f64 {
        self.dewpoint_k.map_or(0.0, air::saturation_vapour_pressure_pa)
    }

    fn virtual_temperature_k(&self) -> f64 {
        air::virtual_temperature_k(self.temperature_k, self.pressure_pa, self.vapour_pressure_pa())
    }
}

/// One piece of the density table: a polynomial in `x = (z - center) * inverse_half_width`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Piece {
    bottom_m: f64,
    center: f64,
    inverse_half_width: f64,
    powers: [f64; NODES],
}

/// A sounding over one ground plane, checked and tabulated.
#[derive(Debug, Clone, PartialEq)]
pub struct Sounding {
    ground_elevation_m: f64,
    /// The measured levels, resolved, by rising altitude.
    measured: Vec<Level>,
    /// The measured levels between the levels of the extensions, below and above.
    table_levels: Vec<Level>,
    pieces: Vec<Piece>,
}

impl Sounding {
    /// A sounding of 2 to 500 levels, strictly ordered (height rising or pressure falling), over
    /// a ground plane at `ground_elevation_m`; the table reaches up to `ceiling_msl_m` at least.
    /// Errors name a field within [`Part::Level`], or [`Param::Levels`] for the whole list.
    pub fn new(specs: &[LevelSpec], ground_elevation_m: f64, ceiling_msl_m: f64) -> Result<Self, Vec<ParamError>> {
        if !(MIN_LEVELS..=MAX_LEVELS).contains(&specs.len()) {
            return Err(vec![ParamError::new(
                Param::Levels,
                format!("must hold {MIN_LEVELS} to {MAX_LEVELS} levels, got {}", specs.len()),
            )]);
        }
        let checked = check_levels(specs)?;
        let measured = resolve(&checked)?;
        let disordered = |pair: &[Level]| {
            pair[1].altitude_msl_m <= pair[0].altitude_msl_m || pair[1].pressure_pa >= pair[0].pressure_pa
        };
        if let Some(i) = measured.windows(2).position(disordered) {
            return Err(vec![ParamError::new(
                Param::Whole,
                "the levels must be strictly ordered, height rising and pressure falling: this one is not above the \
                 one before it, or its pressure is not below",
            )
            .within(Part::Level(i + 1))]);
        }
        let bottom = measured[0].altitude_msl_m.min(ground_elevation_m) - BELOW_M;
        let top = measured[measured.len() - 1].altitude_msl_m.max(ceiling_msl_m) + BELOW_M;
        // The extensions in levels at most a piece apart, so that a temperature linear in
        // geometric height between them follows the lapse rate in geopotential height.
        let beyond = |end: &Level, to: f64| -> Vec<Level> {
            let count = ((to - end.altitude_msl_m).abs() / PIECE_M).ceil().max(1.0) as usize;
            (1..=count)
                .map(|k| extend(end, end.altitude_msl_m + (to - end.altitude_msl_m) * k as f64 / count as f64))
                .collect()
        };
        let mut levels: Vec<Level> = beyond(&measured[0], bottom).into_iter().rev().collect();
        check_extension_below(&levels, &measured[0], ground_elevation_m)?;
        levels.extend_from_slice(&measured);
        levels.extend(beyond(&measured[measured.len() - 1], top));
        let mut sounding = Self { ground_elevation_m, measured, table_levels: levels, pieces: Vec::new() };
        sounding.pieces = sounding.tabulate();
        Ok(sounding)
    }

    /// Elevation of the ground plane above mean sea level, m.
    pub fn ground_elevation_m(&self) -> f64 {
        self.ground_elevation_m
    }

    /// The measured levels, resolved, by rising altitude.
    pub fn levels(&self) -> &[Level] {
        &self.measured
    }

    /// The lowest and highest measured altitudes above mean sea level, m.
    pub fn span_msl_m(&self) -> (f64, f64) {
        (self.measured[0].altitude_msl_m, self.measured[self.measured.len() - 1].altitude_msl_m)
    }

    /// Density at a geometric altitude above mean sea level, from the table, kg/m^3.
    #[inline]
    pub fn density(&self, altitude_msl_m: f64) -> f64 {
        let index = self.pieces.partition_point(|piece| piece.bottom_m <= altitude_msl_m).saturating_sub(1);
        let piece = &self.pieces[index];
        let x = ((altitude_msl_m - piece.center) * piece.inverse_half_width).clamp(-1.0, 1.0);
        piece.powers.iter().rev().fold(0.0, |sum, c| sum * x + c)
    }

    /// The index of the table's piece that holds `altitude_msl_m` (as [`Sounding::density`]
    /// finds it), and its bottom and top altitudes above mean sea level: the lowest piece reaches
    /// down without end, the highest up.
    pub fn piece_at(&self, altitude_msl_m: f64) -> (usize, f64, f64) {
        let upper = self.pieces.partition_point(|piece| piece.bottom_m <= altitude_msl_m);
        let index = upper.saturating_sub(1);
        let bottom = if index == 0 { f64::NEG_INFINITY } else { self.pieces[index].bottom_m };
        (index, bottom, self.pieces.get(index + 1).map_or(f64::INFINITY, |piece| piece.bottom_m))
    }

    /// Density at a geometric altitude above mean sea level by the polynomial of piece `index`,
    /// extended beyond the piece (held beyond the table's ends, as [`Sounding::density`] is),
    /// kg/m^3.
    #[inline]
    pub fn density_in_piece(&self, index: usize, altitude_msl_m: f64) -> f64 {
        let piece = &self.pieces[index];
        let x = (altitude_msl_m - piece.center) * piece.inverse_half_width;
        let x = if index == 0 { x.max(-1.0) } else { x };
        let x = if index + 1 == self.pieces.len() { x.min(1.0) } else { x };
        piece.powers.iter().rev().fold(0.0, |sum, c| sum * x + c)
    }

    /// Density at `up_m` above the ground plane, kg/m^3.
    #[inline]
    pub fn density_above_ground(&self, up_m: f64) -> f64 {
        self.density(self.ground_elevation_m + up_m)
    }

    /// Temperature, K, and pressure, Pa, at a geometric altitude above mean sea level (the exact
    /// model, not the table).
    pub fn temperature_and_pressure(&self, altitude_msl_m: f64) -> (f64, f64) {
        let state = self.exact(altitude_msl_m);
        (state.0, state.1)
    }

    /// The layer (index of its lower level in `table_levels`) that holds `altitude_msl_m`.
    fn layer(&self, altitude_msl_m: f64) -> usize {
        let upper = self.table_levels.partition_point(|level| level.altitude_msl_m <= altitude_msl_m);
        upper.clamp(1, self.table_levels.len() - 1) - 1
    }

    /// Temperature, pressure and density of the exact model at a geometric altitude.
    fn exact(&self, altitude_msl_m: f64) -> (f64, f64, f64) {
        let i = self.layer(altitude_msl_m);
        let (below, above) = (&self.table_levels[i], &self.table_levels[i + 1]);
        let z = altitude_msl_m.clamp(below.altitude_msl_m, above.altitude_msl_m);
        let fraction = (z - below.altitude_msl_m) / (above.altitude_msl_m - below.altitude_msl_m);
        let inside = Inside { below, above };
        let (t, e) = inside.temperature_and_vapour(fraction);
        // Hydrostatic from the lower level, scaled geometrically to meet the upper one.
        let reach = |to: f64| inside.hydrostatic_ln_ratio(to);
        let correction = (above.pressure_pa / below.pressure_pa).ln() - reach(1.0);
        let pressure = below.pressure_pa * (reach(fraction) + correction * fraction).exp();
        let density = air::density_kg_m3(pressure, air::virtual_temperature_k(t, pressure, e));
        (t, pressure, density)
    }

    /// The density table: pieces of at most [`PIECE_M`] over every layer.
    fn tabulate(&self) -> Vec<Piece> {
        let mut pieces = Vec::new();
        for pair in self.table_levels.windows(2) {
            let (lo, hi) = (pair[0].altitude_msl_m, pair[1].altitude_msl_m);
            let count = ((hi - lo) / PIECE_M).ceil().max(1.0) as usize;
            for k in 0..count {
                let bottom = lo + (hi - lo) * k as f64 / count as f64;
                let top = lo + (hi - lo) * (k + 1) as f64 / count as f64;
                pieces.push(self.piece(bottom, top));
            }
        }
        pieces
    }

    /// The interpolating polynomial of the exact density on `[bottom, top]` through Chebyshev nodes.
    fn piece(&self, bottom: f64, top: f64) -> Piece {
        let (center, half) = (0.5 * (bottom + top), 0.5 * (top - bottom));
        let n = NODES as f64;
        let mut coefficients = [0.0; NODES];
        for k in 0..NODES {
            let x = (std::f64::consts::PI * (k as f64 + 0.5) / n).cos();
            // The node's own layer (the piece lies inside one).
            let value = self.exact((center + half * x).clamp(bottom, top)).2;
            let (mut previous, mut current) = (1.0, x);
            coefficients[0] += value / n;
            for coefficient in coefficients[1..].iter_mut() {
                *coefficient += 2.0 * value * current / n;
                (previous, current) = (current, 2.0 * x * current - previous);
            }
        }
        // Powers of x from T_0 = 1, T_1 = x, T_(j+1) = 2x T_j - T_(j-1).
        let mut powers = [0.0; NODES];
        let (mut previous, mut current) = ([0.0; NODES], [0.0; NODES]);
        (previous[0], current[1]) = (1.0, 1.0);
        powers[0] = coefficients[0];
        for coefficient in coefficients.iter().skip(1) {
            for (power, t) in powers.iter_mut().zip(&current) {
                *power += coefficient * t;
            }
            let mut next = [0.0; NODES];
            for i in 0..NODES {
                next[i] = if i > 0 { 2.0 * current[i - 1] } else { 0.0 } - previous[i];
            }
            (previous, current) = (current, next);
        }
        Piece { bottom_m: bottom, center, inverse_half_width: 1.0 / half.max(1e-9), powers }
    }
}

/// The air inside one layer, between two resolved levels.
struct Inside<'a> {
    below: &'a Level,
    above: &'a Level,
}

/// Gauss-Legendre nodes and weights of order 8 on [-1, 1].
const GAUSS: [(f64, f64); 8] = [
    (-0.960_289_856_497_536_2, 0.101_228_536_290_376_26),
    (-0.796_666_477_413_626_7, 0.222_381_034_453_374_47),
    (-0.525_532_409_916_329, 0.313_706_645_877_887_3),
    (-0.183_434_642_495_649_8, 0.362_683_783_378_362),
    (0.183_434_642_495_649_8, 0.362_683_783_378_362),
    (0.525_532_409_916_329, 0.313_706_645_877_887_3),
    (0.796_666_477_413_626_7, 0.222_381_034_453_374_47),
    (0.960_289_856_497_536_2, 0.101_228_536_290_376_26),
];

impl Inside<'_> {
    /// Temperature, K, and vapour pressure, Pa, at `fraction` of the layer's thickness.
    fn temperature_and_vapour(&self, fraction: f64) -> (f64, f64) {
        let (a, b) = (self.below, self.above);
        let t = a.temperature_k + (b.temperature_k - a.temperature_k) * fraction;
        let e = match (a.dewpoint_k, b.dewpoint_k) {
            (Some(da), Some(db)) => air::saturation_vapour_pressure_pa(da + (db - da) * fraction),
            _ => a.vapour_pressure_pa() + (b.vapour_pressure_pa() - a.vapour_pressure_pa()) * fraction,
        };
        (t, e)
    }

    /// ln(p / p_below) of the hydrostatic relation from the lower level to `fraction` of the
    /// layer: -g0 / R_d times the integral of dh / T_v (Gauss-Legendre; the e / p in T_v takes
    /// its pressure from the closed form with the end levels' virtual temperatures).
    fn hydrostatic_ln_ratio(&self, fraction: f64) -> f64 {
        let (a, b) = (self.below, self.above);
        let (tv_a, tv_b) = (a.virtual_temperature_k(), b.virtual_temperature_k());
        let thickness_m = b.altitude_msl_m - a.altitude_msl_m;
        let integral: f64 = GAUSS
            .iter()
            .map(|&(node, weight)| {
                let f = 0.5 * fraction * (node + 1.0);
                let z = a.altitude_msl_m + thickness_m * f;
                let h = air::geopotential_m(z);
                let (t, e) = self.temperature_and_vapour(f);
                let p =
                    air::hydrostatic_pressure_pa(a.pressure_pa, a.geopotential_m, tv_a, h, tv_a + (tv_b - tv_a) * f);
                // dh = (dh/dz) dz, dz = thickness * df.
                let dh_dz = (EARTH_RADIUS_M / (EARTH_RADIUS_M + z)).powi(2);
                weight * dh_dz / air::virtual_temperature_k(t, p, e)
            })
            .sum::<f64>()
            * 0.5
            * fraction
            * thickness_m;
        -STANDARD_GRAVITY / R_DRY * integral
    }
}

/// Each level checked; errors are within [`Part::Level`].
fn check_levels(specs: &[LevelSpec]) -> Result<Vec<LevelSpec>, Vec<ParamError>> {
    let mut errors = Vec::new();
    for (i, spec) in specs.iter().enumerate() {
        let within = |error: ParamError| error.within(Part::Level(i));
        if spec.altitude_msl_m.is_none() && spec.pressure_pa.is_none() {
            errors.push(within(ParamError::new(Param::Whole, "needs altitude_msl_m, pressure_hpa or both")));
        }
        errors.extend(spec.altitude_msl_m.and_then(|z| ALTITUDE_MSL_M.check(z).err()).map(within));
        errors.extend(spec.pressure_pa.and_then(|p| PRESSURE_HPA.check(p / 100.0).err()).map(within));
        errors.extend(TEMPERATURE_C.check(spec.temperature_k - ZERO_CELSIUS_K).err().map(within));
        match spec.humidity {
            Humidity::Dry => {}
            Humidity::Dewpoint(dewpoint) => {
                let celsius = dewpoint - ZERO_CELSIUS_K;
                if !(celsius.is_finite() && celsius >= TEMPERATURE_C.min && dewpoint <= spec.temperature_k + 1e-9) {
                    errors.push(within(ParamError::new(
                        Param::DewpointC,
                        format!("must be a finite number in [{}, temperature_c] C, got {celsius}", TEMPERATURE_C.min),
                    )));
                }
            }
            Humidity::Relative(fraction) => {
                errors.extend(RELATIVE_HUMIDITY_PERCENT.check(fraction * 100.0).err().map(within));
            }
        }
        if let Some((speed, from_deg)) = spec.wind {
            errors.extend(LEVEL_WIND_SPEED_MPS.check(speed).err().map(within));
            errors.extend(limits::check_bearing(Param::WindFromDeg, from_deg).err().map(within));
        }
    }
    let anchored = specs.iter().any(|spec| spec.altitude_msl_m.is_some() && spec.pressure_pa.is_some());
    if errors.is_empty() && !anchored {
        errors.push(ParamError::new(
            Param::Levels,
            "needs at least one level with both altitude_msl_m and pressure_hpa, to tie heights to pressures",
        ));
    }
    if errors.is_empty() { Ok(specs.to_vec()) } else { Err(errors) }
}

/// The levels with every height and pressure, each derived from the nearest level that has
/// both, through the levels in between.
fn resolve(specs: &[LevelSpec]) -> Result<Vec<Level>, Vec<ParamError>> {
    let anchors: Vec<usize> =
        (0..specs.len()).filter(|&i| specs[i].altitude_msl_m.is_some() && specs[i].pressure_pa.is_some()).collect();
    let mut levels: Vec<Option<Level>> = vec![None; specs.len()];
    for &i in &anchors {
        levels[i] = Some(level(&specs[i], specs[i].altitude_msl_m, specs[i].pressure_pa));
    }
    for i in 0..specs.len() {
        if levels[i].is_some() {
            continue;
        }
        // The nearest anchor by position in the list, then step by step from it.
        let nearest = *anchors.iter().min_by_key(|&&a| a.abs_diff(i)).unwrap_or(&0);
        let path: Vec<usize> = if nearest < i { (nearest + 1..=i).collect() } else { (i..nearest).rev().collect() };
        let mut from = levels[nearest].ok_or_else(|| vec![ParamError::new(Param::Levels, "no anchor level")])?;
        for j in path {
            let next = match levels[j] {
                Some(known) => known,
                None => step(&from, &specs[j]),
            };
            if j == i {
                levels[i] = Some(next);
            }
            from = next;
        }
    }
    let resolved: Vec<Level> = levels.into_iter().flatten().collect();
    if resolved.iter().any(|level| !(level.altitude_msl_m.is_finite() && level.pressure_pa.is_finite())) {
        return Err(vec![ParamError::new(
            Param::Levels,
            "the hydrostatic relation gives no finite height or pressure",
        )]);
    }
    Ok(resolved)
}

/// A level from its spec, with the given height and pressure.
fn level(spec: &LevelSpec, altitude_msl_m: Option<f64>, pressure_pa: Option<f64>) -> Level {
    let altitude = altitude_msl_m.unwrap_or(f64::NAN);
    let pressure = pressure_pa.unwrap_or(f64::NAN);
    let dewpoint_k = match spec.humidity {
        Humidity::Dry => None,
        Humidity::Dewpoint(dewpoint) => Some(dewpoint),
        Humidity::Relative(fraction) => dewpoint_for(fraction * air::saturation_vapour_pressure_pa(spec.temperature_k)),
    };
    Level {
        altitude_msl_m: altitude,
        geopotential_m: air::geopotential_m(altitude),
        pressure_pa: pressure,
        temperature_k: spec.temperature_k,
        dewpoint_k,
        wind: spec.wind.map(|(speed, from_deg)| super::wind::vector_from(speed, from_deg)),
        height_derived: spec.altitude_msl_m.is_none(),
        pressure_derived: spec.pressure_pa.is_none(),
    }
}

/// The dewpoint at which the saturation vapour pressure is `vapour_pa` (Bolton inverted); none
/// for dry air.
fn dewpoint_for(vapour_pa: f64) -> Option<f64> {
    (vapour_pa > 0.0).then(|| air::dewpoint_k(vapour_pa))
}

/// The level of `spec` next to `from`: its missing height or pressure by the hypsometric
/// equation with the log-mean virtual temperature of the layer between them.
fn step(from: &Level, spec: &LevelSpec) -> Level {
    let tv_from = from.virtual_temperature_k();
    match (spec.altitude_msl_m, spec.pressure_pa) {
        (None, Some(pressure)) => {
            let mut next = level(spec, Some(from.altitude_msl_m), Some(pressure));
            let thickness =
                air::hypsometric_thickness_m(from.pressure_pa, tv_from, pressure, next.virtual_temperature_k());
            next.altitude_msl_m = air::geometric_m(from.geopotential_m + thickness);
            next.geopotential_m = air::geopotential_m(next.altitude_msl_m);
            next.height_derived = true;
            next
        }
        (Some(altitude), _) => {
            let mut next = level(spec, Some(altitude), Some(from.pressure_pa));
            settle_pressure(from, &mut next);
            next.pressure_derived = true;
            next
        }
        (None, None) => *from,
    }
}

/// A level at `altitude_msl_m` beyond `end`, the end of the sounding: the standard lapse rate from
/// the end's temperature, its dewpoint depression and wind held, the pressure hydrostatic.
fn extend(end: &Level, altitude_msl_m: f64) -> Level {
    let h = air::geopotential_m(altitude_msl_m);
    let temperature_k = end.temperature_k - LAPSE_K_PER_M * (h - end.geopotential_m);
    let dewpoint_k = end.dewpoint_k.map(|dewpoint| temperature_k - (end.temperature_k - dewpoint));
    let mut next = Level {
        altitude_msl_m,
        geopotential_m: h,
        pressure_pa: end.pressure_pa,
        temperature_k,
        dewpoint_k,
        wind: end.wind,
        height_derived: false,
        pressure_derived: true,
    };
    settle_pressure(end, &mut next);
    next
}

/// The levels that extend the sounding below its `lowest` measured one, checked where a fall
/// passes: down to the ground the air must stay within the model's temperatures, and everywhere
/// (down to the margin below the ground) its pressure and virtual temperature finite and
/// positive. A lowest level far above the ground grows hot at the standard lapse rate, and with
/// its dewpoint depression held, its vapour would outweigh the air. The error is at level 0.
fn check_extension_below(extension: &[Level], lowest: &Level, ground_elevation_m: f64) -> Result<(), Vec<ParamError>> {
    let kelvin = |celsius: f64| celsius + ZERO_CELSIUS_K;
    let model = kelvin(TEMPERATURE_C.min)..=kelvin(TEMPERATURE_C.max);
    let unfit = |level: &&Level| {
        let tv = level.virtual_temperature_k();
        let passed = level.altitude_msl_m >= ground_elevation_m;
        (passed && !model.contains(&level.temperature_k))
            || !(level.pressure_pa.is_finite() && level.pressure_pa > 0.0 && tv.is_finite() && tv > 0.0)
    };
    let Some(level) = extension.iter().rev().find(unfit) else {
        return Ok(());
    };
    Err(vec![ParamError::new(
        Param::Whole,
        format!(
            "below this lowest level ({:.0} m) the air is extended down to the ground at {ground_elevation_m:.0} m by \
             the standard lapse rate, with its dewpoint depression held: at {:.0} m that is {:.1} C, outside the \
             model's [{}, {}] C or with more vapour than air; give a level nearer the ground",
            lowest.altitude_msl_m,
            level.altitude_msl_m,
            level.temperature_k - ZERO_CELSIUS_K,
            TEMPERATURE_C.min,
            TEMPERATURE_C.max,
        ),
    )
    .within(Part::Level(0))])
}

/// The hydrostatic pressure of `next` from `from` below or above it. The vapour's share of the
/// virtual temperature needs the pressure, so three passes, each from the last one's pressure.
fn settle_pressure(from: &Level, next: &mut Level) {
    let tv_from = from.virtual_temperature_k();
    for _ in 0..3 {
        next.pressure_pa = air::hydrostatic_pressure_pa(
            from.pressure_pa,
            from.geopotential_m,
            tv_from,
            next.geopotential_m,
            next.virtual_temperature_k(),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ballistics::testing::named;

    fn spec(altitude: Option<f64>, pressure_hpa: Option<f64>, t_c: f64, td_c: Option<f64>) -> LevelSpec {
        LevelSpec {
            altitude_msl_m: altitude,
            pressure_pa: pressure_hpa.map(|p| p * 100.0),
            temperature_k: t_c + ZERO_CELSIUS_K,
            humidity: td_c.map_or(Humidity::Dry, |td| Humidity::Dewpoint(td + ZERO_CELSIUS_K)),
            wind: None,
        }
    }

    /// A lowest level 27.6 km above the ground, hot and humid: extended down at the standard lapse
    /// rate it leaves the model's temperatures (and its held dewpoint depression would give more
    /// vapour than air): refused at level 0, where a density would otherwise be NaN.
    #[test]
    fn a_sounding_that_would_grow_too_hot_down_to_the_ground_is_refused() {
        let specs = [spec(Some(27_628.0), Some(84.26), 54.9, Some(0.0)), spec(Some(33_070.0), None, 0.0, None)];
        let errors = Sounding::new(&specs, 0.0, 11_000.0).map(|_| ()).expect_err("refused");
        assert_eq!(errors.len(), 1);
        assert_eq!(errors[0].parts, [Part::Level(0)], "{errors:?}");
        assert!(errors[0].message.contains("outside the model's [-120, 60] C"), "{errors:?}");
        // The same levels over a ground 27.5 km up are inside the model.
        let high = Sounding::new(&specs, 27_500.0, 11_000.0).expect("accepted");
        assert!(high.density(27_500.0).is_finite() && high.density(27_500.0) > 0.0);
    }

    /// The ISA's levels: a sounding of them is the ISA.
    #[test]
    fn a_sounding_of_the_standard_atmosphere_is_the_standard_atmosphere() {
        let isa = super::super::atmosphere::Atmosphere::isa(0.0, 0.0).unwrap();
        let specs: Vec<LevelSpec> = [0.0, 1000.0, 2500.0, 5000.0]
            .iter()
            .map(|&z| {
                let state = isa.state(z);
                spec(
                    Some(z),
                    Some(state.pressure_pa.unwrap() / 100.0),
                    state.temperature_k.unwrap() - ZERO_CELSIUS_K,
                    None,
                )
            })
            .collect();
        let sounding = Sounding::new(&specs, 0.0, 11_000.0).unwrap();
        for z in [0.0, 300.0, 1700.0, 4999.0, 7000.0, -500.0] {
            let (ours, theirs) = (sounding.density(z), isa.density(z));
            // The ISA's temperature is linear in geopotential height, the sounding's in geometric
            // height between its levels: 2e-6 apart at most over these layers.
            assert!(((ours - theirs) / theirs).abs() < 1e-5, "at {z} m: {ours} vs {theirs}");
        }
    }

    #[test]
    fn the_table_holds_the_exact_model_and_measured_pressures_are_kept() {
        let specs = vec![
            spec(Some(20.0), Some(1014.0), 22.0, Some(18.2)),
            spec(None, Some(1000.0), 20.6, Some(18.1)),
            spec(Some(587.0), Some(949.0), 17.4, Some(17.2)),
            spec(Some(1524.0), None, 12.8, Some(11.8)),
            spec(Some(3142.0), Some(700.0), 5.0, Some(-2.0)),
        ];
        let sounding = Sounding::new(&specs, 0.0, 11_000.0).unwrap();
        for level in sounding.levels() {
            if !level.pressure_derived {
                let (_, p) = sounding.temperature_and_pressure(level.altitude_msl_m);
                assert!((p - level.pressure_pa).abs() < 1e-6, "{} at {}", p, level.altitude_msl_m);
            }
        }
        // The height of the 1000 hPa level from the hypsometric equation, 141 m: near the 136 m
        // of the published table (which derives its heights from the full ascent).
        let derived = sounding.levels()[1];
        assert!(derived.height_derived && (derived.altitude_msl_m - 136.0).abs() < 6.0, "{}", derived.altitude_msl_m);
        for i in 0..=1000 {
            let z = -1500.0 + 15_000.0 * f64::from(i) / 1000.0;
            let (fast, exact) = (sounding.density(z), sounding.exact(z).2);
            assert!(((fast - exact) / exact).abs() < 1e-12, "at {z} m: {fast} vs {exact}");
        }
    }

    #[test]
    fn badly_ordered_or_unanchored_levels_are_refused() {
        let unordered = vec![spec(Some(0.0), Some(1000.0), 15.0, None), spec(Some(-10.0), None, 14.0, None)];
        assert_eq!(
            named(&Sounding::new(&unordered, 0.0, 11_000.0).unwrap_err()[0]),
            (vec![Part::Level(1)], Param::Whole)
        );
        let unanchored = vec![spec(Some(0.0), None, 15.0, None), spec(Some(100.0), None, 14.0, None)];
        assert_eq!(named(&Sounding::new(&unanchored, 0.0, 11_000.0).unwrap_err()[0]), (vec![], Param::Levels));
        let too_few = vec![spec(Some(0.0), Some(1000.0), 15.0, None)];
        assert_eq!(named(&Sounding::new(&too_few, 0.0, 11_000.0).unwrap_err()[0]), (vec![], Param::Levels));
        let wet = vec![spec(Some(0.0), Some(1000.0), 15.0, Some(16.0)), spec(Some(100.0), None, 14.0, None)];
        let wet = Sounding::new(&wet, 0.0, 11_000.0).unwrap_err();
        assert_eq!(named(&wet[0]), (vec![Part::Level(0)], Param::DewpointC));
    }
}
