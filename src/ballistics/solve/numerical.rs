//! The full model, integrated: impact and dense-output trajectory.
//!
//! Without parachutes the fall is one integration from release to the ground. With them it is a
//! sequence of phases, each ending exactly at an event that changes the equations: a stage's
//! trigger (a time, or a height located on the dense output like the ground), the end of its
//! line stretch, the end of its inflation. No step crosses an event. During an inflation the
//! drag force is maximised on the dense output of every step: the opening load.

use nalgebra::Vector2;

use super::contact::{ContactError, Search};
use super::dynamics::{self, DragLaw, Dynamics, STATE_LEN, State, UP};
use super::integrator::{self, Contact, DenseStep, End, Ending, IntegrationError, Stats, Tolerances};
use super::outcome::{Impact, Inflation, Model, Opening, Sample, SolveError, StageOutcome};
use crate::ballistics::model::ground::Rectangle;
use crate::ballistics::model::parachute::{Stage, Trigger};
use crate::ballistics::model::scenario::Scenario;

/// Where `scenario` lands under the full model.
pub fn impact(scenario: &Scenario, tolerances: &Tolerances) -> Result<Impact, SolveError> {
    let (ending, stages) = integrate(scenario, tolerances, None)?;
    Ok(to_impact(scenario, &ending, stages))
}

/// The impact and the dense output of every step, to sample the path at any time.
pub fn impact_with_steps(
    scenario: &Scenario,
    tolerances: &Tolerances,
) -> Result<(Impact, Vec<DenseStep<STATE_LEN>>), SolveError> {
    let mut steps = Vec::with_capacity(64);
    let (ending, stages) = integrate(scenario, tolerances, Some(&mut |step: &DenseStep<STATE_LEN>| steps.push(*step)))?;
    Ok((to_impact(scenario, &ending, stages), steps))
}

fn integrate(
    scenario: &Scenario,
    tolerances: &Tolerances,
    observer: Option<&mut dyn FnMut(&DenseStep<STATE_LEN>)>,
) -> Result<(Ending<STATE_LEN>, Vec<StageOutcome>), SolveError> {
    let system = Dynamics::new(scenario);
    let start = system.initial_state();
    let mut watch = GroundWatch::new(scenario, tolerances.max_checks);
    if scenario.cargo().stages().is_empty() {
        if watch.search.is_none() {
            let ending = integrator::integrate(&system, 0.0, start, End::at_zero(UP), tolerances, observer)?;
            return Ok((ending, Vec::new()));
        }
        let end = End { watch: UP, level: watch.level, time: f64::INFINITY };
        let result = integrator::integrate_to_contact(&system, 0.0, start, end, tolerances, observer, Some(&mut watch))
            .map(|ending| (ending, Vec::new()))
            .map_err(SolveError::from);
        return watch.finish(result);
    }
    let mut descent = Descent { system, stages: scenario.cargo().stages(), tolerances, observer, watch };
    let result = descent.run(start);
    descent.watch.finish(result)
}

/// The terrain contact of a fall, when it falls onto terrain: the search over each step, the
/// first contact found, and why the search stopped without one, if it did (the path left the
/// surface, or the search made all its checks).
struct GroundWatch<'a> {
    search: Option<Search<'a>>,
    /// The level the height is watched for: the plane's 0, or none (`-inf`) over terrain.
    level: f64,
    /// The height above the surface the search looks for: 0, the ground, or a stage's
    /// [`Trigger::AboveGround`] while it is armed, m.
    above_m: f64,
    /// The last contact found in a step (with the surface raised by `above_m`).
    contact: Option<f64>,
    stopped: Option<ContactError>,
    /// The fastest wind the fall can meet, m/s.
    wind_mps: f64,
}

/// How far above the surface the ends of a step must bound its path for the step to be cleared
/// without its dense output, m: the dense output keeps within the integration's tolerance (a
/// micrometre or so) of the path the ends bound.
const CLEAR_MARGIN_M: f64 = 1.0;

impl<'a> GroundWatch<'a> {
    fn new(scenario: &'a Scenario, max_checks: u32) -> Self {
        let search = scenario.ground().surface().map(|surface| Search::new(surface, max_checks));
        let level = if search.is_some() { f64::NEG_INFINITY } else { 0.0 };
        // Only a fall onto terrain asks how far the wind can carry it. Rising, the cargo
        // decelerates at least by gravity: no higher than `top`.
        let wind_mps = if search.is_some() {
            let rise = scenario.velocity().z.max(0.0);
            let top = scenario.position().z + rise * rise / (2.0 * scenario.environment().gravity_mps2());
            scenario.environment().wind().fastest_below(top)
        } else {
            0.0
        };
        Self { search, level, above_m: 0.0, contact: None, stopped: None, wind_mps }
    }

