//! Charts of `pcsph sweep`: cost against error with the Pareto front, and stability maps over
//! (c, dt). Plain data in, PNG out (plotters with the bundled font, see `png2d`).

use std::path::Path;

use plotters::prelude::*;

use super::png2d::render_png;
use crate::Result;

/// One completed run on the cost/error chart.
#[derive(Debug, Clone)]
pub struct CostPoint {
    /// Cost (seconds per simulated second).
    pub cost: f64,
    /// Error (positive).
    pub error: f64,
    /// Series (the method), for the colour.
    pub series: String,
    /// Label written next to Pareto-optimal points.
    pub label: String,
}

/// Indices of the Pareto-optimal points (no other point is both cheaper and more accurate),
/// sorted by cost.
pub fn pareto_front(points: &[CostPoint]) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..points.len())
        .filter(|&i| points[i].cost.is_finite() && points[i].error.is_finite())
        .collect();
    idx.sort_by(|&a, &b| {
        points[a]
            .cost
            .total_cmp(&points[b].cost)
            .then(points[a].error.total_cmp(&points[b].error))
    });
    let mut front = Vec::new();
    let mut best = f64::INFINITY;
    for i in idx {
        if points[i].error < best {
            best = points[i].error;
            front.push(i);
        }
    }
    front
}

/// The series colours of the cost/error chart, in the order of the sorted series names.
pub const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
];

/// log10 range of the positive values, padded.
fn log_range(v: impl Iterator<Item = f64>) -> std::ops::Range<f64> {
    let (lo, hi) = v
        .filter(|x| x.is_finite() && *x > 0.0)
        .fold((f64::INFINITY, 0.0f64), |(a, b), x| (a.min(x), b.max(x)));
    if lo.is_finite() && hi > lo {
        let pad = 0.08 * (hi.log10() - lo.log10()).max(0.1);
        lo.log10() - pad..hi.log10() + pad
    } else if lo.is_finite() {
        lo.log10() - 0.3..lo.log10() + 0.3
    } else {
        -1.0..0.0
    }
}

fn lg(q: (f64, f64)) -> (f64, f64) {
    (q.0.log10(), q.1.log10())
}

/// Cost (x, log) against error (y, log), one colour per series, the Pareto front joined and
/// labelled. Returns the bytes written.
pub fn write_pareto_png(
    path: &Path,
    title: &str,
    cost_label: &str,
    error_label: &str,
    points: &[CostPoint],
) -> Result<u64> {
    let front = pareto_front(points);
    let mut series: Vec<&str> = points.iter().map(|p| p.series.as_str()).collect();
    series.sort();
    series.dedup();
    let xr = log_range(points.iter().map(|p| p.cost));
    let yr = log_range(points.iter().map(|p| p.error));
    render_png(path, (1000, 700), |root| {
        let mut chart = ChartBuilder::on(root)
            .caption(title, ("sans-serif", 22))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(xr.clone(), yr.clone())
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc(cost_label)
            .y_desc(error_label)
            .x_label_formatter(&|v| format!("{:.3}", 10f64.powf(*v)))
            .y_label_formatter(&|v| format!("{:.3}", 10f64.powf(*v)))
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(|e| e.to_string())?;
        for (k, s) in series.iter().enumerate() {
            let col = PALETTE[k % PALETTE.len()];
            let pts: Vec<(f64, f64)> = points
                .iter()
                .filter(|p| p.series == *s && p.cost > 0.0 && p.error > 0.0)
                .map(|p| lg((p.cost, p.error)))
                .collect();
            chart
                .draw_series(pts.iter().map(|&q| Circle::new(q, 5, col.filled())))
                .map_err(|e| e.to_string())?
                .label(*s)
                .legend(move |(x, y)| Circle::new((x, y), 5, col.filled()));
        }
        let line: Vec<(f64, f64)> = front
            .iter()
            .map(|&i| (points[i].cost, points[i].error))
            .filter(|q| q.0 > 0.0 && q.1 > 0.0)
            .map(lg)
            .collect();
        chart
            .draw_series(LineSeries::new(line.clone(), BLACK.stroke_width(2)))
            .map_err(|e| e.to_string())?
            .label("Pareto front")
            .legend(|(x, y)| PathElement::new(vec![(x - 10, y), (x + 10, y)], BLACK));
        chart
            .draw_series(
                line.iter()
                    .map(|&q| Circle::new(q, 8, BLACK.stroke_width(2))),
            )
            .map_err(|e| e.to_string())?;
        chart
            .draw_series(front.iter().filter(|&&i| points[i].error > 0.0).map(|&i| {
                Text::new(
                    points[i].label.clone(),
                    lg((points[i].cost, points[i].error)),
                    ("sans-serif", 13).into_font(),
                )
            }))
            .map_err(|e| e.to_string())?;
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .label_font(("sans-serif", 15))
            .draw()
            .map_err(|e| e.to_string())?;
        Ok(())
    })
}

