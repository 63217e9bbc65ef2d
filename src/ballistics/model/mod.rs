//! What falls and through what: the cargo, the atmosphere, the wind, the scenario, the drop zone, the
//! physical constants, and the ranges the model accepts.

pub mod air;
pub mod atmosphere;
pub mod cargo;
pub mod constants;
pub mod ground;
pub mod limits;
pub mod opening;
pub mod parachute;
pub mod scenario;
pub mod sounding;
pub mod stick;
pub mod wind;
pub mod zone;
