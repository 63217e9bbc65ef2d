//! The acceptability region: the green-light points, at the planned heading and speed, from which
//! every bundle of a stick lands inside a drop zone with at least a given probability, and the
//! release window along the run-in.
//!
//! Over a plane, in a wind that changes with height only, moving the release horizontally moves
//! every impact of every draw by the same vector. So one set of draws of the bundles' impacts
//! (from the planned release) serves every candidate: for one draw, the shifts that keep all its
//! bundles inside are the intersection of the zone translated by minus each bundle's impact, and a
//! candidate's probability is the share of draws whose intersection holds its shift.
//!
//! Counted row by row, never draw by candidate: per draw and row of the grid, each bundle's
//! crossing of the row with its translated zone gives intervals of shifts; their intersection is
//! a run of candidates marked at its two ends in a difference array, and one prefix sum per row
//! gives every count. The cost is draws x rows x bundles x vertices (plus the candidates once).

use nalgebra::Vector2;
use rayon::prelude::*;

use super::dispersion::DispersionError;
use super::inputs::{Errors, Input, perturb};
use super::inside::{Draws, spend_tests};
use super::stick::Bundle;
use crate::ballistics::model::zone::DropZone;
use crate::ballistics::solve::outcome::SolveError;
use crate::ballistics::solve::work::Work;

/// Draws of the impacts an acceptability region is counted over (a probability of 0.9 then has a
/// standard error of 0.003).
pub const REGION_DRAWS: usize = 10_000;
/// The seed of those draws.
pub const REGION_SEED: u64 = 1;
/// Most candidates along either side of the grid.
pub const MAX_SIDE: usize = 250;
/// Most candidates along either side over terrain, where each candidate's falls are simulated.
pub const TERRAIN_MAX_SIDE: usize = 30;
/// The grid's spacing when the request names none, m.
pub const DEFAULT_SPACING_M: f64 = 2.0;
/// Draws per parallel chunk (each chunk counts into its own difference array).
const CHUNK: usize = 500;

/// The candidates: where the pattern's centre is moved to, a square grid over the zone's extent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grid {
    /// The south-west candidate (east, north), m.
    pub first: Vector2<f64>,
    /// Between neighbours, m.
    pub spacing_m: f64,
    /// Candidates west to east.
    pub columns: usize,
    /// Candidates south to north.
    pub rows: usize,
}

impl Grid {
    /// The grid over the extent of `zone`, a candidate at the centre of each square of side
    /// `spacing_m` (a positive finite number) covering it, the squares widened so that neither
    /// side holds more than `max_side` candidates ([`MAX_SIDE`] on the plane,
    /// [`TERRAIN_MAX_SIDE`] over terrain).
    pub fn over(zone: &DropZone, spacing_m: f64, max_side: usize) -> Self {
        let (low, high) = extent(zone.vertices());
        let size = high - low;
        let spacing_m = spacing_m.max(size.x.max(size.y) / max_side as f64);
        let count = |length: f64| ((length / spacing_m).ceil() as usize).clamp(1, max_side);
        let (columns, rows) = (count(size.x), count(size.y));
        let used = Vector2::new((columns - 1) as f64, (rows - 1) as f64) * spacing_m;
        Self { first: low + 0.5 * (size - used), spacing_m, columns, rows }
    }

    /// Candidate (`column`, `row`).
    pub fn at(&self, column: usize, row: usize) -> Vector2<f64> {
        self.first + Vector2::new(column as f64, row as f64) * self.spacing_m
    }

    /// How many candidates there are.
    pub fn candidates(&self) -> usize {
        self.columns * self.rows
    }
}

/// A polygon of the region: its outer ring counter-clockwise and its holes clockwise (east,
/// north), m, none closed (the last vertex is not the first repeated).
#[derive(Debug, Clone, PartialEq)]
pub struct Polygon {
    /// The outer ring.
    pub outer: Vec<Vector2<f64>>,
    /// The holes.
    pub holes: Vec<Vec<Vector2<f64>>>,
}