/// One cell of a stability map.
#[derive(Debug, Clone)]
pub struct MapCell {
    /// Column (index into the panel's column labels).
    pub col: usize,
    /// Row (index into the row labels).
    pub row: usize,
    /// `completed`, `failed` or `rejected`.
    pub status: String,
    /// Text in the cell (e.g. the failure check and time).
    pub text: String,
}

/// One panel (e.g. one iteration count) of a stability map.
#[derive(Debug, Clone)]
pub struct MapPanel {
    /// Panel title.
    pub title: String,
    /// Column labels (c).
    pub cols: Vec<String>,
    /// Row labels (dt).
    pub rows: Vec<String>,
    /// Cells.
    pub cells: Vec<MapCell>,
}

/// The fill of a stability-map cell: green for `completed`, red for `failed`, grey otherwise
/// (`rejected`).
pub fn status_colour(status: &str) -> RGBColor {
    match status {
        "completed" => RGBColor(120, 200, 120),
        "failed" => RGBColor(230, 110, 100),
        _ => RGBColor(180, 180, 180),
    }
}

/// Panels side by side (wrapping after three), cells green (completed), red (failed) or grey
/// (rejected at load), with their text.
pub fn write_stability_png(path: &Path, title: &str, panels: &[MapPanel]) -> Result<u64> {
    let ncol = panels.len().clamp(1, 3);
    let nrow = panels.len().div_ceil(3).max(1);
    let (pw, ph) = (420u32, 300u32);
    render_png(path, (pw * ncol as u32, ph * nrow as u32 + 40), |root| {
        let (head, body) = root.split_vertically(40);
        head.draw(&Text::new(
            title.to_string(),
            (10, 10),
            ("sans-serif", 20).into_font(),
        ))
        .map_err(|e| e.to_string())?;
        let areas = body.split_evenly((nrow, ncol));
        for (panel, area) in panels.iter().zip(areas) {
            let nx = panel.cols.len().max(1);
            let ny = panel.rows.len().max(1);
            let mut chart = ChartBuilder::on(&area)
                .caption(&panel.title, ("sans-serif", 16))
                .margin(8)
                .x_label_area_size(35)
                .y_label_area_size(60)
                .build_cartesian_2d(0.0..nx as f64, 0.0..ny as f64)
                .map_err(|e| e.to_string())?;
            let cols = panel.cols.clone();
            let rows = panel.rows.clone();
            chart
                .configure_mesh()
                .disable_mesh()
                .x_labels(nx * 2 + 1)
                .y_labels(ny * 2 + 1)
                .x_label_formatter(&|v| {
                    let k = (v - 0.5).round();
                    if (v - 0.5 - k).abs() < 1e-6 && k >= 0.0 {
                        cols.get(k as usize).cloned().unwrap_or_default()
                    } else {
                        String::new()
                    }
                })
                .y_label_formatter(&|v| {
                    let k = (v - 0.5).round();
                    if (v - 0.5 - k).abs() < 1e-6 && k >= 0.0 {
                        rows.get(k as usize).cloned().unwrap_or_default()
                    } else {
                        String::new()
                    }
                })
                .x_desc("c (m/s)")
                .y_desc("dt (s)")
                .label_style(("sans-serif", 12))
                .draw()
                .map_err(|e| e.to_string())?;
            for c in &panel.cells {
                let col = status_colour(&c.status);
                let (x, y) = (c.col as f64, c.row as f64);
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(x + 0.03, y + 0.03), (x + 0.97, y + 0.97)],
                        col.filled(),
                    )))
                    .map_err(|e| e.to_string())?;
                for (k, line) in c.text.lines().enumerate() {
                    chart
                        .draw_series(std::iter::once(Text::new(
                            line.to_string(),
                            (x + 0.08, y + 0.8 - 0.22 * k as f64),
                            ("sans-serif", 11).into_font(),
                        )))
                        .map_err(|e| e.to_string())?;
                }
            }
        }
        Ok(())
    })
}

