//! SVG plots of answers (`?format=svg`): the trajectory's side and plan views, the landing
//! dispersion, and the release plan, drawn with plotters' SVG backend at 800 x 600.
//!
//! Plan views have north up and one scale on both axes. Text is measured with an embedded subset
//! of DejaVu Sans (the machine may have no font at all, as CI and the distroless image have
//! none); the SVG carries it as `<text>` for the viewer to draw. Text from the request (a stage's
//! name) is escaped by the backend.

use std::sync::OnceLock;

use axum::http::{HeaderValue, header};
use axum::response::{IntoResponse, Response};
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};

use super::ellipse_outline as outline;
use super::relief::Relief;
use crate::api::error::Problem;
use crate::api::wire::{
    DispersionOutput, DispersionResponse, EllipseOutput, PointOutput, PositionOutput, ReleasePointResponse,
    TrajectoryResponse, WindOutput, WindowOutput,
};

/// Width and height of every plot, px.
const SIZE: (u32, u32) = (800, 600);
/// The font family every text uses.
const FONT: &str = "sans-serif";
/// Margin around a chart, px.
const MARGIN: u32 = 12;
/// Height of the x axis' labels and description, px.
const X_LABELS: u32 = 42;
/// Width of the y axis' labels and description, px.
const Y_LABELS: u32 = 64;

const TRACK: RGBColor = RGBColor(31, 119, 180);
const RELEASE: RGBColor = RGBColor(44, 160, 44);
const IMPACT: RGBColor = RGBColor(214, 39, 40);
const TARGET: RGBColor = RGBColor(0, 0, 0);
const STAGE: RGBColor = RGBColor(148, 103, 189);
const WIND: RGBColor = RGBColor(127, 127, 127);
const SPREAD: RGBColor = RGBColor(255, 127, 14);
const TERRAIN: RGBColor = RGBColor(140, 86, 75);
const ZONE: RGBColor = RGBColor(23, 190, 207);

/// A plot as a response.
pub fn response(svg: String) -> Response {
    ([(header::CONTENT_TYPE, HeaderValue::from_static(super::SVG))], svg).into_response()
}

/// The wind at one height, for the arrows of a plan view.
pub struct WindBand {
    /// Height above the ground plane, m.
    pub up_m: f64,
    /// The wind there.
    pub wind: WindOutput,
}

/// Why a plot could not be drawn: a fault of ours, never of the request.
fn fault(error: impl std::fmt::Display) -> Problem {
    Problem::internal(&format!("the plot could not be drawn: {error}"))
}

/// Registers the embedded font once.
fn font() -> Result<(), Problem> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let registered = *REGISTERED.get_or_init(|| {
        register_font(FONT, FontStyle::Normal, include_bytes!("../../../assets/fonts/DejaVuSans-subset.ttf")).is_ok()
    });
    if registered { Ok(()) } else { Err(fault("the embedded font does not load")) }
}

/// Draws with `draw` on an 800 x 600 white canvas and returns the SVG.
fn svg(draw: impl FnOnce(&DrawingArea<SVGBackend, Shift>) -> Result<(), Problem>) -> Result<String, Problem> {
    font()?;
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(fault)?;
        draw(&root)?;
        root.present().map_err(fault)?;
    }
    Ok(text)
}

/// `[lo, hi]` widened by 8 % on each side (and to at least `min_span`).
fn padded(lo: f64, hi: f64, min_span: f64) -> (f64, f64) {
    let span = (hi - lo).max(min_span);
    let middle = 0.5 * (lo + hi);
    (middle - 0.58 * span, middle + 0.58 * span)
}

