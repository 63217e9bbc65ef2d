//! A stick: several bundles dropped in one pass, one after another at a fixed interval, the
//! aircraft keeping its velocity.

use crate::ballistics::model::cargo::Cargo;
use crate::ballistics::model::limits::{Param, ParamError};

/// Most bundles in a stick.
pub const MAX_BUNDLES: usize = 40;
/// Longest interval between two exits, s.
pub const MAX_INTERVAL_S: f64 = 10.0;
/// Largest standard deviation of an exit's timing, s.
pub const MAX_EXIT_JITTER_S: f64 = 10.0;

/// The bundles of a pass in exit order, the interval between exits and how much each exit after
/// the first may be early or late (a standard deviation, drawn independently per exit).
#[derive(Debug, Clone, PartialEq)]
pub struct Stick {
    bundles: Vec<Cargo>,
    interval_s: f64,
    exit_jitter_s: f64,
}

impl Stick {
    /// One bundle: a single cargo's drop.
    pub fn single(cargo: Cargo) -> Self {
        Self { bundles: vec![cargo], interval_s: 0.0, exit_jitter_s: 0.0 }
    }

    /// 1 to [`MAX_BUNDLES`] bundles, `interval_s` in [0, [`MAX_INTERVAL_S`]], `exit_jitter_s`
    /// in [0, [`MAX_EXIT_JITTER_S`]]; errors name the count, the interval and the jitter.
    pub fn new(bundles: Vec<Cargo>, interval_s: f64, exit_jitter_s: f64) -> Result<Self, Vec<ParamError>> {
        let mut errors = Vec::new();
        if !(1..=MAX_BUNDLES).contains(&bundles.len()) {
            let count = bundles.len();
            errors.push(ParamError::new(Param::BundleCount, format!("must be in [1, {MAX_BUNDLES}], got {count}")));
        }
        for (param, value, max) in
            [(Param::IntervalS, interval_s, MAX_INTERVAL_S), (Param::ExitJitterS, exit_jitter_s, MAX_EXIT_JITTER_S)]
        {
            if !(value.is_finite() && (0.0..=max).contains(&value)) {
                errors.push(ParamError::new(param, format!("must be a finite number in [0, {max}] s, got {value}")));
            }
        }
        if errors.is_empty() { Ok(Self { bundles, interval_s, exit_jitter_s }) } else { Err(errors) }
    }

    /// The bundles, in exit order.
    pub fn bundles(&self) -> &[Cargo] {
        &self.bundles
    }

    /// The time between two exits, s.
    pub fn interval_s(&self) -> f64 {
        self.interval_s
    }

    /// The standard deviation of each exit after the first, s.
    pub fn exit_jitter_s(&self) -> f64 {
        self.exit_jitter_s
    }

    /// When bundle `k` exits after the first, s.
    pub fn exit_s(&self, k: usize) -> f64 {
        k as f64 * self.interval_s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stick_is_checked_and_its_exits_are_an_interval_apart() {
        let cargo = Cargo::new(10.0, 1.0, 0.1).unwrap();
        let stick = Stick::new(vec![cargo.clone(); 3], 1.5, 0.2).unwrap();
        assert_eq!((0..3).map(|k| stick.exit_s(k)).collect::<Vec<_>>(), [0.0, 1.5, 3.0]);
        assert_eq!(Stick::single(cargo.clone()).bundles().len(), 1);
        let params = |result: Result<Stick, Vec<ParamError>>| -> Vec<Param> {
            result.unwrap_err().into_iter().map(|e| e.param).collect()
        };
        assert_eq!(params(Stick::new(Vec::new(), 1.0, 0.0)), [Param::BundleCount]);
        assert_eq!(params(Stick::new(vec![cargo.clone(); 41], 1.0, 0.0)), [Param::BundleCount]);
        assert_eq!(params(Stick::new(vec![cargo.clone()], 10.5, f64::NAN)), [Param::IntervalS, Param::ExitJitterS]);
        assert_eq!(params(Stick::new(vec![cargo], -0.1, -1.0)), [Param::IntervalS, Param::ExitJitterS]);
    }
}
