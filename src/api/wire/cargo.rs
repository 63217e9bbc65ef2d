//! The cargo and its parachute stages, and what each stage did.

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use super::canopies::CanopyUsed;
use super::keyed_forms::{deserialize_forms, whole_option};
use super::position::PositionOutput;
use super::velocity::VelocityOutput;

/// One parachute stage. Its full drag area (the whole system's, canopy and load, once this stage
/// is fully open; of one canopy of a cluster) in exactly one form: `drag_area_m2`; or
/// `drag_coefficient` with `nominal_diameter_m` (Cd pi D0^2 / 4, the load's own drag neglected as
/// ballistic tables do); or `rate_of_descent_mps` (a steady still-air descent speed at
/// `rated_mass_kg`, default this cargo's, and `rated_density_kg_m3` or the ISA's at
/// `rated_altitude_msl_m`, default 1.225 kg/m^3: 2 m_r g0 / (rho_r v^2)); or none, with a
/// `canopy` of the catalogue (`GET /v1/parachutes`) whose entry has a rate of descent. A `canopy`
/// gives its figures to every field the stage leaves out. Its trigger, exactly one of
/// `deploy_after_s`, `deploy_at_up_m` and `deploy_at_height_above_terrain_m`. Its filling, at
/// most one of `inflation_time_s` and `fill_constant` (neither: instant). Stages open in their list order, each never before the one before it is
/// fully open (a trigger met earlier fires at that instant).
#[derive(Debug, Clone, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ParachuteInput {
    /// A name of yours, echoed in the answer (1 to 64 characters, without control or format
    /// characters: Unicode Cc and Cf, such as a bidirectional override or a zero-width space).
    #[schema(example = "main")]
    pub name: String,
    /// A catalogue entry's id (`GET /v1/parachutes`): its figures fill the fields this stage
    /// leaves out, and the answer names it and the sources of the figures it took.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(example = "T-11")]
    pub canopy: Option<String>,
    /// Full drag area of the system once this stage is open, Cd S, m^2, (0, 10000].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(example = 40.0)]
    pub drag_area_m2: Option<f64>,
    /// Drag coefficient of the canopy on its nominal area pi D0^2 / 4, [0.01, 10]; needs
    /// `nominal_diameter_m`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(example = 0.8)]
    pub drag_coefficient: Option<f64>,
    /// Nominal diameter D0 of the canopy, m, (0, 200]: with `drag_coefficient` it gives the drag
    /// area; with `fill_constant` the filling time.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(example = 12.0)]
    pub nominal_diameter_m: Option<f64>,
    /// Steady descent speed of this load under this stage in still air at 1.225 kg/m^3, m/s,
    /// [0.1, 100], as manufacturers and ballistic tables quote it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(example = 7.0)]
    pub rate_of_descent_mps: Option<f64>,
    /// The suspended mass `rate_of_descent_mps` is rated at, kg, [0.001, 100000] (default: the
    /// cargo's mass).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(example = 174.6)]
    pub rated_mass_kg: Option<f64>,
    /// The air density `rate_of_descent_mps` is rated in, kg/m^3, (0, 2] (default 1.225); not with
    /// `rated_altitude_msl_m`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(example = 1.112)]
    pub rated_density_kg_m3: Option<f64>,
    /// The altitude above mean sea level of the ISA (dry, 15 C and 1013.25 hPa at sea level)
    /// whose density `rate_of_descent_mps` is rated in, m, [-1000, 11000]; not with
    /// `rated_density_kg_m3`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(example = 1000.0)]
    pub rated_altitude_msl_m: Option<f64>,
    /// How many equal canopies open together, 1 to 8 (default 1): the drag form is then one
    /// canopy's, and the stage's drag area `count x cluster_efficiency` times it.
    #[serde(default, deserialize_with = "whole_option", skip_serializing_if = "Option::is_none")]
    #[schema(example = 3)]
    pub count: Option<u64>,
    /// The fraction of the sum of a cluster's drag areas that it achieves, (0, 1] (default 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(example = 1.0)]
    pub cluster_efficiency: Option<f64>,
    /// Trigger: seconds after release, [0, 3600] (static line, timer; 0 = at release).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(example = 1.0)]
    pub deploy_after_s: Option<f64>,
    /// Trigger: when the cargo descends through this height above the ground plane, m (an
    /// altimeter zeroed on the drop zone); above 0 and below the release height.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(example = 400.0)]
    pub deploy_at_up_m: Option<f64>,
    /// Trigger: when the cargo descends through this height above the ground under it, m (a
    /// radar or laser altimeter on the load): the terrain with `"ground": "terrain"`, else the
    /// ground plane; above 0 and below the release's height above the ground (on the release
    /// point over terrain, a release that low deploys at once).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(example = 150.0)]
    pub deploy_at_height_above_terrain_m: Option<f64>,
    /// From the trigger to the start of inflation, s, [0, 60] (default 0); the drag area stays
    /// what it was.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(example = 0.5)]
    pub line_stretch_s: Option<f64>,
    /// Filling time, s, [0, 60] (0: instant).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(example = 1.5)]
    pub inflation_time_s: Option<f64>,
    /// Knacke's fill constant n, (0, 100]: the filling time is n D0 / V, V the speed through the
    /// air at the start of inflation (4 to 8 for solid round canopies); needs `nominal_diameter_m`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(example = 6.0)]
    pub fill_constant: Option<f64>,
    /// Pflanz's exponent j of the drag area's growth, (0, 20] (default 1): about 6 for flat
    /// circular canopies, 2 for extended skirts, 1 for ribbon and ring-slot canopies (Knacke, NWC
    /// TP 6575, section 5).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(example = 2.0)]
    pub inflation_exponent: Option<f64>,
    /// Knacke's opening-force coefficient Cx, (0, 5] (default 1.5), for `opening_force_estimate_n`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(example = 1.5)]
    pub opening_force_coefficient: Option<f64>,
}

