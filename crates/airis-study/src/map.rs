//! The top-down map of a real district (SVG): the footprints shaded by roof height,
//! the streets, the base station, the users' paths and the UAV's paths of the
//! learners and the planner on one episode, with a time cue on every path.
//!
//! Implementation details:
//! 1. Each prism's outer ring is filled in grey, darker for a taller roof (its
//!    height against the tallest roof's); its holes are drawn over it in white.
//! 2. The street graph's edges are thin grey-blue lines.
//! 3. Each UAV path is a coloured line from a dot (its start; the first path, the
//!    planner's, in purple); a small ring marks
//!    every 50th slot, and the path's last point carries the slot count and the
//!    altitude there, so that direction, speed and height read off the figure.
//! 4. The users' paths (the same on every path: their mobility is exogenous) are
//!    dashed black lines, from a cross.

use crate::log::TrajectoryRow;
use airis_geom::City;
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use std::path::Path;

const PATH_COLORS: [RGBColor; 6] = [
    RGBColor(148, 103, 189),
    RGBColor(214, 39, 40),
    RGBColor(31, 119, 180),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(140, 86, 75),
];

/// Slots between two time rings on a path.
pub const TIME_CUE_SLOTS: usize = 50;

fn draw_err<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

/// A chart of the city's area in metres, x east and y north, on `area`.
type MapChart<'a, 'b> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// The chart both maps draw on: the area `w x h` (metres) under `title`.
fn map_chart<'a, 'b>(
    area: &'a DrawingArea<SVGBackend<'b>, Shift>,
    title: &str,
    (x0, w): (f64, f64),
    (y0, h): (f64, f64),
    font: u32,
) -> Result<MapChart<'a, 'b>, String> {
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", font))
        .margin(10)
        .x_label_area_size(30)
        .y_label_area_size(45)
        .build_cartesian_2d(x0..w, y0..h)
        .map_err(draw_err)?;
    chart.configure_mesh().disable_mesh().x_desc("x (m, east)").y_desc("y (m, north)").draw().map_err(draw_err)?;
    Ok(chart)
}

/// The source as a black triangle (on a white halo), labelled `name` with its height.
fn draw_source(chart: &mut MapChart<'_, '_>, source: [f64; 3], name: &str) -> Result<(), String> {
    let at = (source[0], source[1]);
    chart.draw_series(std::iter::once(TriangleMarker::new(at, 12, WHITE.filled()))).map_err(draw_err)?;
    chart
        .draw_series(std::iter::once(TriangleMarker::new(at, 9, BLACK.filled())))
        .map_err(draw_err)?
        .label(format!("{name} ({:.0} m up)", source[2]))
        .legend(|(x, y)| TriangleMarker::new((x + 8, y), 6, BLACK.filled()));
    Ok(())
}

/// The legend box, top right.
fn draw_legend<'a, 'b: 'a>(chart: &mut MapChart<'a, 'b>) -> Result<(), String> {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(draw_err)
}

