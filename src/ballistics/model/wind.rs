//! Horizontal wind that varies with height: the air's velocity over the ground.
//!
//! As a vector, wind says where the air goes (`east`, `north`). As meteorologists and pilots
//! give it, a direction says where it comes from: a wind from 270 degrees blows toward the east.

use std::cell::Cell;
use std::sync::Arc;

use nalgebra::Vector2;

use super::limits::{self, Param, ParamError, Part};

/// The wind vector (air moving toward east, north) for a wind of `speed_mps` blowing from
/// `from_deg` (degrees true, clockwise from north).
pub fn vector_from(speed_mps: f64, from_deg: f64) -> Vector2<f64> {
    -unit_toward(from_deg) * speed_mps
}

/// The direction a wind vector comes from, degrees true in `[0, 360)`; 0 for calm air.
pub fn from_direction_deg(wind: Vector2<f64>) -> f64 {
    bearing_deg(-wind)
}

/// The bearing a horizontal vector points to, degrees true in `[0, 360)`; 0 for a zero vector.
pub fn bearing_deg(v: Vector2<f64>) -> f64 {
    let deg = v.x.atan2(v.y).to_degrees();
    let deg = if deg < 0.0 { deg + 360.0 } else { deg };
    if deg >= 360.0 { 0.0 } else { deg }
}

/// The unit vector pointing to a bearing in degrees true (east, north); exact for the cardinal
/// directions, so a wind from 270 has no north component at all.
pub fn unit_toward(bearing_deg: f64) -> Vector2<f64> {
    let quadrant = (bearing_deg / 90.0).floor();
    let (sin, cos) = (bearing_deg - 90.0 * quadrant).to_radians().sin_cos();
    match quadrant.rem_euclid(4.0) as u8 {
        0 => Vector2::new(sin, cos),
        1 => Vector2::new(cos, -sin),
        2 => Vector2::new(-sin, -cos),
        _ => Vector2::new(-cos, sin),
    }
}

/// One measured wind layer of a profile.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Layer {
    /// Height above the ground plane, m.
    pub up_m: f64,
    /// The wind vector at that height, m/s.
    pub velocity: Vector2<f64>,
}

impl Layer {
    /// A layer at `up_m` with a wind of `speed_mps` from `from_deg`.
    pub fn new(up_m: f64, speed_mps: f64, from_deg: f64) -> Result<Self, Vec<ParamError>> {
        let mut errors = Vec::new();
        for result in [
            limits::WIND_UP_M.check(up_m),
            limits::WIND_SPEED_MPS.check(speed_mps),
            limits::check_bearing(Param::FromDeg, from_deg),
        ] {
            if let Err(error) = result {
                errors.push(error);
            }
        }
        if errors.is_empty() { Ok(Self { up_m, velocity: vector_from(speed_mps, from_deg) }) } else { Err(errors) }
    }
}

/// How the wind speed grows with height from one reference measurement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ShearLaw {
    /// `w(z) = w_ref (z / z_ref)^exponent`.
    Power { exponent: f64 },
    /// `w(z) = w_ref ln(z / z0) / ln(z_ref / z0)` above the roughness length `z0`, zero below.
    Log { roughness_length_m: f64 },
}

/// The wind field: horizontal, a function of the height above the ground plane only.
#[derive(Debug, Clone, PartialEq)]
pub enum Wind {
    /// No wind.
    Calm,
    /// The same wind at every height.
    Constant(Vector2<f64>),
    /// Measured layers sorted by height, east/north components interpolated linearly between
    /// them and held at the end values outside them.
    Layers(Vec<Layer>),
    /// A shear law through one reference measurement at `reference_up_m`.
    Shear { reference_up_m: f64, reference: Vector2<f64>, law: ShearLaw },
    /// A forecast ensemble: the weighted mean of its members at every height, the members kept
    /// for the dispersion.
    Ensemble(Arc<Ensemble>),
}

/// Fewest members of an ensemble.
pub const MIN_MEMBERS: usize = 2;
/// Most members of an ensemble.
pub const MAX_MEMBERS: usize = 100;

