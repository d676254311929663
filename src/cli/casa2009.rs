//! `pcsph casa2009`: the obstacle of the paper's experiment 6, generated reproducibly: a text
//! (default "CASA 2009") rasterised from a built-in 5×7 pixel font as raised blocks on a flat
//! floor, written as an ESRI ASCII heightmap (`.asc`, rows north first, sample centres at
//! `cell/2 + i·cell`).
//!
//! Defaults (what `scenes/casa2009.toml` and `terrains/casa2009.asc` use): a 1.6 m × 0.5 m
//! floor at z = 0 sampled every 0.01 m; font pixels of 0.02 m (2 × 2 samples), glyphs 5 pixels
//! wide with 1 pixel between them, letters 0.06 m high; the text starts at x = 0.30 m and is
//! centred in y (so it reads left to right along +x in the top-down shot).

use std::path::PathBuf;

use clap::Args;

use pcsph::{Error, Result};

/// Arguments of `pcsph casa2009`.
#[derive(Debug, Args)]
pub struct Casa2009Args {
    /// Output heightmap (.asc).
    #[arg(long)]
    pub out: PathBuf,
    /// Text to rasterise (A–Z, 0–9, space).
    #[arg(long, default_value = "CASA 2009")]
    pub text: String,
}

/// Layout of the heightmap (all in metres).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Layout {
    /// Floor size [x, y].
    pub size: [f64; 2],
    /// Sample spacing.
    pub cell: f64,
    /// Font pixel size.
    pub pixel: f64,
    /// Letter height above the floor.
    pub height: f64,
    /// x where the text starts.
    pub x0: f64,
}

impl Default for Layout {
    fn default() -> Self {
        Layout {
            size: [1.6, 0.5],
            cell: 0.01,
            pixel: 0.02,
            height: 0.06,
            x0: 0.30,
        }
    }
}

/// The 5×7 glyph of `ch` (rows top first, bit 4 = leftmost column), None if unknown.
pub fn glyph(ch: char) -> Option<[u8; 7]> {
    Some(match ch.to_ascii_uppercase() {
        ' ' => [0; 7],
        'A' => [0x0E, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11],
        'B' => [0x1E, 0x11, 0x11, 0x1E, 0x11, 0x11, 0x1E],
        'C' => [0x0E, 0x11, 0x10, 0x10, 0x10, 0x11, 0x0E],
        'D' => [0x1E, 0x11, 0x11, 0x11, 0x11, 0x11, 0x1E],
        'E' => [0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x1F],
        'F' => [0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x10],
        'G' => [0x0E, 0x11, 0x10, 0x17, 0x11, 0x11, 0x0F],
        'H' => [0x11, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11],
        'I' => [0x0E, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E],
        'J' => [0x07, 0x02, 0x02, 0x02, 0x02, 0x12, 0x0C],
        'K' => [0x11, 0x12, 0x14, 0x18, 0x14, 0x12, 0x11],
        'L' => [0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1F],
        'M' => [0x11, 0x1B, 0x15, 0x15, 0x11, 0x11, 0x11],
        'N' => [0x11, 0x11, 0x19, 0x15, 0x13, 0x11, 0x11],
        'O' => [0x0E, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E],
        'P' => [0x1E, 0x11, 0x11, 0x1E, 0x10, 0x10, 0x10],
        'Q' => [0x0E, 0x11, 0x11, 0x11, 0x15, 0x12, 0x0D],
        'R' => [0x1E, 0x11, 0x11, 0x1E, 0x14, 0x12, 0x11],
        'S' => [0x0F, 0x10, 0x10, 0x0E, 0x01, 0x01, 0x1E],
        'T' => [0x1F, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04],
        'U' => [0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E],
        'V' => [0x11, 0x11, 0x11, 0x11, 0x11, 0x0A, 0x04],
        'W' => [0x11, 0x11, 0x11, 0x15, 0x15, 0x15, 0x0A],
        'X' => [0x11, 0x11, 0x0A, 0x04, 0x0A, 0x11, 0x11],
        'Y' => [0x11, 0x11, 0x0A, 0x04, 0x04, 0x04, 0x04],
        'Z' => [0x1F, 0x01, 0x02, 0x04, 0x08, 0x10, 0x1F],
        '0' => [0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E],
        '1' => [0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E],
        '2' => [0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F],
        '3' => [0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E],
        '4' => [0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02],
        '5' => [0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E],
        '6' => [0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E],
        '7' => [0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08],
        '8' => [0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E],
        '9' => [0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C],
        _ => return None,
    })
}

