//! Settings of one service instance.

/// What an instance of the service is configured with.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Config {
    /// Most samples a trajectory response may have.
    pub max_trajectory_points: usize,
    /// Largest request body accepted, bytes.
    pub body_limit_bytes: usize,
}

impl Default for Config {
    fn default() -> Self {
        Self { max_trajectory_points: 10_000, body_limit_bytes: 64 * 1024 }
    }
}
