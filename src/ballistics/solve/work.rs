//! The work one request may do: a budget of evaluations of the equations of motion, a deadline,
//! and a flag that cancels it.
//!
//! Every solve of a request goes through [`Work::solve`] (most through [`Work::simulate`]).
//! Before a solve starts, the
//! flag, the deadline and the budget are checked; its integration may take no more steps than
//! the budget has left; afterwards its evaluations are counted. A loop of solves (Monte Carlo
//! samples, sensitivities, headings, window edges) therefore stops at its next solve once the
//! request is cancelled, late or over budget. Shared by reference across threads: the counter and
//! the flag are atomic.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::Instant;

use super::impact::simulate_with;
use super::integrator::{IntegrationError, Tolerances};
use super::outcome::{Impact, Model, SolveError, Stop};
use crate::ballistics::model::scenario::Scenario;

/// The budget, deadline and cancellation flag of one request's solves, and what they spent.
#[derive(Debug)]
pub struct Work {
    limit: u64,
    spent: AtomicU64,
    deadline: Option<Instant>,
    cancelled: Option<Arc<AtomicBool>>,
}

impl Default for Work {
    fn default() -> Self {
        Self::unlimited()
    }
}

impl Work {
    /// Work without a budget, a deadline or a way to cancel it (tests, benchmarks, tools).
    pub fn unlimited() -> Self {
        Self { limit: u64::MAX, spent: AtomicU64::new(0), deadline: None, cancelled: None }
    }

    /// At most `limit` evaluations, until `deadline`, stopped once `cancelled` is set.
    pub fn new(limit: u64, deadline: Option<Instant>, cancelled: Option<Arc<AtomicBool>>) -> Self {
        Self { limit, spent: AtomicU64::new(0), deadline, cancelled }
    }

    /// The most evaluations this work may do.
    pub fn limit(&self) -> u64 {
        self.limit
    }

    /// When the work must stop, if ever.
    pub fn deadline(&self) -> Option<Instant> {
        self.deadline
    }

    /// Evaluations done so far.
    pub fn spent(&self) -> u64 {
        self.spent.load(Ordering::Relaxed)
    }

    /// Whether more work may be done now: not cancelled, not late, not over budget.
    pub fn check(&self) -> Result<(), Stop> {
        if self.cancelled.as_ref().is_some_and(|flag| flag.load(Ordering::Relaxed)) {
            return Err(Stop::Cancelled);
        }
        if self.deadline.is_some_and(|deadline| Instant::now() >= deadline) {
            return Err(Stop::DeadlinePassed);
        }
        if self.spent() >= self.limit {
            return Err(Stop::OverBudget { limit: self.limit });
        }
        Ok(())
    }

    /// Counts `units` of work done outside the solver (the grid points of a decoded forecast
    /// field), after checking that more may be done.
    pub fn spend(&self, units: u64) -> Result<(), Stop> {
        self.check()?;
        self.spent.fetch_add(units, Ordering::Relaxed);
        Ok(())
    }

    /// The default tolerances, with no more steps and surface checks than the budget has left
    /// (each step takes at least [`MIN_EVALUATIONS_PER_STEP`] evaluations, each check counts as
    /// one); an error when no more work may be done.
    fn tolerances(&self) -> Result<Tolerances, Stop> {
        self.check()?;
        let tolerances = Tolerances::default();
        let left = self.limit - self.spent();
        let fit = |most: u32, each: u64| most.min(u32::try_from((left / each).saturating_add(1)).unwrap_or(u32::MAX));
        Ok(Tolerances {
            max_steps: fit(tolerances.max_steps, MIN_EVALUATIONS_PER_STEP),
            max_checks: fit(tolerances.max_checks, 1),
            ..tolerances
        })
    }

    /// Counts the `evaluations` of a solve done with `tolerances` (from [`Work::tolerances`]),
    /// and turns a step or check limit that was the budget's, not the model's, into
    /// [`Stop::OverBudget`].
    fn charge<T>(
        &self,
        tolerances: &Tolerances,
        result: Result<T, SolveError>,
        evaluations: u32,
    ) -> Result<T, SolveError> {
        let (spent, result) = match result {
            Err(SolveError::Integration(IntegrationError::StepLimit { steps, t })) => {
                let stop = if tolerances.max_steps < Tolerances::default().max_steps {
                    SolveError::Stopped(Stop::OverBudget { limit: self.limit })
                } else {
                    SolveError::Integration(IntegrationError::StepLimit { steps, t })
                };
                (u64::from(steps) * MIN_EVALUATIONS_PER_STEP, Err(stop))
            }
            Err(SolveError::TooManyChecks { limit }) => {
                let stop = if limit < Tolerances::default().max_checks {
                    SolveError::Stopped(Stop::OverBudget { limit: self.limit })
                } else {
                    SolveError::TooManyChecks { limit }
                };
                (u64::from(limit), Err(stop))
            }
            other => (u64::from(evaluations), other),
        };
        self.spent.fetch_add(spent, Ordering::Relaxed);
        result
    }

