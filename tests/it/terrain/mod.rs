//! Terrain (issue 21): the elevation models' readers and surface, the loading at start, the
//! terrain endpoints, drops, release points and dispersions over terrain.

mod drops;
mod endpoints;
mod files;
mod planning;
mod real;
mod start;
mod surface;
mod trajectory;