/// One point of a boundary curve: the largest passing dt at a speed of sound, and the class
/// of the failure just above it (None: nothing failed up to the search's ceiling).
#[derive(Debug, Clone)]
pub struct BoundaryPoint {
    /// Speed of sound (m/s).
    pub c: f64,
    /// Largest passing dt (s).
    pub dt: f64,
    /// `blow_up`, `accuracy_limit` or `kappa_refused`.
    pub class: Option<String>,
}

/// One curve of a boundary chart (a method setting's stable or accurate boundary).
#[derive(Debug, Clone)]
pub struct BoundaryCurve {
    /// Legend name.
    pub name: String,
    /// Dashed (the accuracy boundary) or solid (the stability boundary).
    pub dashed: bool,
    /// Points (c, dt).
    pub points: Vec<BoundaryPoint>,
    /// A dt that does not depend on c (IISPH), drawn as a horizontal line.
    pub level: Option<f64>,
}

/// A reference line dt = cdt / c.
#[derive(Debug, Clone)]
pub struct RefLine {
    /// Legend name.
    pub name: String,
    /// c·dt (m).
    pub cdt: f64,
}

/// A labelled point (the paper's claim).
#[derive(Debug, Clone)]
pub struct BoundaryMark {
    /// Speed of sound (m/s).
    pub c: f64,
    /// dt (s).
    pub dt: f64,
    /// Label.
    pub label: String,
}

/// The marker of a boundary point by the class of the failure above it: a filled circle for
/// `blow_up`, a filled triangle for `accuracy_limit`, a cross for `kappa_refused`, a ring
/// where nothing failed.
fn class_marker<DB: DrawingBackend>(
    q: (f64, f64),
    class: Option<&str>,
    col: RGBColor,
) -> DynElement<'static, DB, (f64, f64)> {
    match class {
        Some("blow_up") => Circle::new(q, 5, col.filled()).into_dyn(),
        Some("accuracy_limit") => TriangleMarker::new(q, 7, col.filled()).into_dyn(),
        Some("kappa_refused") => Cross::new(q, 6, col.stroke_width(2)).into_dyn(),
        _ => Circle::new(q, 5, col.stroke_width(2)).into_dyn(),
    }
}

