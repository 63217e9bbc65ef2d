//! Parachute stages: what opens, when, and how its drag area grows.
//!
//! A cargo falls with its own drag area until its first stage opens. Each stage is triggered
//! after a time or at a height, waits for its line stretch, then inflates from the drag area the
//! system had then, `D_s`, to the stage's full drag area `D` (the whole system's, canopy and load)
//! by Pflanz's law `D(t) = D_s + (D - D_s) min(1, (t - t_s) / t_f)^j` (Knacke, *Parachute Recovery
//! Systems Design Manual*, NWC TP 6575, 1991, section 5: j about 6 for flat circular canopies, 2
//! for extended skirts, 1 for ribbon and ring-slot canopies). The filling time is given, or
//! Knacke's `t_f = n D0 / V` with the fill constant n (4 to 8 for solid round canopies), the
//! nominal diameter D0 and the speed V through the air at the start of inflation.
//!
//! A stage may be a cluster of `count` equal canopies: its full drag area is then
//! `count x cluster_efficiency` times one canopy's, the efficiency being the fraction of the sum
//! of their drag areas that the cluster achieves.
//!
//! Ordering: the stages open in their list order. A stage deploys at the first instant its
//! trigger is met and the stage before it is fully open; a trigger met earlier fires at that
//! instant. A stage left out (the failure case of an answer's `if_fails`) is simply not in the
//! list, so the next one follows the last one that opened.

use std::sync::Arc;

use super::atmosphere;
use super::constants::STANDARD_GRAVITY;
use super::limits::{self, Limit, Param, ParamError};

/// Most stages a cargo may have.
pub const MAX_STAGES: usize = 4;
/// Knacke's opening-force coefficient when none is given (1.5 to 1.8 for infinite-mass cases).
pub const DEFAULT_OPENING_FORCE_COEFFICIENT: f64 = 1.5;

/// A stage's full drag area (the whole system's, canopy and load).
pub const DRAG_AREA_M2: Limit = Limit { param: Param::DragAreaM2, min: 0.0, min_inclusive: false, max: 10_000.0 };
/// A canopy's nominal diameter.
pub const NOMINAL_DIAMETER_M: Limit =
    Limit { param: Param::NominalDiameterM, min: 0.0, min_inclusive: false, max: 200.0 };
/// A steady rate of descent at sea level.
pub const RATE_OF_DESCENT_MPS: Limit =
    Limit { param: Param::RateOfDescentMps, min: 0.1, min_inclusive: true, max: 100.0 };
/// The mass a rate of descent is rated at (the cargo's limits).
pub const RATED_MASS_KG: Limit = limits::MASS_KG.named(Param::RatedMassKg);
/// The air density a rate of descent is rated at.
pub const RATED_DENSITY_KG_M3: Limit =
    Limit { param: Param::RatedDensityKgM3, min: 0.0, min_inclusive: false, max: 2.0 };
/// The ISA altitude a rate of descent is rated at, above mean sea level.
pub const RATED_ALTITUDE_MSL_M: Limit =
    Limit { param: Param::RatedAltitudeMslM, min: -1_000.0, min_inclusive: true, max: limits::ISA_MAX_ALTITUDE_M };
/// Most canopies a cluster may have.
pub const MAX_CLUSTER: u32 = 8;
/// The fraction of the sum of its canopies' drag areas that a cluster achieves.
pub const CLUSTER_EFFICIENCY: Limit =
    Limit { param: Param::ClusterEfficiency, min: 0.0, min_inclusive: false, max: 1.0 };
/// A time trigger, seconds after release.
pub const DEPLOY_AFTER_S: Limit = Limit { param: Param::DeployAfterS, min: 0.0, min_inclusive: true, max: 3_600.0 };
/// A height trigger above the ground plane (also below the release height, checked with it).
pub const DEPLOY_AT_UP_M: Limit = Limit { param: Param::DeployAtUpM, min: 0.0, min_inclusive: false, max: 11_000.0 };
/// A height trigger above the terrain under the cargo (also below the release's height above it).
pub const DEPLOY_AT_HEIGHT_ABOVE_TERRAIN_M: Limit =
    Limit { param: Param::DeployAtHeightAboveTerrainM, min: 0.0, min_inclusive: false, max: 11_000.0 };
