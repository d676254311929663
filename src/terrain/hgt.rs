//! SRTM .hgt tiles: raw big-endian int16, 1201² (3″) or 3601² (1″), void = −32768, rows
//! north first. The tile's south-west corner comes from the file name (`N47E009.hgt`).

use std::path::Path;

use super::heightmap::{Crs, Heightmap};
use crate::{Error, Result};

/// Parse `N47E009` → (lat 47, lon 9) from a file name.
pub fn corner_from_name(path: &Path) -> Option<(f64, f64)> {
    let stem = path.file_stem()?.to_str()?.to_ascii_uppercase();
    let b = stem.as_bytes();
    if b.len() < 7 {
        return None;
    }
    let lat_sign = match b[0] {
        b'N' => 1.0,
        b'S' => -1.0,
        _ => return None,
    };
    let lat: f64 = stem.get(1..3)?.parse().ok()?;
    let lon_sign = match b[3] {
        b'E' => 1.0,
        b'W' => -1.0,
        _ => return None,
    };
    let lon: f64 = stem.get(4..7)?.parse().ok()?;
    Some((lat_sign * lat, lon_sign * lon))
}

/// Read an .hgt tile.
pub fn read(path: &Path) -> Result<Heightmap> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    let n = match bytes.len() {
        l if l == 1201 * 1201 * 2 => 1201,
        l if l == 3601 * 3601 * 2 => 3601,
        l => {
            return Err(Error::input(
                path,
                "",
                format!(
                    "an SRTM .hgt tile must be 2,884,802 bytes (1201² samples) or 25,934,402 bytes (3601²); this one has {l}"
                ),
                "use an unmodified SRTM tile, or convert the DEM to GeoTIFF or .asc",
            ))
        }
    };
    let (lat, lon) = corner_from_name(path).ok_or_else(|| {
        Error::input(
            path,
            "file name",
            "cannot read the tile's corner from the name",
            "name the tile like N47E009.hgt (south-west corner latitude then longitude)",
        )
    })?;
    let values: Vec<f32> = bytes
        .chunks_exact(2)
        .map(|c| i16::from_be_bytes([c[0], c[1]]) as f32)
        .collect();
    let mut h = Heightmap::from_north_up(n, n, &values, |v| v == -32768.0);
    let step = 1.0 / (n - 1) as f64;
    h.dx = step;
    h.dy = step;
    h.x0 = lon;
    h.y0 = lat;
    h.crs = Crs::Geographic;
    Ok(h)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names() {
        assert_eq!(
            corner_from_name(Path::new("a/N47E009.hgt")),
            Some((47.0, 9.0))
        );
        assert_eq!(
            corner_from_name(Path::new("s12w077.hgt")),
            Some((-12.0, -77.0))
        );
        assert_eq!(corner_from_name(Path::new("dem.hgt")), None);
    }
}