    /// Whether `ending` is on the ground: at the plane's level, or at the contact found.
    fn landed(&self, end: &End, ending: &Ending<STATE_LEN>) -> bool {
        ending.at_level
            && match self.search {
                None => end.level == self.level,
                Some(_) => self.stopped.is_some() || (self.above_m == 0.0 && self.contact == Some(ending.t)),
            }
    }

    /// The result of the integration, with the surface checks counted as evaluations, or
    /// why the search stopped.
    fn finish(
        self,
        result: Result<(Ending<STATE_LEN>, Vec<StageOutcome>), SolveError>,
    ) -> Result<(Ending<STATE_LEN>, Vec<StageOutcome>), SolveError> {
        if let Some(stopped) = self.stopped {
            return Err(stopped.into());
        }
        let checks = self.search.map_or(0, |search| search.checks);
        result.map(|(mut ending, stages)| {
            ending.stats.evaluations += checks;
            (ending, stages)
        })
    }
}

impl Contact<STATE_LEN> for GroundWatch<'_> {
    /// A step is clear when its ends bound its path more than [`CLEAR_MARGIN_M`] above the
    /// surface. The wind has no vertical part and drag opposes the motion through the air, so
    /// while the cargo rises it decelerates by more than gravity: it turns down at most once, and
    /// over a step its height is lowest at an end. Its horizontal velocity relaxes toward the
    /// wind along the path, so its speed stays within the larger of its start's and the fastest
    /// wind's, which bounds how far it moves.
    fn clear(&mut self, t0: f64, y0: &State, t1: f64, y1: &State) -> bool {
        let Some(search) = self.search.as_mut() else {
            return true;
        };
        let speed = (y0[1] * y0[1] + y0[2] * y0[2]).sqrt().max(self.wind_mps);
        let reach = speed * (t1 - t0);
        let (east, north) = (y0[dynamics::EAST], y0[dynamics::NORTH]);
        let rectangle = Rectangle { east: (east - reach, east + reach), north: (north - reach, north + reach) };
        let lowest = y0[UP].min(y1[UP]) - CLEAR_MARGIN_M;
        search.clears(&rectangle, lowest, self.above_m).unwrap_or(false)
    }

    fn first(&mut self, step: &DenseStep<STATE_LEN>) -> Option<f64> {
        let search = self.search.as_mut()?;
        match search.first_contact(step, (step.start(), step.end()), self.above_m) {
            Ok(found) => {
                self.contact = found;
                found
            }
            Err(stopped) => {
                self.stopped = Some(stopped);
                Some(step.start())
            }
        }
    }
}

/// Where a staged fall is between events.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Phase {
    /// Waiting for stage `k`'s trigger; the stage before it has been fully open since `armed_at`.
    Armed { k: usize, armed_at: f64 },
    /// Stage `k`'s height trigger was met; it deploys at `at`, its delay later.
    Delayed { k: usize, at: f64 },
    /// Stage `k` deployed; its lines are stretched at `until`.
    Stretching { k: usize, until: f64 },
    /// Stage `k` inflates until `until`.
    Inflating { k: usize, until: f64 },
    /// Every stage is fully open.
    Open,
}

/// A staged fall, integrated phase by phase.
struct Descent<'a, 'o> {
    system: Dynamics<'a>,
    stages: &'a [Stage],
    tolerances: &'a Tolerances,
    observer: Option<&'o mut dyn FnMut(&DenseStep<STATE_LEN>)>,
    watch: GroundWatch<'a>,
}

impl Descent<'_, '_> {
    fn run(&mut self, start: State) -> Result<(Ending<STATE_LEN>, Vec<StageOutcome>), SolveError> {
        let mut outcomes = vec![StageOutcome::default(); self.stages.len()];
        let (mut t, mut y, mut stats) = (0.0, start, Stats::default());
        let mut phase = Phase::Armed { k: 0, armed_at: 0.0 };
        loop {
            let (end, rewind) = self.end_of(phase, t, &y);
            self.watch.above_m = match phase {
                Phase::Armed { k, .. } => match self.trigger(k) {
                    Trigger::AboveGround(height_m) => height_m,
                    _ => 0.0,
                },
                _ => 0.0,
            };
            let ending = if end.time <= t || (end.level > 0.0 && y[UP] <= end.level) {
                // The event is due now: nothing to integrate.
                Ending { at_level: end.level > 0.0, t, state: y, stats: Stats::default() }
            } else {
                self.phase(phase, t, y, end, rewind, &mut stats, &mut outcomes)?
            };
            stats = add(stats, ending.stats);
            (t, y) = (ending.t, ending.state);
            if self.watch.landed(&end, &ending) {
                return Ok((Ending { stats, ..ending }, outcomes));
            }
            phase = self.event(phase, t, &y, &mut outcomes);
        }
    }

