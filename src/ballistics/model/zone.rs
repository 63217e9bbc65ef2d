//! A drop zone: a simple polygon of usable ground in the local frame, and what a planner asks of
//! it (is a point inside, how far is the edge along a direction, what share of a set of impacts
//! lands inside).

use std::fmt;

use nalgebra::Vector2;

/// Fewest distinct vertices of a zone.
pub const MIN_VERTICES: usize = 3;
/// Most vertices of a zone.
pub const MAX_VERTICES: usize = 200;
/// Widest a zone may be (the largest distance between two of its vertices), m.
pub const MAX_EXTENT_M: f64 = 50_000.0;
/// Vertices closer than this count as one, m.
pub const SAME_VERTEX_M: f64 = 1e-3;

/// Why a ring of points is not a drop zone.
#[derive(Debug, Clone, PartialEq)]
pub enum ZoneError {
    /// Fewer than [`MIN_VERTICES`] or more than [`MAX_VERTICES`] distinct vertices.
    Vertices {
        /// The distinct vertices given.
        count: usize,
    },
    /// The ring encloses no area: its vertices lie on one line.
    NoArea,
    /// Two edges that do not follow each other meet (or two that do fold back on each other).
    SelfIntersecting {
        /// The two edges, each named by its first vertex's index among the distinct vertices.
        edges: (usize, usize),
    },
    /// Two vertices are farther apart than [`MAX_EXTENT_M`].
    TooWide {
        /// The largest distance between two vertices, m.
        extent_m: f64,
    },
}

impl fmt::Display for ZoneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Vertices { count } => write!(
                f,
                "a drop zone needs {MIN_VERTICES} to {MAX_VERTICES} distinct vertices (closer than {SAME_VERTEX_M} m \
                 count as one), got {count}"
            ),
            Self::NoArea => f.write_str("the drop zone's vertices lie on one line: it encloses no area"),
            Self::SelfIntersecting { edges: (a, b) } => write!(
                f,
                "the drop zone's ring crosses itself: its edge from vertex {a} meets its edge from vertex {b}"
            ),
            Self::TooWide { extent_m } => {
                write!(f, "the drop zone is {extent_m:.0} m across, wider than the {MAX_EXTENT_M:.0} m allowed")
            }
        }
    }
}

/// A simple polygon, its vertices counter-clockwise (east, north), m.
#[derive(Debug, Clone, PartialEq)]
pub struct DropZone {
    vertices: Vec<Vector2<f64>>,
    area_m2: f64,
}

/// How far a zone's edge is from a point inside it, along and across a track, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EdgeDistances {
    /// Along the track.
    pub ahead_m: f64,
    /// Against it.
    pub behind_m: f64,
    /// To its left.
    pub left_m: f64,
    /// To its right.
    pub right_m: f64,
}

/// A share of a set of points and its standard error (binomial).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Share {
    /// The fraction of the points.
    pub fraction: f64,
    /// Its standard error, `sqrt(p (1 - p) / n)`.
    pub standard_error: f64,
}

impl Share {
    /// `inside` of `total`; none of none is a share of 0.
    pub fn of(inside: usize, total: usize) -> Self {
        if total == 0 {
            return Self { fraction: 0.0, standard_error: 0.0 };
        }
        let fraction = inside as f64 / total as f64;
        Self { fraction, standard_error: (fraction * (1.0 - fraction) / total as f64).sqrt() }
    }
}

impl DropZone {
    /// The zone whose ring is `points` (in either turning sense; a last point repeating the
    /// first, as GeoJSON closes a ring, and points repeating their predecessor count once).
    pub fn new(points: &[Vector2<f64>]) -> Result<Self, ZoneError> {
        let mut vertices: Vec<Vector2<f64>> = Vec::with_capacity(points.len());
        for &point in points {
            if vertices.last().is_none_or(|last| (point - last).norm() >= SAME_VERTEX_M) {
                vertices.push(point);
            }
        }
        while vertices.len() > 1 && (vertices[vertices.len() - 1] - vertices[0]).norm() < SAME_VERTEX_M {
            vertices.pop();
        }
        if !(MIN_VERTICES..=MAX_VERTICES).contains(&vertices.len()) {
            return Err(ZoneError::Vertices { count: vertices.len() });
        }
        let extent_m = vertices.iter().flat_map(|a| vertices.iter().map(move |b| (a - b).norm())).fold(0.0, f64::max);
        if extent_m > MAX_EXTENT_M {
            return Err(ZoneError::TooWide { extent_m });
        }
        // Every vertex within a millimetre of the line through the first and the one farthest
        // from it: a line, not an area.
        let first = vertices[0];
        let farthest = vertices.iter().copied().max_by(|a, b| (a - first).norm().total_cmp(&(b - first).norm()));
        if let Some(far) = farthest
            && vertices.iter().all(|&p| side(first, far, p).abs() <= SAME_VERTEX_M * (far - first).norm())
        {
            return Err(ZoneError::NoArea);
        }
        if let Some(edges) = crossing(&vertices) {
            return Err(ZoneError::SelfIntersecting { edges });
        }
        let signed = signed_area(&vertices);
        if signed < 0.0 {
            vertices.reverse();
        }
        Ok(Self { vertices, area_m2: signed.abs() })
    }