/// The members of a forecast ensemble, their weights, and their weighted mean profile.
#[derive(Debug, Clone, PartialEq)]
pub struct Ensemble {
    members: Vec<Wind>,
    weights: Vec<f64>,
    /// The mean as one profile of layers, when every member is piecewise linear in height (then
    /// the mean is too, exactly); otherwise the members are averaged at every evaluation.
    mean: Option<Vec<Layer>>,
}

impl Ensemble {
    /// The members, in the order given.
    pub fn members(&self) -> &[Wind] {
        &self.members
    }

    /// The weights, normalized to sum to one.
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }

    /// The weighted mean wind at `up_m`.
    fn at(&self, up_m: f64) -> Vector2<f64> {
        match &self.mean {
            Some(layers) => interpolate(layers, up_m),
            None => self.members.iter().zip(&self.weights).map(|(member, w)| member.at(up_m) * *w).sum(),
        }
    }

    /// The same members turned and shifted by `change`, their weights kept.
    pub fn map(&self, change: impl Fn(&Wind) -> Wind) -> Wind {
        let members: Vec<Wind> = self.members.iter().map(change).collect();
        let mean = mean_layers(&members, &self.weights);
        Wind::Ensemble(Arc::new(Ensemble { members, weights: self.weights.clone(), mean }))
    }
}

/// The weighted mean of piecewise-linear winds as layers at the union of their heights; `None`
/// when a member is a shear law.
fn mean_layers(members: &[Wind], weights: &[f64]) -> Option<Vec<Layer>> {
    let mut heights = Vec::new();
    for member in members {
        match member {
            Wind::Calm | Wind::Constant(_) => {}
            Wind::Layers(layers) => heights.extend(layers.iter().map(|layer| layer.up_m)),
            Wind::Shear { .. } | Wind::Ensemble(_) => return None,
        }
    }
    heights.sort_by(f64::total_cmp);
    heights.dedup();
    if heights.is_empty() {
        heights.push(0.0);
    }
    let at = |up_m: f64| -> Vector2<f64> { members.iter().zip(weights).map(|(m, w)| m.at(up_m) * *w).sum() };
    Some(without_collinear(heights.into_iter().map(|up_m| Layer { up_m, velocity: at(up_m) }).collect()))
}

/// `layers` (sorted by height) without those on the straight line between the layers kept
/// either side of them, to rounding: they put no kink in the profile, so the integrator need not
/// restart a step at them. The wind between the kept layers is the same to rounding.
fn without_collinear(layers: Vec<Layer>) -> Vec<Layer> {
    let on_line = |from: &Layer, to: &Layer, between: &[Layer]| {
        between.iter().all(|layer| {
            let fraction = (layer.up_m - from.up_m) / (to.up_m - from.up_m);
            let line = from.velocity + (to.velocity - from.velocity) * fraction;
            let scale = from.velocity.norm().max(to.velocity.norm()).max(layer.velocity.norm()).max(1.0);
            (layer.velocity - line).norm() <= COLLINEAR_ROUNDING * scale
        })
    };
    let mut kept: Vec<Layer> = Vec::with_capacity(layers.len());
    let mut start = 0;
    for (i, layer) in layers.iter().enumerate() {
        // The kept run from `start` reaches `i` when every layer between lies on its line.
        if i >= start + 2 && on_line(&layers[start], layer, &layers[start + 1..i]) {
            kept.pop();
        } else if i > 0 {
            start = i - 1;
        }
        kept.push(*layer);
    }
    kept
}

/// How far from the line through its neighbours a layer may be and count as on it, relative to
/// the wind's speed there (a few roundings of the interpolation).
const COLLINEAR_ROUNDING: f64 = 8.0 * f64::EPSILON;