    /// Stage `k`'s trigger as this fall meets it: on the plane, a height above the ground is a
    /// height above the reference plane.
    fn trigger(&self, k: usize) -> Trigger {
        match self.stages[k].trigger() {
            Trigger::AboveGround(height_m) if self.watch.search.is_none() => Trigger::AtHeight(height_m),
            trigger => trigger,
        }
    }

    /// Where the integration of `phase` ends, from `(t, y)`, and the delay to rewind by when a
    /// height trigger is to fire before the height is reached (a negative delay).
    fn end_of(&self, phase: Phase, t: f64, y: &State) -> (End, f64) {
        let to_ground = |time: f64| End { watch: UP, level: self.watch.level, time };
        match phase {
            Phase::Armed { k, armed_at } => {
                let stage = &self.stages[k];
                match self.trigger(k) {
                    Trigger::AfterRelease(seconds) => (to_ground((seconds + stage.delay_s()).max(armed_at)), 0.0),
                    // Below the height already (a perturbed release): due now.
                    Trigger::AtHeight(up_m) if y[UP] <= up_m => (to_ground(t), 0.0),
                    Trigger::AtHeight(up_m) => {
                        (End { watch: UP, level: up_m, time: f64::INFINITY }, stage.delay_s().min(0.0))
                    }
                    // Over terrain: the search's contact with the surface raised this much (at once
                    // when the cargo is that low already).
                    Trigger::AboveGround(_) => (to_ground(f64::INFINITY), stage.delay_s().min(0.0)),
                }
            }
            Phase::Delayed { at: until, .. } | Phase::Stretching { until, .. } | Phase::Inflating { until, .. } => {
                (to_ground(until), 0.0)
            }
            Phase::Open => (to_ground(f64::INFINITY), 0.0),
        }
    }

    /// Integrates one phase from `(t, y)` to `end`. During an inflation the peak drag force is
    /// tracked on the dense output; for a negative `rewind` the phase ends that much before the
    /// level was reached (not before it began), on its dense output.
    #[allow(clippy::too_many_arguments)]
    fn phase(
        &mut self,
        phase: Phase,
        t: f64,
        y: State,
        end: End,
        rewind: f64,
        stats: &mut Stats,
        outcomes: &mut [StageOutcome],
    ) -> Result<Ending<STATE_LEN>, SolveError> {
        let used = stats.steps + stats.rejected;
        let remaining = self.tolerances.max_steps.saturating_sub(used);
        if remaining == 0 {
            return Err(IntegrationError::StepLimit { steps: used, t }.into());
        }
        let tolerances = Tolerances { max_steps: remaining, ..*self.tolerances };
        let inflating = matches!(phase, Phase::Inflating { .. });
        let keep = self.observer.is_some() || rewind < 0.0 || inflating;
        let mut steps: Vec<DenseStep<STATE_LEN>> = Vec::new();
        let ending = {
            let mut observe = |step: &DenseStep<STATE_LEN>| steps.push(*step);
            let observer: Option<&mut dyn FnMut(&DenseStep<STATE_LEN>)> = if keep { Some(&mut observe) } else { None };
            let terrain = self.watch.search.is_some();
            self.watch.contact = None;
            let contact: Option<&mut dyn Contact<STATE_LEN>> = if terrain { Some(&mut self.watch) } else { None };
            integrator::integrate_to_contact(&self.system, t, y, end, &tolerances, observer, contact)
        }
        .map_err(|error| match error {
            IntegrationError::StepLimit { steps, t } => IntegrationError::StepLimit { steps: steps + used, t },
            other => other,
        })?;
        if let Phase::Inflating { k, .. } = phase
            && let Some(inflation) = outcomes[k].opening.as_mut().and_then(|o| o.inflation.as_mut())
        {
            // On the steps as far as the phase went (the impact may come first).
            let valid: Vec<DenseStep<STATE_LEN>> = steps.iter().map(|step| step.until(ending.t)).collect();
            let peak = peak_force(&self.system, &valid);
            inflation.peak_drag_force_n = inflation.peak_drag_force_n.max(peak);
        }
        let ending = if rewind < 0.0 && ending.at_level && !self.watch.landed(&end, &ending) {
            let at = (ending.t + rewind).max(t);
            let step = steps.iter().find(|step| step.end() >= at).or(steps.last());
            let state = step.map_or(ending.state, |step| step.state_at(at));
            Ending { t: at, state, ..ending }
        } else {
            ending
        };
        if let Some(observer) = self.observer.as_mut() {
            for step in steps.iter().filter(|step| step.start() < ending.t || step.start() == t) {
                observer(&step.until(ending.t));
            }
        }
        Ok(ending)
    }