/// Whether font pixel (column `px` from the left of the text, row `py` from the top) is set.
fn pixel_on(glyphs: &[[u8; 7]], px: i64, py: i64) -> bool {
    if px < 0 || !(0..7).contains(&py) {
        return false;
    }
    let (g, c) = ((px / 6) as usize, px % 6);
    c < 5 && g < glyphs.len() && glyphs[g][py as usize] & (0x10 >> c) != 0
}

/// The heightmap text (.asc) of `text` with layout `l`.
pub fn heightmap_asc(text: &str, l: &Layout) -> Result<String> {
    let glyphs = text
        .chars()
        .map(|c| {
            glyph(c).ok_or_else(|| {
                Error::input(
                    "--text",
                    "",
                    format!("no glyph for '{c}'"),
                    "use letters A-Z, digits and spaces",
                )
            })
        })
        .collect::<Result<Vec<_>>>()?;
    let nx = (l.size[0] / l.cell).round() as usize;
    let ny = (l.size[1] / l.cell).round() as usize;
    let width = (6 * glyphs.len()).saturating_sub(1) as f64 * l.pixel;
    if l.x0 + width > l.size[0] {
        return Err(Error::input(
            "--text",
            "",
            format!(
                "'{text}' is {width:.3} m long and does not fit the {} m floor",
                l.size[0]
            ),
            "use a shorter text",
        ));
    }
    let y_top = 0.5 * (l.size[1] + 7.0 * l.pixel);
    let mut out = format!(
        "ncols {nx}\nnrows {ny}\nxllcorner 0\nyllcorner 0\ncellsize {}\nNODATA_value -9999\n",
        l.cell
    );
    for row in 0..ny {
        // Row 0 is north (largest y).
        let y = (ny - 1 - row) as f64 * l.cell + 0.5 * l.cell;
        let py = ((y_top - y) / l.pixel).floor() as i64;
        let line: Vec<&str> = (0..nx)
            .map(|i| {
                let x = i as f64 * l.cell + 0.5 * l.cell;
                let px = ((x - l.x0) / l.pixel).floor() as i64;
                if x >= l.x0 && pixel_on(&glyphs, px, py) {
                    "1"
                } else {
                    "0"
                }
            })
            .collect();
        out += &line.join(" ").replace('1', &format!("{}", l.height));
        out.push('\n');
    }
    Ok(out)
}

/// Run `pcsph casa2009`.
pub fn run(a: &Casa2009Args) -> Result<()> {
    let text = heightmap_asc(&a.text, &Layout::default())?;
    if let Some(d) = a.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(d).map_err(|e| Error::io(d, e))?;
    }
    std::fs::write(&a.out, text).map_err(|e| Error::io(&a.out, e))?;
    eprintln!("wrote {} ('{}')", a.out.display(), a.text);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_is_rasterised_inside_the_floor() {
        let t = heightmap_asc("CASA 2009", &Layout::default()).unwrap();
        let hm = pcsph::terrain::asc::parse(&t, std::path::Path::new("c.asc")).unwrap();
        assert_eq!((hm.nx, hm.ny), (160, 50));
        let raised = hm.z.iter().filter(|&&z| z > 0.0).count();
        // Every font pixel covers 2 × 2 samples.
        let pixels: u32 = "CASA 2009"
            .chars()
            .map(|c| {
                glyph(c)
                    .unwrap()
                    .iter()
                    .map(|r| r.count_ones())
                    .sum::<u32>()
            })
            .sum();
        assert_eq!(raised, 4 * pixels as usize);
        assert!(heightmap_asc("CASA 2009 TOO LONG TEXT HERE", &Layout::default()).is_err());
        assert!(heightmap_asc("ç", &Layout::default()).is_err());
    }
}