impl Wind {
    /// A constant wind given as the vector the air moves along, m/s.
    pub fn constant_vector(east_mps: f64, north_mps: f64) -> Result<Self, Vec<ParamError>> {
        let errors: Vec<ParamError> = [
            limits::check_component(Param::EastMps, limits::WIND_SPEED_MPS, east_mps),
            limits::check_component(Param::NorthMps, limits::WIND_SPEED_MPS, north_mps),
        ]
        .into_iter()
        .filter_map(Result::err)
        .collect();
        if !errors.is_empty() {
            return Err(errors);
        }
        let v = Vector2::new(east_mps, north_mps);
        if v.norm() > limits::WIND_SPEED_MPS.max {
            return Err(vec![ParamError::new(
                Param::Whole,
                format!(
                    "wind speed {:.3} m/s exceeds the {} m/s the model accepts",
                    v.norm(),
                    limits::WIND_SPEED_MPS.max
                ),
            )]);
        }
        Ok(Self::Constant(v))
    }

    /// A constant wind of `speed_mps` from `from_deg`.
    pub fn constant_from(speed_mps: f64, from_deg: f64) -> Result<Self, Vec<ParamError>> {
        Layer::new(0.0, speed_mps, from_deg).map(|layer| Self::Constant(layer.velocity))
    }

    /// A profile of 1 to [`limits::MAX_WIND_LAYERS`] layers at distinct heights (any order).
    pub fn layers(mut layers: Vec<Layer>) -> Result<Self, Vec<ParamError>> {
        if layers.is_empty() || layers.len() > limits::MAX_WIND_LAYERS {
            return Err(vec![ParamError::new(
                Param::Layers,
                format!("must hold 1 to {} layers, got {}", limits::MAX_WIND_LAYERS, layers.len()),
            )]);
        }
        layers.sort_by(|a, b| a.up_m.total_cmp(&b.up_m));
        if let Some(pair) = layers.windows(2).find(|pair| pair[0].up_m == pair[1].up_m) {
            return Err(vec![ParamError::new(
                Param::Layers,
                format!("two layers share the height {} m", pair[0].up_m),
            )]);
        }
        Ok(Self::Layers(without_collinear(layers)))
    }

    /// A shear law through a measurement of `speed_mps` from `from_deg` at `reference_up_m`.
    pub fn shear(reference_up_m: f64, speed_mps: f64, from_deg: f64, law: ShearLaw) -> Result<Self, Vec<ParamError>> {
        let mut errors = match Layer::new(reference_up_m, speed_mps, from_deg) {
            Ok(_) => Vec::new(),
            Err(errors) => errors,
        };
        errors.iter_mut().filter(|e| e.param == Param::UpM).for_each(|e| e.param = Param::ReferenceUpM);
        match law {
            ShearLaw::Power { exponent } => errors.extend(limits::POWER_LAW_EXPONENT.check(exponent).err()),
            ShearLaw::Log { roughness_length_m } => match limits::ROUGHNESS_LENGTH_M.check(roughness_length_m) {
                Err(error) => errors.push(error),
                Ok(z0) if reference_up_m.is_finite() && reference_up_m <= z0 => errors.push(ParamError::new(
                    Param::ReferenceUpM,
                    format!("must be above the roughness length {z0} m, got {reference_up_m}"),
                )),
                Ok(_) => {}
            },
        }
        if reference_up_m == 0.0 && matches!(law, ShearLaw::Power { .. }) {
            errors.push(ParamError::new(Param::ReferenceUpM, "must be above the ground for a power law"));
        }
        if !errors.is_empty() {
            return Err(errors);
        }
        Ok(Self::Shear { reference_up_m, reference: vector_from(speed_mps, from_deg), law })
    }