    /// What happens at the end of `phase`, at `(t, y)`, and the phase that follows.
    fn event(&mut self, phase: Phase, t: f64, y: &State, outcomes: &mut [StageOutcome]) -> Phase {
        match phase {
            Phase::Armed { k, .. } => match self.stages[k].trigger() {
                Trigger::AtHeight(_) | Trigger::AboveGround(_) if self.stages[k].delay_s() > 0.0 => {
                    Phase::Delayed { k, at: t + self.stages[k].delay_s() }
                }
                _ => self.deploy(k, t, y, outcomes),
            },
            Phase::Delayed { k, .. } => self.deploy(k, t, y, outcomes),
            Phase::Stretching { k, .. } => self.inflate(k, t, y, outcomes),
            Phase::Inflating { k, .. } => self.open(k, t, y, outcomes),
            Phase::Open => Phase::Open,
        }
    }

    /// Stage `k` deploys at `(t, y)`.
    fn deploy(&mut self, k: usize, t: f64, y: &State, outcomes: &mut [StageOutcome]) -> Phase {
        let (relative, _) = self.system.air(y);
        outcomes[k].opening =
            Some(Opening { deploy: sample(t, y), deploy_airspeed_mps: relative.norm(), inflation: None });
        Phase::Stretching { k, until: t + self.stages[k].line_stretch_s() }
    }

    /// Stage `k`'s lines are stretched at `(t, y)`: it starts to fill from the drag area the
    /// system has now.
    fn inflate(&mut self, k: usize, t: f64, y: &State, outcomes: &mut [StageOutcome]) -> Phase {
        let stage = &self.stages[k];
        let (relative, density) = self.system.air(y);
        let from = self.system.drag().at(t);
        let to = self.full(stage);
        let filling_s = stage.filling_time_s(relative.norm());
        let inflation = Inflation {
            start: sample(t, y),
            dynamic_pressure_pa: 0.5 * density * relative.norm_squared(),
            airspeed_mps: relative.norm(),
            density_kg_m3: density,
            peak_drag_force_n: self.system.drag_force_n(t, y),
            full_open: None,
            drift_at_full_open: Vector2::zeros(),
        };
        if let Some(opening) = outcomes[k].opening.as_mut() {
            opening.inflation = Some(inflation);
        }
        if filling_s > 0.0 {
            let inverse_duration = 1.0 / filling_s;
            self.system.set_drag(DragLaw::Inflating {
                start_s: t,
                inverse_duration,
                from,
                to,
                exponent: stage.exponent(),
            });
            Phase::Inflating { k, until: t + filling_s }
        } else {
            self.open(k, t, y, outcomes)
        }
    }

    /// Stage `k` is fully open at `(t, y)`; the next one is armed.
    fn open(&mut self, k: usize, t: f64, y: &State, outcomes: &mut [StageOutcome]) -> Phase {
        self.system.set_drag(DragLaw::Constant(self.full(&self.stages[k])));
        let force = self.system.drag_force_n(t, y);
        if let Some(inflation) = outcomes[k].opening.as_mut().and_then(|o| o.inflation.as_mut()) {
            inflation.peak_drag_force_n = inflation.peak_drag_force_n.max(force);
            inflation.full_open = Some(sample(t, y));
            inflation.drift_at_full_open = dynamics::split(y).2;
        }
        if k + 1 < self.stages.len() { Phase::Armed { k: k + 1, armed_at: t } } else { Phase::Open }
    }

    /// D / (2 m) of `stage` once fully open.
    fn full(&self, stage: &Stage) -> f64 {
        0.5 * stage.drag_area_m2() / self.system.mass_kg()
    }
}

/// Intervals per step over which the drag force is first compared: a step's ends and middle
/// (an inflation's steps are short against the force's rise and fall; 8 gave the same peaks to
/// 1e-14 for four times the forces).
const PEAK_GRID: usize = 2;
/// Golden-section iterations of the refinement: they shrink the bracket (at most a step) to
/// 1.6e-5 of it, where the force at a smooth maximum differs from the peak by about 1e-9 of it.
const PEAK_REFINEMENTS: usize = 23;