/// How many draws land every bundle inside the zone from each candidate.
#[derive(Debug, Clone, PartialEq)]
pub struct Region {
    /// The candidates.
    pub grid: Grid,
    /// Where the pattern's centre is from the planned release (east, north), m: candidate `c`
    /// is the planned release moved by `c - center`.
    pub center: Vector2<f64>,
    /// The draws counted over.
    pub draws: usize,
    /// Per candidate, row by row from the south, west to east.
    counts: Vec<u32>,
}

impl Region {
    /// Counts, for each candidate of `grid`, the `draws` in which every bundle lands inside
    /// `zone` when the release is moved so that `center` comes to the candidate.
    pub fn count(zone: &DropZone, draws: &Draws, center: Vector2<f64>, grid: Grid) -> Self {
        let (low, high) = extent(zone.vertices());
        let width = grid.columns + 1;
        if draws.bundles == 0 {
            return Self { grid, center, draws: 0, counts: vec![0; grid.candidates()] };
        }
        let chunk = CHUNK * draws.bundles;
        let differences = draws
            .impacts
            .par_chunks(chunk)
            .map(|chunk| {
                let mut difference = vec![0_i32; grid.rows * width];
                let mut rows = Rows::default();
                for pattern in chunk.chunks_exact(draws.bundles) {
                    // Rows whose shift keeps every bundle within the zone's north-south extent.
                    let shifted = |p: &Vector2<f64>| p - center;
                    let south = pattern.iter().map(|p| low.y - shifted(p).y).fold(f64::NEG_INFINITY, f64::max);
                    let north = pattern.iter().map(|p| high.y - shifted(p).y).fold(f64::INFINITY, f64::min);
                    let Some((from, to)) = span(south, north, grid.first.y, grid.spacing_m, grid.rows) else {
                        continue;
                    };
                    for row in from..=to {
                        let y = grid.first.y + row as f64 * grid.spacing_m;
                        // The candidate at (x, y) moves impact p to p - center + (x, y).
                        let feasible = rows.feasible(zone.vertices(), pattern.iter().map(|p| p - center), y);
                        for &(west, east) in feasible {
                            if let Some((a, b)) = span(west, east, grid.first.x, grid.spacing_m, grid.columns) {
                                difference[row * width + a] += 1;
                                difference[row * width + b + 1] -= 1;
                            }
                        }
                    }
                }
                difference
            })
            .reduce(
                || vec![0; grid.rows * width],
                |mut sum, more| {
                    sum.iter_mut().zip(more).for_each(|(s, m)| *s += m);
                    sum
                },
            );
        let mut counts = Vec::with_capacity(grid.candidates());
        for row in differences.chunks_exact(width) {
            let mut running = 0_i32;
            counts.extend(row[..grid.columns].iter().map(|d| {
                running += d;
                running.unsigned_abs()
            }));
        }
        Self { grid, center, draws: draws.len(), counts }
    }

    /// The share of the draws that `count` is.
    fn share(&self, count: u32) -> f64 {
        if self.draws == 0 { 0.0 } else { f64::from(count) / self.draws as f64 }
    }

    /// The candidates reaching `level`, as (column, row).
    pub fn reaching(&self, level: f64) -> impl Iterator<Item = (usize, usize)> + '_ {
        let columns = self.grid.columns;
        self.counts
            .iter()
            .enumerate()
            .filter(move |&(_, &count)| self.share(count) >= level)
            .map(move |(i, _)| (i % columns, i / columns))
    }

    /// The best probability any candidate reaches and the nearest such candidate to the planned
    /// release's.
    pub fn best(&self) -> (f64, Vector2<f64>) {
        let best = self.counts.iter().copied().max().unwrap_or(0);
        let at = (0..self.grid.rows)
            .flat_map(|row| (0..self.grid.columns).map(move |column| (column, row)))
            .filter(|&(column, row)| self.counts[row * self.grid.columns + column] == best)
            .map(|(column, row)| self.grid.at(column, row))
            .min_by(|a, b| (a - self.center).norm().total_cmp(&(b - self.center).norm()))
            .unwrap_or(self.center);
        (self.share(best), at)
    }

    /// The region reaching `level` as polygons of the grid's cells (a square of the spacing
    /// around each candidate), in the candidates' frame.
    pub fn polygons(&self, level: f64) -> Vec<Polygon> {
        let mut inside = vec![false; self.grid.candidates()];
        for (column, row) in self.reaching(level) {
            inside[row * self.grid.columns + column] = true;
        }
        let corner = |(i, j): (i64, i64)| {
            self.grid.first + (Vector2::new(i as f64, j as f64) - Vector2::new(0.5, 0.5)) * self.grid.spacing_m
        };
        traced(&inside, self.grid.columns, self.grid.rows)
            .into_iter()
            .map(|(outer, holes)| Polygon {
                outer: outer.into_iter().map(corner).collect(),
                holes: holes.into_iter().map(|hole| hole.into_iter().map(corner).collect()).collect(),
            })
            .collect()
    }
}

