//! PNG plots (plotters, bitmap backend, DejaVu Sans embedded so they work on any machine).

use super::trace::{joint_name, TraceRow};
use anyhow::{anyhow, Result};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

static FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

fn register_font() {
    REGISTER.call_once(|| {
        // the font is ours and valid; if it were not, text would be missing, not the plot
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// The range of the finite points (x0, x1, y0, y1); the unit square when there are none.
fn bounds<'a>(points: impl Iterator<Item = &'a (f64, f64)>) -> (f64, f64, f64, f64) {
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y) in points.filter(|(x, y)| x.is_finite() && y.is_finite()) {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if x0 > x1 {
        (0.0, 1.0, 0.0, 1.0)
    } else {
        (x0, x1, y0, y1)
    }
}

/// A moment marked on the time plots: a vertical line and its label.
pub struct Mark {
    /// When, s.
    pub t_s: f64,
    /// What (a push, a fault, the supervisor's new state).
    pub label: String,
}

/// One line of a panel.
pub struct Line<'a> {
    /// Legend text.
    pub label: String,
    /// Colour.
    pub color: RGBColor,
    /// Points (t, value).
    pub points: &'a [(f64, f64)],
}

const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

/// The i-th colour of the palette.
pub fn color(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// A chart over f64 x and y on the bitmap backend.
type Chart<'a, 'b> =
    ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Decimals for the tick labels of an axis spanning `range`: ticks about a tenth of it apart
/// must not print alike (a roll of a few thousandths of a degree is not "0.0, 0.0, -0.0").
fn tick_decimals(range: f64) -> usize {
    if !(range.is_finite() && range > 0.0) {
        return 1;
    }
    let step = range / 10.0;
    (-step.log10().floor()).clamp(0.0, 9.0) as usize
}

/// Whether a line's label names a right leg (`fr_...`, `rr_...`): drawn dashed.
fn is_right_leg(label: &str) -> bool {
    label.starts_with("fr_") || label.starts_with("rr_")
}

/// The series' legend in `corner`.
fn legend<'a, 'b: 'a>(
    chart: &mut Chart<'a, 'b>,
    corner: SeriesLabelPosition,
) -> std::result::Result<(), String> {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", 13))
        .position(corner)
        .draw()
        .map_err(|e| e.to_string())
}

/// The corner whose legend box (`box_frac`: its width and height as fractions of the plot's)
/// covers the fewest of the points, the upper right one on a tie, so that the legend hides as
/// little data as it can.
fn quiet_corner<'p>(
    points: impl Iterator<Item = &'p (f64, f64)> + Clone,
    (x0, x1, y0, y1): (f64, f64, f64, f64),
    box_frac: (f64, f64),
) -> SeriesLabelPosition {
    let (w, h) = ((x1 - x0) * box_frac.0, (y1 - y0) * box_frac.1);
    let corners = [
        (SeriesLabelPosition::UpperRight, (x1 - w, x1), (y1 - h, y1)),
        (SeriesLabelPosition::UpperLeft, (x0, x0 + w), (y1 - h, y1)),
        (SeriesLabelPosition::LowerRight, (x1 - w, x1), (y0, y0 + h)),
        (SeriesLabelPosition::LowerLeft, (x0, x0 + w), (y0, y0 + h)),
    ];
    let covered = |(xs, ys): ((f64, f64), (f64, f64))| {
        points
            .clone()
            .filter(|(x, y)| (xs.0..=xs.1).contains(x) && (ys.0..=ys.1).contains(y))
            .count()
    };
    let mut best = (SeriesLabelPosition::UpperRight, usize::MAX);
    for (corner, xs, ys) in corners {
        let n = covered((xs, ys));
        if n < best.1 {
            best = (corner, n);
        }
    }
    best.0
}

/// The legend's box as fractions of a plot `size_px` wide and high: a line of 20 px per label,
/// 7 px per character of the longest plus the sample line.
fn legend_box(labels: &[&str], size_px: (u32, u32)) -> (f64, f64) {
    let chars = labels.iter().map(|l| l.len()).max().unwrap_or(0) as f64;
    let w = (7.0 * chars + 50.0) / f64::from(size_px.0.max(1));
    let h = (20.0 * labels.len() as f64 + 10.0) / f64::from(size_px.1.max(1));
    (w.min(1.0), h.min(1.0))
}