/// The east and north ranges of `points` padded and made one scale for a plot `width` x
/// `height` px: north up, a metre as long on both axes.
fn plan_ranges(points: &[(f64, f64)], width: u32, height: u32) -> ((f64, f64), (f64, f64)) {
    let (mut east, mut north) = ((f64::INFINITY, f64::NEG_INFINITY), (f64::INFINITY, f64::NEG_INFINITY));
    for &(x, y) in points {
        east = (east.0.min(x), east.1.max(x));
        north = (north.0.min(y), north.1.max(y));
    }
    let (east, north) = (padded(east.0, east.1, 10.0), padded(north.0, north.1, 10.0));
    let plot_w = f64::from(width.saturating_sub(Y_LABELS + 2 * MARGIN).max(1));
    let plot_h = f64::from(height.saturating_sub(X_LABELS + 2 * MARGIN).max(1));
    let metres_per_px = ((east.1 - east.0) / plot_w).max((north.1 - north.0) / plot_h);
    let grow = |(lo, hi): (f64, f64), px: f64| {
        let middle = 0.5 * (lo + hi);
        (middle - 0.5 * metres_per_px * px, middle + 0.5 * metres_per_px * px)
    };
    (grow(east, plot_w), grow(north, plot_h))
}

/// A chart of `area` (already titled) over the given ranges, with its mesh and axis
/// descriptions.
fn chart<'a, 'b>(
    area: &'a DrawingArea<SVGBackend<'b>, Shift>,
    x: (f64, f64),
    y: (f64, f64),
    x_desc: &str,
    y_desc: &str,
) -> Result<Chart<'a, 'b>, Problem> {
    let mut chart = ChartBuilder::on(area)
        .margin(MARGIN)
        .x_label_area_size(X_LABELS)
        .y_label_area_size(Y_LABELS)
        .build_cartesian_2d(x.0..x.1, y.0..y.1)
        .map_err(fault)?;
    // Whole metres once the span is wider than a few tens of them.
    let decimals = |span: f64| if span > 20.0 { 0 } else { 1 };
    let (x_decimals, y_decimals) = (decimals(x.1 - x.0), decimals(y.1 - y.0));
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .x_label_formatter(&|v| format!("{v:.x_decimals$}"))
        .y_label_formatter(&|v| format!("{v:.y_decimals$}"))
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 14))
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .map_err(fault)?;
    Ok(chart)
}

/// Draws the chart's legend in the corner of its plot that holds the fewest of `marks` (data
/// coordinates), upper right when they tie.
fn legend<'a, 'b: 'a>(chart: &mut Chart<'a, 'b>, marks: &[(f64, f64)]) -> Result<(), Problem> {
    let (x, y) = (chart.x_range(), chart.y_range());
    let (mid_x, mid_y) = (0.5 * (x.start + x.end), 0.5 * (y.start + y.end));
    let corners = [
        (SeriesLabelPosition::UpperRight, true, true),
        (SeriesLabelPosition::UpperLeft, false, true),
        (SeriesLabelPosition::LowerRight, true, false),
        (SeriesLabelPosition::LowerLeft, false, false),
    ];
    let crowding = |right: bool, upper: bool| {
        marks.iter().filter(|(px, py)| (*px > mid_x) == right && (*py > mid_y) == upper).count()
    };
    let position = corners
        .into_iter()
        .min_by_key(|(_, right, upper)| crowding(*right, *upper))
        .map_or(SeriesLabelPosition::UpperRight, |(position, _, _)| position);
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.4))
        .label_font((FONT, 13))
        .draw()
        .map_err(fault)
}

/// A chart in metres on both axes.
type Chart<'a, 'b> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A plan view of `area` (east and north in metres, one scale) that holds `extent`, and the
/// longer of its two spans.
fn plan_chart<'a, 'b>(
    area: &'a DrawingArea<SVGBackend<'b>, Shift>,
    extent: &[(f64, f64)],
) -> Result<(Chart<'a, 'b>, f64), Problem> {
    let (width, height) = area.dim_in_pixel();
    let (east, north) = plan_ranges(extent, width, height);
    let span = (east.1 - east.0).max(north.1 - north.0);
    Ok((chart(area, east, north, "east (m)", "north (m)")?, span))
}

/// One labelled point marker: a filled circle of `color`.
fn point(chart: &mut Chart<'_, '_>, at: (f64, f64), color: RGBColor, label: &str) -> Result<(), Problem> {
    chart
        .draw_series(std::iter::once(Circle::new(at, 6, color.filled())))
        .map_err(fault)?
        .label(label)
        .legend(move |(x, y)| Circle::new((x + 10, y), 5, color.filled()));
    Ok(())
}

