//! Digital elevation models, read at start and queried as one surface.
//!
//! Outside the ballistics core (which never sees a latitude or a file): the readers of
//! [`geotiff`] (EPSG:4326 GeoTIFF) and [`hgt`] (SRTM tiles) turn a file into a [`Grid`], the
//! [`load`](mod@load) step reads the files an operator names within a memory budget, and [`Terrain`] is
//! the surface over them: bilinear between four samples, seamless across adjacent tiles of one
//! grid, the finer model winning where models overlap.
//!
//! Heights are metres above mean sea level exactly as the models give them: geoid (orthometric)
//! heights for SRTM and most national models, not heights above the WGS84 ellipsoid.

pub mod geotiff;
mod grid;
pub mod hgt;
pub mod load;
mod surface;

pub use grid::{Bounds, Grid, Placement, Sampling, metres_per_degree};
pub use load::{LoadError, MAX_FILES, load};
pub use surface::{Elevation, Lookup, Piece, Terrain};
