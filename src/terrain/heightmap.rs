//! The one heightmap type every DEM reader produces.

use serde::{Deserialize, Serialize};

/// What the horizontal coordinates of a DEM are.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Crs {
    /// Longitude/latitude in degrees (cell sizes in degrees until converted).
    Geographic,
    /// A projected CRS in metres (e.g. UTM).
    Projected,
    /// Local metric coordinates (e.g. an .asc with xll = yll = 0, a PNG).
    Local,
}

impl std::fmt::Display for Crs {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Crs::Geographic => "geographic (degrees)",
            Crs::Projected => "projected (metres)",
            Crs::Local => "local (metres)",
        })
    }
}

/// A regular grid of elevations in metres.
///
/// Coordinates: x = east, y = north, z = up. Sample `(i, j)` (column i, row j) sits at
/// `(x0 + i·dx, y0 + j·dy)`; **row 0 is the southern edge** (file readers flip the
/// north-up rows of .asc/.tif/.hgt/.png). `z[i + nx·j]`; nodata samples have `valid = false`
/// and an unspecified `z`.
#[derive(Debug, Clone, PartialEq)]
pub struct Heightmap {
    /// Samples per row (west → east).
    pub nx: usize,
    /// Rows (south → north).
    pub ny: usize,
    /// Sample spacing along x (metres, or degrees if `crs` is geographic).
    pub dx: f64,
    /// Sample spacing along y.
    pub dy: f64,
    /// x of column 0 (sample centre).
    pub x0: f64,
    /// y of row 0 (sample centre, southern row).
    pub y0: f64,
    /// Elevations, `z[i + nx·j]`.
    pub z: Vec<f32>,
    /// `false` where the DEM has no data.
    pub valid: Vec<bool>,
    /// Horizontal coordinate kind.
    pub crs: Crs,
}

impl Heightmap {
    /// A heightmap with every sample valid.
    pub fn new(nx: usize, ny: usize, dx: f64, dy: f64, z: Vec<f32>) -> Self {
        assert_eq!(z.len(), nx * ny, "heightmap size");
        Heightmap {
            nx,
            ny,
            dx,
            dy,
            x0: 0.0,
            y0: 0.0,
            valid: vec![true; z.len()],
            z,
            crs: Crs::Local,
        }
    }

    /// Build from rows stored north-first (file order): row 0 of `rows` is the northern edge.
    /// `nodata` marks invalid samples.
    pub fn from_north_up(
        nx: usize,
        ny: usize,
        values: &[f32],
        nodata: impl Fn(f32) -> bool,
    ) -> Self {
        let mut z = vec![0.0f32; nx * ny];
        let mut valid = vec![true; nx * ny];
        for r in 0..ny {
            let j = ny - 1 - r;
            for i in 0..nx {
                let v = values[i + nx * r];
                let ok = !nodata(v) && v.is_finite();
                z[i + nx * j] = if ok { v } else { 0.0 };
                valid[i + nx * j] = ok;
            }
        }
        Heightmap {
            nx,
            ny,
            dx: 1.0,
            dy: 1.0,
            x0: 0.0,
            y0: 0.0,
            z,
            valid,
            crs: Crs::Local,
        }
    }

    /// Index of sample (i, j).
    #[inline]
    pub fn idx(&self, i: usize, j: usize) -> usize {
        i + self.nx * j
    }

    /// Elevation at sample (i, j).
    #[inline]
    pub fn at(&self, i: usize, j: usize) -> f32 {
        self.z[i + self.nx * j]
    }

    /// Number of nodata samples.
    pub fn nodata_count(&self) -> usize {
        self.valid.iter().filter(|v| !**v).count()
    }

    /// (min, max) over valid samples, or None if none is valid.
    pub fn z_range(&self) -> Option<(f32, f32)> {
        let mut r: Option<(f32, f32)> = None;
        for (z, _) in self.z.iter().zip(&self.valid).filter(|(_, v)| **v) {
            r = Some(match r {
                None => (*z, *z),
                Some((lo, hi)) => (lo.min(*z), hi.max(*z)),
            });
        }
        r
    }

    /// Mean over valid samples.
    pub fn z_mean(&self) -> Option<f64> {
        let (mut s, mut n) = (0.0f64, 0usize);
        for (z, _) in self.z.iter().zip(&self.valid).filter(|(_, v)| **v) {
            s += *z as f64;
            n += 1;
        }
        (n > 0).then(|| s / n as f64)
    }

    /// Horizontal extent covered by the samples: `((nx−1)·dx, (ny−1)·dy)`.
    pub fn extent(&self) -> (f64, f64) {
        (
            (self.nx.max(1) - 1) as f64 * self.dx,
            (self.ny.max(1) - 1) as f64 * self.dy,
        )
    }

    /// Bilinear elevation at (x, y) in the map's coordinates, clamped to the map.
    pub fn height(&self, x: f64, y: f64) -> f32 {
        let fx = ((x - self.x0) / self.dx).clamp(0.0, (self.nx - 1) as f64);
        let fy = ((y - self.y0) / self.dy).clamp(0.0, (self.ny - 1) as f64);
        let i = (fx.floor() as usize).min(self.nx.saturating_sub(2));
        let j = (fy.floor() as usize).min(self.ny.saturating_sub(2));
        let (tx, ty) = ((fx - i as f64) as f32, (fy - j as f64) as f32);
        let i1 = (i + 1).min(self.nx - 1);
        let j1 = (j + 1).min(self.ny - 1);
        let (a, b) = (self.at(i, j), self.at(i1, j));
        let (c, d) = (self.at(i, j1), self.at(i1, j1));
        (a * (1.0 - tx) + b * tx) * (1.0 - ty) + (c * (1.0 - tx) + d * tx) * ty
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn north_up_rows_are_flipped() {
        // File order: first row is north.
        let v = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
        let h = Heightmap::from_north_up(3, 2, &v, |z| z == 5.0);
        assert_eq!(h.at(0, 1), 1.0); // north-west
        assert_eq!(h.at(2, 0), 6.0); // south-east
        assert!(!h.valid[h.idx(1, 0)]);
        assert_eq!(h.nodata_count(), 1);
        assert_eq!(h.z_range(), Some((1.0, 6.0)));
    }

    #[test]
    fn bilinear_height() {
        let h = Heightmap::new(2, 2, 1.0, 1.0, vec![0.0, 1.0, 2.0, 3.0]);
        assert!((h.height(0.5, 0.5) - 1.5).abs() < 1e-6);
        assert!((h.height(1.0, 0.0) - 1.0).abs() < 1e-6);
        assert!((h.height(-5.0, 9.0) - 2.0).abs() < 1e-6);
    }
}