/// The release and impact markers at the two ends of `path`.
fn ends(chart: &mut Chart<'_, '_>, path: &[(f64, f64)]) -> Result<(), Problem> {
    if let (Some(first), Some(last)) = (path.first(), path.last()) {
        point(chart, *first, RELEASE, "release")?;
        point(chart, *last, IMPACT, "impact")?;
    }
    Ok(())
}

/// The target's marker: a cross.
fn target(chart: &mut Chart<'_, '_>, at: (f64, f64)) -> Result<(), Problem> {
    chart
        .draw_series(std::iter::once(Cross::new(at, 8, TARGET.stroke_width(2))))
        .map_err(fault)?
        .label("target")
        .legend(|(x, y)| Cross::new((x + 10, y), 6, TARGET.stroke_width(2)));
    Ok(())
}

/// One labelled line through `points` in `style`.
fn line(chart: &mut Chart<'_, '_>, points: Vec<(f64, f64)>, style: ShapeStyle, label: &str) -> Result<(), Problem> {
    chart
        .draw_series(std::iter::once(PathElement::new(points, style)))
        .map_err(fault)?
        .label(label)
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
    Ok(())
}

/// An arrow from `from` along `delta` (data units), its head a fifth of its length.
fn arrow(from: (f64, f64), delta: (f64, f64), style: ShapeStyle) -> Vec<PathElement<(f64, f64)>> {
    let to = (from.0 + delta.0, from.1 + delta.1);
    let back = (-delta.0 * 0.2, -delta.1 * 0.2);
    let side = (-back.1 * 0.5, back.0 * 0.5);
    vec![
        PathElement::new(vec![from, to], style),
        PathElement::new(vec![to, (to.0 + back.0 + side.0, to.1 + back.1 + side.1)], style),
        PathElement::new(vec![to, (to.0 + back.0 - side.0, to.1 + back.1 - side.1)], style),
    ]
}

/// The wind arrows of a plan view, one per band drawn from its (east, north), with one length
/// scale, the longest a tenth of `span` m; each labelled with its height, speed and direction.
fn wind_arrows(
    chart: &mut Chart<'_, '_>,
    bands: &[(f64, f64, &WindBand)],
    span: f64,
    label: &str,
) -> Result<(), Problem> {
    let fastest = bands.iter().map(|(_, _, band)| band.wind.speed_mps).fold(0.0, f64::max);
    if fastest <= 0.0 {
        return Ok(());
    }
    let scale = 0.1 * span / fastest;
    let style = WIND.stroke_width(2);
    // A band whose wind is the one below's (a constant wind) adds nothing.
    let mut distinct: Vec<&(f64, f64, &WindBand)> = Vec::new();
    for band in bands {
        let same = distinct.last().is_some_and(|(_, _, last)| {
            (last.wind.east_mps - band.2.wind.east_mps).hypot(last.wind.north_mps - band.2.wind.north_mps) < 0.05
        });
        if !same {
            distinct.push(band);
        }
    }
    let bands = distinct;
    let arrows = bands.iter().flat_map(|(east, north, band)| {
        arrow((*east, *north), (band.wind.east_mps * scale, band.wind.north_mps * scale), style)
    });
    chart
        .draw_series(arrows)
        .map_err(fault)?
        .label(label)
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
    // Each label a little north of its arrow's tail.
    let texts = bands.iter().map(|(east, north, band)| {
        Text::new(
            format!("{:.0} m: {:.1} m/s from {:.0}°", band.up_m, band.wind.speed_mps, band.wind.from_deg),
            (*east, *north + 0.03 * span),
            (FONT, 12).into_font().color(&WIND),
        )
    });
    chart.draw_series(texts).map_err(fault)?;
    Ok(())
}

