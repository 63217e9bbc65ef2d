//! How it falls: the equations of motion, the integrator, the three models, the one dispatch
//! over them (an impact, or a sampled trajectory), the work a request may do, and the seed
//! paper's analysis. The models import their shared types from `outcome`, a leaf, and `impact`
//! dispatches over them.

pub mod analysis;
pub mod analytic;
pub mod clearance;
pub mod contact;
pub mod dynamics;
pub mod impact;
pub mod integrator;
pub mod minimum;
pub mod numerical;
pub mod outcome;
pub mod trajectory;
pub mod vacuum;
pub mod work;