    /// The vertices, counter-clockwise.
    pub fn vertices(&self) -> &[Vector2<f64>] {
        &self.vertices
    }

    /// The area enclosed, m^2.
    pub fn area_m2(&self) -> f64 {
        self.area_m2
    }

    /// The edges, each from a vertex to the next.
    fn edges(&self) -> impl Iterator<Item = (Vector2<f64>, Vector2<f64>)> + '_ {
        let n = self.vertices.len();
        (0..n).map(move |i| (self.vertices[i], self.vertices[(i + 1) % n]))
    }

    /// Whether `point` is inside the zone or on its edge.
    pub fn contains(&self, point: Vector2<f64>) -> bool {
        let mut inside = false;
        for (a, b) in self.edges() {
            if on_segment(point, a, b) {
                return true;
            }
            // Crossing number: edges straddling the horizontal line through the point, crossed
            // to its east.
            if (a.y > point.y) != (b.y > point.y) {
                let east = a.x + (point.y - a.y) / (b.y - a.y) * (b.x - a.x);
                if east > point.x {
                    inside = !inside;
                }
            }
        }
        inside
    }

    /// How far from `point` (inside the zone) its edge is along `direction` (any length): the
    /// nearest crossing of the ray with an edge, m; none when the point is outside.
    pub fn distance_to_edge(&self, point: Vector2<f64>, direction: Vector2<f64>) -> Option<f64> {
        if !self.contains(point) || direction.norm() == 0.0 {
            return None;
        }
        let unit = direction.normalize();
        self.edges().filter_map(|(a, b)| ray_hits(point, unit, a, b)).min_by(f64::total_cmp)
    }

    /// The distances from `point` to the edge along `track` (east, north; north when it is
    /// zero), against it, and to its left and right; none when the point is outside.
    pub fn edge_distances(&self, point: Vector2<f64>, track: Vector2<f64>) -> Option<EdgeDistances> {
        let ahead = if track.norm() > 0.0 { track.normalize() } else { Vector2::new(0.0, 1.0) };
        let left = Vector2::new(-ahead.y, ahead.x);
        let along = |direction: Vector2<f64>| self.distance_to_edge(point, direction);
        Some(EdgeDistances {
            ahead_m: along(ahead)?,
            behind_m: along(-ahead)?,
            left_m: along(left)?,
            right_m: along(-left)?,
        })
    }

    /// The share of `points` inside the zone.
    pub fn share_inside(&self, points: &[Vector2<f64>]) -> Share {
        Share::of(points.iter().filter(|&&p| self.contains(p)).count(), points.len())
    }
}

/// The shoelace sum: the signed area of the ring (positive counter-clockwise), m^2.
fn signed_area(vertices: &[Vector2<f64>]) -> f64 {
    let n = vertices.len();
    0.5 * (0..n).map(|i| vertices[i].perp(&vertices[(i + 1) % n])).sum::<f64>()
}

/// The first pair of edges of the ring that meet although they do not follow each other, or
/// that follow each other and fold back (overlap beyond their shared vertex).
fn crossing(vertices: &[Vector2<f64>]) -> Option<(usize, usize)> {
    let n = vertices.len();
    let edge = |i: usize| (vertices[i], vertices[(i + 1) % n]);
    for i in 0..n {
        for j in i + 1..n {
            let (a, b) = edge(i);
            let (c, d) = edge(j);
            let adjacent = j == i + 1 || (i == 0 && j == n - 1);
            let meet = if adjacent {
                // They share a vertex; they overlap when the other ends fold onto the shared edge.
                let (shared, before, after) = if j == i + 1 { (b, a, d) } else { (a, b, c) };
                (before - shared).perp(&(after - shared)).abs()
                    <= f64::EPSILON * 16.0 * (before - shared).norm() * (after - shared).norm()
                    && (before - shared).dot(&(after - shared)) > 0.0
            } else {
                segments_meet(a, b, c, d)
            };
            if meet {
                return Some((i, j));
            }
        }
    }
    None
}