/// Line stretch: from the trigger to the start of inflation.
pub const LINE_STRETCH_S: Limit = Limit { param: Param::LineStretchS, min: 0.0, min_inclusive: true, max: 60.0 };
/// A given filling time.
pub const INFLATION_TIME_S: Limit = Limit { param: Param::InflationTimeS, min: 0.0, min_inclusive: true, max: 60.0 };
/// Knacke's fill constant n.
pub const FILL_CONSTANT: Limit = Limit { param: Param::FillConstant, min: 0.0, min_inclusive: false, max: 100.0 };
/// Pflanz's inflation exponent j.
pub const INFLATION_EXPONENT: Limit =
    Limit { param: Param::InflationExponent, min: 0.0, min_inclusive: false, max: 20.0 };
/// Knacke's opening-force coefficient Cx.
pub const OPENING_FORCE_COEFFICIENT: Limit =
    Limit { param: Param::OpeningForceCoefficient, min: 0.0, min_inclusive: false, max: 5.0 };
/// Longest a stage's name may be, characters.
pub const MAX_NAME_CHARS: usize = 64;

/// When a stage is triggered.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Trigger {
    /// This many seconds after release (static line, timer; 0 = at release).
    AfterRelease(f64),
    /// When the cargo descends through this height above the ground plane, m (a barometric
    /// altimeter zeroed at the reference elevation).
    AtHeight(f64),
    /// When the cargo descends through this height above the ground under it, m (a radar or
    /// laser altimeter): the terrain, or the reference plane without terrain. Met at release when
    /// the release is this low already.
    AboveGround(f64),
}

/// How long a stage takes to fill once its lines are stretched.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Filling {
    /// This many seconds (0: the drag area jumps to the full one).
    Time(f64),
    /// Knacke's `t_f = n D0 / V`, V the speed through the air at the start of inflation.
    FillConstant {
        /// The fill constant n.
        n: f64,
        /// The canopy's nominal diameter D0, m.
        nominal_diameter_m: f64,
    },
}

/// Where a stage's figures come from, echoed in answers: a catalogue entry and the figures
/// taken from it, each with its source.
#[derive(Debug, Clone, PartialEq)]
pub struct Provenance {
    /// The entry's id.
    pub id: String,
    /// The entry's name.
    pub name: String,
    /// The figures taken from it: (field, value as published, source).
    pub figures: Vec<(String, String, String)>,
    /// What an answer should say about the entry's use, in words: what was assumed where the
    /// entry is silent, a published limit the cargo exceeds.
    pub notes: Vec<String>,
}

/// One parachute stage, checked.
#[derive(Debug, Clone, PartialEq)]
pub struct Stage {
    name: String,
    provenance: Option<Arc<Provenance>>,
    drag_area_m2: f64,
    trigger: Trigger,
    delay_s: f64,
    line_stretch_s: f64,
    filling: Filling,
    exponent: f64,
    opening_force_coefficient: f64,
}

/// A stage's settings before they are checked; `None` takes the default.
#[derive(Debug, Clone, PartialEq)]
pub struct StageSpec {
    /// Its name, echoed in answers.
    pub name: String,
    /// The system's full drag area once this stage is open, m^2; of one canopy of a cluster.
    pub drag_area_m2: f64,
    /// How many equal canopies open together, 1 to [`MAX_CLUSTER`] (default 1).
    pub count: Option<u32>,
    /// The fraction of the sum of their drag areas the cluster achieves, (0, 1] (default 1).
    pub cluster_efficiency: Option<f64>,
    /// Where its figures come from (a catalogue entry), echoed in answers.
    pub provenance: Option<Arc<Provenance>>,
    /// Its trigger.
    pub trigger: Trigger,
    /// From the trigger to the start of inflation, s (default 0).
    pub line_stretch_s: Option<f64>,
    /// Its filling (default: instant).
    pub filling: Option<Filling>,
    /// Pflanz's exponent j (default 1).
    pub exponent: Option<f64>,
    /// Knacke's opening-force coefficient Cx (default 1.5).
    pub opening_force_coefficient: Option<f64>,
}

