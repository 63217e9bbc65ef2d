//! What the cargo lands on: the reference plane (`up = 0`), or a terrain surface queried in the
//! local frame.
//!
//! The core never sees a latitude or a file: a [`Surface`] answers heights above the reference
//! plane at local east and north, and describes a small rectangle of it well enough for the
//! solver to bound the clearance of a path over it (see `solve::contact`).

use std::fmt;
use std::sync::Arc;

/// Where a surface has no height: the point, east and north in the local frame, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OffSurface {
    /// East of the point, m.
    pub east_m: f64,
    /// North of the point, m.
    pub north_m: f64,
    /// Whether a model covers the point but has a void there (else no model covers it).
    pub void: bool,
}

/// A rectangle of the local frame, m: `[east.0, east.1] x [north.0, north.1]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rectangle {
    /// Western and eastern edges, m.
    pub east: (f64, f64),
    /// Southern and northern edges, m.
    pub north: (f64, f64),
}

impl Rectangle {
    /// The centre, (east, north), m.
    pub fn centre(&self) -> (f64, f64) {
        (0.5 * (self.east.0 + self.east.1), 0.5 * (self.north.0 + self.north.1))
    }

    /// The length of the diagonal, m.
    pub fn diagonal(&self) -> f64 {
        let (east, north) = (self.east.1 - self.east.0, self.north.1 - self.north.0);
        (east * east + north * north).sqrt()
    }

    /// This rectangle widened by `margin_m` on every side.
    pub fn widened(&self, margin_m: f64) -> Self {
        Self {
            east: (self.east.0 - margin_m, self.east.1 + margin_m),
            north: (self.north.0 - margin_m, self.north.1 + margin_m),
        }
    }

    /// Whether `other` lies within this rectangle.
    pub fn holds(&self, other: &Self) -> bool {
        self.east.0 <= other.east.0
            && other.east.1 <= self.east.1
            && self.north.0 <= other.north.0
            && other.north.1 <= self.north.1
    }
}

/// What a surface says about a rectangle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Patch {
    /// The rectangle lies in one smooth piece of the surface (one cell of a model): there the
    /// height is `height_m + slope . (p - centre) + r(p)` with `|r(p)| <= remainder_m`.
    Smooth {
        /// The height at the rectangle's centre above the reference plane, m.
        height_m: f64,
        /// The height's gradient there, (d/d east, d/d north).
        slope: (f64, f64),
        /// A bound of the departure from that plane over the rectangle, m.
        remainder_m: f64,
        /// A bound of the gradient's length over the rectangle (m per m).
        steepest: f64,
    },
    /// The rectangle spans pieces: a bound of the height over it, m.
    Highest(f64),
}

impl Patch {
    /// A bound of the height over `rectangle` (the rectangle this patch describes): a smooth
    /// piece rises from its centre by at most its steepest gradient times the distance.
    pub fn highest(&self, rectangle: &Rectangle) -> f64 {
        match *self {
            Self::Highest(highest) => highest,
            Self::Smooth { height_m, steepest, .. } => height_m + steepest * 0.5 * rectangle.diagonal(),
        }
    }
}

/// A terrain surface in the local frame: heights above the reference plane, m.
pub trait Surface: Send + Sync + fmt::Debug {
    /// The height at `(east_m, north_m)`, or where it has none.
    fn height_m(&self, east_m: f64, north_m: f64) -> Result<f64, OffSurface>;

    /// What the surface is over `rectangle`; an error names a point of it without a height.
    fn patch(&self, rectangle: &Rectangle) -> Result<Patch, OffSurface>;

    /// A bound of the height over `rectangle`, where a looser one than its patch's may be
    /// cheaper (by default its patch's); an error names a point of it without a height.
    fn highest_m(&self, rectangle: &Rectangle) -> Result<f64, OffSurface> {
        self.patch(rectangle).map(|patch| patch.highest(rectangle))
    }
}

/// The ground a fall ends on.
#[derive(Debug, Clone, Default)]
pub enum Ground {
    /// The reference plane, `up = 0` (the ground of every answer without terrain).
    #[default]
    Plane,
    /// A terrain surface.
    Terrain(Arc<dyn Surface>),
}

impl PartialEq for Ground {
    /// Two grounds are equal when both are the plane or both are the same surface.
    fn eq(&self, other: &Self) -> bool {
        match (self, other) {
            (Self::Plane, Self::Plane) => true,
            (Self::Terrain(a), Self::Terrain(b)) => Arc::ptr_eq(a, b),
            _ => false,
        }
    }
}

impl Ground {
    /// The terrain surface, when the ground is one.
    pub fn surface(&self) -> Option<&dyn Surface> {
        match self {
            Self::Plane => None,
            Self::Terrain(surface) => Some(surface.as_ref()),
        }
    }

    /// The height of the ground at `(east_m, north_m)` above the reference plane, m.
    pub fn height_m(&self, east_m: f64, north_m: f64) -> Result<f64, OffSurface> {
        match self {
            Self::Plane => Ok(0.0),
            Self::Terrain(surface) => surface.height_m(east_m, north_m),
        }
    }
}