    /// A forecast ensemble of 2 to [`MAX_MEMBERS`] winds (none itself an ensemble), weighted by
    /// `weights` (normalized; equal when `None`). Errors name the members and the weights.
    pub fn ensemble(members: Vec<Wind>, weights: Option<Vec<f64>>) -> Result<Self, Vec<ParamError>> {
        let count = members.len();
        if !(MIN_MEMBERS..=MAX_MEMBERS).contains(&count) {
            return Err(vec![ParamError::new(
                Param::Members,
                format!("must hold {MIN_MEMBERS} to {MAX_MEMBERS} members, got {count}"),
            )]);
        }
        if members.iter().any(|member| matches!(member, Wind::Ensemble(_))) {
            return Err(vec![ParamError::new(Param::Members, "a member cannot itself be an ensemble")]);
        }
        let weights = weights.unwrap_or_else(|| vec![1.0; count]);
        let total: f64 = weights.iter().sum();
        if weights.len() != count {
            return Err(vec![ParamError::new(
                Param::Weights,
                format!("must hold one weight per member, {count}, got {}", weights.len()),
            )]);
        }
        if let Some(i) = weights.iter().position(|w| !(w.is_finite() && *w >= 0.0)) {
            return Err(vec![
                ParamError::new(Param::Whole, "must be a finite number at least 0").within(Part::Weight(i)),
            ]);
        }
        if !(total > 0.0 && total.is_finite()) {
            return Err(vec![ParamError::new(Param::Weights, "must not all be 0")]);
        }
        let weights: Vec<f64> = weights.iter().map(|w| w / total).collect();
        let mean = mean_layers(&members, &weights);
        Ok(Self::Ensemble(Arc::new(Ensemble { members, weights, mean })))
    }

    /// The ensemble behind this wind, if it is one.
    pub fn as_ensemble(&self) -> Option<&Ensemble> {
        match self {
            Self::Ensemble(ensemble) => Some(ensemble),
            _ => None,
        }
    }

    /// The number of forecast ensemble members (0 when this wind is not an ensemble).
    pub fn ensemble_size(&self) -> usize {
        self.as_ensemble().map_or(0, |ensemble| ensemble.members().len())
    }

    /// The wind vector at `up_m` above the ground plane, m/s.
    #[inline(always)]
    pub fn at(&self, up_m: f64) -> Vector2<f64> {
        match self {
            Self::Calm => Vector2::zeros(),
            Self::Constant(v) => *v,
            Self::Layers(layers) => interpolate(layers, up_m),
            Self::Shear { reference_up_m, reference, law } => reference * shear_factor(*law, *reference_up_m, up_m),
            Self::Ensemble(ensemble) => ensemble.at(up_m),
        }
    }

    /// The fastest the wind blows at any height up to `up_m`, m/s (a bound: over layers, the
    /// fastest layer at any height).
    pub fn fastest_below(&self, up_m: f64) -> f64 {
        match self {
            Self::Calm => 0.0,
            Self::Constant(v) => v.norm(),
            // Linear between the layers and held beyond them: fastest at a layer.
            Self::Layers(layers) => layers.iter().map(|layer| layer.velocity.norm()).fold(0.0, f64::max),
            // Both laws grow with height.
            Self::Shear { .. } => self.at(up_m).norm(),
            // A weighted mean is no faster than its fastest member.
            Self::Ensemble(ensemble) => {
                ensemble.members().iter().map(|member| member.fastest_below(up_m)).fold(0.0, f64::max)
            }
        }
    }

    /// Whether the wind is the same at every height.
    pub fn is_uniform(&self) -> bool {
        match self {
            Self::Calm | Self::Constant(_) => true,
            Self::Layers(layers) => layers.len() == 1,
            Self::Shear { .. } => false,
            Self::Ensemble(ensemble) => match &ensemble.mean {
                Some(layers) => layers.len() == 1,
                None => false,
            },
        }
    }
}

/// The ratio `w(up_m) / w(reference_up_m)` of a shear law.
#[inline(never)]
fn shear_factor(law: ShearLaw, reference_up_m: f64, up_m: f64) -> f64 {
    match law {
        ShearLaw::Power { exponent } => {
            if up_m <= 0.0 {
                0.0
            } else {
                (up_m / reference_up_m).powf(exponent)
            }
        }
        ShearLaw::Log { roughness_length_m } => {
            if up_m <= roughness_length_m {
                0.0
            } else {
                (up_m / roughness_length_m).ln() / (reference_up_m / roughness_length_m).ln()
            }
        }
    }
}

