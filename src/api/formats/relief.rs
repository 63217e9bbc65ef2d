//! The terrain under a trajectory's plot: its profile along the ground track (side view) and
//! its contour lines over a plan view, traced by the `contour` crate's marching squares on a
//! grid of at most 100 x 100 samples.

use contour::ContourBuilder;

/// Samples of the grid along the longer side of a plan view (at most this many on each side).
const GRID: usize = 100;
/// The profile samples the terrain at least this many times along the ground track (more when
/// the path has more samples: at each of them).
const PROFILE_POINTS: usize = 400;
/// The most contour lines a plan view draws (`interval_m` gives about 6 to 15).
const MOST_LINES: f64 = 15.0;
/// The smallest contour interval, m.
const SMALLEST_INTERVAL_M: f64 = 1.0;

/// The terrain a plot draws, seen from the answer's local frame.
pub struct Relief {
    /// The terrain's height above the reference plane at local (east, north), m; none over a
    /// void or outside every model.
    pub height_m: Box<dyn Fn(f64, f64) -> Option<f64> + Send + Sync>,
    /// The reference plane's height above mean sea level, m.
    pub reference_msl_m: f64,
}

/// A plan view's contour lines.
#[derive(Debug, Clone, PartialEq)]
pub struct Contours {
    /// The height between two lines, m.
    pub interval_m: f64,
    /// The lowest and highest terrain on the grid, m above mean sea level.
    pub range_msl_m: (f64, f64),
    /// Each line's height above mean sea level, m, and its points (east, north), m.
    pub lines: Vec<(f64, Vec<(f64, f64)>)>,
}

impl Relief {
    /// The terrain's profile under `track` (east, north points, m) against the distance along
    /// it: runs of (distance, height above the reference plane), split where it has no height.
    /// It is sampled at each point of `track` and between them, at least 400 times in all.
    pub fn profile(&self, track: &[(f64, f64)]) -> Vec<Vec<(f64, f64)>> {
        let segments = track.len().saturating_sub(1).max(1);
        let per_segment = PROFILE_POINTS.div_ceil(segments);
        let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
        let mut distance = 0.0;
        let mut visit = |along: f64, east: f64, north: f64| match ((self.height_m)(east, north), runs.last_mut()) {
            (Some(height), Some(run)) => run.push((along, height)),
            (None, Some(run)) if !run.is_empty() => runs.push(Vec::new()),
            _ => {}
        };
        if let Some(&(east, north)) = track.first() {
            visit(0.0, east, north);
        }
        for pair in track.windows(2) {
            let ((e0, n0), (e1, n1)) = (pair[0], pair[1]);
            let length = (e1 - e0).hypot(n1 - n0);
            for k in 1..=per_segment {
                let f = k as f64 / per_segment as f64;
                visit(distance + f * length, e0 + f * (e1 - e0), n0 + f * (n1 - n0));
            }
            distance += length;
        }
        runs.retain(|run| !run.is_empty());
        runs
    }

    /// The terrain's contour lines over `east` x `north` (m), heights above mean sea level; none
    /// when the terrain has no height there or is flat. A line stops where a sample of the grid
    /// has no height, rather than tracing the edge of the void.
    pub fn contours(&self, east: (f64, f64), north: (f64, f64)) -> Option<Contours> {
        let (width, height) = (east.1 - east.0, north.1 - north.0);
        if !(width > 0.0 && height > 0.0) {
            return None;
        }
        let step = width.max(height) / (GRID - 1) as f64;
        let columns = ((width / step).ceil() as usize + 1).min(GRID);
        let rows = ((height / step).ceil() as usize + 1).min(GRID);
        let mut values = Vec::with_capacity(columns * rows);
        for row in 0..rows {
            for column in 0..columns {
                let at = (east.0 + column as f64 * step, north.0 + row as f64 * step);
                values.push((self.height_m)(at.0, at.1).map_or(f64::NAN, |h| h + self.reference_msl_m));
            }
        }
        let (low, high) = values
            .iter()
            .filter(|v| v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| (lo.min(v), hi.max(v)));
        let interval_m = interval_m(high - low)?;
        let thresholds: Vec<f64> = ((low / interval_m).ceil() as i64..=(high / interval_m).floor() as i64)
            .map(|k| k as f64 * interval_m)
            .collect();
        let traced = ContourBuilder::new(columns, rows, true).lines(&values, &thresholds).ok()?;
        let grid = Grid { values: &values, columns, rows };
        let lines = traced
            .iter()
            .flat_map(|line| {
                let level = line.threshold();
                line.geometry().0.iter().flat_map(move |ring| {
                    grid.runs(ring.0.iter().map(|c| (c.x, c.y))).into_iter().map(move |run| {
                        (level, run.into_iter().map(|(x, y)| (east.0 + x * step, north.0 + y * step)).collect())
                    })
                })
            })
            .collect();
        Some(Contours { interval_m, range_msl_m: (low, high), lines })
    }
}

/// The grid a plan view's contours are traced on: row by row, from the south-west corner.
#[derive(Clone, Copy)]
struct Grid<'a> {
    values: &'a [f64],
    columns: usize,
    rows: usize,
}

