//! The ballistics core: pure physics, no HTTP, no serde, no async.
//!
//! A cargo is a point mass under gravity and quadratic drag on its velocity through the air, in
//! a local east-north-up frame on a flat earth (`up = 0` on the ground plane under the target).
//! Every value is built through a checking constructor, so a [`Scenario`] that exists is valid.

pub mod analysis;
pub mod analytic;
pub mod atmosphere;
pub mod cargo;
pub mod dispersion;
pub mod dynamics;
pub mod impact;
pub mod integrator;
pub mod limits;
pub mod normal2d;
pub mod numerical;
pub mod optimal;
pub mod planner;
pub mod scenario;
pub mod trajectory;
pub mod uncertainty;
pub mod vacuum;
pub mod wind;
pub mod window;

pub use analysis::{PaperAnalysis, paper_analysis};
pub use atmosphere::Atmosphere;
pub use cargo::Cargo;
pub use dispersion::{
    Cep, Contribution, Dispersion, DispersionError, Method, MonteCarloOptions, linearized, monte_carlo,
};
pub use impact::{Impact, Model, Sample, SolveError, simulate};
pub use limits::ParamError;
pub use normal2d::Ellipse;
pub use optimal::{HeadingCep, HeadingRange, OptimalRelease, optimal_heading};
pub use planner::{Aircraft, Approach, PlanError, PlanRequest, ReleasePlan, RunIn, plan};
pub use scenario::{Environment, ReleaseVelocity, STANDARD_GRAVITY, Scenario};
pub use trajectory::{Sampling, Trajectory, trajectory};
pub use uncertainty::{Input, Sigmas, Uncertainty};
pub use wind::{Layer, ShearLaw, Wind};
pub use window::{LandingRadius, Probability, ProbableWindow, Window, probable_release_window, release_window};

#[cfg(test)]
mod dispersion_tests;
#[cfg(test)]
mod tests;
