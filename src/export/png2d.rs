//! 2D PNG plots with plotters and the bundled DejaVu Sans font (no system fonts needed):
//! particle frames coloured by pressure with a colour bar (like Figure 2 of Bao et al. 2009),
//! and velocity segments (like Figure 1). Images are drawn into memory and written
//! atomically.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use glam::Vec3A;
use plotters::prelude::*;
use plotters::style::FontStyle;

use super::frame::{FieldData, FrameSink, FrameView, RunInfo};
use super::io::{create_dir, write_bytes_atomic};
use crate::run_dir::layout::{frame_file, OutputFormat};
use crate::{Error, Result};

static FONT: OnceLock<bool> = OnceLock::new();

/// Register the bundled font as `sans-serif` (once per process); false if it failed.
pub fn register_font() -> bool {
    *FONT.get_or_init(|| {
        plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            include_bytes!("../../assets/DejaVuSans.ttf"),
        )
        .is_ok()
    })
}

fn draw_err(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::io(path, std::io::Error::other(format!("drawing failed: {e}")))
}

/// A blue → cyan → green → yellow → red colour map, `t` in [0, 1].
pub fn colour_map(t: f32) -> RGBColor {
    const STOPS: [[f32; 3]; 5] = [
        [0.0, 0.0, 0.9],
        [0.0, 0.8, 1.0],
        [0.1, 0.9, 0.2],
        [1.0, 0.9, 0.0],
        [0.9, 0.05, 0.0],
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = t * 4.0;
    let i = (x.floor() as usize).min(3);
    let f = x - i as f32;
    let c = |k: usize| ((STOPS[i][k] * (1.0 - f) + STOPS[i + 1][k] * f) * 255.0) as u8;
    RGBColor(c(0), c(1), c(2))
}

/// Draw into an RGB buffer of `size` with `draw`, then encode as PNG and write atomically.
pub fn render_png(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(
        &DrawingArea<BitMapBackend, plotters::coord::Shift>,
    ) -> std::result::Result<(), String>,
) -> Result<u64> {
    if !register_font() {
        return Err(draw_err(path, "the bundled font could not be loaded"));
    }
    let mut buf = vec![255u8; size.0 as usize * size.1 as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| draw_err(path, e))?;
        draw(&root).map_err(|e| draw_err(path, e))?;
        root.present().map_err(|e| draw_err(path, e))?;
    }
    let img = image::RgbImage::from_raw(size.0, size.1, buf)
        .ok_or_else(|| draw_err(path, "image buffer size"))?;
    let mut bytes = Vec::new();
    img.write_to(
        &mut std::io::Cursor::new(&mut bytes),
        image::ImageFormat::Png,
    )
    .map_err(|e| draw_err(path, e))?;
    write_bytes_atomic(path, &bytes)
}

/// Axis ranges with equal scale in x and y that fit `lo..hi` into a plot of `w × h` pixels.
/// Axes labelled in metres, no grid lines (both 2D plots).
fn draw_xy_axes<DB: DrawingBackend>(
    chart: &mut ChartContext<
        '_,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf32, plotters::coord::types::RangedCoordf32>,
    >,
) -> std::result::Result<(), String> {
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .label_style(("sans-serif", 12))
        .draw()
        .map_err(|e| e.to_string())
}

fn equal_ranges(
    lo: Vec3A,
    hi: Vec3A,
    w: u32,
    h: u32,
) -> (std::ops::Range<f32>, std::ops::Range<f32>) {
    let (sx, sy) = ((hi.x - lo.x).max(1e-6), (hi.y - lo.y).max(1e-6));
    let scale = (sx / w.max(1) as f32).max(sy / h.max(1) as f32);
    let (cx, cy) = ((lo.x + hi.x) / 2.0, (lo.y + hi.y) / 2.0);
    let (hx, hy) = (scale * w as f32 / 2.0, scale * h as f32 / 2.0);
    (cx - hx..cx + hx, cy - hy..cy + hy)
}

