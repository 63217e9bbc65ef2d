//! The service against independent integrations of the same model (`tests/reference/`).

mod forecasts;
mod parachutes;
mod soundings;
mod sticks;
mod terrain;