/// A panel's ranges (x, and y padded by 8 %), the decimals its y ticks need ([`tick_decimals`])
/// and the room their labels take beside the axis's name, px.
fn y_axis(lines: &[Line<'_>]) -> (f64, f64, f64, f64, usize, u32) {
    let (x0, x1, y0, y1) = bounds(lines.iter().flat_map(|l| l.points.iter()));
    let pad = ((y1 - y0) * 0.08).max(1e-6);
    let (y0, y1) = (y0 - pad, y1 + pad);
    let x1 = if x1 > x0 { x1 } else { x0 + 1.0 };
    let decimals = tick_decimals(y1 - y0);
    let digits = (y0.abs().max(y1.abs()).max(1.0).log10().floor() as u32 + 1) as usize;
    let label_px = (32 + 8 * (decimals + digits + 2)).max(64) as u32;
    (x0, x1, y0, y1, decimals, label_px)
}

#[allow(clippy::too_many_arguments)]
fn panel(
    area: &DrawingArea<BitMapBackend<'_>, Shift>,
    title: &str,
    x_label: &str,
    y_label: &str,
    lines: &[Line<'_>],
    label_px: u32,
    marks: &[Mark],
    label_marks: bool,
) -> Result<()> {
    let err = |e: &dyn std::fmt::Display| anyhow!("plot `{title}`: {e}");
    let (x0, x1, y0, y1, decimals, _) = y_axis(lines);
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 20))
        .margin(8)
        .x_label_area_size(36)
        .y_label_area_size(label_px)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| err(&e))?;
    let y_fmt = |v: &f64| format!("{v:.decimals$}");
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .y_label_formatter(&y_fmt)
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(|e| err(&e))?;
    // the moments marked: a grey dashed line each, labelled in the first panel
    let grey = RGBColor(120, 120, 120);
    for m in marks.iter().filter(|m| m.t_s >= x0 && m.t_s <= x1) {
        chart
            .draw_series(DashedLineSeries::new(
                [(m.t_s, y0), (m.t_s, y1)],
                4,
                4,
                grey.stroke_width(1),
            ))
            .map_err(|e| err(&e))?;
        if label_marks {
            chart
                .draw_series(std::iter::once(Text::new(
                    m.label.clone(),
                    (m.t_s, y1),
                    ("sans-serif", 11).into_font().color(&grey),
                )))
                .map_err(|e| err(&e))?;
        }
    }
    for l in lines {
        let c = l.color;
        // the right legs' lines dashed: where a left/right pair overlaps (a symmetric terrain)
        // the line drawn first still shows through the gaps
        let series = if is_right_leg(&l.label) {
            chart.draw_series(DashedLineSeries::new(
                l.points.iter().copied(),
                8,
                5,
                c.stroke_width(2),
            ))
        } else {
            chart.draw_series(LineSeries::new(l.points.iter().copied(), c.stroke_width(2)))
        };
        let dashed = is_right_leg(&l.label);
        series
            .map_err(|e| err(&e))?
            .label(l.label.clone())
            .legend(move |(x, y)| {
                if dashed {
                    EmptyElement::at((x, y))
                        + PathElement::new(vec![(0, 0), (7, 0)], c.stroke_width(2))
                        + PathElement::new(vec![(11, 0), (18, 0)], c.stroke_width(2))
                } else {
                    EmptyElement::at((x, y))
                        + PathElement::new(vec![(0, 0), (18, 0)], c.stroke_width(2))
                        + PathElement::new(vec![(0, 0), (0, 0)], c.stroke_width(2))
                }
            });
    }
    if lines.len() > 1 || lines.iter().any(|l| !l.label.is_empty()) {
        let labels: Vec<&str> = lines.iter().map(|l| l.label.as_str()).collect();
        let corner = quiet_corner(
            lines.iter().flat_map(|l| l.points.iter()),
            (x0, x1, y0, y1),
            legend_box(&labels, chart.plotting_area().dim_in_pixel()),
        );
        legend(&mut chart, corner).map_err(|e| err(&e))?;
    }
    Ok(())
}