impl Stage {
    /// A checked stage; errors name the fields of [`StageSpec`].
    pub fn new(spec: StageSpec) -> Result<Self, Vec<ParamError>> {
        let mut errors = Vec::new();
        let chars = spec.name.chars().count();
        if chars == 0 || chars > MAX_NAME_CHARS || !limits::is_plain_text(&spec.name) {
            errors.push(ParamError::new(
                Param::StageName,
                format!("must be 1 to {MAX_NAME_CHARS} characters without control or format characters"),
            ));
        }
        errors.extend(DRAG_AREA_M2.check(spec.drag_area_m2).err());
        let count = spec.count.unwrap_or(1);
        if count == 0 || count > MAX_CLUSTER {
            errors.push(ParamError::new(
                Param::CanopyCount,
                format!("must be a whole number of canopies from 1 to {MAX_CLUSTER}, got {count}"),
            ));
        }
        let efficiency = spec.cluster_efficiency.unwrap_or(1.0);
        errors.extend(CLUSTER_EFFICIENCY.check(efficiency).err());
        errors.extend(
            match spec.trigger {
                Trigger::AfterRelease(s) => DEPLOY_AFTER_S.check(s),
                Trigger::AtHeight(up_m) => DEPLOY_AT_UP_M.check(up_m),
                Trigger::AboveGround(height_m) => DEPLOY_AT_HEIGHT_ABOVE_TERRAIN_M.check(height_m),
            }
            .err(),
        );
        let line_stretch_s = spec.line_stretch_s.unwrap_or(0.0);
        let exponent = spec.exponent.unwrap_or(1.0);
        let opening_force_coefficient = spec.opening_force_coefficient.unwrap_or(DEFAULT_OPENING_FORCE_COEFFICIENT);
        let filling = spec.filling.unwrap_or(Filling::Time(0.0));
        let checks = [
            (LINE_STRETCH_S, line_stretch_s),
            (INFLATION_EXPONENT, exponent),
            (OPENING_FORCE_COEFFICIENT, opening_force_coefficient),
        ];
        errors.extend(checks.iter().filter_map(|(limit, value)| limit.check(*value).err()));
        match filling {
            Filling::Time(seconds) => errors.extend(INFLATION_TIME_S.check(seconds).err()),
            Filling::FillConstant { n, nominal_diameter_m } => {
                errors.extend(FILL_CONSTANT.check(n).err());
                errors.extend(NOMINAL_DIAMETER_M.check(nominal_diameter_m).err());
            }
        }
        if !errors.is_empty() {
            return Err(errors);
        }
        Ok(Self {
            name: spec.name,
            provenance: spec.provenance,
            drag_area_m2: spec.drag_area_m2 * f64::from(count) * efficiency,
            trigger: spec.trigger,
            delay_s: 0.0,
            line_stretch_s,
            filling,
            exponent,
            opening_force_coefficient,
        })
    }

    /// The stage's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Where its figures come from, when a catalogue entry gave them.
    pub fn provenance(&self) -> Option<&Provenance> {
        self.provenance.as_deref()
    }

    /// The system's full drag area once this stage is open (every canopy of a cluster), m^2.
    pub fn drag_area_m2(&self) -> f64 {
        self.drag_area_m2
    }

    /// The trigger.
    pub fn trigger(&self) -> Trigger {
        self.trigger
    }

    /// How late (positive) or early the stage deploys against its trigger, s (an uncertainty's
    /// draw; 0 for a planned stage).
    pub fn delay_s(&self) -> f64 {
        self.delay_s
    }

    /// From the trigger to the start of inflation, s.
    pub fn line_stretch_s(&self) -> f64 {
        self.line_stretch_s
    }

    /// The filling.
    pub fn filling(&self) -> Filling {
        self.filling
    }

    /// The filling time for a speed through the air of `airspeed_mps` at the start of inflation, s.
    pub fn filling_time_s(&self, airspeed_mps: f64) -> f64 {
        match self.filling {
            Filling::Time(seconds) => seconds,
            // A canopy that starts to fill at rest in the air fills at its own pace, bounded.
            Filling::FillConstant { n, nominal_diameter_m } => {
                (n * nominal_diameter_m / airspeed_mps.max(1e-3)).min(INFLATION_TIME_S.max)
            }
        }
    }

