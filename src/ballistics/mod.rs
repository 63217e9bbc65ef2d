//! The ballistics core: pure physics, no HTTP, no serde, no async.
//!
//! A cargo is a point mass under gravity and quadratic drag on its velocity through the air, in
//! a local east-north-up frame on a flat earth (`up = 0` on the ground plane under the target).
//! Every value is built through a checking constructor, so a [`Scenario`] that exists is valid.

pub mod analysis;
pub mod analytic;
pub mod atmosphere;
pub mod cargo;
pub mod dynamics;
pub mod impact;
pub mod integrator;
pub mod limits;
pub mod numerical;
pub mod planner;
pub mod scenario;
pub mod trajectory;
pub mod vacuum;
pub mod wind;

pub use analysis::{PaperAnalysis, paper_analysis};
pub use atmosphere::Atmosphere;
pub use cargo::Cargo;
pub use impact::{Impact, Model, Sample, SolveError, simulate};
pub use limits::ParamError;
pub use planner::{Aircraft, Approach, PlanError, PlanRequest, ReleasePlan, RunIn, plan};
pub use scenario::{Environment, ReleaseVelocity, STANDARD_GRAVITY, Scenario};
pub use trajectory::{Sampling, Trajectory, trajectory};
pub use wind::{Layer, ShearLaw, Wind};

#[cfg(test)]
mod tests;