/// The pattern's centre: the midpoint of the first and last of the bundles' nominal `impacts`
/// (none without any).
pub fn pattern_center(impacts: &[Vector2<f64>]) -> Option<Vector2<f64>> {
    Some(0.5 * (impacts.first()? + impacts.last()?))
}

/// How far a shift of the release can move the pattern's `center` and still land it in `zone`:
/// to the zone's farthest vertex, m.
pub fn reach_m(zone: &DropZone, center: Vector2<f64>) -> f64 {
    zone.vertices().iter().map(|v| (v - center).norm()).fold(0.0, f64::max)
}

impl Region {
    /// Over terrain, where the impacts do not move rigidly with the release: for each candidate
    /// of `grid` every one of the planned `bundles`' releases is moved by the candidate's shift
    /// from `center` and its nominal fall simulated; a draw lands its bundles at those impacts
    /// plus its deviations from the planned ones (the errors linearized at the planned release). A candidate whose
    /// release cannot be made there (at or under the terrain, or off the models) counts none.
    pub fn simulated(
        zone: &DropZone,
        draws: &Draws,
        bundles: &[Bundle],
        center: Vector2<f64>,
        grid: Grid,
        work: &Work,
    ) -> Result<Self, DispersionError> {
        let counts = (0..grid.candidates())
            .into_par_iter()
            .map(|i| {
                let shift = grid.at(i % grid.columns, i / grid.columns) - center;
                count_moved(zone, draws, bundles, shift, work)
            })
            .collect::<Result<Vec<u32>, _>>()?;
        Ok(Self { grid, center, draws: draws.len(), counts })
    }
}

/// Over terrain, the shifts along `direction` (a unit vector) of the planned `bundles`' releases
/// reaching `level`, sampled every `spacing_m` within [`reach_m`] of the pattern's centre either
/// side of the planned release, each from its own falls as [`Region::simulated`] counts them: the intervals between the first and last sample of each run
/// reaching the level, in order.
pub fn along_simulated(
    zone: &DropZone,
    draws: &Draws,
    bundles: &[Bundle],
    direction: Vector2<f64>,
    level: f64,
    spacing_m: f64,
    work: &Work,
) -> Result<Vec<(f64, f64)>, DispersionError> {
    let steps = (run_in_reach_m(zone, bundles) / spacing_m).ceil() as i64;
    let offsets: Vec<f64> = (-steps..=steps).map(|i| i as f64 * spacing_m).collect();
    let needed = (level * draws.len() as f64).ceil().max(1.0) as u32;
    let reached = offsets
        .par_iter()
        .map(|&t| count_moved(zone, draws, bundles, direction * t, work).map(|count| count >= needed))
        .collect::<Result<Vec<bool>, _>>()?;
    let mut intervals: Vec<(f64, f64)> = Vec::new();
    let mut run: Option<(f64, f64)> = None;
    for (&t, reached) in offsets.iter().zip(reached) {
        run = match (run, reached) {
            (None, true) => Some((t, t)),
            (Some((start, _)), true) => Some((start, t)),
            (Some(done), false) => {
                intervals.push(done);
                None
            }
            (None, false) => None,
        };
    }
    intervals.extend(run);
    Ok(intervals)
}

