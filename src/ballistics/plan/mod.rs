//! Where to let go: the release point (of one cargo or a stick), the optimal heading (for the
//! dispersion or a drop zone) and the release window.

pub mod optimal;
pub mod planner;
pub mod stick;
pub mod window;
pub mod zone_heading;
