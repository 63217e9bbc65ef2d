//! Where to let go: the release point, the optimal heading and the release window.

pub mod optimal;
pub mod planner;
pub mod window;