impl Grid<'_> {
    /// The runs of a traced ring (the crate's coordinates: sample `(i, j)` at `(i + 0.5, j +
    /// 0.5)`) in the grid's own coordinates (sample `(i, j)` at `(i, j)`), split at the points
    /// that lie outside the samples or next to one without a height, with at least two points
    /// each.
    fn runs(&self, ring: impl Iterator<Item = (f64, f64)>) -> Vec<Vec<(f64, f64)>> {
        let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
        for (x, y) in ring.map(|(x, y)| (x - 0.5, y - 0.5)) {
            match (self.supported(x, y), runs.last_mut()) {
                (true, Some(run)) => run.push((x, y)),
                (false, Some(run)) if !run.is_empty() => runs.push(Vec::new()),
                _ => {}
            }
        }
        runs.retain(|run| run.len() >= 2);
        runs
    }

    /// Whether `(x, y)` lies within the samples and the samples around it all have heights.
    fn supported(&self, x: f64, y: f64) -> bool {
        let within = |v: f64, n: usize| (0.0..=(n - 1) as f64).contains(&v);
        if !(within(x, self.columns) && within(y, self.rows)) {
            return false;
        }
        let (x0, x1, y0, y1) = (x.floor() as usize, x.ceil() as usize, y.floor() as usize, y.ceil() as usize);
        [(x0, y0), (x1, y0), (x0, y1), (x1, y1)]
            .iter()
            .all(|&(i, j)| self.values.get(j * self.columns + i).is_some_and(|v| v.is_finite()))
    }
}

/// A round contour interval for terrain spanning `range_m` (1, 2 or 5 times a power of ten, at
/// least [`SMALLEST_INTERVAL_M`]) that gives at most [`MOST_LINES`] lines and, over a range
/// wide enough, at least 6; none when the range is not positive.
fn interval_m(range_m: f64) -> Option<f64> {
    if !(range_m.is_finite() && range_m > 0.0) {
        return None;
    }
    let least = (range_m / MOST_LINES).max(SMALLEST_INTERVAL_M);
    let decade = 10f64.powf(least.log10().floor());
    [1.0, 2.0, 5.0, 10.0].into_iter().map(|m| m * decade).find(|step| *step >= least * (1.0 - 1e-12))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A tilted plane, 0.1 m up per metre east, at 1000 m above mean sea level at the origin;
    /// without heights west of `void_west_of`.
    fn tilted(void_west_of: f64) -> Relief {
        Relief {
            height_m: Box::new(move |east, _| (east >= void_west_of).then_some(0.1 * east)),
            reference_msl_m: 1000.0,
        }
    }

    #[test]
    fn an_interval_is_round_and_gives_six_to_fifteen_lines() {
        for range in [7.0, 13.0, 60.0, 99.0, 150.0, 151.0, 420.0, 1980.0, 12_345.0] {
            let step = interval_m(range).unwrap();
            let lines = range / step;
            assert!((6.0..=15.0).contains(&lines), "{range} m: every {step} m, {lines} lines");
            let mantissa = step / 10f64.powf(step.log10().floor());
            assert!([1.0, 2.0, 5.0].iter().any(|m| (mantissa - m).abs() < 1e-9), "{step}");
        }
        assert_eq!(interval_m(3.0), Some(1.0));
        assert_eq!(interval_m(0.0), None);
        assert_eq!(interval_m(f64::NAN), None);
    }

    #[test]
    fn the_profile_samples_between_the_points_and_follows_the_distance() {
        let runs = tilted(f64::NEG_INFINITY).profile(&[(0.0, 0.0), (300.0, 400.0)]);
        assert_eq!(runs.len(), 1);
        assert_eq!(runs[0].len(), PROFILE_POINTS + 1);
        let (along, height) = *runs[0].last().unwrap();
        assert!((along - 500.0).abs() < 1e-9 && (height - 30.0).abs() < 1e-9, "{along} {height}");
    }

    #[test]
    fn the_profile_breaks_over_a_void() {
        let runs = tilted(100.0).profile(&[(200.0, 0.0), (0.0, 0.0), (200.0, 0.0)]);
        assert_eq!(runs.len(), 2);
        assert!(runs.iter().flatten().all(|(along, _)| !(100.0..300.0).contains(along) || *along == 100.0));
    }

    #[test]
    fn contours_of_a_tilted_plane_run_north_at_their_heights() {
        // Samples every 10 m from 5 to 995 m east: 1000.5 to 1099.5 m.
        let contours = tilted(f64::NEG_INFINITY).contours((5.0, 995.0), (0.0, 500.0)).unwrap();
        assert_eq!(contours.interval_m, 10.0);
        assert_eq!(contours.range_msl_m, (1000.5, 1099.5));
        let mut levels: Vec<f64> = contours.lines.iter().map(|(level, _)| *level).collect();
        levels.dedup();
        assert_eq!(levels, (101..=109).map(|k| f64::from(k) * 10.0).collect::<Vec<_>>());
        for (level, points) in &contours.lines {
            for (east, north) in points {
                // Linear interpolation is exact on a plane.
                assert!((1000.0 + 0.1 * east - level).abs() < 1e-6, "{level} at {east}");
                assert!((0.0..=500.0).contains(north));
            }
            let (south, north) =
                points.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(s, n), p| (s.min(p.1), n.max(p.1)));
            assert!(south < 1.0 && north > 499.0, "{level}: {south} to {north}");
        }
    }

    #[test]
    fn contours_stop_at_a_void() {
        let contours = tilted(500.0).contours((0.0, 990.0), (0.0, 500.0)).unwrap();
        assert_eq!(contours.range_msl_m.0, 1050.0);
        assert!(!contours.lines.is_empty());
        assert!(contours.lines.iter().flat_map(|(_, points)| points).all(|(east, _)| *east >= 500.0));
        assert!(tilted(2000.0).contours((0.0, 990.0), (0.0, 500.0)).is_none());
    }
}
