//! One file per endpoint.

pub mod batch;
pub mod dispersion;
pub mod health;
pub mod impact;
pub mod metrics;
pub mod release_point;
pub mod time_to_target;
pub mod trajectory;

use crate::api::problem::Problem;

/// Runs CPU-heavy work (a batch, a Monte Carlo run, a heading search) on the blocking pool, off
/// the async runtime.
pub async fn off_runtime<T: Send + 'static>(
    work: impl FnOnce() -> Result<T, Problem> + Send + 'static,
) -> Result<T, Problem> {
    tokio::task::spawn_blocking(work).await.map_err(|error| Problem::internal(&format!("a worker failed: {error}")))?
}