/// How far beyond a height the piece of a profile is chosen that the height moves into, m: layer
/// heights closer than that to it count as passed (the wind's and the air's own levels, which may
/// differ in the last bits, are entered together).
pub const ENTRY_NUDGE_M: f64 = 1e-6;

/// The wind of one fall, fast to evaluate inside the integrator: a layered profile (or an
/// ensemble's mean one) is read by the formula of the layer it was entered in, extended beyond
/// that layer's heights (the integrator cuts its steps where they leave it), without a search
/// per evaluation; inside the layer the same values as [`Wind::at`], bit for bit.
#[derive(Debug)]
pub enum WindProfile<'a> {
    /// The same wind at every height.
    Uniform(Vector2<f64>),
    /// Layers sorted by height, and the index of the first layer at or above the piece entered.
    Layers { layers: &'a [Layer], upper: Cell<usize> },
    /// A shear law or an ensemble averaged at every evaluation.
    Other(&'a Wind),
}

impl Wind {
    /// This wind prepared for the evaluations of one fall.
    pub fn profile(&self) -> WindProfile<'_> {
        let layers = match self {
            Self::Calm => return WindProfile::Uniform(Vector2::zeros()),
            Self::Constant(v) => return WindProfile::Uniform(*v),
            Self::Layers(layers) => layers,
            Self::Ensemble(ensemble) => match &ensemble.mean {
                Some(layers) => layers,
                None => return WindProfile::Other(self),
            },
            Self::Shear { .. } => return WindProfile::Other(self),
        };
        match layers.as_slice() {
            [only] => WindProfile::Uniform(only.velocity),
            _ => WindProfile::Layers { layers, upper: Cell::new(0) },
        }
    }
}

impl WindProfile<'_> {
    /// The wind vector at `up_m` above the ground plane, m/s, as [`Wind::at`] gives it.
    pub fn at(&self, up_m: f64) -> Vector2<f64> {
        match self {
            Self::Layers { layers, .. } => interpolate(layers, up_m),
            _ => self.in_piece(up_m),
        }
    }

    /// Enters the layer that holds `up_m`, or on a layer's height the one above it when `rising`
    /// (the one below otherwise), and gives its lowest and highest heights; `None` for a wind
    /// without layers.
    pub fn enter(&self, up_m: f64, rising: bool) -> Option<(f64, f64)> {
        let Self::Layers { layers, upper } = self else {
            return None;
        };
        let toward = if rising { up_m + ENTRY_NUDGE_M } else { up_m - ENTRY_NUDGE_M };
        let i = layers.partition_point(|layer| layer.up_m < toward);
        upper.set(i);
        let below = i.checked_sub(1).map_or(f64::NEG_INFINITY, |i| layers[i].up_m);
        Some((below, layers.get(i).map_or(f64::INFINITY, |layer| layer.up_m)))
    }

    /// The wind vector at `up_m` by the formula of the layer entered last, m/s.
    #[inline(always)]
    pub fn in_piece(&self, up_m: f64) -> Vector2<f64> {
        match self {
            Self::Uniform(v) => *v,
            Self::Layers { layers, upper } => between(layers, upper.get(), up_m),
            Self::Other(wind) => wind.at(up_m),
        }
    }
}

#[inline(never)]
fn interpolate(layers: &[Layer], up_m: f64) -> Vector2<f64> {
    between(layers, layers.partition_point(|layer| layer.up_m < up_m), up_m)
}