    /// Pflanz's exponent j.
    pub fn exponent(&self) -> f64 {
        self.exponent
    }

    /// Knacke's opening-force coefficient Cx.
    pub fn opening_force_coefficient(&self) -> f64 {
        self.opening_force_coefficient
    }

    /// The same stage deploying `delay_s` later and with its full drag area scaled by `scale`
    /// (an uncertainty's draw).
    pub fn perturbed(&self, delay_s: f64, scale: f64) -> Self {
        // Up to the largest cluster of the largest canopies.
        let area = (self.drag_area_m2 * scale).clamp(f64::MIN_POSITIVE, DRAG_AREA_M2.max * f64::from(MAX_CLUSTER));
        Self { delay_s: self.delay_s + delay_s, drag_area_m2: area, ..self.clone() }
    }
}

/// The full drag area of a canopy of drag coefficient `cd` and nominal diameter `d0`, the load's
/// own drag neglected (as ballistic tables quote it): `Cd pi D0^2 / 4`.
pub fn canopy_drag_area_m2(drag_coefficient: f64, nominal_diameter_m: f64) -> f64 {
    drag_coefficient * std::f64::consts::PI * nominal_diameter_m * nominal_diameter_m / 4.0
}

/// The full drag area of a canopy that descends steadily at `rate_mps` carrying `rated_mass_kg`
/// in still air of `rated_density_kg_m3` at standard gravity: `2 m_r g0 / (rho_r v^2)`.
pub fn drag_area_for_rated_descent_m2(rate_mps: f64, rated_mass_kg: f64, rated_density_kg_m3: f64) -> f64 {
    2.0 * rated_mass_kg * STANDARD_GRAVITY / (rated_density_kg_m3 * rate_mps * rate_mps)
}

/// The density of the ISA (dry, 15 C and 1013.25 hPa at sea level) at the rating altitude
/// `altitude_msl_m`, checked against [`RATED_ALTITUDE_MSL_M`], kg/m^3.
pub fn rated_density_at_altitude(altitude_msl_m: f64) -> Result<f64, ParamError> {
    RATED_ALTITUDE_MSL_M.check(altitude_msl_m).map(atmosphere::isa_density_kg_m3)
}

/// Checks the number of stages.
pub fn check_count(count: usize) -> Result<(), ParamError> {
    if count == 0 || count > MAX_STAGES {
        Err(ParamError::new(Param::Stages, format!("must hold 1 to {MAX_STAGES} stages, got {count}")))
    } else {
        Ok(())
    }
}