/// A PNG of stacked panels, each `(title, y label, lines)`, written atomically.
pub fn stacked(
    path: &Path,
    panels: &[(String, String, Vec<Line<'_>>)],
    x_label: &str,
) -> Result<()> {
    stacked_marked(path, panels, x_label, &[])
}

/// [`stacked`] with moments marked on every panel (labelled on the first).
pub fn stacked_marked(
    path: &Path,
    panels: &[(String, String, Vec<Line<'_>>)],
    x_label: &str,
    marks: &[Mark],
) -> Result<()> {
    register_font();
    let tmp = crate::output::temp_path(path);
    {
        let height = 300 * panels.len().max(1) as u32;
        let root = BitMapBackend::new(&tmp, (1000, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| anyhow!("plot: {e}"))?;
        let areas = root.split_evenly((panels.len().max(1), 1));
        // one label width for all, so that the panels' time axes line up
        let label_px = panels
            .iter()
            .map(|(_, _, lines)| y_axis(lines).5)
            .max()
            .unwrap_or(64);
        for (k, (area, (title, y, lines))) in areas.iter().zip(panels).enumerate() {
            panel(area, title, x_label, y, lines, label_px, marks, k == 0)?;
        }
        root.present()
            .map_err(|e| anyhow!("plot {}: {e}", path.display()))?;
    }
    crate::output::commit(path)
}

/// Per-variant plot: attitude, height (with the ground under the wheels), the hip and knee
/// torques and the wheel torques against time, the `marks` (pushes, faults, the supervisor's
/// states) on each panel.
pub fn run_plot(
    path: &Path,
    title: &str,
    rows: &[TraceRow],
    wheel_radius_m: f64,
    marks: &[Mark],
) -> Result<()> {
    let col = |f: &dyn Fn(&TraceRow) -> f64| -> Vec<(f64, f64)> {
        rows.iter().map(|r| (r.t_s, f(r))).collect()
    };
    let pitch = col(&|r| r.pitch_deg);
    let roll = col(&|r| r.roll_deg);
    let dpitch = col(&|r| r.desired_pitch_deg);
    let height = col(&|r| r.z_m);
    // the ground under the wheels: their centres' mean less the radius
    let ground = col(&|r| r.wheel_z_m.iter().sum::<f64>() / 4.0 - wheel_radius_m);
    let legs: Vec<usize> = (0..12).filter(|k| k % 3 != 2).collect();
    let wheels: Vec<usize> = (0..12).filter(|k| k % 3 == 2).collect();
    let series = |ks: &[usize]| -> Vec<Vec<(f64, f64)>> {
        ks.iter().map(|&k| col(&|r| r.torque_nm[k])).collect()
    };
    let (leg_data, wheel_data) = (series(&legs), series(&wheels));
    let names = |ks: &[usize]| -> Vec<String> { ks.iter().map(|&k| joint_name(k)).collect() };
    let (leg_names, wheel_names) = (names(&legs), names(&wheels));
    fn to_lines<'a>(data: &'a [Vec<(f64, f64)>], names: &[String]) -> Vec<Line<'a>> {
        data.iter()
            .zip(names)
            .enumerate()
            .map(|(i, (p, n))| Line {
                label: n.clone(),
                color: color(i),
                points: p,
            })
            .collect()
    }
    let line = |label: &str, i: usize, points| Line {
        label: label.into(),
        color: color(i),
        points,
    };
    stacked_marked(
        path,
        &[
            (
                format!("{title}: attitude"),
                "deg".into(),
                vec![
                    line("pitch", 0, &pitch),
                    line("roll", 1, &roll),
                    line("pitch set point", 2, &dpitch),
                ],
            ),
            (
                format!("{title}: centre of mass height, the ground under the wheels"),
                "m".into(),
                vec![line("z", 0, &height), line("ground", 3, &ground)],
            ),
            (
                format!("{title}: hip and knee torques"),
                "N m".into(),
                to_lines(&leg_data, &leg_names),
            ),
            (
                format!("{title}: wheel torques"),
                "N m".into(),
                to_lines(&wheel_data, &wheel_names),
            ),
        ],
        "time (s)",
        marks,
    )
}

/// All variants overlaid: pitch, roll and height against time (like the thesis's Fig 6-6,
/// 6-9 to 6-11).
pub fn overlay_plot(path: &Path, title: &str, runs: &[(String, &[TraceRow])]) -> Result<()> {
    let series = |f: &dyn Fn(&TraceRow) -> f64| -> Vec<Vec<(f64, f64)>> {
        runs.iter()
            .map(|(_, rows)| rows.iter().map(|r| (r.t_s, f(r))).collect())
            .collect()
    };
    let (pitch, roll, height) = (
        series(&|r| r.pitch_deg),
        series(&|r| r.roll_deg),
        series(&|r| r.z_m),
    );
    fn lines<'a>(data: &'a [Vec<(f64, f64)>], runs: &[(String, &[TraceRow])]) -> Vec<Line<'a>> {
        data.iter()
            .zip(runs)
            .enumerate()
            .map(|(i, (p, (n, _)))| Line {
                label: n.clone(),
                color: color(i),
                points: p,
            })
            .collect()
    }
    let mut panels = vec![(format!("{title}: pitch"), "deg".into(), lines(&pitch, runs))];
    // a variant pitching far more than the others flattens them to one line: theirs again,
    // on their own scale
    let steady = steadier(&pitch);
    if !steady.is_empty() && steady.len() < pitch.len() {
        let zoom: Vec<Line<'_>> = lines(&pitch, runs)
            .into_iter()
            .enumerate()
            .filter(|(i, _)| steady.contains(i))
            .map(|(_, l)| l)
            .collect();
        panels.push((
            format!("{title}: pitch, the steadier variants"),
            "deg".into(),
            zoom,
        ));
    }
    panels.push((format!("{title}: roll"), "deg".into(), lines(&roll, runs)));
    panels.push((
        format!("{title}: centre of mass height"),
        "m".into(),
        lines(&height, runs),
    ));
    stacked(path, &panels, "time (s)")
}

/// The series whose largest |value| is within 3x the smallest such, when some other's is
/// over 10x it (indices; empty when no series stands out so).
fn steadier(series: &[Vec<(f64, f64)>]) -> Vec<usize> {
    let peak: Vec<f64> = series
        .iter()
        .map(|s| s.iter().map(|p| p.1.abs()).fold(0.0, f64::max))
        .collect();
    let low = peak.iter().copied().fold(f64::INFINITY, f64::min);
    let high = peak.iter().copied().fold(0.0, f64::max);
    if !(low > 0.0 && high > 10.0 * low) {
        return Vec::new();
    }
    (0..peak.len()).filter(|&i| peak[i] <= 3.0 * low).collect()
}

/// A scatter plot of points, one colour per series, written atomically.
pub fn scatter(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[(String, Vec<(f64, f64)>)],
) -> Result<()> {
    register_font();
    let tmp = crate::output::temp_path(path);
    {
        let root = BitMapBackend::new(&tmp, (900, 560)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| anyhow!("plot: {e}"))?;
        let (x0, x1, y0, y1) = bounds(series.iter().flat_map(|(_, p)| p.iter()));
        let (px, py) = (((x1 - x0) * 0.05).max(1e-6), ((y1 - y0) * 0.08).max(1e-6));
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 20))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(x0 - px..x1 + px, y0 - py..y1 + py)
            .map_err(|e| anyhow!("plot: {e}"))?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .label_style(("sans-serif", 13))
            .draw()
            .map_err(|e| anyhow!("plot: {e}"))?;
        for (i, (label, p)) in series.iter().enumerate() {
            let c = color(i);
            chart
                .draw_series(p.iter().map(|&(x, y)| Circle::new((x, y), 4, c.filled())))
                .map_err(|e| anyhow!("plot: {e}"))?
                .label(label.clone())
                .legend(move |(x, y)| Circle::new((x + 8, y), 4, c.filled()));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .label_font(("sans-serif", 13))
            .draw()
            .map_err(|e| anyhow!("plot: {e}"))?;
        root.present()
            .map_err(|e| anyhow!("plot {}: {e}", path.display()))?;
    }
    crate::output::commit(path)
}