    /// Where `scenario` lands under `model`, counted against this work.
    pub fn simulate(&self, scenario: &Scenario, model: Model) -> Result<Impact, SolveError> {
        self.solve(|tolerances| simulate_with(scenario, model, tolerances), |impact| impact.stats.evaluations)
    }

    /// Where `scenario` lands under `model` and how close it passed the terrain before: the
    /// smallest height above it at a local minimum of that height (none when it only
    /// decreases, or on the plane), counted against this work with its surface checks.
    pub fn ridge_clearance(&self, scenario: &Scenario, model: Model) -> Result<(Impact, Option<f64>), SolveError> {
        self.solve(
            |tolerances| super::clearance::ridge_clearance(scenario, model, tolerances),
            |(impact, _, checks)| impact.stats.evaluations + checks,
        )
        .map(|(impact, clearance, _)| (impact, clearance))
    }

    /// Runs `solve` with the default tolerances limited to what the budget has left, once the
    /// flag, the deadline and the budget allow it, and counts the `evaluations` of its answer.
    pub fn solve<T>(
        &self,
        solve: impl FnOnce(&Tolerances) -> Result<T, SolveError>,
        evaluations: impl FnOnce(&T) -> u32,
    ) -> Result<T, SolveError> {
        let tolerances = self.tolerances().map_err(SolveError::Stopped)?;
        let result = solve(&tolerances);
        let spent = result.as_ref().map_or(0, evaluations);
        self.charge(&tolerances, result, spent)
    }
}

/// Fewest evaluations an accepted or rejected step of the integrator takes.
pub const MIN_EVALUATIONS_PER_STEP: u64 = 9;

#[cfg(test)]
mod tests {
    use nalgebra::Vector3;

    use super::*;
    use crate::ballistics::{Atmosphere, Cargo, Environment, ReleaseVelocity, Wind};

    fn seed() -> Scenario {
        let environment = Environment::new(None, Atmosphere::constant(1.225).unwrap(), Wind::Calm).unwrap();
        let velocity = ReleaseVelocity::Vector(Vector3::new(50.0, 0.0, 0.0));
        Scenario::new(Cargo::new(10.0, 1.05, 0.09).unwrap(), Vector3::new(0.0, 0.0, 200.0), velocity, environment)
            .unwrap()
    }

    #[test]
    fn solves_are_counted_and_the_answer_is_the_plain_one() {
        let work = Work::unlimited();
        let counted = work.simulate(&seed(), Model::Numerical).unwrap();
        assert_eq!(counted, crate::ballistics::simulate(&seed(), Model::Numerical).unwrap());
        assert_eq!(work.spent(), u64::from(counted.stats.evaluations));
        work.simulate(&seed(), Model::Numerical).unwrap();
        assert_eq!(work.spent(), 2 * u64::from(counted.stats.evaluations));
    }

    #[test]
    fn a_budget_stops_the_integration_that_would_exceed_it() {
        let evaluations = u64::from(crate::ballistics::simulate(&seed(), Model::Numerical).unwrap().stats.evaluations);
        let work = Work::new(evaluations / 2, None, None);
        assert_eq!(
            work.simulate(&seed(), Model::Numerical),
            Err(SolveError::Stopped(Stop::OverBudget { limit: evaluations / 2 }))
        );
        assert_eq!(work.check(), Err(Stop::OverBudget { limit: evaluations / 2 }));
        // One that fits goes through, and the next one finds the budget spent.
        let work = Work::new(evaluations + 1, None, None);
        assert!(work.simulate(&seed(), Model::Numerical).is_ok());
        assert!(matches!(work.simulate(&seed(), Model::Numerical), Err(SolveError::Stopped(Stop::OverBudget { .. }))));
    }

    #[test]
    fn the_flag_and_the_deadline_stop_the_next_solve() {
        let flag = Arc::new(AtomicBool::new(false));
        let work = Work::new(u64::MAX, None, Some(flag.clone()));
        assert!(work.simulate(&seed(), Model::Vacuum).is_ok());
        flag.store(true, Ordering::Relaxed);
        assert_eq!(work.simulate(&seed(), Model::Vacuum), Err(SolveError::Stopped(Stop::Cancelled)));
        let late = Work::new(u64::MAX, Some(Instant::now()), None);
        assert_eq!(late.simulate(&seed(), Model::Vacuum), Err(SolveError::Stopped(Stop::DeadlinePassed)));
    }
}