/// How far either side of the planned release the run-in's samples over terrain reach: the
/// [`reach_m`] of the `bundles`' pattern, m.
pub fn run_in_reach_m(zone: &DropZone, bundles: &[Bundle]) -> f64 {
    let impacts: Vec<Vector2<f64>> = bundles.iter().map(|bundle| bundle.dispersion.nominal.at.position.xy()).collect();
    pattern_center(&impacts).map_or(0.0, |center| reach_m(zone, center))
}

/// The draws in which every bundle lands inside `zone` when the planned `bundles`' releases are
/// moved by `shift` and their falls simulated (none when a release cannot be made there).
fn count_moved(
    zone: &DropZone,
    draws: &Draws,
    bundles: &[Bundle],
    shift: Vector2<f64>,
    work: &Work,
) -> Result<u32, DispersionError> {
    let moved = Errors::only(Input::ReleaseEast, shift.x).with(Input::ReleaseNorth, shift.y);
    let mut offsets = Vec::with_capacity(bundles.len());
    for bundle in bundles {
        let Ok(release) = perturb(&bundle.scenario, &moved) else { return Ok(0) };
        let nominal = &bundle.dispersion.nominal;
        match work.simulate(&release, nominal.model) {
            Ok(impact) => offsets.push(impact.at.position.xy() - nominal.at.position.xy()),
            Err(SolveError::OffTerrain(_)) => return Ok(0),
            Err(error) => return Err(error.into()),
        }
    }
    let inside = draws
        .impacts
        .chunks_exact(draws.bundles.max(1))
        .filter(|pattern| pattern.iter().zip(&offsets).all(|(&at, offset)| zone.contains(at + offset)))
        .count();
    spend_tests(work, zone, draws.impacts.len() as u64, 0)?;
    Ok(u32::try_from(inside).unwrap_or(u32::MAX))
}

/// The shifts along `direction` (a unit vector) of the release from which every bundle of a draw
/// lands inside `zone` with at least `level` of `draws`: the intervals (m along the direction, in
/// order), exact up to the draws.
pub fn along(zone: &DropZone, draws: &Draws, direction: Vector2<f64>, level: f64) -> Vec<(f64, f64)> {
    let vertices: Vec<Vector2<f64>> = zone.vertices().iter().map(|&v| turn(v, direction)).collect();
    let turned = Draws { bundles: draws.bundles, impacts: draws.impacts.iter().map(|&p| turn(p, direction)).collect() };
    let mut rows = Rows::default();
    let mut events: Vec<(f64, i32)> = Vec::new();
    for pattern in turned.impacts.chunks_exact(draws.bundles.max(1)) {
        for &(start, end) in rows.feasible(&vertices, pattern.iter().copied(), 0.0) {
            events.push((start, 1));
            events.push((end, -1));
        }
    }
    // At a tie, an interval opens before another closes: touching intervals count together.
    events.sort_by(|a, b| a.0.total_cmp(&b.0).then(b.1.cmp(&a.1)));
    let needed = (level * draws.len() as f64).ceil().max(1.0) as i32;
    let mut intervals = Vec::new();
    let mut count = 0;
    let mut opened = None;
    for (at, change) in events {
        count += change;
        match opened {
            None if count >= needed => opened = Some(at),
            Some(start) if count < needed => {
                intervals.push((start, at));
                opened = None;
            }
            _ => {}
        }
    }
    intervals
}

/// `point` in the frame whose first axis is `direction` (a unit vector) and second its left.
fn turn(point: Vector2<f64>, direction: Vector2<f64>) -> Vector2<f64> {
    Vector2::new(point.dot(&direction), direction.perp(&point))
}

/// The south-west and north-east corners of the box around `vertices`.
fn extent(vertices: &[Vector2<f64>]) -> (Vector2<f64>, Vector2<f64>) {
    let low = vertices.iter().fold(Vector2::repeat(f64::INFINITY), |low, v| low.inf(v));
    let high = vertices.iter().fold(Vector2::repeat(f64::NEG_INFINITY), |high, v| high.sup(v));
    (low, high)
}

