//! The model's profile at a point: which fields of the file it takes ([`Plan`]), and the levels
//! read from them ([`Profile`]).
//!
//! A plan picks one valid time and one grid (the first isobaric geopotential height's), and on
//! them the isobaric gh, t, r, u and v and the surface fields (orography, surface pressure, 2 m
//! temperature, humidity and dewpoint, 10 m wind). Reading decodes those fields only, each at
//! the four grid points around the point, and interpolates bilinearly in the grid's index space;
//! grid-relative winds are interpolated as stored and then turned to east and north at the point.

use std::collections::{BTreeMap, BTreeSet};

use super::ForecastError;
use super::decode::values_at;
use super::grid::{Cell, Grid, distance_m};
use super::product::{Level, Product, Quantity, product};
use super::scan::{self, FieldSections};
use super::time::{self, Seconds};
use crate::ballistics::air;

/// Most distinct valid times a problem lists.
const LISTED_TIMES: usize = 20;

/// The fields chosen for a profile, not yet decoded.
#[derive(Debug)]
pub struct Plan {
    grid: Grid,
    cell: Cell,
    point: (f64, f64),
    fields: BTreeMap<(Level, Quantity), FieldSections>,
    centre: u16,
    reference: Seconds,
    valid: Seconds,
    notes: Vec<String>,
}

/// One level of a profile.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProfileLevel {
    /// Geometric height above mean sea level, m.
    pub height_m: f64,
    /// Pressure, hPa (absent at the surface when the file has no surface pressure).
    pub pressure_hpa: Option<f64>,
    /// Temperature, K.
    pub temperature_k: f64,
    /// Relative humidity with respect to water, %.
    pub relative_humidity_percent: Option<f64>,
    /// Dewpoint, K (only at the surface, where the file has it and no relative humidity).
    pub dewpoint_k: Option<f64>,
    /// The wind's east and north components, m/s.
    pub wind_mps: Option<(f64, f64)>,
}

/// A level the profile leaves out, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct SkippedLevel {
    /// The level's pressure, hPa.
    pub pressure_hpa: f64,
    /// Why it was left out.
    pub reason: String,
}

/// One of the four grid points around the point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Neighbour {
    /// Its column and row in the file.
    pub index: (usize, usize),
    /// Its latitude and longitude, degrees.
    pub position: (f64, f64),
    /// Its great-circle distance from the point, m.
    pub distance_m: f64,
    /// Its bilinear weight.
    pub weight: f64,
}

/// Where the profile came from.
#[derive(Debug, Clone, PartialEq)]
pub struct Source {
    /// The originating centre (common code table C-11).
    pub centre: u16,
    /// The reference time.
    pub reference: Seconds,
    /// The valid time.
    pub valid: Seconds,
    /// The grid.
    pub grid: Grid,
    /// The point asked for, degrees.
    pub point: (f64, f64),
    /// The point's fractional column and row.
    pub at: (f64, f64),
    /// The four grid points around it.
    pub neighbours: [Neighbour; 4],
    /// The model's orography there, geometric height above mean sea level, m.
    pub orography_m: Option<f64>,
    /// How far the grid's axes turn from east and north there, degrees (0 for earth-relative winds).
    pub wind_rotation_deg: f64,
}

/// The model's profile at a point.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    /// The levels, lowest first: the surface (when the file has it), then the isobaric levels
    /// above it.
    pub levels: Vec<ProfileLevel>,
    /// Isobaric levels left out.
    pub skipped: Vec<SkippedLevel>,
    /// Where it came from.
    pub source: Source,
    /// What a reader should know about how it was made.
    pub notes: Vec<String>,
}