/// Checks a drag coefficient of a canopy (the cargo's limits).
pub fn check_canopy_drag_coefficient(drag_coefficient: f64) -> Result<f64, ParamError> {
    limits::DRAG_COEFFICIENT.check(drag_coefficient)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ballistics::model::constants::SEA_LEVEL_DENSITY;

    fn spec() -> StageSpec {
        StageSpec {
            name: "main".into(),
            drag_area_m2: 30.0,
            count: None,
            cluster_efficiency: None,
            provenance: None,
            trigger: Trigger::AfterRelease(1.0),
            line_stretch_s: None,
            filling: None,
            exponent: None,
            opening_force_coefficient: None,
        }
    }

    #[test]
    fn defaults_are_instant_filling_exponent_one_and_knackes_cx() {
        let stage = Stage::new(spec()).unwrap();
        assert_eq!(stage.filling(), Filling::Time(0.0));
        assert_eq!(stage.line_stretch_s(), 0.0);
        assert_eq!(stage.exponent(), 1.0);
        assert_eq!(stage.opening_force_coefficient(), 1.5);
        assert_eq!(stage.delay_s(), 0.0);
    }

    #[test]
    fn every_bad_field_is_named() {
        let bad = StageSpec {
            name: String::new(),
            drag_area_m2: 0.0,
            count: Some(9),
            cluster_efficiency: Some(1.5),
            provenance: None,
            trigger: Trigger::AtHeight(-5.0),
            line_stretch_s: Some(-1.0),
            filling: Some(Filling::FillConstant { n: 0.0, nominal_diameter_m: f64::NAN }),
            exponent: Some(0.0),
            opening_force_coefficient: Some(9.0),
        };
        let errors = Stage::new(bad).unwrap_err();
        assert!(errors.iter().all(|e| e.parts.is_empty()));
        let params: Vec<Param> = errors.iter().map(|e| e.param).collect();
        assert_eq!(
            params,
            [
                Param::StageName,
                Param::DragAreaM2,
                Param::CanopyCount,
                Param::ClusterEfficiency,
                Param::DeployAtUpM,
                Param::LineStretchS,
                Param::InflationExponent,
                Param::OpeningForceCoefficient,
                Param::FillConstant,
                Param::NominalDiameterM
            ]
        );
    }

    #[test]
    fn drag_areas_from_a_canopy_and_from_a_rate_of_descent() {
        // A T-10 (35 ft, Cd 0.8): 72 m^2.
        let d0 = 35.0 * 0.3048;
        assert!((canopy_drag_area_m2(0.8, d0) - 0.8 * std::f64::consts::PI * d0 * d0 / 4.0).abs() < 1e-12);
        // 100 kg at 7 m/s: the weight balances the drag at sea level.
        let area = drag_area_for_rated_descent_m2(7.0, 100.0, SEA_LEVEL_DENSITY);
        assert!((0.5 * 1.225 * area * 49.0 - 100.0 * 9.80665).abs() < 1e-9);
    }

    #[test]
    fn knackes_filling_time_is_n_d0_over_v() {
        let stage = Stage::new(StageSpec {
            filling: Some(Filling::FillConstant { n: 6.0, nominal_diameter_m: 10.0 }),
            ..spec()
        })
        .unwrap();
        assert!((stage.filling_time_s(30.0) - 2.0).abs() < 1e-15);
        assert_eq!(stage.filling_time_s(0.0), INFLATION_TIME_S.max);
    }

    #[test]
    fn a_cluster_of_two_at_efficiency_one_is_one_canopy_of_twice_the_drag_area() {
        let two = Stage::new(StageSpec { count: Some(2), ..spec() }).unwrap();
        let one = Stage::new(StageSpec { drag_area_m2: 60.0, ..spec() }).unwrap();
        assert_eq!(two.drag_area_m2(), one.drag_area_m2());
        let lossy = Stage::new(StageSpec { count: Some(3), cluster_efficiency: Some(0.9), ..spec() }).unwrap();
        assert!((lossy.drag_area_m2() - 3.0 * 0.9 * 30.0).abs() < 1e-12);
        assert!(Stage::new(StageSpec { count: Some(0), ..spec() }).is_err());
        assert!(Stage::new(StageSpec { count: Some(8), ..spec() }).is_ok());
    }

    #[test]
    fn a_rated_descent_gives_the_rate_at_its_weight_and_density() {
        // 174.6 kg at 5.79 m/s in air of 1.0 kg/m^3: the weight balances the drag there.
        let area = drag_area_for_rated_descent_m2(5.79, 174.6, 1.0);
        assert!((0.5 * 1.0 * area * 5.79 * 5.79 - 174.6 * STANDARD_GRAVITY).abs() < 1e-9);
        // Twice the rated mass in the same air needs twice the drag area for the same rate.
        let (one, two) =
            (drag_area_for_rated_descent_m2(7.0, 100.0, 1.2), drag_area_for_rated_descent_m2(7.0, 200.0, 1.2));
        assert!((two - 2.0 * one).abs() < 1e-12);
        // The ISA: 1.225 kg/m^3 at sea level, 0.9093 at 3,000 m (USSA 1976 table).
        assert!((rated_density_at_altitude(0.0).unwrap() - 1.225).abs() < 1e-4);
        assert!((rated_density_at_altitude(3000.0).unwrap() - 0.9093).abs() < 1e-4);
        assert_eq!(rated_density_at_altitude(12_000.0).unwrap_err().param, Param::RatedAltitudeMslM);
    }
}
