//! airdrop-planner: mission planning for cargo drops from low-speed aircraft and UAVs.
//!
//! Dependencies point one way: the binary uses [`server`] and [`api`], the API uses
//! [`ballistics`] and [`terrain`] (the elevation models, which the [`config`] of an instance
//! holds once loaded); both the server and the API use [`shares`] (what clients hold).

pub mod api;
pub mod ballistics;
pub mod config;
pub mod forecast;
pub mod keys;
pub mod server;
pub mod shares;
pub mod telemetry;
pub mod terrain;
pub mod tls;

pub use config::Config;

/// The whole service as an axum router, used by the binary and by the tests.
pub fn app(config: &Config) -> axum::Router {
    api::router(config)
}
