//! The request and response bodies: serde + utoipa types only, JSON in snake_case, SI units with
//! the unit in each field name, unknown fields refused. Requests are checked when they become core
//! values (`check`); every number of a response is finite (`view`). One file per subject, every
//! type re-exported here.

mod batch;
mod canopies;
mod cargo;
mod dispersion;
mod forecast;
mod impact;
pub mod keyed_forms;
mod position;
mod release_point;
mod scenario;
mod service;
mod stick;
mod terrain;
mod trajectory;
mod uncertainty;
mod velocity;
mod weather;
mod window;
mod zone;

pub use batch::*;
pub use canopies::*;
pub use cargo::*;
pub use dispersion::*;
pub use forecast::*;
pub use impact::*;
pub use position::*;
pub use release_point::*;
pub use scenario::*;
pub use service::*;
pub use stick::*;
pub use terrain::*;
pub use trajectory::*;
pub use uncertainty::*;
pub use velocity::*;
pub use weather::*;
pub use window::*;
pub use zone::*;
