//! Where to let go: the release point (of one cargo or a stick), the optimal heading and the
//! release window.

pub mod optimal;
pub mod planner;
pub mod stick;
pub mod window;
