//! Terrain (issue 21): the elevation models' readers and surface, the loading at start, and the
//! terrain endpoints.

mod drops;
mod endpoints;
mod files;
mod real;
mod start;
mod surface;
mod trajectory;