/// The largest drag force over `steps` of an inflation, each valid to its end: the best point
/// of a grid over every step, refined by golden-section search between its neighbours in the two
/// steps with the best grid points (the force is smooth inside a step).
fn peak_force(system: &Dynamics<'_>, steps: &[DenseStep<STATE_LEN>]) -> f64 {
    let force = |step: &DenseStep<STATE_LEN>, t: f64| system.drag_force_n(t, &step.state_at(t));
    let at = |step: &DenseStep<STATE_LEN>, i: usize| {
        step.start() + (step.end() - step.start()) * i as f64 / PEAK_GRID as f64
    };
    // The best grid point of each step: (force, step, index).
    let mut best: Vec<(f64, usize, usize)> = steps
        .iter()
        .enumerate()
        .map(|(k, step)| {
            (0..=PEAK_GRID)
                .map(|i| (force(step, at(step, i)), k, i))
                .fold((f64::NEG_INFINITY, k, 0), |a, b| if b.0 > a.0 { b } else { a })
        })
        .collect();
    best.sort_by(|a, b| b.0.total_cmp(&a.0));
    let ratio = 0.5 * (5f64.sqrt() - 1.0);
    best.iter()
        .take(2)
        .map(|&(grid_best, k, i)| {
            let step = &steps[k];
            let (mut lo, mut hi) = (at(step, i.saturating_sub(1)), at(step, (i + 1).min(PEAK_GRID)));
            let (mut x1, mut x2) = (hi - ratio * (hi - lo), lo + ratio * (hi - lo));
            let (mut f1, mut f2) = (force(step, x1), force(step, x2));
            for _ in 0..PEAK_REFINEMENTS {
                if f1 >= f2 {
                    (hi, x2, f2) = (x2, x1, f1);
                    x1 = hi - ratio * (hi - lo);
                    f1 = force(step, x1);
                } else {
                    (lo, x1, f1) = (x1, x2, f2);
                    x2 = lo + ratio * (hi - lo);
                    f2 = force(step, x2);
                }
            }
            f1.max(f2).max(grid_best)
        })
        .fold(0.0, f64::max)
}

fn add(a: Stats, b: Stats) -> Stats {
    Stats { steps: a.steps + b.steps, rejected: a.rejected + b.rejected, evaluations: a.evaluations + b.evaluations }
}

/// The time, position and velocity of a state.
fn sample(t: f64, y: &State) -> Sample {
    let (position, velocity, _) = dynamics::split(y);
    Sample { t, position, velocity }
}

fn to_impact(scenario: &Scenario, ending: &Ending<STATE_LEN>, stages: Vec<StageOutcome>) -> Impact {
    let (position, velocity, drift) = dynamics::split(&ending.state);
    let displacement = (position - scenario.position()).xy();
    Impact {
        model: Model::Numerical,
        at: Sample { t: ending.t, position, velocity },
        drift,
        forward_throw: displacement - drift,
        mass_kg: scenario.cargo().mass_kg(),
        stats: ending.stats,
        stages: stages.into_boxed_slice(),
    }
}