/// The terrain's profile under the side view's path: each run filled down to `bottom`, with
/// its outline.
fn profile(chart: &mut Chart<'_, '_>, runs: &[Vec<(f64, f64)>], bottom: f64) -> Result<(), Problem> {
    let fill = TERRAIN.mix(0.25).filled();
    let areas = runs.iter().filter_map(|run| {
        let (first, last) = (run.first()?, run.last()?);
        let mut outline = Vec::with_capacity(run.len() + 2);
        outline.push((first.0, bottom));
        outline.extend_from_slice(run);
        outline.push((last.0, bottom));
        Some(Polygon::new(outline, fill))
    });
    chart.draw_series(areas).map_err(fault)?;
    let style = TERRAIN.stroke_width(2);
    chart
        .draw_series(runs.iter().map(|run| PathElement::new(run.clone(), style)))
        .map_err(fault)?
        .label("terrain")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
    Ok(())
}

/// The terrain's contour lines over the plan view's extent, the interval in the legend.
fn contour_lines(chart: &mut Chart<'_, '_>, relief: &Relief) -> Result<(), Problem> {
    let (east, north) = (chart.x_range(), chart.y_range());
    let Some(contours) = relief.contours((east.start, east.end), (north.start, north.end)) else {
        return Ok(());
    };
    let style = TERRAIN.mix(0.55).stroke_width(1);
    let (low, high) = contours.range_msl_m;
    chart
        .draw_series(contours.lines.into_iter().map(|(_, points)| PathElement::new(points, style)))
        .map_err(fault)?
        .label(format!("terrain contours every {} m ({low:.0} to {high:.0} m MSL)", contours.interval_m))
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
    Ok(())
}

/// The trajectory: a side view (height over the distance along the ground track, the stages'
/// deployment and full-open points marked, and the terrain's profile under it) above a plan view
/// (the ground track, release, impact, the wind at the heights of `bands`, and the terrain's
/// contour lines). `relief` is the terrain the path fell over, none on the plane.
pub fn trajectory(answer: &TrajectoryResponse, bands: &[WindBand], relief: Option<&Relief>) -> Result<String, Problem> {
    let samples = &answer.samples;
    // Distance along the ground track, sample by sample.
    let mut along = Vec::with_capacity(samples.len());
    let mut total = 0.0;
    for (i, s) in samples.iter().enumerate() {
        if i > 0 {
            total += (s.east_m - samples[i - 1].east_m).hypot(s.north_m - samples[i - 1].north_m);
        }
        along.push(total);
    }
    let at_time = |t: f64| {
        samples
            .iter()
            .zip(&along)
            .min_by(|a, b| (a.0.t_s - t).abs().total_cmp(&(b.0.t_s - t).abs()))
            .map(|(s, d)| (*d, s.up_m))
    };
    let top = samples.iter().map(|s| s.up_m).fold(0.0, f64::max);
    let track: Vec<(f64, f64)> = samples.iter().map(|s| (s.east_m, s.north_m)).collect();
    let terrain = relief.map(|relief| relief.profile(&track)).unwrap_or_default();
    svg(|root| {
        let (upper, lower) = root.split_vertically(SIZE.1 / 2);
        // Side view.
        let upper = upper.titled("Side view", (FONT, 17)).map_err(fault)?;
        let x = padded(0.0, total, 10.0);
        let (y, y_desc) = match relief {
            None => ((0.0, top * 1.12 + 1.0), "height above the ground (m)"),
            Some(_) => {
                let lowest =
                    samples.iter().map(|s| s.up_m).chain(terrain.iter().flatten().map(|p| p.1)).fold(top, f64::min);
                let span = top - lowest;
                ((lowest - 0.12 * span - 1.0, top + 0.12 * span + 1.0), "height above the reference plane (m)")
            }
        };
        let mut side = chart(&upper, x, y, "distance along the ground track (m)", y_desc)?;
        if !terrain.is_empty() {
            profile(&mut side, &terrain, y.0)?;
        }
        let path: Vec<(f64, f64)> = along.iter().zip(samples).map(|(d, s)| (*d, s.up_m)).collect();
        line(&mut side, path.clone(), TRACK.stroke_width(2), "trajectory")?;
        ends(&mut side, &path)?;
        for stage in &answer.impact.stages {
            if let Some(at) = stage.deploy_time_s.and_then(at_time) {
                side.draw_series(std::iter::once(TriangleMarker::new(at, 7, STAGE.filled())))
                    .map_err(fault)?
                    .label(format!("{}: deployed", stage.name))
                    .legend(|(x, y)| TriangleMarker::new((x + 10, y), 6, STAGE.filled()));
            }
            if let Some(at) = stage.full_open_time_s.and_then(at_time) {
                side.draw_series(std::iter::once(Circle::new(at, 6, STAGE.stroke_width(2))))
                    .map_err(fault)?
                    .label(format!("{}: fully open", stage.name))
                    .legend(|(x, y)| Circle::new((x + 10, y), 5, STAGE.stroke_width(2)));
            }
        }
        legend(&mut side, &path)?;
        // Plan view.
        let lower = lower.titled("Plan view (north up)", (FONT, 17)).map_err(fault)?;
        let (mut plan, span) = plan_chart(&lower, &track)?;
        if let Some(relief) = relief {
            contour_lines(&mut plan, relief)?;
        }
        line(&mut plan, track.clone(), TRACK.stroke_width(2), "ground track")?;
        ends(&mut plan, &track)?;
        // Each band's arrow where the cargo passes its height.
        let anchored: Vec<(f64, f64, &WindBand)> = bands
            .iter()
            .filter_map(|band| {
                let s =
                    samples.iter().min_by(|a, b| (a.up_m - band.up_m).abs().total_cmp(&(b.up_m - band.up_m).abs()))?;
                Some((s.east_m, s.north_m, band))
            })
            .collect();
        wind_arrows(&mut plan, &anchored, span, "wind (where the air goes)")?;
        legend(&mut plan, &track)
    })
}

