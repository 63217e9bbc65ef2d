//! The request's names of the core's parameters and the pointers of the core's errors: one
//! accumulator of field problems ([`FieldProblems`], `collect`) and one way to point a core
//! error at its field (`at`).

use crate::api::error::FieldProblem;
use crate::ballistics::limits::{Param, ParamError, Part, Sigma};

/// Invalid fields found so far.
pub type FieldProblems = Vec<FieldProblem>;

/// The request's name of a core parameter: where the API decides how every field the core
/// checks is spelled (`""` for a value as a whole).
pub fn name(param: Param) -> &'static str {
    match param {
        Param::Whole => "",
        Param::MassKg => "mass_kg",
        Param::DragCoefficient => "drag_coefficient",
        Param::ReferenceAreaM2 => "reference_area_m2",
        Param::BallisticCoefficientKgM2 => "ballistic_coefficient_kg_m2",
        Param::Stages => "parachutes",
        Param::StageName => "name",
        Param::DragAreaM2 => "drag_area_m2",
        Param::NominalDiameterM => "nominal_diameter_m",
        Param::RateOfDescentMps => "rate_of_descent_mps",
        Param::RatedMassKg => "rated_mass_kg",
        Param::RatedDensityKgM3 => "rated_density_kg_m3",
        Param::RatedAltitudeMslM => "rated_altitude_msl_m",
        Param::CanopyCount => "count",
        Param::ClusterEfficiency => "cluster_efficiency",
        Param::DeployAfterS => "deploy_after_s",
        Param::DeployAtUpM => "deploy_at_up_m",
        Param::DeployAtHeightAboveTerrainM => "deploy_at_height_above_terrain_m",
        Param::LineStretchS => "line_stretch_s",
        Param::InflationTimeS => "inflation_time_s",
        Param::FillConstant => "fill_constant",
        Param::InflationExponent => "inflation_exponent",
        Param::OpeningForceCoefficient => "opening_force_coefficient",
        Param::GravityMps2 => "gravity_mps2",
        Param::DensityKgM3 => "density_kg_m3",
        Param::TemperatureDeviationK => "temperature_deviation_k",
        Param::GroundElevationM => "ground_elevation_m",
        Param::SurfacePressureHpa => "surface_pressure_hpa",
        Param::QnhHpa => "qnh_hpa",
        Param::SurfaceTemperatureC => "surface_temperature_c",
        Param::SurfaceDewpointC => "surface_dewpoint_c",
        Param::EastM => "east_m",
        Param::NorthM => "north_m",
        Param::UpM => "up_m",
        Param::EastMps => "east_mps",
        Param::NorthMps => "north_mps",
        Param::UpMps => "up_mps",
        Param::SpeedMps => "speed_mps",
        Param::GroundSpeedMps => "ground_speed_mps",
        Param::AirspeedMps => "airspeed_mps",
        Param::IndicatedAirspeedMps => "indicated_airspeed_mps",
        Param::VerticalSpeedMps => "vertical_speed_mps",
        Param::TrackDeg => "track_deg",
        Param::HeadingDeg => "heading_deg",
        Param::FromDeg => "from_deg",
        Param::ToDeg => "to_deg",
        Param::ReferenceUpM => "reference_up_m",
        Param::PowerLawExponent => "power_law_exponent",
        Param::RoughnessLengthM => "roughness_length_m",
        Param::Layers => "layers",
        Param::Members => "ensemble",
        Param::Weights => "weights",
        Param::Levels => "levels",
        Param::AltitudeMslM => "altitude_msl_m",
        Param::PressureHpa => "pressure_hpa",
        Param::TemperatureC => "temperature_c",
        Param::DewpointC => "dewpoint_c",
        Param::RelativeHumidityPercent => "relative_humidity_percent",
        Param::WindSpeedMps => "wind_speed_mps",
        Param::WindFromDeg => "wind_from_deg",
        Param::IntervalS => "interval_s",
        Param::Points => "points",
        Param::Samples => "samples",
        Param::KeepPoints => "keep_points",
        Param::TargetRadiusM => "target_radius_m",
        Param::Probability => "probability",
        Param::BundleCount => "count",
        Param::ExitJitterS => "exit_jitter_s",
        Param::Sigma(Sigma::WindMps) => "wind_mps",
        Param::Sigma(Sigma::WindDirectionDeg) => "wind_direction_deg",
        Param::Sigma(Sigma::ReleaseTimingS) => "release_timing_s",
        Param::Sigma(Sigma::ReleaseHorizontalM) => "release_horizontal_m",
        Param::Sigma(Sigma::ReleaseVerticalM) => "release_vertical_m",
        Param::Sigma(Sigma::ReleaseVelocityMps) => "release_velocity_mps",
        Param::Sigma(Sigma::DragCoefficientRelative) => "drag_coefficient_relative",
        Param::Sigma(Sigma::MassRelative) => "mass_relative",
        Param::Sigma(Sigma::DeploymentDelayS) => "deployment_delay_s",
        Param::Sigma(Sigma::DragAreaRelative) => "drag_area_relative",
    }
}

