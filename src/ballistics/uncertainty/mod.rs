//! How sure the answer is: the uncertain inputs, the landing dispersion of one cargo and of a
//! stick of bundles, the probability of landing inside a drop zone, and the bivariate normal
//! distribution behind them.

pub mod dispersion;
pub mod inputs;
pub mod inside;
pub mod normal2d;
pub mod region;
pub mod stick;