/// The run from above: the terrain's footprints (rough ground grey, a patch of its own friction
/// blue, each named), the course (when there is one), the body's true trail and the pose
/// guidance was given (odometry's estimate), x and y at the same scale, written atomically.
pub fn top_down_plot(
    path: &Path,
    title: &str,
    terrain: &[wlv_sim::Footprint],
    course: Option<&[[f64; 2]]>,
    rows: &[TraceRow],
    note: Option<&str>,
) -> Result<()> {
    register_font();
    let err = |e: &dyn std::fmt::Display| anyhow!("plot {}: {e}", path.display());
    let course: Vec<(f64, f64)> = course
        .unwrap_or_default()
        .iter()
        .map(|w| (w[0], w[1]))
        .collect();
    let trail: Vec<(f64, f64)> = rows.iter().map(|r| (r.x_m, r.y_m)).collect();
    let estimate: Vec<(f64, f64)> = rows
        .iter()
        .filter_map(|r| r.pose_estimate.map(|e| (e[0], e[1])))
        .collect();
    let bounded: Vec<(f64, f64)> = terrain.iter().flat_map(|f| f.corners).flatten().collect();
    let (x0, x1, y0, y1) = bounds(course.iter().chain(&trail).chain(&estimate).chain(&bounded));
    // equal scale: pad the shorter side so a metre is as long across as along
    let span = (x1 - x0).max(y1 - y0).max(1.0) * 1.1;
    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    let tmp = crate::output::temp_path(path);
    {
        let root = BitMapBackend::new(&tmp, (900, 900)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 20))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(
                cx - span / 2.0..cx + span / 2.0,
                cy - span / 2.0..cy + span / 2.0,
            )
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_desc("x (m)")
            .y_desc("y (m)")
            .label_style(("sans-serif", 13))
            .draw()
            .map_err(|e| err(&e))?;
        // the terrain under it all: a footprint across every y spans the plot's height
        let (ylo, yhi) = (cy - span / 2.0, cy + span / 2.0);
        let (rough, icy) = (RGBColor(160, 160, 160), RGBColor(120, 180, 230));
        let mut shown = (false, false);
        for f in terrain {
            let corners = f.corners.unwrap_or([
                (f.x_range.0, ylo),
                (f.x_range.1, ylo),
                (f.x_range.1, yhi),
                (f.x_range.0, yhi),
            ]);
            // clamped to the view: a polygon far outside it is not drawn at all
            let corners: Vec<(f64, f64)> = corners
                .iter()
                .map(|&(x, y)| (x.clamp(cx - span, cx + span), y.clamp(cy - span, cy + span)))
                .collect();
            let c = if f.friction.is_some() { icy } else { rough };
            let drawn = chart
                .draw_series([Polygon::new(corners.clone(), c.mix(0.3).filled())])
                .map_err(|e| err(&e))?;
            let first = if f.friction.is_some() {
                !std::mem::replace(&mut shown.1, true)
            } else {
                !std::mem::replace(&mut shown.0, true)
            };
            if first {
                let label = if f.friction.is_some() {
                    "own friction"
                } else {
                    "terrain"
                };
                drawn.label(label).legend(move |(x, y)| {
                    Rectangle::new([(x, y - 5), (x + 18, y + 5)], c.mix(0.5).filled())
                });
            }
            let name = match f.friction {
                Some(mu) => format!("{} (friction {mu})", f.kind),
                None => f.kind.to_string(),
            };
            // named just above its top left (text hangs down from its anchor)
            let left = corners.iter().map(|c| c.0).fold(f64::MAX, f64::min);
            let top = corners.iter().map(|c| c.1).fold(f64::MIN, f64::max);
            chart
                .draw_series([Text::new(
                    name,
                    (left, (top + 0.03 * span).min(yhi)),
                    ("sans-serif", 12).into_font().color(&RGBColor(90, 90, 90)),
                )])
                .map_err(|e| err(&e))?;
        }
        let series = [
            ("course", course.as_slice(), RGBColor(31, 119, 180)),
            ("true trail", trail.as_slice(), RGBColor(214, 39, 40)),
            (
                "pose estimate",
                estimate.as_slice(),
                RGBColor(148, 103, 189),
            ),
        ];
        for (label, points, c) in series {
            if points.is_empty() {
                continue;
            }
            chart
                .draw_series(LineSeries::new(points.iter().copied(), c.stroke_width(2)))
                .map_err(|e| err(&e))?
                .label(label)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2))
                });
        }
        if !course.is_empty() {
            chart
                .draw_series(
                    course
                        .iter()
                        .map(|&p| Circle::new(p, 4, RGBColor(31, 119, 180).filled())),
                )
                .map_err(|e| err(&e))?;
        }
        // the start and the way the vehicle set off (a tenth of the plot long)
        if let Some(first) = rows.first() {
            let green = RGBColor(44, 160, 44);
            let (sx, sy) = (first.x_m, first.y_m);
            let yaw = first.yaw_deg.to_radians();
            let tip = (sx + 0.1 * span * yaw.cos(), sy + 0.1 * span * yaw.sin());
            chart
                .draw_series([Circle::new((sx, sy), 6, green.filled())])
                .map_err(|e| err(&e))?
                .label("start, and the way it set off")
                .legend(move |(x, y)| Circle::new((x + 9, y), 5, green.filled()));
            chart
                .draw_series(LineSeries::new([(sx, sy), tip], green.stroke_width(3)))
                .map_err(|e| err(&e))?;
        }
        if let Some(note) = note {
            chart
                .draw_series([Text::new(
                    note.to_string(),
                    (cx - span * 0.48, cy - span * 0.47),
                    ("sans-serif", 14).into_font(),
                )])
                .map_err(|e| err(&e))?;
        }
        let everything: Vec<(f64, f64)> = course
            .iter()
            .chain(&trail)
            .chain(&estimate)
            .copied()
            .collect();
        let labels = [
            "course",
            "true trail",
            "pose estimate",
            "start, and the way it set off",
            "terrain",
            "own friction",
        ];
        let corner = quiet_corner(
            everything.iter(),
            (
                cx - span / 2.0,
                cx + span / 2.0,
                cy - span / 2.0,
                cy + span / 2.0,
            ),
            legend_box(&labels, chart.plotting_area().dim_in_pixel()),
        );
        legend(&mut chart, corner).map_err(|e| err(&e))?;
        root.present().map_err(|e| err(&e))?;
    }
    crate::output::commit(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn corner_of(points: &[(f64, f64)]) -> SeriesLabelPosition {
        quiet_corner(points.iter(), (0.0, 10.0, 0.0, 10.0), (0.3, 0.3))
    }

    #[test]
    fn the_legend_goes_where_the_data_is_not() {
        // a line rising to the upper right (the step test's pitch): not there
        let rising: Vec<(f64, f64)> = (0..=100)
            .map(|i| (f64::from(i) * 0.1, f64::from(i) * 0.1))
            .collect();
        let c = corner_of(&rising);
        assert!(
            matches!(
                c,
                SeriesLabelPosition::UpperLeft | SeriesLabelPosition::LowerRight
            ),
            "{c:?}"
        );
        // data along the top: a lower corner
        let top: Vec<(f64, f64)> = (0..=100).map(|i| (f64::from(i) * 0.1, 9.5)).collect();
        assert!(matches!(
            corner_of(&top),
            SeriesLabelPosition::LowerRight | SeriesLabelPosition::LowerLeft
        ));
        // nothing in the way: the upper right, as before
        assert!(matches!(corner_of(&[]), SeriesLabelPosition::UpperRight));
        // a box as wide as the plot covers everything everywhere: still a valid corner
        let c = quiet_corner(top.iter(), (0.0, 10.0, 0.0, 10.0), (1.0, 1.0));
        assert!(matches!(c, SeriesLabelPosition::UpperRight), "{c:?}");
    }

    #[test]
    fn tick_labels_have_the_decimals_their_spacing_needs() {
        assert_eq!(tick_decimals(10.0), 0);
        assert_eq!(tick_decimals(1.0), 1);
        assert_eq!(tick_decimals(0.03), 3);
        assert_eq!(tick_decimals(0.0), 1);
        assert_eq!(tick_decimals(f64::NAN), 1);
        // ticks a tenth of the range apart differ in the last printed decimal
        for range in [0.003, 0.07, 2.5, 40.0, 900.0] {
            let d = tick_decimals(range);
            let (a, b) = (format!("{:.d$}", 0.0), format!("{:.d$}", range / 10.0));
            assert_ne!(a, b, "range {range}");
        }
    }

    #[test]
    fn right_legs_are_the_dashed_twins() {
        let dashed: Vec<bool> = (0..12)
            .map(|k| is_right_leg(&crate::record::trace::joint_name(k)))
            .collect();
        // fl, fr, rl, rr: each leg's three joints
        let per_leg: Vec<bool> = dashed.chunks(3).map(|c| c[0]).collect();
        assert_eq!(per_leg, [false, true, false, true]);
        assert!(dashed.chunks(3).all(|c| c.iter().all(|d| *d == c[0])));
        assert!(!is_right_leg("pitch") && !is_right_leg("a/vmc"));
    }

    #[test]
    fn the_legend_box_grows_with_its_labels() {
        let small = legend_box(&["a"], (900, 250));
        let big = legend_box(&["a long label for a run", "b", "c"], (900, 250));
        assert!(big.0 > small.0 && big.1 > small.1, "{small:?} {big:?}");
        assert!(big.0 <= 1.0 && big.1 <= 1.0);
    }
}