/// Plot a 2D frame: particles as dots coloured by the `pressure` field, with a colour bar.
/// `range` fixes the colour-bar range (Pa); `None` uses the frame's min and max.
pub fn write_pressure_png(
    path: &Path,
    frame: &FrameView,
    domain: (Vec3A, Vec3A),
    spacing: f32,
    size: [u32; 2],
    range: Option<[f32; 2]>,
) -> Result<u64> {
    frame.validate(path)?;
    let Some(FieldData::Scalar(p)) = frame.field("pressure") else {
        return Err(Error::input(
            path,
            "[output] fields",
            "the png plot colours particles by pressure, but the frame has no pressure field",
            "add \"pressure\" to [output] fields",
        ));
    };
    let [lo_p, hi_p] = range.unwrap_or_else(|| {
        let finite = p.iter().copied().filter(|x| x.is_finite());
        let lo = finite.clone().fold(f32::INFINITY, f32::min);
        let hi = finite.fold(f32::NEG_INFINITY, f32::max);
        if lo.is_finite() && hi > lo {
            [lo, hi]
        } else if lo.is_finite() {
            [lo, lo + 1.0]
        } else {
            [0.0, 1.0]
        }
    });
    let title = format!(
        "t = {:.3} s   ({} particles)",
        frame.time,
        frame.positions.len()
    );
    render_png(path, (size[0], size[1]), |root| {
        let bar_w = 110.min(size[0] / 4);
        let (plot, bar) = root.split_horizontally(size[0] - bar_w);
        let (pw, ph) = plot.dim_in_pixel();
        let (xr, yr) = equal_ranges(
            domain.0,
            domain.1,
            pw.saturating_sub(70),
            ph.saturating_sub(70),
        );
        let mut chart = ChartBuilder::on(&plot)
            .caption(&title, ("sans-serif", 18))
            .margin(8)
            .x_label_area_size(35)
            .y_label_area_size(45)
            .build_cartesian_2d(xr.clone(), yr)
            .map_err(|e| e.to_string())?;
        draw_xy_axes(&mut chart)?;
        let px_per_m = chart.plotting_area().dim_in_pixel().0 as f32 / (xr.end - xr.start);
        let r = ((0.5 * spacing * px_per_m).round() as i32).clamp(1, 8);
        let span = hi_p - lo_p;
        chart
            .draw_series(frame.positions.iter().zip(p).map(|(x, &pv)| {
                let c = colour_map((pv - lo_p) / span);
                Circle::new((x.x, x.y), r, c.filled())
            }))
            .map_err(|e| e.to_string())?;
        draw_colour_bar(&bar, lo_p, hi_p)
    })
}

fn draw_colour_bar(
    area: &DrawingArea<BitMapBackend, plotters::coord::Shift>,
    lo: f32,
    hi: f32,
) -> std::result::Result<(), String> {
    let e = |e: DrawingAreaErrorKind<_>| e.to_string();
    let (w, h) = area.dim_in_pixel();
    let (top, bottom) = (40i32, h as i32 - 45);
    let (x0, x1) = (10i32, 30i32.min(w as i32));
    let n = (bottom - top).max(1);
    for k in 0..n {
        let t = 1.0 - k as f32 / n as f32;
        area.draw(&Rectangle::new(
            [(x0, top + k), (x1, top + k + 1)],
            colour_map(t).filled(),
        ))
        .map_err(e)?;
    }
    area.draw(&Rectangle::new(
        [(x0, top), (x1, bottom)],
        BLACK.stroke_width(1),
    ))
    .map_err(e)?;
    let style = ("sans-serif", 12).into_font().color(&BLACK);
    for k in 0..=4 {
        let t = k as f32 / 4.0;
        let y = bottom - (t * (bottom - top) as f32) as i32;
        area.draw(&PathElement::new(vec![(x1, y), (x1 + 4, y)], BLACK))
            .map_err(e)?;
        let dec = if hi - lo >= 100.0 {
            0
        } else if hi - lo >= 1.0 {
            2
        } else {
            4
        };
        area.draw(&Text::new(
            format!("{:.dec$}", lo + t * (hi - lo)),
            (x1 + 6, y - 6),
            style.clone(),
        ))
        .map_err(e)?;
    }
    area.draw(&Text::new("p (Pa)", (x0, top - 25), style))
        .map_err(e)?;
    Ok(())
}