/// A circle of `radius` around `center`, as points.
fn circle(center: (f64, f64), radius: f64) -> Vec<(f64, f64)> {
    (0..=96)
        .map(|k| {
            let a = std::f64::consts::TAU * f64::from(k) / 96.0;
            (center.0 + radius * a.cos(), center.1 + radius * a.sin())
        })
        .collect()
}

fn xy(p: &PositionOutput) -> (f64, f64) {
    (p.east_m, p.north_m)
}

/// The landing dispersion in plan: the 1- and 2-sigma ellipses and the CEP50 and CEP90 circles
/// around the mean impact, the mean, the target, the Monte Carlo points when kept, the drop zone
/// with the probability of landing inside it, and a stick's later bundles (their 2-sigma
/// ellipses and every bundle's nominal impact).
pub fn dispersion(answer: &DispersionResponse) -> Result<String, Problem> {
    let d = &answer.dispersion;
    let mean = xy(&d.mean_impact);
    let aim = xy(&d.target);
    let one = outline(mean, &d.ellipse_1sigma);
    let two = outline(mean, &d.ellipse_2sigma);
    let cep50 = circle(mean, d.cep_around_mean.cep50_m);
    let cep90 = circle(mean, d.cep_around_mean.cep90_m);
    let points: Vec<(f64, f64)> = d.points.iter().map(|p| (p.east_m, p.north_m)).collect();
    let zone: Vec<(f64, f64)> =
        answer.drop_zone.iter().flat_map(|z| &z.vertices).map(|p| (p.east_m, p.north_m)).collect();
    // A stick's later bundles: each one's 2-sigma ellipse around its mean, and the nominal impacts.
    let later: Vec<Vec<(f64, f64)>> = answer
        .stick
        .iter()
        .flat_map(|stick| stick.bundles.iter().skip(1))
        .filter_map(|bundle| bundle.dispersion.as_ref())
        .map(|dispersion| outline(xy(&dispersion.mean_impact), &dispersion.ellipse_2sigma))
        .collect();
    let impacts: Vec<(f64, f64)> =
        answer.stick.iter().flat_map(|stick| &stick.bundles).map(|bundle| xy(&bundle.impact)).collect();
    let mut extent: Vec<(f64, f64)> =
        two.iter().chain(&cep90).chain(&points).chain(&zone).chain(later.iter().flatten()).copied().collect();
    extent.push(aim);
    svg(|root| {
        let area = root.titled("Landing dispersion (north up)", (FONT, 18)).map_err(fault)?;
        let (mut plan, _) = plan_chart(&area, &extent)?;
        if let Some(drop_zone) = &answer.drop_zone {
            let mut ring = zone.clone();
            ring.extend(zone.first());
            let label = match &drop_zone.probability_all_inside {
                Some(all) => format!("drop zone: {:.1} % inside", 100.0 * all.probability),
                None => "drop zone".to_owned(),
            };
            line(&mut plan, ring, ZONE.stroke_width(2), &label)?;
        }
        if !points.is_empty() {
            plan.draw_series(points.iter().map(|p| Circle::new(*p, 2, TRACK.mix(0.45).filled())))
                .map_err(fault)?
                .label("Monte Carlo impacts")
                .legend(|(x, y)| Circle::new((x + 10, y), 3, TRACK.mix(0.6).filled()));
        }
        line(&mut plan, one, SPREAD.stroke_width(2), "1-sigma ellipse")?;
        line(&mut plan, two, SPREAD.mix(0.6).stroke_width(2), "2-sigma ellipse")?;
        if !later.is_empty() {
            plan.draw_series(later.into_iter().map(|ring| PathElement::new(ring, SPREAD.mix(0.6).stroke_width(1))))
                .map_err(fault)?
                .label("later bundles' 2-sigma ellipses")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], SPREAD.mix(0.6).stroke_width(1)));
            plan.draw_series(impacts.iter().map(|at| Circle::new(*at, 4, IMPACT.mix(0.7).filled())))
                .map_err(fault)?
                .label("bundles' nominal impacts")
                .legend(|(x, y)| Circle::new((x + 10, y), 4, IMPACT.mix(0.7).filled()));
        }
        line(&mut plan, cep50, STAGE.stroke_width(1), &format!("CEP50 {:.1} m", d.cep_around_mean.cep50_m))?;
        line(&mut plan, cep90, STAGE.mix(0.6).stroke_width(1), &format!("CEP90 {:.1} m", d.cep_around_mean.cep90_m))?;
        point(&mut plan, mean, IMPACT, "mean impact")?;
        target(&mut plan, aim)?;
        legend(&mut plan, &extent)
    })
}