/// Which side of the line through `a` and `b` the point `p` is on: positive to the left.
fn side(a: Vector2<f64>, b: Vector2<f64>, p: Vector2<f64>) -> f64 {
    (b - a).perp(&(p - a))
}

/// Whether `p` lies on the segment from `a` to `b` (to rounding).
fn on_segment(p: Vector2<f64>, a: Vector2<f64>, b: Vector2<f64>) -> bool {
    let length = (b - a).norm();
    side(a, b, p).abs() <= 1e-9 * length.max(1.0) * length.max(1.0)
        && (p - a).dot(&(b - a)) >= 0.0
        && (p - b).dot(&(a - b)) >= 0.0
}

/// Whether the segments `a b` and `c d` share a point (touching counts).
fn segments_meet(a: Vector2<f64>, b: Vector2<f64>, c: Vector2<f64>, d: Vector2<f64>) -> bool {
    let (d1, d2) = (side(c, d, a), side(c, d, b));
    let (d3, d4) = (side(a, b, c), side(a, b, d));
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0)) && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0)) {
        return true;
    }
    on_segment(a, c, d) || on_segment(b, c, d) || on_segment(c, a, b) || on_segment(d, a, b)
}

/// Where the ray from `origin` along the unit `direction` crosses the segment `a b`: its
/// distance, m; none when it misses.
fn ray_hits(origin: Vector2<f64>, direction: Vector2<f64>, a: Vector2<f64>, b: Vector2<f64>) -> Option<f64> {
    let edge = b - a;
    let denominator = direction.perp(&edge);
    if denominator == 0.0 {
        // Parallel: along the edge itself when the origin is on its line.
        return on_segment(origin, a, b).then_some(0.0);
    }
    let offset = a - origin;
    let along = offset.perp(&edge) / denominator;
    let within = offset.perp(&direction) / denominator;
    (along >= 0.0 && (0.0..=1.0).contains(&within)).then_some(along)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ring(points: &[(f64, f64)]) -> Vec<Vector2<f64>> {
        points.iter().map(|&(x, y)| Vector2::new(x, y)).collect()
    }

    /// An L: the square of 100 m less its north-east quarter.
    fn l_shape() -> DropZone {
        DropZone::new(&ring(&[(0.0, 0.0), (100.0, 0.0), (100.0, 50.0), (50.0, 50.0), (50.0, 100.0), (0.0, 100.0)]))
            .unwrap()
    }

    #[test]
    fn a_ring_in_either_sense_closed_or_not_is_the_same_zone() {
        let square = [(0.0, 0.0), (40.0, 0.0), (40.0, 30.0), (0.0, 30.0)];
        let open = DropZone::new(&ring(&square)).unwrap();
        let mut closed = square.to_vec();
        closed.push(square[0]);
        let mut clockwise = square.to_vec();
        clockwise.reverse();
        assert_eq!(DropZone::new(&ring(&closed)).unwrap(), open);
        assert_eq!(DropZone::new(&ring(&clockwise)).unwrap().area_m2(), 1200.0);
        assert!(signed_area(DropZone::new(&ring(&clockwise)).unwrap().vertices()) > 0.0);
        assert_eq!(open.area_m2(), 1200.0);
    }

    #[test]
    fn inside_outside_and_on_the_edge_of_a_concave_zone() {
        let zone = l_shape();
        assert_eq!(zone.area_m2(), 7500.0);
        for (p, inside) in [
            ((25.0, 25.0), true),
            ((75.0, 25.0), true),
            ((25.0, 75.0), true),
            ((75.0, 75.0), false),
            ((50.0, 75.0), true),
            ((100.0, 10.0), true),
            ((0.0, 0.0), true),
            ((-1e-6, 50.0), false),
            ((101.0, 25.0), false),
            ((60.0, 50.0 + 1e-6), false),
        ] {
            assert_eq!(zone.contains(Vector2::new(p.0, p.1)), inside, "{p:?}");
        }
    }

    #[test]
    fn the_edge_along_a_direction_is_the_nearest_crossing() {
        let zone = l_shape();
        let from = Vector2::new(25.0, 25.0);
        assert_eq!(zone.distance_to_edge(from, Vector2::new(1.0, 0.0)), Some(75.0));
        assert_eq!(zone.distance_to_edge(from, Vector2::new(0.0, 3.0)), Some(75.0));
        assert_eq!(zone.distance_to_edge(from, Vector2::new(-1.0, 0.0)), Some(25.0));
        let diagonal = zone.distance_to_edge(from, Vector2::new(1.0, 1.0)).unwrap();
        assert!((diagonal - 25.0 * 2f64.sqrt()).abs() < 1e-9, "{diagonal}");
        assert_eq!(zone.distance_to_edge(Vector2::new(75.0, 75.0), Vector2::new(1.0, 0.0)), None);
        // Flying north-east from (25, 25): ahead the notch's corner side, left the west edge.
        let around = zone.edge_distances(from, Vector2::new(3.0, 3.0)).unwrap();
        let root2 = 2f64.sqrt();
        assert!((around.ahead_m - 25.0 * root2).abs() < 1e-9, "{around:?}");
        assert!((around.behind_m - 25.0 * root2).abs() < 1e-9, "{around:?}");
        assert!((around.left_m - 25.0 * root2).abs() < 1e-9, "{around:?}");
        assert!((around.right_m - 25.0 * root2).abs() < 1e-9, "{around:?}");
        // Flying east: ahead 75 m to the far edge, behind 25, left (north) 75, right (south) 25;
        // no ground speed counts as flying north.
        let east = zone.edge_distances(from, Vector2::new(10.0, 0.0)).unwrap();
        assert_eq!((east.ahead_m, east.behind_m, east.left_m, east.right_m), (75.0, 25.0, 75.0, 25.0));
        let hover = zone.edge_distances(from, Vector2::zeros()).unwrap();
        assert_eq!((hover.ahead_m, hover.behind_m, hover.left_m, hover.right_m), (75.0, 25.0, 25.0, 75.0));
        assert_eq!(zone.edge_distances(Vector2::new(75.0, 75.0), Vector2::new(1.0, 0.0)), None);
    }

    #[test]
    fn rings_that_are_not_simple_polygons_are_refused() {
        let cases = [
            (ring(&[(0.0, 0.0), (10.0, 0.0)]), ZoneError::Vertices { count: 2 }),
            (ring(&[(0.0, 0.0), (10.0, 0.0), (10.0, 0.0), (0.0, 0.0)]), ZoneError::Vertices { count: 2 }),
            (ring(&[(0.0, 0.0), (10.0, 0.0), (20.0, 0.0)]), ZoneError::NoArea),
            // A bow tie: its first and third edges cross.
            (
                ring(&[(0.0, 0.0), (10.0, 10.0), (10.0, 0.0), (0.0, 10.0)]),
                ZoneError::SelfIntersecting { edges: (0, 2) },
            ),
            // A spike folding back along its own edge.
            (
                ring(&[(0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (10.0, 5.0), (0.0, 10.0)]),
                ZoneError::SelfIntersecting { edges: (1, 2) },
            ),
            // A vertex touching another edge.
            (
                ring(&[(0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (5.0, 0.0), (0.0, 10.0)]),
                ZoneError::SelfIntersecting { edges: (0, 2) },
            ),
        ];
        for (points, error) in cases {
            assert_eq!(DropZone::new(&points), Err(error), "{points:?}");
        }
        let wide = ring(&[(0.0, 0.0), (50_001.0, 0.0), (0.0, 10.0)]);
        assert!(matches!(DropZone::new(&wide), Err(ZoneError::TooWide { .. })));
        let many: Vec<Vector2<f64>> = (0..201)
            .map(|i| {
                let angle = std::f64::consts::TAU * f64::from(i) / 201.0;
                Vector2::new(100.0 * angle.cos(), 100.0 * angle.sin())
            })
            .collect();
        assert_eq!(DropZone::new(&many), Err(ZoneError::Vertices { count: 201 }));
        assert!(DropZone::new(&many[..200]).is_ok());
    }

    #[test]
    fn a_share_of_points_and_its_standard_error() {
        let zone = l_shape();
        let points: Vec<Vector2<f64>> =
            (0..100).map(|i| Vector2::new(f64::from(i % 10) * 10.0 + 5.0, f64::from(i / 10) * 10.0 + 5.0)).collect();
        let share = zone.share_inside(&points);
        assert_eq!(share.fraction, 0.75);
        assert!((share.standard_error - (0.75f64 * 0.25 / 100.0).sqrt()).abs() < 1e-15);
        assert_eq!(zone.share_inside(&[]), Share { fraction: 0.0, standard_error: 0.0 });
    }
}