/// Largest stable dt against c, log-log: a colour per setting (curves in pairs: stable
/// solid, accurate dashed), markers by failure class, reference lines dt = cdt/c in black
/// (dashed) and grey, the marks as black diamonds with their labels.
pub fn write_boundary_png(
    path: &Path,
    title: &str,
    curves: &[BoundaryCurve],
    lines: &[RefLine],
    marks: &[BoundaryMark],
    c_range: &[f64],
) -> Result<u64> {
    let cs: Vec<f64> = c_range
        .iter()
        .copied()
        .chain(marks.iter().map(|m| m.c))
        .collect();
    let xr = log_range(cs.iter().copied());
    let (c_lo, c_hi) = (10f64.powf(xr.start), 10f64.powf(xr.end));
    let dts = curves
        .iter()
        .flat_map(|c| c.points.iter().map(|p| p.dt).chain(c.level))
        .chain(marks.iter().map(|m| m.dt))
        .chain(lines.iter().flat_map(|l| [l.cdt / c_lo, l.cdt / c_hi]));
    let yr = log_range(dts);
    render_png(path, (1100, 800), |root| {
        let mut chart = ChartBuilder::on(root)
            .caption(title, ("sans-serif", 17))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(75)
            .build_cartesian_2d(xr.clone(), yr.clone())
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc("speed of sound c (m/s)")
            .y_desc("largest stable time step δt (s)")
            .x_label_formatter(&|v| format!("{:.3}", 10f64.powf(*v)))
            .y_label_formatter(&|v| format!("{:.2e}", 10f64.powf(*v)))
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(|e| e.to_string())?;
        let (x0, x1) = (xr.start, xr.end);
        for (k, l) in lines.iter().enumerate() {
            let pts = vec![lg((c_lo, l.cdt / c_lo)), lg((c_hi, l.cdt / c_hi))];
            let col = if k == 0 {
                BLACK
            } else {
                RGBColor(130, 130, 130)
            };
            chart
                .draw_series(DashedLineSeries::new(pts, 8, 5, col.stroke_width(2)))
                .map_err(|e| e.to_string())?
                .label(l.name.clone())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x - 10, y), (x + 10, y)], col.stroke_width(2))
                });
        }
        for (k, cv) in curves.iter().enumerate() {
            let col = PALETTE[(k / 2) % PALETTE.len()];
            let mut pts: Vec<&BoundaryPoint> = cv.points.iter().collect();
            pts.sort_by(|a, b| a.c.total_cmp(&b.c));
            let mut line: Vec<(f64, f64)> = pts.iter().map(|p| lg((p.c, p.dt))).collect();
            if let Some(dt) = cv.level {
                line = vec![(x0, dt.log10()), (x1, dt.log10())];
            }
            if line.is_empty() {
                continue;
            }
            let style = col.stroke_width(if cv.dashed { 1 } else { 2 });
            let drawn = if cv.dashed {
                chart.draw_series(DashedLineSeries::new(line.clone(), 6, 4, style))
            } else {
                chart.draw_series(LineSeries::new(line.clone(), style))
            }
            .map_err(|e| e.to_string())?;
            if !cv.dashed {
                drawn.label(cv.name.clone()).legend(move |(x, y)| {
                    PathElement::new(vec![(x - 10, y), (x + 10, y)], col.stroke_width(2))
                });
            }
            chart
                .draw_series(
                    pts.iter()
                        .map(|p| class_marker(lg((p.c, p.dt)), p.class.as_deref(), col)),
                )
                .map_err(|e| e.to_string())?;
        }
        for (class, text) in [
            (Some("blow_up"), "● blow-up just above"),
            (Some("accuracy_limit"), "▲ accuracy limit just above"),
            (Some("kappa_refused"), "✕ κ refusal just above"),
            (None, "○ nothing failed up to 1/fps"),
        ] {
            chart
                .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
                .map_err(|e| e.to_string())?
                .label(text)
                .legend(move |(x, y)| match class {
                    Some("blow_up") => Circle::new((x, y), 5, BLACK.filled()).into_dyn(),
                    Some("accuracy_limit") => {
                        TriangleMarker::new((x, y), 7, BLACK.filled()).into_dyn()
                    }
                    Some(_) => Cross::new((x, y), 6, BLACK.stroke_width(2)).into_dyn(),
                    None => Circle::new((x, y), 5, BLACK.stroke_width(2)).into_dyn(),
                });
        }
        chart
            .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
            .map_err(|e| e.to_string())?
            .label("dashed: largest accurate δt where below the stable one")
            .legend(|(x, y)| PathElement::new(vec![(x - 10, y), (x + 10, y)], BLACK));
        for m in marks {
            let q = lg((m.c, m.dt));
            chart
                .draw_series([
                    Polygon::new(
                        vec![
                            (q.0 - 0.012, q.1),
                            (q.0, q.1 + 0.025),
                            (q.0 + 0.012, q.1),
                            (q.0, q.1 - 0.025),
                        ],
                        BLACK.filled(),
                    )
                    .into_dyn(),
                    Text::new(
                        m.label.clone(),
                        (q.0 + 0.02, q.1),
                        ("sans-serif", 13).into_font(),
                    )
                    .into_dyn(),
                ])
                .map_err(|e| e.to_string())?;
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerLeft)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 13))
            .draw()
            .map_err(|e| e.to_string())?;
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(cost: f64, error: f64, series: &str) -> CostPoint {
        CostPoint {
            cost,
            error,
            series: series.to_string(),
            label: format!("{series} {cost}"),
        }
    }

    /// Each series' dots are drawn in its palette colour: two points of each of three series,
    /// far apart, plus the legend's dot, give three filled dots per colour (a filled dot of
    /// radius 5 is 81 pixels; the front's labels cover part of the dots they start at:
    /// measured 186, 243 and 243 pixels, deterministic with the bundled font).
    #[test]
    fn every_series_is_drawn_in_its_colour() {
        let points = [
            point(1.0, 0.5, "a"),
            point(10.0, 0.05, "a"),
            point(3.0, 2.0, "b"),
            point(30.0, 1.0, "b"),
            point(2.0, 4.0, "c"),
            point(20.0, 3.0, "c"),
        ];
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("pareto.png");
        write_pareto_png(&path, "t", "cost", "error", &points).unwrap();
        let img = image::open(&path).unwrap().to_rgb8();
        assert_eq!(img.dimensions(), (1000, 700));
        let counts: Vec<usize> = PALETTE[..3]
            .iter()
            .map(|c| img.pixels().filter(|p| p.0 == [c.0, c.1, c.2]).count())
            .collect();
        eprintln!("pixels per series colour {counts:?}");
        for ((s, n), least) in ["a", "b", "c"].iter().zip(&counts).zip([180, 240, 240]) {
            assert!(*n >= least, "series {s}: {n} pixels of its colour");
        }
        assert_eq!(pareto_front(&points), vec![0, 1]);
    }
}
