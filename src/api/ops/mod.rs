//! The operations, one file each, behind one trait: [`Operation::prepare`] checks a request and
//! probes what its cost depends on, [`Operation::cost`] states that cost, and
//! [`Operation::answer`] does the rest. [`answer`] is the one sequence every operation follows
//! (prepare, admit against the budgets, answer); the batch prepares its items through the same
//! trait and admits them together.

pub mod batch;
pub mod dispersion;
pub mod extras;
pub mod impact;
pub mod release_point;
pub mod time_to_target;
pub mod trajectory;

use std::sync::Arc;

use crate::api::check::fields;
use crate::api::error::{FieldProblem, Problem};
use crate::api::jobs::{Budgets, Cost, Halt};
use crate::ballistics::{DispersionError, PlanError, Work};
use crate::terrain::Terrain;

/// What the operations take from the server's settings.
#[derive(Debug, Clone)]
pub struct Settings {
    /// Most samples a trajectory may have.
    pub max_trajectory_points: usize,
    /// The elevation models loaded at start.
    pub terrain: Arc<Terrain>,
}

/// One operation: a request checked and probed, ready to be answered.
pub trait Operation: Sized {
    /// The request body it answers.
    type Request;
    /// The answer it gives.
    type Answer;

    /// How many falls the request asks for, as far as its shape tells before it is checked (a
    /// Monte Carlo run's samples, a batch's items): what the inline attempt expects it to cost.
    fn falls(_request: &Self::Request) -> u64 {
        1
    }

    /// Checks `request` and solves what its cost depends on (its nominal fall, mostly).
    fn prepare(request: &Self::Request, settings: &Settings, work: &Work) -> Result<Self, Halt>;

    /// What answering it costs.
    fn cost(&self) -> &Cost;

    /// The answer.
    fn answer(self, work: &Work) -> Result<Self::Answer, Halt>;
}

/// The answer to `request` as operation `O` under `work`: prepared, admitted against `budgets`,
/// answered.
pub fn answer<O: Operation>(
    request: &O::Request,
    settings: &Settings,
    work: &Work,
    budgets: &Budgets,
) -> Result<O::Answer, Halt> {
    let prepared = O::prepare(request, settings, work)?;
    budgets.admit(prepared.cost(), work)?;
    prepared.answer(work)
}

impl From<DispersionError> for Halt {
    fn from(error: DispersionError) -> Self {
        match error {
            DispersionError::Invalid(errors) => Problem::invalid(fields::dispersion_problems(errors)).into(),
            DispersionError::Solve(error) => error.into(),
            off @ DispersionError::OffTerrain { .. } => {
                Problem::invalid(vec![FieldProblem::new("/uncertainty", off.to_string())]).into()
            }
        }
    }
}

impl From<PlanError> for Halt {
    fn from(error: PlanError) -> Self {
        match error {
            PlanError::Invalid(errors) => Problem::invalid(fields::plan_problems(errors)).into(),
            PlanError::Solve(error) => error.into(),
        }
    }
}