/// Draws the top-down map of `city` to `path` (a street grid of boxes or a real
/// district of prisms): the buildings filled and shaded by roof height, the streets
/// (a district's graph, or the grid's roads), the source, the users' paths (dashed)
/// and `paths`, `(name, rows)`, each UAV path with a dot at its start, a ring every
/// [`TIME_CUE_SLOTS`] slots and its last slot and altitude; the first of them
/// (conventionally the planner) drawn first, in purple.
pub fn city_map(
    path: &Path,
    title: &str,
    city: &City,
    source: [f64; 3],
    paths: &[(String, Vec<TrajectoryRow>)],
) -> Result<(), String> {
    let (w, h) = (city.config().size_x_m, city.config().size_y_m);
    // The view holds the area and the source (the box city's stands outside it).
    let margin = |s: f64| if s < 0.0 { s - 10.0 } else { 0.0 };
    let (x0, y0) = (margin(source[0]), margin(source[1]));
    let px = 900u32;
    let py = ((px as f64) * (h - y0) / (w - x0)).round() as u32 + 60;
    let root = SVGBackend::new(path, (px, py)).into_drawing_area();
    root.fill(&WHITE).map_err(draw_err)?;
    let mut chart = map_chart(&root, title, (x0, w), (y0, h), 20)?;
    let boxes = city.buildings();
    let top = city.prisms().iter().map(|p| p.roof_m()).chain(boxes.iter().map(|b| b.max.z)).fold(1.0, f64::max);
    let grey = |z: f64| {
        let shade = (225.0 - 170.0 * (z / top).clamp(0.0, 1.0)) as u8;
        RGBColor(shade, shade, shade)
    };
    let road = RGBColor(120, 150, 190).mix(0.35);
    let width = city.config().road_width_m / 2.0;
    for &x in city.roads().road_x() {
        chart
            .draw_series(std::iter::once(Rectangle::new([(x - width, 0.0), (x + width, h)], road.filled())))
            .map_err(draw_err)?;
    }
    for &y in city.roads().road_y() {
        chart
            .draw_series(std::iter::once(Rectangle::new([(0.0, y - width), (w, y + width)], road.filled())))
            .map_err(draw_err)?;
    }
    for b in boxes {
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(b.min.x, b.min.y), (b.max.x, b.max.y)],
                grey(b.max.z).filled(),
            )))
            .map_err(draw_err)?;
    }
    for p in city.prisms() {
        let ring = |r: &[airis_geom::Point2]| r.iter().map(|q| (q.x, q.y)).collect::<Vec<_>>();
        chart
            .draw_series(std::iter::once(Polygon::new(ring(p.outer()), grey(p.roof_m()).filled())))
            .map_err(draw_err)?;
        for hole in p.holes() {
            chart.draw_series(std::iter::once(Polygon::new(ring(hole), WHITE.filled()))).map_err(draw_err)?;
        }
    }
    if let Some(g) = city.roads().graph() {
        let street = RGBColor(120, 150, 190).mix(0.6);
        let nodes = g.nodes();
        chart
            .draw_series(
                g.edges()
                    .map(|(a, b)| PathElement::new(vec![(nodes[a].x, nodes[a].y), (nodes[b].x, nodes[b].y)], street)),
            )
            .map_err(draw_err)?;
    }
    // Buildings: a legend entry for the shading.
    chart
        .draw_series(std::iter::once(Rectangle::new([(0.0, 0.0), (0.0, 0.0)], RGBColor(55, 55, 55).filled())))
        .map_err(draw_err)?
        .label(format!("buildings (darker: taller, up to {top:.0} m)"))
        .legend(|(x, y)| Rectangle::new([(x, y - 5), (x + 16, y + 5)], RGBColor(120, 120, 120).filled()));
    if let Some((_, rows)) = paths.first()
        && let Some(r0) = rows.first()
    {
        for u in 0..r0.users_m.len() {
            let pts: Vec<(f64, f64)> = rows.iter().map(|r| (r.users_m[u][0], r.users_m[u][1])).collect();
            let s = chart.draw_series(DashedLineSeries::new(pts, 6, 4, BLACK.stroke_width(2))).map_err(draw_err)?;
            if u == 0 {
                s.label("users (dashed, start crossed)")
                    .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(2)));
            }
            let (x, y) = (r0.users_m[u][0], r0.users_m[u][1]);
            chart.draw_series(std::iter::once(Cross::new((x, y), 6, BLACK.stroke_width(2)))).map_err(draw_err)?;
        }
    }
    for (k, (name, rows)) in paths.iter().enumerate() {
        let c = PATH_COLORS[k % PATH_COLORS.len()];
        let pts: Vec<(f64, f64)> = rows.iter().map(|r| (r.uav_m[0], r.uav_m[1])).collect();
        chart
            .draw_series(LineSeries::new(pts.clone(), c.stroke_width(2)))
            .map_err(draw_err)?
            .label(format!("{name}: UAV (dot: start; ring: every {TIME_CUE_SLOTS} slots)"))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
        if let Some(&p0) = pts.first() {
            chart.draw_series(std::iter::once(Circle::new(p0, 5, c.filled()))).map_err(draw_err)?;
        }
        chart
            .draw_series(pts.iter().step_by(TIME_CUE_SLOTS).skip(1).map(|&p| Circle::new(p, 4, c.stroke_width(2))))
            .map_err(draw_err)?;
        if let Some(last) = rows.last() {
            let label = format!("t={} z={:.0} m", last.t, last.uav_m[2]);
            chart
                .draw_series(std::iter::once(Text::new(
                    label,
                    (last.uav_m[0], last.uav_m[1]),
                    ("sans-serif", 12).into_font().color(&c),
                )))
                .map_err(draw_err)?;
        }
    }
    draw_source(&mut chart, source, if city.prisms().is_empty() { "source" } else { "base station" })?;
    draw_legend(&mut chart)?;
    root.present().map_err(draw_err)
}