/// The indices of the `count` grid lines `first + i * spacing` within [`low`, `high`].
fn span(low: f64, high: f64, first: f64, spacing: f64, count: usize) -> Option<(usize, usize)> {
    let from = ((low - first) / spacing).ceil().max(0.0);
    let to = ((high - first) / spacing).floor().min(count as f64 - 1.0);
    (from <= to).then_some((from as usize, to as usize))
}

/// Scratch space for the intervals of one row (reused from row to row).
#[derive(Default)]
struct Rows {
    crossings: Vec<f64>,
    feasible: Vec<(f64, f64)>,
    next: Vec<(f64, f64)>,
}

impl Rows {
    /// The x at which a point `(x, y)` added to every one of `impacts` leaves each inside the
    /// ring `vertices`: the intersection over the impacts of the ring's crossings of the line at
    /// height `y + p.y`, moved by `-p.x`; intervals in order.
    fn feasible(
        &mut self,
        vertices: &[Vector2<f64>],
        impacts: impl Iterator<Item = Vector2<f64>>,
        y: f64,
    ) -> &[(f64, f64)] {
        self.feasible.clear();
        for (k, p) in impacts.enumerate() {
            crossings(vertices, y + p.y, &mut self.crossings);
            let moved = self.crossings.chunks_exact(2).map(|pair| (pair[0] - p.x, pair[1] - p.x));
            if k == 0 {
                self.feasible.extend(moved);
            } else {
                self.next.clear();
                intersect(&self.feasible, moved, &mut self.next);
                std::mem::swap(&mut self.feasible, &mut self.next);
            }
            if self.feasible.is_empty() {
                break;
            }
        }
        &self.feasible
    }
}

/// The x of every crossing of the ring `vertices` with the line at height `y`, in order (an
/// even number: an edge holds its lower end and not its upper one).
fn crossings(vertices: &[Vector2<f64>], y: f64, out: &mut Vec<f64>) {
    out.clear();
    let mut a = vertices[vertices.len() - 1];
    for &b in vertices {
        if (a.y > y) != (b.y > y) {
            out.push(a.x + (y - a.y) / (b.y - a.y) * (b.x - a.x));
        }
        a = b;
    }
    out.sort_unstable_by(f64::total_cmp);
}

/// The intersection of two ordered lists of disjoint intervals, in order, into `out`.
fn intersect(a: &[(f64, f64)], b: impl Iterator<Item = (f64, f64)>, out: &mut Vec<(f64, f64)>) {
    let mut i = 0;
    for (start, end) in b {
        while i < a.len() && a[i].1 < start {
            i += 1;
        }
        let mut j = i;
        while j < a.len() && a[j].0 <= end {
            let (low, high) = (a[j].0.max(start), a[j].1.min(end));
            if low <= high {
                out.push((low, high));
            }
            j += 1;
        }
    }
}

/// A ring of cell corners (column, row of the corner south-west of each cell).
type Ring = Vec<(i64, i64)>;