/// Samples of the path at increasing `times` (inside the flight) from the dense output.
pub fn sample_at(steps: &[DenseStep<STATE_LEN>], times: &[f64]) -> Vec<Sample> {
    let mut index = 0;
    times
        .iter()
        .map(|&t| {
            while index + 1 < steps.len() && steps[index].end() < t {
                index += 1;
            }
            sample(t, &steps[index].state_at(t))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use nalgebra::Vector3;

    use super::*;
    use crate::ballistics::model::constants::SEA_LEVEL_DENSITY;
    use crate::ballistics::model::parachute::{Filling, StageSpec, drag_area_for_rated_descent_m2};
    use crate::ballistics::testing::*;
    use crate::ballistics::*;

    #[test]
    fn a_wind_from_270_moves_the_cargo_east_and_both_forms_agree() {
        let cargo = Cargo::new(10.0, 1.05, 0.09).unwrap();
        let from = scenario(
            cargo.clone(),
            200.0,
            Vector3::zeros(),
            environment(1.225, Wind::constant_from(8.0, 270.0).unwrap()),
        );
        let vector = scenario(
            cargo.clone(),
            200.0,
            Vector3::zeros(),
            environment(1.225, Wind::constant_vector(8.0, 0.0).unwrap()),
        );
        let a = simulate(&from, Model::Numerical).unwrap();
        let b = simulate(&vector, Model::Numerical).unwrap();
        assert!(a.at.position.x > 10.0, "east {}", a.at.position.x);
        assert!(a.at.position.y.abs() < 1e-9);
        assert!((a.at.position - b.at.position).norm() < 1e-9);
    }

    #[test]
    fn mirroring_the_crosswind_mirrors_the_impact() {
        let cargo = Cargo::new(10.0, 1.05, 0.09).unwrap();
        let at = |north: f64| {
            let wind = Wind::constant_vector(0.0, north).unwrap();
            simulate(
                &scenario(cargo.clone(), 200.0, Vector3::new(50.0, 0.0, 0.0), environment(1.225, wind)),
                Model::Numerical,
            )
            .unwrap()
        };
        let (left, right) = (at(6.0), at(-6.0));
        assert!((left.at.position.x - right.at.position.x).abs() < 1e-9);
        assert!((left.at.position.y + right.at.position.y).abs() < 1e-9);
        assert!(left.at.position.y > 1.0);
    }

    #[test]
    fn halving_the_tolerance_converges() {
        let s = reference_drop();
        let run = |tol: f64| {
            solve::numerical::impact(&s, &Tolerances { relative: tol, absolute: tol, ..Default::default() }).unwrap()
        };
        let finest = run(1e-13);
        let mut previous = f64::INFINITY;
        for tol in [1e-5, 1e-7, 1e-9, 1e-11] {
            let error = (run(tol).at.position - finest.at.position).norm();
            assert!(error < previous, "tolerance {tol}: error {error} did not shrink from {previous}");
            previous = error;
        }
        assert!((run(1e-9).time_of_fall_s() - finest.time_of_fall_s()).abs() < 1e-8);
    }

    #[test]
    fn one_layer_equals_a_constant_wind() {
        let cargo = Cargo::new(10.0, 1.05, 0.09).unwrap();
        let layered = Wind::layers(vec![Layer::new(80.0, 7.0, 200.0).unwrap()]).unwrap();
        let constant = Wind::constant_from(7.0, 200.0).unwrap();
        let a = simulate(
            &scenario(cargo.clone(), 200.0, Vector3::new(20.0, 0.0, 0.0), environment(1.225, layered)),
            Model::Numerical,
        )
        .unwrap();
        let b = simulate(
            &scenario(cargo.clone(), 200.0, Vector3::new(20.0, 0.0, 0.0), environment(1.225, constant)),
            Model::Numerical,
        )
        .unwrap();
        assert!((a.at.position - b.at.position).norm() < 1e-9);
    }

    #[test]
    fn sheared_wind_drifts_less_than_its_release_height_value() {
        let cargo = Cargo::new(10.0, 1.05, 0.09).unwrap();
        let shear = Wind::shear(200.0, 10.0, 270.0, ShearLaw::Power { exponent: 0.143 }).unwrap();
        let s = scenario(cargo.clone(), 200.0, Vector3::zeros(), environment(1.225, shear));
        let impact = simulate(&s, Model::Numerical).unwrap();
        let uniform = 10.0 * impact.time_of_fall_s();
        assert!(impact.drift.x > 0.5 * uniform && impact.drift.x < uniform, "{}", impact.drift.x);
    }

    #[test]
    fn isa_density_falls_with_altitude_and_lengthens_nothing_unexpected() {
        let cargo = Cargo::new(10.0, 1.05, 0.09).unwrap();
        let at = |elevation: f64| {
            let environment = Environment::new(None, Atmosphere::isa(elevation, 0.0).unwrap(), Wind::Calm).unwrap();
            simulate(&scenario(cargo.clone(), 200.0, Vector3::zeros(), environment), Model::Numerical)
                .unwrap()
                .time_of_fall_s()
        };
        // Thinner air in the mountains: a faster fall.
        assert!(at(3000.0) < at(0.0));
    }

    #[test]
    fn a_canopy_open_from_release_falls_as_the_seed_closed_form() {
        // 100 kg under 30 m^2 from 300 m at rest: t = tau arccosh(exp(h k / m)), k = rho D / 2.
        let s = calm(cargo(100.0, vec![stage("main", 30.0, Trigger::AfterRelease(0.0))]), 300.0, Vector3::zeros());
        let impact = simulate(&s, Model::Numerical).unwrap();
        let k = 0.5 * 1.225 * 30.0;
        let terminal = (100.0 * G / k).sqrt();
        let tau = terminal / G;
        let time = tau * (300.0 * k / 100.0).exp().acosh();
        let speed = terminal * (1.0 - (-2.0 * G * 300.0 / (terminal * terminal)).exp()).sqrt();
        assert!(relative(impact.time_of_fall_s(), time) < 1e-9, "{} vs {time}", impact.time_of_fall_s());
        assert!(relative(impact.speed_mps(), speed) < 1e-9, "{} vs {speed}", impact.speed_mps());
        // The closed form of the analytic model is exact here too.
        let analytic = simulate(&s, Model::Analytic).unwrap();
        assert!(relative(analytic.time_of_fall_s(), time) < 1e-12);
        let opening = impact.stages[0].opening.as_ref().unwrap();
        assert_eq!(opening.deploy.t, 0.0);
        assert_eq!(impact.stages[0].full_open().unwrap().t, 0.0);
    }

    #[test]
    fn a_canopy_quoted_at_sea_level_descends_faster_in_thin_air() {
        // 4.36 m/s at 1.225 kg/m^3; at 2,500 m of the ISA (0.9569 kg/m^3) v sqrt(rho0 / rho) = 4.93 m/s.
        let area = drag_area_for_rated_descent_m2(4.36, 2.0, SEA_LEVEL_DENSITY);
        let s = drop(
            cargo(2.0, vec![stage("canopy", area, Trigger::AfterRelease(0.0))]),
            3500.0,
            Vector3::zeros(),
            Atmosphere::isa(0.0, 0.0).unwrap(),
            Wind::Calm,
        );
        let path = trajectory(&s, Model::Numerical, Sampling::Interval(1.0), 10_000, &Work::unlimited()).unwrap();
        let at_2500 = path.samples.windows(2).find(|pair| pair[1].position.z <= 2500.0).unwrap()[1];
        let rate = -at_2500.velocity.z;
        assert!((rate - 4.93).abs() / 4.93 < 0.005, "{rate} m/s at {} m", at_2500.position.z);
        // The local terminal speed at the sample's height; the canopy lags it slightly as the air
        // thickens on the way down (6e-5 here), so the descent is steady to 1e-4, not exactly.
        let expected = 4.36 * (1.225 / Atmosphere::isa(0.0, 0.0).unwrap().density(at_2500.position.z)).sqrt();
        assert!(relative(rate, expected) < 1e-4, "{rate} vs {expected}");
    }

    #[test]
    fn a_filling_of_zero_and_of_a_microsecond_agree() {
        let with = |filling: f64| {
            let spec = StageSpec {
                filling: Some(Filling::Time(filling)),
                line_stretch_s: Some(0.3),
                ..stage("main", 40.0, Trigger::AfterRelease(1.0))
            };
            let s = drop(
                cargo(100.0, vec![spec]),
                150.0,
                Vector3::new(60.0, 0.0, 0.0),
                Atmosphere::isa(0.0, 0.0).unwrap(),
                Wind::constant_from(5.0, 250.0).unwrap(),
            );
            simulate(&s, Model::Numerical).unwrap()
        };
        let (instant, micro) = (with(0.0), with(1e-6));
        assert!((instant.time_of_fall_s() - micro.time_of_fall_s()).abs() < 1e-6);
        assert!((instant.at.position - micro.at.position).norm() < 1e-4);
        let peak =
            |impact: &Impact| impact.stages[0].opening.as_ref().unwrap().inflation.as_ref().unwrap().peak_drag_force_n;
        assert!(relative(peak(&micro), peak(&instant)) < 1e-4, "{} vs {}", peak(&micro), peak(&instant));
    }

    #[test]
    fn events_land_where_they_are_due_and_a_static_line_drop_slows_to_its_canopy_rate() {
        // The humanitarian bundle: 100 kg, static line 1 s after release at 60 m/s from 150 m, a 7 m/s
        // cargo canopy, 0.5 s line stretch, 1.5 s filling.
        let area = drag_area_for_rated_descent_m2(7.0, 100.0, SEA_LEVEL_DENSITY);
        let spec = StageSpec {
            line_stretch_s: Some(0.5),
            filling: Some(Filling::Time(1.5)),
            exponent: Some(2.0),
            ..stage("cargo canopy", area, Trigger::AfterRelease(1.0))
        };
        let s = calm(cargo(100.0, vec![spec]), 150.0, Vector3::new(60.0, 0.0, 0.0));
        let impact = simulate(&s, Model::Numerical).unwrap();
        let opening = impact.stages[0].opening.as_ref().unwrap();
        let inflation = opening.inflation.as_ref().unwrap();
        assert_eq!(opening.deploy.t, 1.0);
        assert_eq!(inflation.start.t, 1.5);
        assert_eq!(inflation.full_open.unwrap().t, 3.0);
        // Near the ground the bundle descends at the canopy's rate.
        assert!((impact.at.velocity.z + 7.0).abs() < 0.1, "{}", impact.at.velocity.z);
        // The opening load: at least the drag at full open, far above the weight.
        let full = inflation.full_open.unwrap();
        let at_full = 0.5 * 1.225 * area * full.velocity.norm_squared();
        assert!(inflation.peak_drag_force_n >= at_full * (1.0 - 1e-12));
        assert!(inflation.peak_drag_force_n > 5.0 * 100.0 * G);
        // A monotone growth of the drag area never exceeds q D at the start of inflation.
        assert!(inflation.peak_drag_force_n <= inflation.dynamic_pressure_pa * area);
    }

    #[test]
    fn a_height_trigger_fires_at_its_height_and_the_ordering_rule_holds() {
        // A drogue at release (filling 2 s), then a main at 400 m whose timer, 0.5 s, comes before
        // the drogue is open: the timer waits for the drogue.
        let drogue =
            StageSpec { filling: Some(Filling::Time(2.0)), ..stage("drogue", 2.0, Trigger::AfterRelease(0.0)) };
        let main = StageSpec { filling: Some(Filling::Time(1.0)), ..stage("main", 60.0, Trigger::AtHeight(400.0)) };
        let timed =
            StageSpec { filling: Some(Filling::Time(1.0)), ..stage("timed main", 60.0, Trigger::AfterRelease(0.5)) };
        let by_height =
            simulate(&calm(cargo(150.0, vec![drogue.clone(), main]), 1200.0, Vector3::zeros()), Model::Numerical)
                .unwrap();
        let deploy = &by_height.stages[1].opening.as_ref().unwrap().deploy;
        assert!((deploy.position.z - 400.0).abs() < 1e-9, "deployed at {} m", deploy.position.z);
        let by_timer =
            simulate(&calm(cargo(150.0, vec![drogue, timed]), 1200.0, Vector3::zeros()), Model::Numerical).unwrap();
        let drogue_open = by_timer.stages[0].full_open().unwrap().t;
        assert_eq!(drogue_open, 2.0);
        assert_eq!(by_timer.stages[1].opening.as_ref().unwrap().deploy.t, drogue_open);
    }

    #[test]
    fn a_trigger_after_the_impact_never_fires_and_a_failed_stage_is_left_out() {
        let late = stage("late", 30.0, Trigger::AfterRelease(100.0));
        let s = calm(cargo(10.0, vec![late]), 100.0, Vector3::new(20.0, 0.0, 0.0));
        let impact = simulate(&s, Model::Numerical).unwrap();
        assert!(impact.stages[0].opening.is_none());
        let free = simulate(
            &calm(Cargo::new(10.0, 1.05, 0.09).unwrap(), 100.0, Vector3::new(20.0, 0.0, 0.0)),
            Model::Numerical,
        )
        .unwrap();
        assert!((impact.at.position - free.at.position).norm() < 1e-9, "it fell as without a parachute");
        // Left out, the first stage of two makes the second follow the release.
        let two = cargo(
            80.0,
            vec![stage("first", 5.0, Trigger::AfterRelease(1.0)), stage("second", 40.0, Trigger::AfterRelease(2.0))],
        );
        let failed = two.without_stage(0);
        let only_second = simulate(&calm(failed, 500.0, Vector3::zeros()), Model::Numerical).unwrap();
        assert_eq!(only_second.stages.len(), 1);
        assert_eq!(only_second.stages[0].opening.as_ref().unwrap().deploy.t, 2.0);
    }

    #[test]
    fn a_perturbed_release_below_a_height_trigger_deploys_at_release() {
        let main = stage("main", 30.0, Trigger::AtHeight(300.0));
        let s = calm(cargo(100.0, vec![main]), 250.0, Vector3::zeros());
        let impact = simulate(&s, Model::Numerical).unwrap();
        assert_eq!(impact.stages[0].opening.as_ref().unwrap().deploy.t, 0.0);
    }

    #[test]
    fn a_deployment_delay_moves_a_height_trigger_later_or_earlier_along_the_path() {
        let main = stage("main", 40.0, Trigger::AtHeight(600.0));
        let s = calm(cargo(120.0, vec![main]), 1500.0, Vector3::new(30.0, 0.0, 0.0));
        let on_time = simulate(&s, Model::Numerical).unwrap();
        let crossing = on_time.stages[0].opening.as_ref().unwrap().deploy.t;
        for delay in [0.8, -0.8] {
            let errors = uncertainty::inputs::Errors::only(Input::DeploymentDelay(0), delay);
            let late = uncertainty::inputs::perturb(&s, &errors).unwrap();
            let impact = simulate(&late, Model::Numerical).unwrap();
            let deploy = &impact.stages[0].opening.as_ref().unwrap().deploy;
            assert!((deploy.t - (crossing + delay)).abs() < 1e-9, "{delay}: {} vs {}", deploy.t, crossing + delay);
            // Before the deployment the cargo falls free: its state then is the free fall's (for an
            // early deployment, read back on the dense output of the phase it ended).
            let free = calm(Cargo::new(120.0, 1.05, 0.09).unwrap(), 1500.0, Vector3::new(30.0, 0.0, 0.0));
            let path =
                trajectory(&free, Model::Numerical, Sampling::Interval(deploy.t), 10_000, &Work::unlimited()).unwrap();
            assert!((path.samples[1].position - deploy.position).norm() < 1e-6, "{delay}");
            assert!((path.samples[1].velocity - deploy.velocity).norm() < 1e-6, "{delay}");
            if delay > 0.0 {
                assert!(deploy.position.z < 600.0);
            } else {
                assert!(deploy.position.z > 600.0);
            }
            // A later deployment lands later and further along the throw.
            let (t, east) = (impact.time_of_fall_s(), impact.at.position.x);
            let (t0, east0) = (on_time.time_of_fall_s(), on_time.at.position.x);
            assert_eq!(t < t0, delay > 0.0, "{delay}: {t} vs {t0}");
            assert_eq!(east > east0, delay > 0.0, "{delay}: {east} vs {east0}");
        }
    }
}