impl Plan {
    /// The fields of `fields` (of `bytes`) a profile at `point` (latitude and longitude,
    /// degrees) and `valid_time` (required when the file has several) takes.
    pub fn new(
        bytes: &[u8],
        fields: &[FieldSections],
        point: (f64, f64),
        valid_time: Option<Seconds>,
    ) -> Result<Self, ForecastError> {
        let products: Vec<(Product, &FieldSections)> =
            fields.iter().filter_map(|field| Some((product(bytes, field)?, field))).collect();
        let heights = |product: &Product| {
            product.quantity == Quantity::GeopotentialHeight && matches!(product.level, Level::Isobaric(_))
        };
        let times: BTreeSet<Seconds> = products.iter().filter(|(p, _)| heights(p)).map(|(p, _)| p.valid).collect();
        let listed = || {
            let mut list: Vec<String> = times.iter().take(LISTED_TIMES).map(|t| time::format(*t)).collect();
            if times.len() > LISTED_TIMES {
                list.push(format!("and {} more", times.len() - LISTED_TIMES));
            }
            list.join(", ")
        };
        let valid = match (valid_time, times.len()) {
            (_, 0) => {
                return Err(ForecastError::Missing(
                    "the file has no geopotential height (gh) on isobaric levels: a profile needs gh, temperature and wind on isobaric levels".into(),
                ));
            }
            (None, 1) => times.first().copied().unwrap_or_default(),
            (None, _) => {
                return Err(ForecastError::ValidTime(format!(
                    "the file holds {} valid times: give valid_time, one of {}",
                    times.len(),
                    listed()
                )));
            }
            (Some(asked), _) if times.contains(&asked) => asked,
            (Some(asked), _) => {
                return Err(ForecastError::ValidTime(format!(
                    "the file has no field valid at {}: its valid times are {}",
                    time::format(asked),
                    listed()
                )));
            }
        };
        let Some((first, first_field)) = products.iter().find(|(p, _)| heights(p) && p.valid == valid) else {
            return Err(ForecastError::Missing("no geopotential height at the valid time".into()));
        };
        let grid_bytes = &bytes[first_field.grid.clone()];
        let grid = Grid::parse(grid_bytes)?;
        if grid.ni * grid.nj != first_field.points {
            return Err(ForecastError::Malformed(format!(
                "section 3 declares {} points and a grid of {} x {}",
                first_field.points, grid.ni, grid.nj
            )));
        }
        let cell = grid.locate(point.0, point.1).ok_or_else(|| {
            ForecastError::Outside(format!(
                "lat_deg {}, lon_deg {} is outside the file's grid (template 3.{}, {} x {} points from {:.3}, {:.3})",
                point.0,
                point.1,
                grid.template(),
                grid.ni,
                grid.nj,
                grid.point(0, 0).0,
                grid.point(0, 0).1,
            ))
        })?;
        let mut chosen = BTreeMap::new();
        let (mut other_grid, mut duplicates) = (0, 0);
        for (product, field) in &products {
            if product.valid != valid {
                continue;
            }
            if bytes[field.grid.clone()] != *grid_bytes {
                other_grid += 1;
                continue;
            }
            if chosen.insert((product.level, product.quantity), (*field).clone()).is_some() {
                duplicates += 1;
            }
        }
        let mut notes = vec![];
        if other_grid > 0 {
            notes.push(format!(
                "{other_grid} fields on another grid than the first geopotential height's were not used"
            ));
        }
        if duplicates > 0 {
            notes.push(format!(
                "{duplicates} fields repeat a quantity and level already read: the last of each was used"
            ));
        }
        Ok(Self { grid, cell, point, fields: chosen, centre: first.centre, reference: first.reference, valid, notes })
    }

    /// The grid points the decoding of the plan's fields goes through.
    pub fn points(&self) -> u64 {
        self.fields.values().map(|field| field.points as u64).sum()
    }

    /// The profile, decoding each field after `spend` has agreed to its grid points (it
    /// answers `Err` to stop the reading: over budget, late, cancelled).
    pub fn read<E>(
        &self,
        bytes: &[u8],
        mut spend: impl FnMut(u64) -> Result<(), E>,
    ) -> Result<Result<Profile, ForecastError>, E> {
        let offsets: Vec<usize> = self.cell.corners.iter().map(|(i, j, _)| self.grid.offset(*i, *j)).collect();
        let mut values: BTreeMap<(Level, Quantity), Option<f64>> = BTreeMap::new();
        for (&(level, quantity), field) in &self.fields {
            spend(field.points as u64)?;
            let at_corners = match values_at(bytes, field, &offsets) {
                Ok(at_corners) => at_corners,
                Err(error) => {
                    return Ok(Err(ForecastError::Undecodable(format!(
                        "the {} at {} (message {}): {}",
                        quantity.name(),
                        level.describe(),
                        field.message,
                        error.0
                    ))));
                }
            };
            values.insert((level, quantity), self.interpolate(&at_corners));
        }
        Ok(self.assemble(&values))
    }

    /// The bilinear value of the four corners' values, if all four have one.
    fn interpolate(&self, corners: &[Option<f64>]) -> Option<f64> {
        corners
            .iter()
            .zip(&self.cell.corners)
            .try_fold(0.0, |sum, (value, (_, _, weight))| Some(sum + value.as_ref()? * weight))
    }

