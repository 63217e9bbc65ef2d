//! Core results into response bodies: pure mapping, and the notes that say what a model assumed.
//! Nothing here solves.

pub mod forecast;
pub mod impact;
pub mod notes;
pub mod place;
pub mod release_point;
pub mod stick;
pub mod terrain;
pub mod values;
pub mod zone;
