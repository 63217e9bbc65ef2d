//! A forecast's profile into the answer of `POST /v1/soundings`: the levels in the form the
//! JSON `sounding` reads (degrees C, speed and from-direction, heights to the millimetre), each
//! value within what that input accepts.

use crate::api::error::{FieldProblem, Problem};
use crate::api::wire::{
    ForecastGridOutput, ForecastPointOutput, ForecastProfileResponse, ForecastSourceOutput, GridForecastPointOutput,
    SkippedLevelOutput, SoundingLevelInput,
};
use crate::ballistics::constants::ZERO_CELSIUS_K;
use crate::ballistics::sounding;
use crate::forecast::grid::Kind;
use crate::forecast::product::centre_name;
use crate::forecast::{Profile, ProfileLevel, time};

/// The answer for `profile`: 422 naming the level when a value is outside what the sounding
/// input accepts (a relative humidity over 100 %, supersaturation, is taken as 100 % and noted).
pub fn profile(profile: &Profile) -> Result<ForecastProfileResponse, Problem> {
    let mut notes = profile.notes.clone();
    let mut clamped = 0;
    let levels =
        profile.levels.iter().map(|level| sounding_level(level, &mut clamped)).collect::<Result<Vec<_>, _>>()?;
    if clamped > 0 {
        notes.push(format!("{clamped} relative humidities over 100 % (supersaturation) were taken as 100 %"));
    }
    let source = &profile.source;
    let grid = &source.grid;
    let resolution = match &grid.kind {
        Kind::LatLon { step, .. } => format!("{} x {} deg", step.0, step.1),
        Kind::Lambert(lambert) => format!("{} x {} m", lambert.step_m.0, lambert.step_m.1),
    };
    Ok(ForecastProfileResponse {
        levels,
        source: ForecastSourceOutput {
            centre: source.centre,
            centre_name: centre_name(source.centre).map(str::to_owned),
            reference_time: time::format(source.reference),
            valid_time: time::format(source.valid),
            grid: ForecastGridOutput {
                template: format!("3.{}", grid.template()),
                columns: grid.ni,
                rows: grid.nj,
                resolution,
                earth_radius_m: grid.radius_m,
                grid_relative_winds: grid.grid_relative_winds,
                wind_rotation_deg: source.wind_rotation_deg,
                index: [source.at.0, source.at.1],
            },
            point: ForecastPointOutput { lat_deg: source.point.0, lon_deg: source.point.1 },
            neighbours: source
                .neighbours
                .iter()
                .map(|n| GridForecastPointOutput {
                    column: n.index.0,
                    row: n.index.1,
                    lat_deg: n.position.0,
                    lon_deg: n.position.1,
                    distance_m: round(n.distance_m),
                    weight: n.weight,
                })
                .collect(),
            orography_m: source.orography_m.map(round),
        },
        skipped_levels: profile
            .skipped
            .iter()
            .map(|skipped| SkippedLevelOutput { pressure_hpa: skipped.pressure_hpa, reason: skipped.reason.clone() })
            .collect(),
        notes,
    })
}

/// One level in the sounding's form; `clamped` counts humidities taken down to 100 %.
fn sounding_level(level: &ProfileLevel, clamped: &mut usize) -> Result<SoundingLevelInput, Problem> {
    let name = match level.pressure_hpa {
        Some(pressure) => format!("the level at {pressure} hPa"),
        None => "the surface level".to_owned(),
    };
    let within = |what: &str, limit: crate::ballistics::limits::Limit, value: f64| {
        limit.check(value).map_err(|error| {
            Problem::invalid(vec![FieldProblem::new("", format!("{name}: its {what} {}", error.message))])
        })
    };
    let humidity = level.relative_humidity_percent.map(|rh| {
        if rh > 100.0 {
            *clamped += 1;
        }
        rh.clamp(0.0, 100.0)
    });
    let wind = level.wind_mps.map(|(east, north)| {
        let speed = east.hypot(north);
        let from = if speed > 0.0 { (-east).atan2(-north).to_degrees().rem_euclid(360.0) } else { 0.0 };
        // rem_euclid can give 360 for a tiny negative angle.
        (speed, if from >= 360.0 { 0.0 } else { from })
    });
    Ok(SoundingLevelInput {
        altitude_msl_m: Some(within("height", sounding::ALTITUDE_MSL_M, round(level.height_m))?),
        pressure_hpa: level.pressure_hpa.map(|p| within("pressure", sounding::PRESSURE_HPA, p)).transpose()?,
        temperature_c: within("temperature", sounding::TEMPERATURE_C, level.temperature_k - ZERO_CELSIUS_K)?,
        dewpoint_c: level
            .dewpoint_k
            .map(|k| {
                within(
                    "dewpoint",
                    sounding::TEMPERATURE_C,
                    (k - ZERO_CELSIUS_K).min(level.temperature_k - ZERO_CELSIUS_K),
                )
            })
            .transpose()?,
        relative_humidity_percent: humidity,
        wind_speed_mps: wind
            .map(|(speed, _)| within("wind speed", sounding::LEVEL_WIND_SPEED_MPS, speed))
            .transpose()?,
        wind_from_deg: wind.map(|(_, from)| from),
    })
}

/// `value` to the millimetre.
fn round(value: f64) -> f64 {
    (value * 1000.0).round() / 1000.0
}
