//! The ballistics core: pure physics, no HTTP, no serde, no async.
//!
//! A cargo is a point mass under gravity and quadratic drag on its velocity through the air, in
//! a local east-north-up frame on a flat earth (`up = 0` on the ground plane under the target).
//! Every value is built through a checking constructor, so a [`Scenario`] that exists is valid.

mod model;
mod plan;
mod solve;
mod uncertainty;

// The model's vocabulary, by subject: each module's checked values, its ranges and its formulas.
pub use model::{air, atmosphere, constants, ground, limits, opening, parachute, sounding, stick, wind, zone};

pub use model::atmosphere::Atmosphere;
pub use model::cargo::Cargo;
pub use model::constants::STANDARD_GRAVITY;
pub use model::limits::{Param, ParamError, Part, Sigma};
pub use model::scenario::{Environment, GroundError, ReleaseVelocity, Scenario, apex_up_m, true_airspeed_mps};
pub use model::wind::{Layer, ShearLaw, Wind};
pub use plan::optimal::{HeadingCep, HeadingRange, OptimalRelease, heading_evaluations, optimal_heading};
pub use plan::planner::{Aircraft, Approach, PlanError, PlanRequest, ReleasePlan, RunIn, plan};
pub use plan::stick::{AIM_TOLERANCE_M, Aim, MAX_ROUNDS, StickPlan, plan_stick};
pub use plan::window::{
    LandingRadius, Probability, ProbableWindow, TARGET_RADIUS_M, WINDOW_SOLVES, Window, probable_release_window,
    release_window,
};
pub use plan::zone_heading::{ZoneRelease, ZoneScore, ZoneSearch, zone_heading, zone_heading_evaluations};
pub use solve::analysis::{PaperAnalysis, paper_analysis};
pub use solve::impact::simulate;
pub use solve::integrator::IntegrationError;
pub use solve::outcome::{Impact, Model, Sample, SolveError, Stop};
pub use solve::trajectory::{MIN_INTERVAL_S, Sampling, Trajectory, trajectory};
pub use solve::work::Work;
pub use uncertainty::dispersion::{
    Cep, Contribution, Dispersion, DispersionError, MAX_KEPT_POINTS, MAX_SAMPLES, MIN_SAMPLES, Method,
    MonteCarloOptions, linearization_solves, linearized, linearized_solves, monte_carlo,
};
pub use uncertainty::inputs::{Input, SIGMA_LIMITS, Sigmas, Uncertainty, with_member};
pub use uncertainty::inside::{
    LINEARIZED_DRAW_EVALUATIONS, LINEARIZED_DRAWS, LinearStick, StickInside, evaluations_per_test, spend_tests,
};
pub use uncertainty::normal2d::Ellipse;
pub use uncertainty::region;
pub use uncertainty::stick::{Bundle, StickDispersion, releases, stick_dispersion};

#[cfg(test)]
mod testing;