/// The path, below the value the core checked, of the field a core error is about: `mass_kg`,
/// `position/up_m`, `levels/2/dewpoint_c`; empty for that value itself; `uncertainty` for a
/// field of a random draw of the uncertain inputs (which its detail names, see `at`).
pub fn field(error: &ParamError) -> String {
    path(&error.parts, error.param)
}

fn path(parts: &[Part], param: Param) -> String {
    let mut steps = Vec::new();
    for part in parts {
        steps.push(match part {
            Part::Position => "position".to_owned(),
            Part::Velocity => "velocity".to_owned(),
            Part::Aircraft => "aircraft".to_owned(),
            Part::Target => "target".to_owned(),
            Part::CurrentPosition => "current_position".to_owned(),
            Part::Level(i) => format!("levels/{i}"),
            Part::Weight(i) => format!("weights/{i}"),
            Part::Draw => return "uncertainty".to_owned(),
            // A later bundle's release (its detail names it): the stick moved it there.
            Part::Bundle(_) => return "stick".to_owned(),
        });
    }
    if param != Param::Whole {
        steps.push(name(param).to_owned());
    }
    steps.join("/")
}

/// Points `error` at `prefix` + its field; a random draw's at the uncertainty, the drawn field
/// and its message in the detail.
pub(super) fn at(prefix: &str) -> impl Fn(ParamError) -> FieldProblem + '_ {
    move |error| {
        let field = field(&error);
        let pointer = if field.is_empty() { prefix.to_owned() } else { format!("{prefix}/{field}") };
        let detail = match error.parts.split_first() {
            Some((Part::Draw, drawn)) => format!(
                "a draw of the input errors leaves the model's range ({}: {})",
                path(drawn, error.param),
                error.message
            ),
            _ => error.message,
        };
        FieldProblem::new(pointer, detail)
    }
}

/// Collects the errors of `result` into `problems`, keeping the value when there is one.
pub(super) fn collect<T>(problems: &mut FieldProblems, result: Result<T, FieldProblems>) -> Option<T> {
    result.map_err(|errors| problems.extend(errors)).ok()
}

/// Points the errors of the dispersion functions into the body: the standard deviations under
/// `/uncertainty`, everything else (`target/east_m`, `samples`, `aircraft/velocity`) from the top.
pub fn dispersion_problems(errors: Vec<ParamError>) -> FieldProblems {
    errors
        .into_iter()
        .map(|error| {
            let under_uncertainty = error.parts.is_empty() && matches!(error.param, Param::Sigma(_));
            at(if under_uncertainty { "/uncertainty" } else { "" })(error)
        })
        .collect()
}

/// Points the planner's own parameter errors (`target/east_m`, `aircraft/up_m`, ...) into the body.
pub fn plan_problems(errors: Vec<ParamError>) -> FieldProblems {
    errors.into_iter().map(at("")).collect()
}
