//! The integration tests, one binary with a module per subject: requests through the router
//! (`airdrop_planner::app` with `tower::ServiceExt::oneshot`), and the real binary as a child
//! process on a loopback port. Shared helpers are in `support`.

mod support;

mod access;
mod angles;
mod batch;
mod binary;
mod budgets;
mod denial;
mod dispersion;
mod errors;
mod forecast;
mod geodetic;
mod hostile;
mod impact;
mod middleware;
mod no_panic;
mod openapi;
mod page;
mod parachutes;
mod plots;
mod readme;
mod reference;
mod regions;
mod release_point;
mod rigging;
mod shutdown;
mod sticks;
mod terrain;
mod trajectory;
mod weather;
mod zones;
