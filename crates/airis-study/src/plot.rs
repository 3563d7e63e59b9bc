//! SVG figures with plotters: smoothed training curves with a band over seeds, means
//! with their intervals over a categorical axis, and 3-D trajectories with the
//! buildings, the users and the SU.

use crate::log::TrajectoryRow;
use airis_geom::Building;
use plotters::coord::ranged3d::Cartesian3d;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use std::path::Path;

/// A series for [`curves`]: a name and one curve per seed.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend name.
    pub name: String,
    /// One curve per seed (episode-indexed values).
    pub seeds: Vec<Vec<f64>>,
}

const COLORS: [RGBColor; 8] = [
    RGBColor(214, 39, 40),
    RGBColor(31, 119, 180),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

/// Trailing moving average over `w` points.
pub fn smooth(v: &[f64], w: usize) -> Vec<f64> {
    let w = w.max(1);
    let mut out = Vec::with_capacity(v.len());
    let mut acc = 0.0;
    for i in 0..v.len() {
        acc += v[i];
        if i >= w {
            acc -= v[i - w];
        }
        out.push(acc / (i + 1).min(w) as f64);
    }
    out
}

/// Mean and standard deviation over seeds at each episode (up to the shortest curve).
pub fn mean_std(seeds: &[Vec<f64>]) -> (Vec<f64>, Vec<f64>) {
    let n = seeds.iter().map(Vec::len).min().unwrap_or(0);
    let k = seeds.len().max(1) as f64;
    let mut m = vec![0.0; n];
    let mut s = vec![0.0; n];
    for i in 0..n {
        m[i] = seeds.iter().map(|c| c[i]).sum::<f64>() / k;
        s[i] = (seeds.iter().map(|c| (c[i] - m[i]).powi(2)).sum::<f64>() / k).sqrt();
    }
    (m, s)
}

fn draw_err<E: std::fmt::Debug>(e: E) -> String {
    format!("{e:?}")
}

/// The y range that holds every finite `mean +- std` of `stats` (`0..1` when none
/// is finite; at least 1 wide).
fn band_range(stats: &[(Vec<f64>, Vec<f64>)]) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for (m, s) in stats {
        for (a, b) in m.iter().zip(s) {
            if a.is_finite() && b.is_finite() {
                lo = lo.min(a - b);
                hi = hi.max(a + b);
            }
        }
    }
    if !lo.is_finite() || !hi.is_finite() {
        (lo, hi) = (0.0, 1.0);
    }
    if hi - lo < 1e-9 {
        hi = lo + 1.0;
    }
    (lo, hi)
}

/// Plots smoothed curves (window `window`), the mean over seeds with a band of one
/// standard deviation, one colour per series.
pub fn curves(path: &Path, title: &str, y_label: &str, series: &[Series], window: usize) -> Result<(), String> {
    let root = SVGBackend::new(path, (900, 540)).into_drawing_area();
    root.fill(&WHITE).map_err(draw_err)?;
    let stats: Vec<(Vec<f64>, Vec<f64>)> = series
        .iter()
        .map(|s| {
            let sm: Vec<Vec<f64>> = s.seeds.iter().map(|c| smooth(c, window)).collect();
            mean_std(&sm)
        })
        .collect();
    let n = stats.iter().map(|(m, _)| m.len()).max().unwrap_or(1).max(2);
    let (lo, hi) = band_range(&stats);
    let pad = 0.05 * (hi - lo);
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(0f64..(n - 1) as f64, (lo - pad)..(hi + pad))
        .map_err(draw_err)?;
    chart.configure_mesh().x_desc("episode").y_desc(y_label).draw().map_err(draw_err)?;
    // At most about 600 points per curve: the curves are smoothed over `window`
    // episodes already, and a 3000-episode SVG stays small.
    let stride = n.div_ceil(600).max(1);
    let keep = |i: &usize| i.is_multiple_of(stride) || *i + 1 == n;
    for (k, (s, (m, sd))) in series.iter().zip(&stats).enumerate() {
        let c = COLORS[k % COLORS.len()];
        let idx: Vec<usize> = (0..m.len()).filter(|i| keep(i) || *i + 1 == m.len()).collect();
        if s.seeds.len() > 1 {
            let mut poly: Vec<(f64, f64)> = idx.iter().map(|&i| (i as f64, m[i] + sd[i])).collect();
            poly.extend(idx.iter().rev().map(|&i| (i as f64, m[i] - sd[i])));
            chart.draw_series(std::iter::once(Polygon::new(poly, c.mix(0.18).filled()))).map_err(draw_err)?;
        }
        chart
            .draw_series(LineSeries::new(idx.iter().map(|&i| (i as f64, m[i])), c.stroke_width(2)))
            .map_err(draw_err)?
            .label(format!("{} ({} seed{})", s.name, s.seeds.len(), if s.seeds.len() == 1 { "" } else { "s" }))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::LowerRight)
        .draw()
        .map_err(draw_err)?;
    root.present().map_err(draw_err)
}

