//! `pcsph scene preview`: a top-down picture of a scene before it runs: the terrain
//! colour-coded by height with hillshade, the water blocks (blue) and the domain (red)
//! outlined, labelled with the bundled font.

use std::path::Path;

use plotters::prelude::*;

use crate::error::{Error, Result};
use crate::export::png2d::render_png;
use crate::scene::{BoundarySpec, Setup};
use crate::terrain::Heightmap;

/// Colour of normalised height `t` in [0, 1]: green lowlands → brown → grey → white peaks.
fn terrain_colour(t: f64) -> (f64, f64, f64) {
    let stops = [
        (0.0, (70.0, 130.0, 60.0)),
        (0.35, (150.0, 170.0, 90.0)),
        (0.65, (150.0, 110.0, 70.0)),
        (0.85, (160.0, 160.0, 160.0)),
        (1.0, (250.0, 250.0, 250.0)),
    ];
    let t = t.clamp(0.0, 1.0);
    for w in stops.windows(2) {
        let ((a, ca), (b, cb)) = (w[0], w[1]);
        if t <= b {
            let s = (t - a) / (b - a);
            return (
                ca.0 + s * (cb.0 - ca.0),
                ca.1 + s * (cb.1 - ca.1),
                ca.2 + s * (cb.2 - ca.2),
            );
        }
    }
    stops[4].1
}