/// The boundary of the cells marked in `inside` (`columns` x `rows`, row by row): per connected
/// part its outer ring (counter-clockwise) and its holes (clockwise), collinear corners dropped.
/// Cells touching at a corner only are separate parts.
fn traced(inside: &[bool], columns: usize, rows: usize) -> Vec<(Ring, Vec<Ring>)> {
    let cell = |i: i64, j: i64| {
        i >= 0 && j >= 0 && (i as usize) < columns && (j as usize) < rows && inside[j as usize * columns + i as usize]
    };
    // Every side between a cell inside and one outside, directed with the inside on its left.
    let mut edges: std::collections::HashMap<(i64, i64), Vec<(i64, i64)>> = std::collections::HashMap::new();
    for j in 0..rows as i64 {
        for i in 0..columns as i64 {
            if !cell(i, j) {
                continue;
            }
            let sides = [
                (!cell(i, j - 1), (i, j), (i + 1, j)),
                (!cell(i + 1, j), (i + 1, j), (i + 1, j + 1)),
                (!cell(i, j + 1), (i + 1, j + 1), (i, j + 1)),
                (!cell(i - 1, j), (i, j + 1), (i, j)),
            ];
            for (open, from, to) in sides {
                if open {
                    edges.entry(from).or_default().push(to);
                }
            }
        }
    }
    let mut starts: Vec<(i64, i64)> = edges.keys().copied().collect();
    starts.sort_unstable();
    let mut rings = Vec::new();
    for start in starts {
        while let Some(first) = edges.get_mut(&start).and_then(Vec::pop) {
            let mut ring = vec![start];
            let (mut from, mut at) = (start, first);
            while at != start {
                ring.push(at);
                let incoming = (at.0 - from.0, at.1 - from.1);
                let next = edges.get_mut(&at).and_then(|outgoing| {
                    // At a corner two cells touch diagonally: turn left, keeping them apart.
                    let left = (at.0 - incoming.1, at.1 + incoming.0);
                    let pick = outgoing.iter().position(|&to| to == left).unwrap_or(0);
                    (!outgoing.is_empty()).then(|| outgoing.swap_remove(pick))
                });
                let Some(next) = next else { break };
                (from, at) = (at, next);
            }
            rings.push(without_collinear(ring));
        }
    }
    let (outers, holes): (Vec<Ring>, Vec<Ring>) = rings.into_iter().partition(|ring| twice_area(ring) > 0);
    let mut parts: Vec<(Ring, Vec<Ring>)> = outers.into_iter().map(|outer| (outer, Vec::new())).collect();
    for hole in holes {
        // The middle of one of the hole's north-south sides: never level with a corner.
        let probe = vertical_midpoint(&hole);
        let around =
            parts.iter_mut().filter(|(outer, _)| encloses(outer, probe)).min_by_key(|(outer, _)| twice_area(outer));
        if let Some((_, holes)) = around {
            holes.push(hole);
        }
    }
    parts
}

/// `ring` without the corners where it goes straight on.
fn without_collinear(ring: Ring) -> Ring {
    let n = ring.len();
    (0..n)
        .filter(|&i| {
            let (a, b, c) = (ring[(i + n - 1) % n], ring[i], ring[(i + 1) % n]);
            (b.0 - a.0) * (c.1 - b.1) != (b.1 - a.1) * (c.0 - b.0)
        })
        .map(|i| ring[i])
        .collect()
}

/// Twice the ring's signed area (positive counter-clockwise), in cells.
fn twice_area(ring: &Ring) -> i64 {
    let n = ring.len();
    (0..n).map(|i| ring[i].0 * ring[(i + 1) % n].1 - ring[(i + 1) % n].0 * ring[i].1).sum()
}

/// The middle of the first cell side along the ring's first north-south side, in half cells.
fn vertical_midpoint(ring: &Ring) -> (i64, i64) {
    let n = ring.len();
    (0..n)
        .map(|i| (ring[i], ring[(i + 1) % n]))
        .find(|(a, b)| a.0 == b.0)
        .map_or((0, 0), |(a, b)| (2 * a.0, 2 * a.1 + (b.1 - a.1).signum()))
}