/// Plot velocity as line segments from each particle (a dot) along its velocity, scaled so the
/// longest segment is 5% of the larger extent (like Figure 1 of the paper). 800 × 800 pixels.
pub fn plot_velocity_segments(
    path: &Path,
    positions: &[Vec3A],
    velocities: &[Vec3A],
    title: &str,
) -> Result<u64> {
    if positions.len() != velocities.len() {
        return Err(Error::input(
            path,
            "velocity plot",
            format!(
                "{} positions but {} velocities",
                positions.len(),
                velocities.len()
            ),
            "pass one velocity per particle",
        ));
    }
    let finite = |v: &Vec3A| v.is_finite();
    let (mut lo, mut hi) = (Vec3A::splat(f32::INFINITY), Vec3A::splat(f32::NEG_INFINITY));
    for p in positions.iter().filter(|p| finite(p)) {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    if !lo.is_finite() {
        lo = Vec3A::ZERO;
        hi = Vec3A::ONE;
    }
    let ext = (hi - lo).max_element().max(1e-6);
    let pad = Vec3A::splat(0.08 * ext);
    let vmax = velocities
        .iter()
        .filter(|v| finite(v))
        .map(|v| v.length())
        .fold(0.0f32, f32::max);
    let scale = if vmax > 0.0 { 0.05 * ext / vmax } else { 0.0 };
    let size = (800u32, 800u32);
    let caption = format!("{title}   (max |v| = {vmax:.3e} m/s)");
    render_png(path, size, |root| {
        let (xr, yr) = equal_ranges(lo - pad, hi + pad, size.0 - 70, size.1 - 80);
        let mut chart = ChartBuilder::on(root)
            .caption(&caption, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(50)
            .build_cartesian_2d(xr, yr)
            .map_err(|e| e.to_string())?;
        draw_xy_axes(&mut chart)?;
        let ok = |i: &usize| finite(&positions[*i]) && finite(&velocities[*i]);
        chart
            .draw_series((0..positions.len()).filter(ok).map(|i| {
                let (p, v) = (positions[i], positions[i] + velocities[i] * scale);
                PathElement::new(vec![(p.x, p.y), (v.x, v.y)], BLUE.stroke_width(1))
            }))
            .map_err(|e| e.to_string())?;
        chart
            .draw_series(
                (0..positions.len())
                    .filter(ok)
                    .map(|i| Circle::new((positions[i].x, positions[i].y), 1, BLACK.filled())),
            )
            .map_err(|e| e.to_string())?;
        Ok(())
    })
}

/// The 2D pressure-plot sink: `png/frame_NNNNN.png`.
pub struct PngSink {
    out_dir: PathBuf,
    domain: (Vec3A, Vec3A),
    spacing: f32,
    size: [u32; 2],
    range: Option<[f32; 2]>,
}

impl PngSink {
    /// A sink for `info` (domain, spacing) with the image size and colour range of `spec`.
    pub fn new(spec: &super::spec::OutputSpec, info: &RunInfo) -> Self {
        PngSink {
            out_dir: info.out_dir.clone(),
            domain: info.domain,
            spacing: info.spacing,
            size: spec.png_size,
            range: spec.pressure_range,
        }
    }
}

impl FrameSink for PngSink {
    fn begin(&mut self, _info: &RunInfo) -> Result<()> {
        create_dir(&self.out_dir.join(OutputFormat::Png.dir()))
    }

    fn frame(&mut self, frame: &FrameView) -> Result<Vec<String>> {
        let rel = frame_file(OutputFormat::Png, frame.index);
        write_pressure_png(
            &self.out_dir.join(&rel),
            frame,
            self.domain,
            self.spacing,
            self.size,
            self.range,
        )?;
        Ok(vec![rel])
    }

    fn finish(&mut self) -> Result<()> {
        Ok(())
    }
}
