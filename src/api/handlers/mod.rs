//! One file per endpoint.

pub mod batch;
pub mod dispersion;
pub mod health;
pub mod impact;
pub mod metrics;
pub mod release_point;
pub mod time_to_target;
pub mod trajectory;