/// Write the preview PNG of `setup` to `out` (`size` in pixels). Returns the file size.
pub fn write_preview(setup: &Setup, out: &Path, size: (u32, u32)) -> Result<u64> {
    let dim = setup.params.dim;
    let mut maps: Vec<Heightmap> = Vec::new();
    for b in &setup.boundaries {
        if let BoundarySpec::Terrain(t) = b {
            maps.push(t.heightmap(&setup.dir)?.0);
        }
    }
    if dim != 3 && !maps.is_empty() {
        return Err(Error::input(
            &setup.path,
            "dim",
            "a terrain preview needs a 3D scene",
            "set dim = 3",
        ));
    }
    // View: the union of the terrain and the domain, x east, y north (2D scenes: x, y up).
    let (mut lo, mut hi) = (
        [setup.domain.0.x as f64, setup.domain.0.y as f64],
        [setup.domain.1.x as f64, setup.domain.1.y as f64],
    );
    let (mut zlo, mut zhi) = (f64::INFINITY, f64::NEG_INFINITY);
    for hm in &maps {
        let (ex, ey) = hm.extent();
        lo = [lo[0].min(hm.x0), lo[1].min(hm.y0)];
        hi = [hi[0].max(hm.x0 + ex), hi[1].max(hm.y0 + ey)];
        if let Some((a, b)) = hm.z_range() {
            zlo = zlo.min(a as f64);
            zhi = zhi.max(b as f64);
        }
    }
    let (w, h) = size;
    let (top, margin) = (50i32, 30i32);
    let (pw, ph) = (
        (w as i32 - 2 * margin).max(10),
        (h as i32 - top - margin).max(10),
    );
    let scale = ((hi[0] - lo[0]) / pw as f64)
        .max((hi[1] - lo[1]) / ph as f64)
        .max(1e-9);
    let ox = margin as f64 + 0.5 * (pw as f64 - (hi[0] - lo[0]) / scale);
    let oy = top as f64 + 0.5 * (ph as f64 + (hi[1] - lo[1]) / scale);
    let to_px = |x: f64, y: f64| -> (i32, i32) {
        (
            (ox + (x - lo[0]) / scale).round() as i32,
            (oy - (y - lo[1]) / scale).round() as i32,
        )
    };
    let title = format!(
        "{}: top view{}",
        setup.name,
        if zhi > zlo {
            format!(", terrain z {zlo:.2} .. {zhi:.2} m")
        } else {
            String::new()
        }
    );
    let (dlo, dhi) = setup.domain;
    let fluids = setup.fluids.clone();
    render_png(out, size, |root| {
        let e = |e: DrawingAreaErrorKind<_>| e.to_string();
        if let Some(hm) = maps.first() {
            let (ex, ey) = hm.extent();
            let (l, d) = ((-1.0f64, 1.0, 1.4), hm.dx.min(hm.dy));
            let ln = (l.0 * l.0 + l.1 * l.1 + l.2 * l.2).sqrt();
            let (x0p, y1p) = to_px(hm.x0, hm.y0 + ey);
            let (x1p, y0p) = to_px(hm.x0 + ex, hm.y0);
            for py in y1p.max(0)..=y0p.min(h as i32 - 1) {
                for px in x0p.max(0)..=x1p.min(w as i32 - 1) {
                    let x = lo[0] + (px as f64 - ox) * scale;
                    let y = lo[1] + (oy - py as f64) * scale;
                    let z = hm.height(x, y) as f64;
                    let gx = (hm.height(x + d, y) as f64 - hm.height(x - d, y) as f64) / (2.0 * d);
                    let gy = (hm.height(x, y + d) as f64 - hm.height(x, y - d) as f64) / (2.0 * d);
                    let nn = (gx * gx + gy * gy + 1.0).sqrt();
                    let shade = ((-gx * l.0 - gy * l.1 + l.2) / (nn * ln)).clamp(0.0, 1.0);
                    let (r, g, b) = terrain_colour((z - zlo) / (zhi - zlo).max(1e-12));
                    let k = 0.35 + 0.65 * shade;
                    root.draw_pixel(
                        (px, py),
                        &RGBColor((r * k) as u8, (g * k) as u8, (b * k) as u8),
                    )
                    .map_err(e)?;
                }
            }
        }
        let water = RGBColor(30, 90, 230);
        for f in &fluids {
            let a = to_px(f.min.x as f64, f.max.y as f64);
            let b = to_px(f.max.x as f64, f.min.y as f64);
            root.draw(&Rectangle::new([a, b], water.mix(0.35).filled()))
                .map_err(e)?;
            root.draw(&Rectangle::new([a, b], water.stroke_width(3)))
                .map_err(e)?;
        }
        let a = to_px(dlo.x as f64, dhi.y as f64);
        let b = to_px(dhi.x as f64, dlo.y as f64);
        root.draw(&Rectangle::new([a, b], RED.stroke_width(2)))
            .map_err(e)?;
        let font = ("sans-serif", 18).into_font().color(&BLACK);
        let small = ("sans-serif", 13).into_font().color(&BLACK);
        root.draw(&Text::new(title.clone(), (margin, 8), font))
            .map_err(e)?;
        root.draw(&Rectangle::new(
            [(margin, 32), (margin + 14, 44)],
            water.filled(),
        ))
        .map_err(e)?;
        root.draw(&Text::new(
            "water".to_string(),
            (margin + 18, 31),
            small.clone(),
        ))
        .map_err(e)?;
        root.draw(&Rectangle::new(
            [(margin + 80, 32), (margin + 94, 44)],
            RED.stroke_width(2),
        ))
        .map_err(e)?;
        root.draw(&Text::new(
            format!(
                "domain x {:.2}..{:.2}  y {:.2}..{:.2}{} m",
                dlo.x,
                dhi.x,
                dlo.y,
                dhi.y,
                if dim == 3 {
                    format!("  z {:.2}..{:.2}", dlo.z, dhi.z)
                } else {
                    String::new()
                }
            ),
            (margin + 98, 31),
            small.clone(),
        ))
        .map_err(e)?;
        let (sx, sy) = to_px(lo[0], lo[1]);
        root.draw(&Text::new(
            format!("({:.1}, {:.1})", lo[0], lo[1]),
            (sx, (sy + 4).min(h as i32 - 16)),
            small.clone(),
        ))
        .map_err(e)?;
        let (ex_, ey_) = to_px(hi[0], hi[1]);
        root.draw(&Text::new(
            format!("({:.1}, {:.1})", hi[0], hi[1]),
            ((ex_ - 80).max(0), (ey_ - 16).max(top - 4)),
            small,
        ))
        .map_err(e)?;
        Ok(())
    })
}
