//! Request bodies into core values: all validation. Each core constructor checks its own ranges;
//! the files here add the JSON pointer of every field it rejects (`fields`), and check what spans
//! several fields.

pub mod batch;
pub mod canopy;
pub mod cargo;
pub mod dispersion;
pub mod fields;
pub mod forecast;
pub mod ground;
pub mod json;
pub mod plan;
pub mod position;
pub mod query;
pub mod release_point;
pub mod scenario;
pub mod stick;
pub mod terrain;
pub mod trajectory;
pub mod weather;
pub mod zone;