/// The release plan in plan view: the target, the release point, the predicted impact, the
/// run-in line from the current position, the release window, the wind at release; with a drop
/// zone its outline, a stick's nominal impacts, the 2-sigma ellipses (each bundle's), the
/// acceptability region and its window.
pub fn release_point(answer: &ReleasePointResponse) -> Result<String, Problem> {
    let aim = xy(&answer.target);
    let release = xy(&answer.release_point);
    let impact = xy(&answer.predicted_impact);
    let along = (answer.track_deg.to_radians().sin(), answer.track_deg.to_radians().cos());
    let current = answer.current_position.as_ref().map(xy);
    let on_run_in = |w: &WindowOutput| {
        let at = |offset: f64| (release.0 + along.0 * offset, release.1 + along.1 * offset);
        vec![at(w.start_m), at(w.end_m)]
    };
    let window = answer.release_window.as_ref().and_then(|w| w.probable.as_ref().or(w.exact.as_ref()));
    let segment = window.map(on_run_in);
    let closed = |ring: &[PointOutput]| {
        let mut points: Vec<(f64, f64)> = ring.iter().map(|p| (p.east_m, p.north_m)).collect();
        points.extend(points.first().copied());
        points
    };
    let zone = answer.drop_zone.as_ref().map(|zone| closed(&zone.vertices));
    let region = answer.acceptability_region.as_ref();
    let rings: Vec<Vec<(f64, f64)>> = region
        .iter()
        .flat_map(|region| &region.parts)
        .flat_map(|part| std::iter::once(&part.outer).chain(&part.holes))
        .map(|ring| closed(ring))
        .collect();
    let region_segment = region.and_then(|region| region.window.as_ref()).map(on_run_in);
    let impacts: Vec<(f64, f64)> =
        answer.stick.iter().flat_map(|stick| &stick.bundles).map(|bundle| xy(&bundle.impact)).collect();
    let ellipses: Vec<Vec<(f64, f64)>> =
        release_ellipses(answer).map(|(mean, ellipse)| outline(xy(mean), ellipse)).collect();
    let mut extent = vec![aim, release, impact];
    extent.extend(current);
    extent.extend(ellipses.iter().flatten());
    extent.extend(segment.iter().flatten());
    extent.extend(zone.iter().flatten());
    extent.extend(rings.iter().flatten());
    extent.extend(region_segment.iter().flatten());
    svg(|root| {
        let area = root.titled("Release plan (north up)", (FONT, 18)).map_err(fault)?;
        let (mut plan, span) = plan_chart(&area, &extent)?;
        if let (Some(ring), Some(drop_zone)) = (zone, &answer.drop_zone) {
            let label = match &drop_zone.probability_all_inside {
                Some(all) => format!("drop zone: {:.1} % inside", 100.0 * all.probability),
                None => "drop zone".to_owned(),
            };
            line(&mut plan, ring, ZONE.stroke_width(2), &label)?;
        }
        if let Some(region) = region.filter(|_| !rings.is_empty()) {
            let style = RELEASE.mix(0.8).stroke_width(1);
            plan.draw_series(rings.into_iter().map(|ring| PathElement::new(ring, style)))
                .map_err(fault)?
                .label(format!("green lights with {:.0} % all inside", 100.0 * region.probability))
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
        }
        // The run-in: from the current position (or a stretch before the release) through it.
        let from = current.unwrap_or((release.0 - along.0 * 0.3 * span, release.1 - along.1 * 0.3 * span));
        line(&mut plan, vec![from, release], TRACK.stroke_width(2), "run-in")?;
        if let Some(segment) = segment {
            line(&mut plan, segment, RELEASE.stroke_width(5), "release window")?;
        }
        if let Some(segment) = region_segment {
            line(&mut plan, segment, RELEASE.mix(0.6).stroke_width(4), "green-light window")?;
        }
        if let Some(current) = current {
            point(&mut plan, current, TRACK, "aircraft now")?;
        }
        point(&mut plan, release, RELEASE, "release point")?;
        line(&mut plan, vec![release, impact], IMPACT.mix(0.5).stroke_width(1), "fall (release to impact)")?;
        if !ellipses.is_empty() {
            let style = SPREAD.mix(0.6).stroke_width(1);
            plan.draw_series(ellipses.into_iter().map(|ring| PathElement::new(ring, style)))
                .map_err(fault)?
                .label("2-sigma ellipses")
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
        }
        if impacts.len() > 1 {
            plan.draw_series(impacts.iter().map(|at| Circle::new(*at, 4, IMPACT.mix(0.7).filled())))
                .map_err(fault)?
                .label("bundles' nominal impacts")
                .legend(|(x, y)| Circle::new((x + 10, y), 4, IMPACT.mix(0.7).filled()));
        }
        point(&mut plan, impact, IMPACT, "predicted impact")?;
        target(&mut plan, aim)?;
        let band = WindBand { up_m: answer.release_point.up_m, wind: answer.wind_at_release };
        wind_arrows(&mut plan, &[(release.0, release.1, &band)], span, "wind at release (where the air goes)")?;
        legend(&mut plan, &extent)
    })
}

/// The 2-sigma ellipses of a release plan, each with its mean impact: each bundle's of a stick,
/// else the cargo's (none without an uncertainty).
pub fn release_ellipses(answer: &ReleasePointResponse) -> impl Iterator<Item = (&PositionOutput, &EllipseOutput)> {
    let bundles: Vec<&DispersionOutput> =
        answer.stick.iter().flat_map(|stick| &stick.bundles).filter_map(|bundle| bundle.dispersion.as_ref()).collect();
    let dispersions = if bundles.is_empty() { answer.dispersion.iter().collect() } else { bundles };
    dispersions.into_iter().map(|d| (&d.mean_impact, &d.ellipse_2sigma))
}