/// A series for [`intervals`]: a name and, per x position, its mean with a 95%
/// interval `(mean, lo, hi)`, or `None` where the series has no value there.
#[derive(Debug, Clone)]
pub struct IntervalSeries {
    /// Legend name.
    pub name: String,
    /// One point per x tick.
    pub points: Vec<Option<(f64, f64, f64)>>,
}

/// Plots each series as its means joined by a line over the categorical x ticks
/// `ticks`, with a vertical bar for each interval, one colour per series.
pub fn intervals(
    path: &Path,
    title: &str,
    (x_label, y_label): (&str, &str),
    ticks: &[String],
    series: &[IntervalSeries],
) -> Result<(), String> {
    let root = SVGBackend::new(path, (900, 540)).into_drawing_area();
    root.fill(&WHITE).map_err(draw_err)?;
    let vals = series.iter().flat_map(|s| s.points.iter().flatten()).flat_map(|&(m, a, b)| [m, a, b]);
    let (mut lo, mut hi) =
        vals.filter(|v| v.is_finite()).fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| (l.min(v), h.max(v)));
    if !lo.is_finite() || !hi.is_finite() {
        (lo, hi) = (0.0, 1.0);
    }
    lo = lo.min(0.0);
    let pad = 0.06 * (hi - lo).max(1e-9);
    let n = ticks.len().max(1);
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(-0.5f64..(n as f64 - 0.5), lo..(hi + pad))
        .map_err(draw_err)?;
    let tick_names = ticks.to_vec();
    chart
        .configure_mesh()
        .x_labels(n)
        .x_label_formatter(&|x| {
            let i = x.round();
            if (x - i).abs() < 1e-6 && i >= 0.0 {
                tick_names.get(i as usize).cloned().unwrap_or_default()
            } else {
                String::new()
            }
        })
        .x_desc(x_label)
        .y_desc(y_label)
        .draw()
        .map_err(draw_err)?;
    let k_all = series.len().max(1) as f64;
    for (k, s) in series.iter().enumerate() {
        let c = COLORS[k % COLORS.len()];
        // Spread the series a little along x so their bars do not overlap.
        let dx = 0.25 * ((k as f64 + 0.5) / k_all - 0.5);
        let pts: Vec<(f64, f64, f64, f64)> =
            s.points.iter().enumerate().filter_map(|(i, p)| p.map(|(m, a, b)| (i as f64 + dx, m, a, b))).collect();
        chart
            .draw_series(LineSeries::new(pts.iter().map(|&(x, m, _, _)| (x, m)), c.stroke_width(2)))
            .map_err(draw_err)?
            .label(s.name.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
        chart.draw_series(pts.iter().map(|&(x, m, _, _)| Circle::new((x, m), 4, c.filled()))).map_err(draw_err)?;
        for &(x, _, a, b) in &pts {
            chart
                .draw_series(std::iter::once(PathElement::new(vec![(x, a), (x, b)], c.stroke_width(2))))
                .map_err(draw_err)?;
        }
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(draw_err)?;
    root.present().map_err(draw_err)
}

/// A 3-D view of buildings (wire boxes), the SU, the users' paths and the UAV paths
/// (each with its ground shadow and time marks; a planner's in black). The caption is
/// `title` and the time marks' legend.
pub fn trajectory_3d(
    path: &Path,
    title: &str,
    buildings: &[Building],
    area: (f64, f64),
    source: [f64; 3],
    runs: &[(String, Vec<TrajectoryRow>)],
) -> Result<(), String> {
    let root = SVGBackend::new(path, (900, 760)).into_drawing_area();
    root.fill(&WHITE).map_err(draw_err)?;
    let xmin = source[0].min(0.0);
    let caption = format!("{title}; marks every {TIME_MARK_SLOTS} slots, shadows on the ground");
    let mut chart = ChartBuilder::on(&root)
        .caption(caption, ("sans-serif", 18))
        .margin(10)
        .build_cartesian_3d(xmin..area.0, 0f64..130.0, 0f64..area.1)
        .map_err(draw_err)?;
    chart.with_projection(|mut p| {
        p.yaw = 0.6;
        p.pitch = 0.45;
        p.scale = 0.85;
        p.into_matrix()
    });
    chart.configure_axes().light_grid_style(BLACK.mix(0.08)).max_light_lines(3).draw().map_err(draw_err)?;
    draw_buildings(&mut chart, buildings)?;
    chart
        .draw_series(std::iter::once(Circle::new((source[0], source[2], source[1]), 6, BLACK.filled())))
        .map_err(draw_err)?
        .label("SU")
        .legend(|(x, y)| Circle::new((x + 10, y), 5, BLACK.filled()));
    for (k, (name, rows)) in runs.iter().enumerate() {
        draw_run(&mut chart, k, name, rows)?;
    }
    chart.configure_series_labels().background_style(WHITE.mix(0.85)).border_style(BLACK).draw().map_err(draw_err)?;
    root.present().map_err(draw_err)
}

/// The 3-D chart of [`trajectory_3d`]; plotters' 3-D y axis is vertical, so points
/// are `(x, z, y)`.
type Chart3d<'a, 'b> = ChartContext<'a, SVGBackend<'b>, Cartesian3d<RangedCoordf64, RangedCoordf64, RangedCoordf64>>;

/// Each building as a roof outline and four vertical edges.
fn draw_buildings(chart: &mut Chart3d<'_, '_>, buildings: &[Building]) -> Result<(), String> {
    let grey = RGBColor(120, 120, 120).mix(0.55);
    for b in buildings {
        let (x0, x1, y0, y1, h) = (b.min.x, b.max.x, b.min.y, b.max.y, b.max.z);
        let roof = vec![(x0, h, y0), (x1, h, y0), (x1, h, y1), (x0, h, y1), (x0, h, y0)];
        chart.draw_series(std::iter::once(PathElement::new(roof, grey.stroke_width(1)))).map_err(draw_err)?;
        for (x, y) in [(x0, y0), (x1, y0), (x1, y1), (x0, y1)] {
            chart
                .draw_series(std::iter::once(PathElement::new(vec![(x, 0.0, y), (x, h, y)], grey.stroke_width(1))))
                .map_err(draw_err)?;
        }
    }
    Ok(())
}

/// Slots between the time marks on a drawn path.
pub const TIME_MARK_SLOTS: usize = 60;

/// Run `k`'s UAV path (labelled; its start a dot, its end a triangle), with its
/// shadow on the ground and a drop line at every time mark (so that its altitude
/// reads off the perspective), the marks labelled with their slot (`t=60`, every
/// [`TIME_MARK_SLOTS`]), and its users' paths (start crossed).
fn draw_run(chart: &mut Chart3d<'_, '_>, k: usize, name: &str, rows: &[TrajectoryRow]) -> Result<(), String> {
    // A planner's path (the yardstick) is black; the learners' take the palette.
    let c = if name.ends_with("planner") { RGBColor(20, 20, 20) } else { COLORS[k % COLORS.len()] };
    let at = |r: &TrajectoryRow| (r.uav_m[0], r.uav_m[2], r.uav_m[1]);
    let ground = |r: &TrajectoryRow| (r.uav_m[0], 0.0, r.uav_m[1]);
    chart.draw_series(LineSeries::new(rows.iter().map(ground), c.mix(0.35).stroke_width(1))).map_err(draw_err)?;
    chart
        .draw_series(LineSeries::new(rows.iter().map(at), c.stroke_width(3)))
        .map_err(draw_err)?
        .label(format!("{name}: UAV"))
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(3)));
    let Some(r0) = rows.first() else { return Ok(()) };
    chart.draw_series(std::iter::once(Circle::new(at(r0), 5, c.filled()))).map_err(draw_err)?;
    for r in rows.iter().filter(|r| r.t > 0 && r.t % TIME_MARK_SLOTS == 0) {
        chart
            .draw_series(std::iter::once(PathElement::new(vec![ground(r), at(r)], c.mix(0.5).stroke_width(1))))
            .map_err(draw_err)?;
        chart.draw_series(std::iter::once(Circle::new(at(r), 3, c.filled()))).map_err(draw_err)?;
        chart
            .draw_series(std::iter::once(Text::new(
                format!("t={}", r.t),
                at(r),
                ("sans-serif", 12).into_font().color(&c),
            )))
            .map_err(draw_err)?;
    }
    if let Some(last) = rows.last().filter(|l| l.t > 0) {
        chart.draw_series(std::iter::once(TriangleMarker::new(at(last), 6, c.filled()))).map_err(draw_err)?;
    }
    for u in 0..r0.users_m.len() {
        let uc = COLORS[(k + 3 + u) % COLORS.len()];
        let path = rows.iter().map(|r| (r.users_m[u][0], 0.0, r.users_m[u][1]));
        chart.draw_series(LineSeries::new(path, uc.stroke_width(2))).map_err(draw_err)?;
        let start = (r0.users_m[u][0], 0.0, r0.users_m[u][1]);
        chart.draw_series(std::iter::once(Cross::new(start, 5, uc.stroke_width(2)))).map_err(draw_err)?;
    }
    Ok(())
}