/// The wind at `up_m` between the layers `upper - 1` and `upper` (or the end layer held).
#[inline(always)]
fn between(layers: &[Layer], upper: usize, up_m: f64) -> Vector2<f64> {
    match (upper.checked_sub(1).and_then(|i| layers.get(i)), layers.get(upper)) {
        (Some(below), Some(above)) => {
            let fraction = (up_m - below.up_m) / (above.up_m - below.up_m);
            below.velocity + (above.velocity - below.velocity) * fraction
        }
        (Some(only), None) | (None, Some(only)) => only.velocity,
        (None, None) => Vector2::zeros(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ballistics::testing::{drop, named, reference_cargo};
    use crate::ballistics::{Atmosphere, Model, simulate};

    /// Layers every 20 m from 0 to 1,980 m whose wind grows along one line, and a kink at `kink`.
    fn on_a_line(kink: Option<usize>) -> Vec<Layer> {
        (0..100)
            .map(|i| {
                let (east, north) = (2.0 + 0.1 * f64::from(i), -1.0 + 0.05 * f64::from(i));
                let bend = if Some(i as usize) == kink { 3.0 } else { 0.0 };
                Layer { up_m: 20.0 * f64::from(i), velocity: Vector2::new(east + bend, north) }
            })
            .collect()
    }

    #[test]
    fn no_wind_below_a_height_is_faster_than_its_fastest_below() {
        let layers = Wind::layers(vec![
            Layer::new(0.0, 4.0, 90.0).unwrap(),
            Layer::new(300.0, 12.0, 180.0).unwrap(),
            Layer::new(900.0, 7.0, 270.0).unwrap(),
        ])
        .unwrap();
        let shear = Wind::shear(10.0, 8.0, 270.0, ShearLaw::Log { roughness_length_m: 0.03 }).unwrap();
        let ensemble = Wind::ensemble(vec![layers.clone(), shear.clone()], Some(vec![0.3, 0.7])).unwrap();
        // The bound is the fastest wind itself, except for an ensemble's mean (its fastest member).
        for (wind, tight) in [
            (Wind::Calm, true),
            (Wind::constant_from(6.0, 45.0).unwrap(), true),
            (layers, true),
            (shear, true),
            (ensemble, false),
        ] {
            let fastest = wind.fastest_below(1500.0);
            let seen = (-100..=1500).map(|up| wind.at(f64::from(up)).norm()).fold(0.0, f64::max);
            assert!(seen <= fastest * (1.0 + 1e-12), "{wind:?}: {seen} above {fastest}");
            assert!(!tight || seen >= fastest * (1.0 - 1e-12), "{wind:?}: the bound {fastest} is loose ({seen})");
        }
    }

    #[test]
    fn collinear_layers_are_merged_and_the_wind_between_them_kept() {
        let Wind::Layers(merged) = Wind::layers(on_a_line(None)).unwrap() else { panic!("layers") };
        assert_eq!(merged.len(), 2, "{merged:?}");
        let Wind::Layers(bent) = Wind::layers(on_a_line(Some(40))).unwrap() else { panic!("layers") };
        assert_eq!(bent.iter().map(|l| l.up_m).collect::<Vec<_>>(), [0.0, 780.0, 800.0, 820.0, 1980.0]);
        // A fall through the merged layers is the fall through the two ends, step for step, and
        // cheaper than through every level (each a restart of the integrator's step).
        let fall = |wind: Wind| {
            let atmosphere = Atmosphere::isa(15.0, 0.0).unwrap();
            let s = drop(reference_cargo(), 1900.0, nalgebra::Vector3::new(40.0, 0.0, 0.0), atmosphere, wind);
            simulate(&s, Model::Numerical).unwrap()
        };
        let line = on_a_line(None);
        let merged_fall = fall(Wind::layers(line.clone()).unwrap());
        let ends_fall = fall(Wind::Layers(vec![line[0], line[99]]));
        assert_eq!((merged_fall.at, merged_fall.stats), (ends_fall.at, ends_fall.stats));
        let every_level = fall(Wind::Layers(line));
        assert!(every_level.stats.evaluations > merged_fall.stats.evaluations);
        assert!((every_level.at.position - merged_fall.at.position).norm() < 1e-6);
        let given = Wind::Layers(on_a_line(Some(40)));
        for k in 0..=3960 {
            let up_m = 0.5 * f64::from(k);
            let (a, b) = (Wind::Layers(bent.clone()).at(up_m), given.at(up_m));
            assert!((a - b).norm() < 1e-12, "{up_m}: {a} vs {b}");
        }
    }

    fn close(a: Vector2<f64>, b: Vector2<f64>) -> bool {
        (a - b).norm() < 1e-12
    }

    #[test]
    fn a_profile_reads_every_wind_as_the_wind_does_bit_for_bit_inside_the_layer_entered() {
        let layers = Wind::layers(
            (0..100)
                .map(|i| Layer::new(f64::from(i) * 20.0, 3.0 + f64::from(i % 7), f64::from(i * 37 % 360)).unwrap())
                .collect(),
        )
        .unwrap();
        let one = Wind::layers(vec![Layer::new(80.0, 7.0, 200.0).unwrap()]).unwrap();
        let shear = Wind::shear(200.0, 10.0, 270.0, ShearLaw::Power { exponent: 0.143 }).unwrap();
        let ensemble = Wind::ensemble(vec![layers.clone(), Wind::constant_vector(2.0, -1.0).unwrap()], None).unwrap();
        // Down a fall, a jump back up, on layers exactly, and outside.
        let mut heights: Vec<f64> = (0..=400).map(|i| 2100.0 - 5.3 * f64::from(i)).collect();
        heights.extend([1500.0, 1520.0, 0.0, 20.0, -30.0, 1980.0, 5000.0, 40.0, 39.999, 40.001]);
        for wind in [Wind::Calm, Wind::constant_vector(3.0, 4.0).unwrap(), one, layers.clone(), shear, ensemble] {
            let profile = wind.profile();
            for &up in &heights {
                assert_eq!(profile.at(up), wind.at(up), "{wind:?} at {up} m");
                for rising in [false, true] {
                    if let Some((below, above)) = profile.enter(up, rising) {
                        assert!(below <= up && up <= above, "{up} m in [{below}, {above}]");
                    }
                    // On a layer's height the layer above gives its value up to rounding.
                    assert!(close(profile.in_piece(up), wind.at(up)), "{wind:?} at {up} m");
                }
            }
        }
        // On a layer's height the layer it moves into; beyond its heights its formula extended.
        let profile = layers.profile();
        assert_eq!(profile.enter(40.0, false), Some((20.0, 40.0)));
        assert_eq!(profile.enter(40.0, true), Some((40.0, 60.0)));
        let (low, high) = (layers.at(40.0), layers.at(60.0));
        assert!(close(profile.in_piece(80.0), high + (high - low)));
        assert_eq!(profile.enter(-5.0, false), Some((f64::NEG_INFINITY, 0.0)));
        assert_eq!(profile.enter(1990.0, false), Some((1980.0, f64::INFINITY)));
        assert_eq!(profile.in_piece(3000.0), layers.at(1990.0));
    }

    #[test]
    fn cardinal_bearings_are_exact_and_others_are_unit_vectors() {
        assert_eq!(unit_toward(0.0), Vector2::new(0.0, 1.0));
        assert_eq!(unit_toward(90.0), Vector2::new(1.0, 0.0));
        assert_eq!(unit_toward(180.0), Vector2::new(0.0, -1.0));
        assert_eq!(unit_toward(270.0), Vector2::new(-1.0, 0.0));
        for deg in [1.0, 45.0, 123.4, 200.0, 359.99] {
            let u = unit_toward(deg);
            let (sin, cos) = f64::to_radians(deg).sin_cos();
            assert!((u - Vector2::new(sin, cos)).norm() < 1e-15, "{deg}");
            assert!((bearing_deg(u) - deg).abs() < 1e-12, "{deg}");
        }
    }

    #[test]
    fn a_wind_from_the_west_blows_toward_the_east() {
        assert!(close(vector_from(10.0, 270.0), Vector2::new(10.0, 0.0)));
        assert!(close(vector_from(10.0, 0.0), Vector2::new(0.0, -10.0)));
        assert!((from_direction_deg(Vector2::new(10.0, 0.0)) - 270.0).abs() < 1e-12);
        assert!((from_direction_deg(Vector2::new(0.0, -10.0)) - 0.0).abs() < 1e-12);
    }

    #[test]
    fn layers_interpolate_components_and_hold_the_ends() {
        let wind = Wind::layers(vec![
            Layer::new(100.0, 10.0, 270.0).unwrap(),
            Layer::new(0.0, 0.0, 0.0).unwrap(),
            Layer::new(200.0, 10.0, 180.0).unwrap(),
        ])
        .unwrap();
        assert!(close(wind.at(-5.0), Vector2::zeros()));
        assert!(close(wind.at(50.0), Vector2::new(5.0, 0.0)));
        assert!(close(wind.at(150.0), Vector2::new(5.0, 5.0)));
        assert!(close(wind.at(100.0), Vector2::new(10.0, 0.0)));
        assert!(close(wind.at(500.0), Vector2::new(0.0, 10.0)));
    }

    #[test]
    fn duplicate_layer_heights_are_refused() {
        let layer = Layer::new(10.0, 1.0, 90.0).unwrap();
        assert!(Wind::layers(vec![layer, layer]).is_err());
        assert!(Wind::layers(vec![]).is_err());
    }

    #[test]
    fn shear_laws_pass_through_the_reference_and_vanish_at_the_ground() {
        for law in [ShearLaw::Power { exponent: 1.0 / 7.0 }, ShearLaw::Log { roughness_length_m: 0.03 }] {
            let wind = Wind::shear(10.0, 8.0, 270.0, law).unwrap();
            assert!(close(wind.at(10.0), Vector2::new(8.0, 0.0)));
            assert!(close(wind.at(0.0), Vector2::zeros()));
            assert!(wind.at(100.0).x > 8.0);
        }
        let log = Wind::shear(10.0, 8.0, 270.0, ShearLaw::Log { roughness_length_m: 0.5 }).unwrap();
        assert!(close(log.at(0.4), Vector2::zeros()));
    }

    #[test]
    fn an_ensemble_is_the_weighted_mean_of_its_members_at_every_height() {
        let a =
            Wind::layers(vec![Layer::new(0.0, 4.0, 270.0).unwrap(), Layer::new(100.0, 8.0, 270.0).unwrap()]).unwrap();
        let b = Wind::constant_from(6.0, 180.0).unwrap();
        let ensemble = Wind::ensemble(vec![a.clone(), b.clone()], Some(vec![3.0, 1.0])).unwrap();
        for up in [-10.0, 0.0, 37.0, 100.0, 500.0] {
            assert!(close(ensemble.at(up), a.at(up) * 0.75 + b.at(up) * 0.25), "{up}");
        }
        // A shear law member is averaged at every evaluation, exactly too.
        let shear = Wind::shear(10.0, 8.0, 270.0, ShearLaw::Power { exponent: 0.143 }).unwrap();
        let mixed = Wind::ensemble(vec![shear.clone(), b.clone()], None).unwrap();
        assert!(close(mixed.at(55.0), (shear.at(55.0) + b.at(55.0)) * 0.5));
        assert_eq!(named(&Wind::ensemble(vec![b.clone()], None).unwrap_err()[0]), (vec![], Param::Members));
        let one_weight = Wind::ensemble(vec![b.clone(), b.clone()], Some(vec![1.0])).unwrap_err();
        assert_eq!(named(&one_weight[0]), (vec![], Param::Weights));
        let negative = Wind::ensemble(vec![b.clone(), b], Some(vec![1.0, -1.0])).unwrap_err();
        assert_eq!(named(&negative[0]), (vec![Part::Weight(1)], Param::Whole));
    }

    #[test]
    fn invalid_winds_name_their_fields() {
        let errors = Wind::constant_from(-1.0, 400.0).unwrap_err();
        let params: Vec<_> = errors.iter().map(named).collect();
        assert_eq!(params, [(vec![], Param::SpeedMps), (vec![], Param::FromDeg)]);
        let errors = Wind::shear(0.01, 5.0, 90.0, ShearLaw::Log { roughness_length_m: 0.1 }).unwrap_err();
        assert_eq!(named(&errors[0]), (vec![], Param::ReferenceUpM));
    }
}