    /// The profile from the interpolated `values`.
    fn assemble(&self, values: &BTreeMap<(Level, Quantity), Option<f64>>) -> Result<Profile, ForecastError> {
        let get = |level: Level, quantity: Quantity| values.get(&(level, quantity)).copied().flatten();
        let rotation = self.grid.rotation(self.point.1);
        let rotation = if self.grid.grid_relative_winds { rotation } else { 0.0 };
        let wind = |level: Level| {
            let (u, v) = (get(level, Quantity::WindU)?, get(level, Quantity::WindV)?);
            Some((u * rotation.cos() + v * rotation.sin(), -u * rotation.sin() + v * rotation.cos()))
        };
        let two_m = Level::AboveGround(2000);
        let orography_m = get(Level::Surface, Quantity::GeopotentialHeight).map(air::geometric_m);
        let surface_hpa = get(Level::Surface, Quantity::Pressure).map(|pa| pa / 100.0);
        let mut notes = self.notes.clone();
        let mut levels = vec![];
        match (orography_m, get(two_m, Quantity::Temperature)) {
            (Some(height_m), Some(temperature_k)) => {
                let relative_humidity_percent = get(two_m, Quantity::RelativeHumidity);
                levels.push(ProfileLevel {
                    height_m,
                    pressure_hpa: surface_hpa,
                    temperature_k,
                    relative_humidity_percent,
                    dewpoint_k: get(two_m, Quantity::Dewpoint).filter(|_| relative_humidity_percent.is_none()),
                    wind_mps: wind(Level::AboveGround(10_000)),
                });
                notes.push(
                    "the lowest level is the model's surface: at its orography, with its surface pressure, 2 m temperature and humidity and 10 m wind where the file has them".into(),
                );
            }
            (Some(_), None) => notes.push("the file has the orography but no 2 m temperature: no surface level".into()),
            (None, _) => notes.push("the file has no orography (surface geopotential height): no surface level".into()),
        }
        let isobaric: BTreeSet<i64> = self
            .fields
            .keys()
            .filter_map(|(level, _)| match level {
                Level::Isobaric(millipascals) => Some(*millipascals),
                _ => None,
            })
            .collect();
        let mut skipped = vec![];
        for &millipascals in isobaric.iter().rev() {
            let level = Level::Isobaric(millipascals);
            let pressure_hpa = level.pressure_hpa().unwrap_or_default();
            let mut skip = |reason: String| skipped.push(SkippedLevel { pressure_hpa, reason });
            let (Some(height), Some(temperature_k)) =
                (get(level, Quantity::GeopotentialHeight), get(level, Quantity::Temperature))
            else {
                skip("the file has no geopotential height or no temperature at this level at the point".into());
                continue;
            };
            let height_m = air::geometric_m(height);
            if let Some(surface) = surface_hpa.filter(|surface| pressure_hpa >= *surface) {
                skip(format!("below the model's surface: the surface pressure there is {surface:.2} hPa"));
                continue;
            }
            if let Some(orography) = orography_m.filter(|orography| height_m <= *orography) {
                skip(format!(
                    "below the model's surface: its height {height_m:.1} m is not above the orography's {orography:.1} m"
                ));
                continue;
            }
            levels.push(ProfileLevel {
                height_m,
                pressure_hpa: Some(pressure_hpa),
                temperature_k,
                relative_humidity_percent: get(level, Quantity::RelativeHumidity),
                dewpoint_k: None,
                wind_mps: wind(level),
            });
        }
        if levels.iter().all(|level| level.wind_mps.is_none()) {
            return Err(ForecastError::Missing(
                "the file has no wind (u and v) on the isobaric levels it has at the point: a profile needs gh, temperature and wind on isobaric levels".into(),
            ));
        }
        if levels.len() < 2 {
            return Err(ForecastError::Missing(format!(
                "the file gives {} level above the model's surface at the point; a sounding needs 2",
                levels.len()
            )));
        }
        if self.grid.grid_relative_winds {
            notes.push(format!(
                "the file's winds are relative to its grid: turned by {:.3} degrees to east and north at the point",
                rotation.to_degrees()
            ));
        }
        let neighbours = self.cell.corners.map(|(i, j, weight)| {
            let position = self.grid.point(i, j);
            Neighbour {
                index: (i, j),
                position,
                distance_m: distance_m(self.grid.radius_m, self.point, position),
                weight,
            }
        });
        Ok(Profile {
            levels,
            skipped,
            source: Source {
                centre: self.centre,
                reference: self.reference,
                valid: self.valid,
                grid: self.grid.clone(),
                point: self.point,
                at: self.cell.at,
                neighbours,
                orography_m,
                wind_rotation_deg: rotation.to_degrees(),
            },
            notes,
        })
    }
}

/// The fields of `bytes` (see [`scan::fields`]), the plan of the profile at `point` and
/// `valid_time`.
pub fn plan(bytes: &[u8], point: (f64, f64), valid_time: Option<Seconds>) -> Result<Plan, ForecastError> {
    let fields = scan::fields(bytes)?;
    Plan::new(bytes, &fields, point, valid_time)
}
