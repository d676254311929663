//! 16-bit grayscale PNG heightmaps. Pixel values 0..65535 map linearly onto a z range that
//! the scene (or the command line) must give; row 0 of the image is the northern edge.

use std::path::Path;

use super::heightmap::{Crs, Heightmap};
use crate::{Error, Result};

/// Read a 16-bit PNG with elevations `z_range.0 + v/65535·(z_range.1 − z_range.0)` and
/// horizontal sample spacing `cell` (metres).
pub fn read(path: &Path, z_range: Option<[f64; 2]>, cell: Option<[f64; 2]>) -> Result<Heightmap> {
    let [lo, hi] = z_range.ok_or_else(|| {
        Error::input(
            path,
            "",
            "a PNG heightmap holds normalised values and needs an elevation range",
            "give z_range = [LO, HI] in the terrain entry (or --z-range LO,HI on the command line)",
        )
    })?;
    let img = image::ImageReader::open(path)
        .map_err(|e| Error::io(path, e))?
        .decode()
        .map_err(|e| {
            Error::input(
                path,
                "",
                format!("cannot decode the PNG ({e})"),
                "give a 16-bit grayscale PNG",
            )
        })?;
    if img.color() != image::ColorType::L16 {
        return Err(Error::input(
            path,
            "",
            format!(
                "the PNG is {:?}, not 16-bit grayscale; 8 bits give only 256 height levels (terraces)",
                img.color()
            ),
            "export the heightmap as a 16-bit grayscale PNG, or use a GeoTIFF",
        ));
    }
    let l16 = img.into_luma16();
    let (w, h) = (l16.width() as usize, l16.height() as usize);
    let scale = ((hi - lo) / 65535.0) as f32;
    let values: Vec<f32> = l16
        .as_raw()
        .iter()
        .map(|v| lo as f32 + *v as f32 * scale)
        .collect();
    let mut hm = Heightmap::from_north_up(w, h, &values, |_| false);
    let [cx, cy] = cell.unwrap_or([1.0, 1.0]);
    hm.dx = cx;
    hm.dy = cy;
    hm.crs = Crs::Local;
    Ok(hm)
}

/// Write a heightmap as a 16-bit grayscale PNG (north row first), mapping `z_range` onto
/// 0..65535 (values outside are clamped; nodata becomes 0).
pub fn write(path: &Path, hm: &Heightmap, z_range: (f32, f32)) -> Result<()> {
    let (lo, hi) = z_range;
    let span = (hi - lo).max(f32::MIN_POSITIVE);
    let img = image::ImageBuffer::<image::Luma<u16>, Vec<u16>>::from_fn(
        hm.nx as u32,
        hm.ny as u32,
        |x, r| {
            let j = hm.ny - 1 - r as usize;
            let k = hm.idx(x as usize, j);
            let v = if hm.valid[k] {
                ((hm.z[k] - lo) / span * 65535.0)
                    .round()
                    .clamp(0.0, 65535.0)
            } else {
                0.0
            };
            image::Luma([v as u16])
        },
    );
    img.save_with_format(path, image::ImageFormat::Png)
        .map_err(|e| {
            Error::input(
                path,
                "",
                format!("cannot write PNG ({e})"),
                "check the output path",
            )
        })
}