/// A coverage map: `rate_mbps[j][i]` is the rate at the UAV position of column `i`,
/// row `j` of a `cell_m` grid from the origin, at one altitude; drawn as a heat map
/// (white at 0, dark red at the largest rate) over the city's buildings (outlined),
/// with the source and the user.
pub fn coverage_map(
    path: &Path,
    title: &str,
    city: &City,
    source: [f64; 3],
    user: [f64; 2],
    cell_m: f64,
    rate_mbps: &[Vec<f64>],
) -> Result<(), String> {
    let (w, h) = (city.config().size_x_m, city.config().size_y_m);
    let px = 860u32;
    let py = ((px as f64) * h / w).round() as u32 + 60;
    let root = SVGBackend::new(path, (px + 110, py)).into_drawing_area();
    root.fill(&WHITE).map_err(draw_err)?;
    let (main, bar) = root.split_horizontally(px);
    let mut chart = map_chart(&main, title, (0.0, w), (0.0, h), 18)?;
    let top = rate_mbps.iter().flatten().copied().fold(0.0, f64::max).max(1e-12);
    let heat = |v: f64| {
        let f = (v / top).clamp(0.0, 1.0);
        RGBColor(255 - (75.0 * f) as u8, (255.0 * (1.0 - f)) as u8, (255.0 * (1.0 - f)) as u8)
    };
    for (j, row) in rate_mbps.iter().enumerate() {
        let cells = row.iter().enumerate().map(|(i, &v)| {
            let (x0, y0) = (i as f64 * cell_m, j as f64 * cell_m);
            Rectangle::new([(x0, y0), ((x0 + cell_m).min(w), (y0 + cell_m).min(h))], heat(v).filled())
        });
        chart.draw_series(cells).map_err(draw_err)?;
    }
    let outline = RGBColor(60, 60, 60);
    for b in city.buildings() {
        let r =
            vec![(b.min.x, b.min.y), (b.max.x, b.min.y), (b.max.x, b.max.y), (b.min.x, b.max.y), (b.min.x, b.min.y)];
        chart.draw_series(std::iter::once(PathElement::new(r, outline.stroke_width(1)))).map_err(draw_err)?;
    }
    for p in city.prisms() {
        for ring in std::iter::once(p.outer()).chain(p.holes().iter().map(|h| &h[..])) {
            let mut r: Vec<(f64, f64)> = ring.iter().map(|q| (q.x, q.y)).collect();
            r.push(r[0]);
            chart.draw_series(std::iter::once(PathElement::new(r, outline.stroke_width(1)))).map_err(draw_err)?;
        }
    }
    chart
        .draw_series(std::iter::once(Cross::new((user[0], user[1]), 8, BLACK.stroke_width(3))))
        .map_err(draw_err)?
        .label("user")
        .legend(|(x, y)| Cross::new((x + 8, y), 5, BLACK.stroke_width(2)));
    if (0.0..=w).contains(&source[0]) && (0.0..=h).contains(&source[1]) {
        draw_source(&mut chart, source, "source")?;
    }
    draw_legend(&mut chart)?;
    // The colour bar: 0 to the largest rate.
    let mut cb = ChartBuilder::on(&bar)
        .margin_top(50)
        .margin_bottom(40)
        .y_label_area_size(50)
        .build_cartesian_2d(0f64..1.0, 0f64..top)
        .map_err(draw_err)?;
    cb.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc("rate (Mbit/s)")
        .y_label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 14))
        .draw()
        .map_err(draw_err)?;
    let steps = 50;
    cb.draw_series((0..steps).map(|k| {
        let (v0, v1) = (top * k as f64 / steps as f64, top * (k + 1) as f64 / steps as f64);
        Rectangle::new([(0.0, v0), (1.0, v1)], heat(0.5 * (v0 + v1)).filled())
    }))
    .map_err(draw_err)?;
    root.present().map_err(draw_err)
}