/// Cargo described by its drag coefficient and reference area.
#[derive(Debug, Clone, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct CargoDrag {
    /// Mass, kg.
    #[schema(example = 10.0)]
    pub mass_kg: f64,
    /// Drag coefficient referred to `reference_area_m2` (dimensionless; a cube about 1.05).
    #[schema(example = 1.05)]
    pub drag_coefficient: f64,
    /// Reference (frontal, midsection) area, m^2.
    #[schema(example = 0.09)]
    pub reference_area_m2: f64,
    /// Parachute stages, 1 to 4, in the order they open (absent: a free fall).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub parachutes: Option<Vec<ParachuteInput>>,
}

/// Cargo described by its ballistic coefficient.
#[derive(Debug, Clone, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct CargoBallistic {
    /// Mass, kg.
    #[schema(example = 10.0)]
    pub mass_kg: f64,
    /// Ballistic coefficient m / (Cd S), kg/m^2.
    #[schema(example = 105.8)]
    pub ballistic_coefficient_kg_m2: f64,
    /// Parachute stages, 1 to 4, in the order they open (absent: a free fall).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub parachutes: Option<Vec<ParachuteInput>>,
}

/// The cargo: mass and drag, in one of two forms.
#[derive(Debug, Clone, Serialize, ToSchema)]
#[serde(untagged)]
pub enum CargoInput {
    /// Drag coefficient and reference area.
    Drag(CargoDrag),
    /// Ballistic coefficient.
    Ballistic(CargoBallistic),
}

deserialize_forms!(
    CargoInput,
    "the cargo",
    [
        ("the drag form", ["drag_coefficient", "reference_area_m2"], CargoInput::Drag),
        ("the ballistic form", ["ballistic_coefficient_kg_m2"], CargoInput::Ballistic),
    ]
);

/// Where and how hard the cargo lands if one parachute stage does not open (every other stage
/// doing what the ordering rule says).
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
pub struct FailureOutput {
    /// Impact point.
    pub impact: PositionOutput,
    /// Time from release to impact, s.
    #[schema(example = 12.4)]
    pub time_of_fall_s: f64,
    /// Ground velocity at impact.
    pub impact_velocity: VelocityOutput,
    /// Kinetic energy at impact, J.
    #[schema(example = 61000.0)]
    pub impact_energy_j: f64,
}

/// What one parachute stage did: its deployment, its filling and the load of its opening.
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
pub struct StageOutput {
    /// The stage's name, as the request gave it.
    #[schema(example = "main")]
    pub name: String,
    /// The catalogue entry the stage named, with the source of each figure it took from it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub canopy: Option<CanopyUsed>,
    /// The stage's full drag area as used (every canopy of a cluster), m^2.
    #[schema(example = 32.7)]
    pub drag_area_m2: f64,
    /// Whether its trigger fired before the impact.
    #[schema(example = true)]
    pub deployed: bool,
    /// When the trigger fired, s after release.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = 1.0)]
    pub deploy_time_s: Option<f64>,
    /// Where the trigger fired.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub deploy_position: Option<PositionOutput>,
    /// Speed through the air when the trigger fired, m/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = 42.0)]
    pub deploy_speed_mps: Option<f64>,
    /// When the line stretch ended and the filling began, s after release.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = 1.5)]
    pub inflation_start_time_s: Option<f64>,
    /// When the stage was fully open, s after release; absent when the impact came first.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = 3.0)]
    pub full_open_time_s: Option<f64>,
    /// Where the stage was fully open.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub full_open_position: Option<PositionOutput>,
    /// Release height minus the height when fully open, m.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = 34.0)]
    pub height_lost_m: Option<f64>,
    /// The largest drag force 0.5 rho D(t) |v - w|^2 of the simulation over the filling, N. While
    /// the load slows during the filling (a canopy opened at speed) it stays below the dynamic
    /// pressure at the start of filling times the full drag area; a canopy opened slowly, the
    /// load still gaining speed, can exceed that. Real canopies overshoot (see
    /// `opening_force_estimate_n`).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = 21000.0)]
    pub peak_drag_force_n: Option<f64>,
    /// That force over the weight m g0: what an accelerometer on the load reads, g.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = 21.4)]
    pub peak_deceleration_g: Option<f64>,
    /// Knacke's ballistic parameter A = 2 m / (rho D V t_f) at the start of filling (V the speed
    /// through the air then, t_f the filling time); absent when infinite (an instant filling, a
    /// canopy at rest in the air).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = 0.073)]
    pub ballistic_parameter: Option<f64>,
    /// Pflanz's force reduction factor X1 for A and the inflation exponent j: the largest
    /// tau^j / (1 + tau^(j+1) / (A (j+1)))^2 over the filling, what the load's slowing while its
    /// canopy fills takes off q D (a horizontal path without gravity), (0, 1].
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = 0.102)]
    pub force_reduction_factor: Option<f64>,
    /// The simulated factor, `peak_drag_force_n` over q D, to compare with X1; absent when q D is
    /// zero.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = 0.105)]
    pub simulated_force_reduction_factor: Option<f64>,
    /// Knacke's opening force, Cx X1 q D: the opening-force coefficient (for a real canopy's
    /// overshoot) times X1 times the dynamic pressure at the start of filling times the full
    /// drag area, N. Rig for the larger of this and `peak_drag_force_n`.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = 6400.0)]
    pub opening_force_estimate_n: Option<f64>,
    /// Where and how hard the cargo lands if this stage does not open.
    pub if_fails: FailureOutput,
}