/// Whether `ring` encloses `probe` (in half cells, level with no corner).
fn encloses(ring: &Ring, probe: (i64, i64)) -> bool {
    let n = ring.len();
    let mut inside = false;
    for i in 0..n {
        let (a, b) = (ring[i], ring[(i + 1) % n]);
        let (ay, by) = (2 * a.1, 2 * b.1);
        if a.0 == b.0 && (ay > probe.1) != (by > probe.1) && 2 * a.0 > probe.0 {
            inside = !inside;
        }
    }
    inside
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ballistics::testing::{normal_cdf, rectangle};
    use crate::ballistics::uncertainty::inputs::Input;
    use crate::ballistics::uncertainty::inside::{LinearBundle, LinearStick};

    fn one_draw(impacts: Vec<Vector2<f64>>) -> Draws {
        Draws { bundles: impacts.len(), impacts }
    }

    #[test]
    fn without_error_the_region_is_the_zone_shortened_by_the_pattern() {
        // Two bundles 30 m apart east-west over a 100 x 40 m zone: the centre may go anywhere
        // 15 m inside the east and west edges.
        let zone = rectangle(0.0, 0.0, 100.0, 40.0);
        let draws = one_draw(vec![Vector2::new(-15.0, 0.0), Vector2::new(15.0, 0.0)]);
        let grid = Grid::over(&zone, 1.0, MAX_SIDE);
        assert_eq!((grid.columns, grid.rows, grid.first), (100, 40, Vector2::new(0.5, 0.5)));
        let region = Region::count(&zone, &draws, Vector2::zeros(), grid);
        let reached: Vec<(usize, usize)> = region.reaching(0.5).collect();
        assert_eq!(reached.len(), 70 * 40);
        assert!(reached.iter().all(|&(column, _)| (15..85).contains(&column)));
        let polygons = region.polygons(0.5);
        assert_eq!(polygons.len(), 1);
        let ring = &polygons[0].outer;
        let expected = [(15.0, 0.0), (85.0, 0.0), (85.0, 40.0), (15.0, 40.0)];
        assert_eq!(ring.len(), 4);
        assert!(expected.iter().all(|&(x, y)| ring.contains(&Vector2::new(x, y))), "{ring:?}");
        assert_eq!(region.best().0, 1.0);
        // Along the track (east) from the planned release, whose centre is at the zone's
        // south-west corner: from 15 to 85 m on.
        let intervals = along(&zone, &draws, Vector2::new(1.0, 0.0), 0.5);
        assert_eq!(intervals.len(), 1);
        assert!((intervals[0].0 - 15.0).abs() < 1e-9 && (intervals[0].1 - 85.0).abs() < 1e-9, "{intervals:?}");
    }

    #[test]
    fn a_grid_never_holds_more_than_250_candidates_a_side() {
        let zone = rectangle(0.0, 0.0, 2000.0, 300.0);
        let grid = Grid::over(&zone, 2.0, MAX_SIDE);
        assert_eq!((grid.columns, grid.rows, grid.spacing_m), (MAX_SIDE, 38, 8.0));
        assert_eq!((grid.at(0, 0).x, grid.at(grid.columns - 1, 0).x), (4.0, 1996.0));
        // A zone small enough keeps the spacing asked for.
        assert_eq!(Grid::over(&rectangle(0.0, 0.0, 300.0, 100.0), 2.0, MAX_SIDE).spacing_m, 2.0);
    }

    #[test]
    fn a_waisted_zone_gives_two_parts_and_a_ring_gives_a_hole() {
        // Two 40 m squares joined by a 4 m wide corridor: a pattern 10 m across (north-south)
        // fits in either square but not in the corridor.
        let zone = DropZone::new(
            &[
                (0.0, 0.0),
                (40.0, 0.0),
                (40.0, 18.0),
                (60.0, 18.0),
                (60.0, 0.0),
                (100.0, 0.0),
                (100.0, 40.0),
                (60.0, 40.0),
                (60.0, 22.0),
                (40.0, 22.0),
                (40.0, 40.0),
                (0.0, 40.0),
            ]
            .map(|(x, y)| Vector2::new(x, y)),
        )
        .unwrap();
        let draws = one_draw(vec![Vector2::new(0.0, -5.0), Vector2::new(0.0, 5.0)]);
        let region = Region::count(&zone, &draws, Vector2::zeros(), Grid::over(&zone, 1.0, MAX_SIDE));
        let polygons = region.polygons(0.5);
        assert_eq!(polygons.len(), 2, "{polygons:?}");
        assert!(polygons.iter().all(|p| p.holes.is_empty()));
        // Candidates in a ring of cells: one part with one hole.
        let mut inside = vec![true; 25];
        inside[12] = false;
        let parts = traced(&inside, 5, 5);
        assert_eq!(parts.len(), 1);
        assert_eq!((parts[0].0.len(), parts[0].1.len()), (4, 1));
        assert!(twice_area(&parts[0].1[0]) == -2);
        // Two cells touching at a corner: two parts.
        let diagonal = [true, false, false, true];
        assert_eq!(traced(&diagonal, 2, 2).len(), 2);
    }

    #[test]
    fn a_rigid_stick_over_a_rectangle_has_the_closed_forms_region_and_window() {
        // Three bundles 30 m apart along the track (east), only shared errors: 18 m east and
        // 7 m north. All land inside a 200 x 60 m rectangle exactly when the middle one lands
        // inside it shortened by 30 m at each end: the normal mass over 140 x 60 m.
        let (sx, sy) = (18.0, 7.0);
        let bundle = |east: f64| LinearBundle {
            center: Vector2::new(east, 0.0),
            shared: vec![(Input::WindEast, Vector2::new(sx, 0.0)), (Input::WindNorth, Vector2::new(0.0, sy))],
            own: Vec::new(),
        };
        let stick = LinearStick { weights: vec![1.0], members: vec![vec![bundle(-30.0), bundle(0.0), bundle(30.0)]] };
        let zone = rectangle(-100.0, -30.0, 100.0, 30.0);
        let level = 0.9;
        let draws = stick.sample(REGION_DRAWS, REGION_SEED);
        assert_eq!((draws.len(), draws.bundles), (REGION_DRAWS, 3));
        assert_eq!(draws, stick.sample(REGION_DRAWS, REGION_SEED), "seeded");
        let region = Region::count(&zone, &draws, Vector2::zeros(), Grid::over(&zone, 2.0, MAX_SIDE));
        // The closed form: the candidate c reaches the level when the mass of N(c, diag(sx, sy))
        // over [-70, 70] x [-30, 30] does; its area integrated on a 0.1 m grid.
        let mass = |c: Vector2<f64>| {
            (normal_cdf((70.0 - c.x) / sx) - normal_cdf((-70.0 - c.x) / sx))
                * (normal_cdf((30.0 - c.y) / sy) - normal_cdf((-30.0 - c.y) / sy))
        };
        let step = 0.1;
        let exact: f64 = (0..2000)
            .flat_map(|i| {
                (0..600).map(move |j| Vector2::new(-100.0 + step * (i as f64 + 0.5), -30.0 + step * (j as f64 + 0.5)))
            })
            .filter(|&c| mass(c) >= level)
            .count() as f64
            * step
            * step;
        let spacing = region.grid.spacing_m;
        let area = region.reaching(level).count() as f64 * spacing * spacing;
        // On a 1 m grid the area is the closed form's to 0.5 % (over seeds 1 to 9, -0.2 to +1.4 %).
        // On the 2 m grid a side of the rectangular region can flip a whole column or row of
        // cells: +1.9 % here, and -2.3 to +2.7 % over those seeds.
        let fine = Region::count(&zone, &draws, Vector2::zeros(), Grid::over(&zone, 1.0, MAX_SIDE));
        let fine_area = fine.reaching(level).count() as f64;
        assert!((fine_area / exact - 1.0).abs() < 0.02, "{fine_area} m^2 against {exact}");
        assert!((area / exact - 1.0).abs() < 0.03, "{area} m^2 against {exact}");
        // The polygons hold the same area, in one part.
        let polygons = region.polygons(level);
        assert_eq!(polygons.len(), 1);
        let ring = &polygons[0].outer;
        let shoelace: f64 = 0.5 * (0..ring.len()).map(|i| ring[i].perp(&ring[(i + 1) % ring.len()])).sum::<f64>();
        assert!((shoelace - area).abs() < 1e-6, "{shoelace} against {area}");
        // Along the track through the planned release: the closed form's interval, from the
        // level of the east-west mass alone given the north-south mass at the centre.
        let intervals = along(&zone, &draws, Vector2::new(1.0, 0.0), level);
        assert_eq!(intervals.len(), 1, "{intervals:?}");
        let reach = |x: f64| mass(Vector2::new(x, 0.0)) - level;
        let (mut inner, mut outer) = (0.0, 100.0);
        for _ in 0..60 {
            let middle = 0.5 * (inner + outer);
            if reach(middle) >= 0.0 { inner = middle } else { outer = middle }
        }
        let (start, end) = intervals[0];
        // Within a metre: the draws' sampling error of 0.003 at a slope of about 0.006 per m.
        assert!((start + inner).abs() < 1.0 && (end - inner).abs() < 1.0, "{intervals:?} against +-{inner}");
        let (best, at) = region.best();
        // The best candidate: where the closed form's mass is near its peak of 0.9999.
        assert!(best > 0.999 && mass(at) > 0.998, "{best} at {at}");
    }
}
