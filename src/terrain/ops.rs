//! Pure heightmap operations: nodata fill, geographic → metric, crop, resample, vertical
//! exaggeration and fit-to-domain. Each returns a new map (or an error naming the problem).

use std::collections::VecDeque;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::heightmap::{Crs, Heightmap};
use crate::{Error, Result};

/// What to do with nodata samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NodataPolicy {
    /// Copy the nearest valid sample (breadth-first, 4-neighbour distance).
    #[default]
    Nearest,
    /// Set every void to the lowest valid elevation (holes become flat floor).
    Lowest,
    /// Refuse a DEM with voids.
    Error,
}

/// Fill nodata samples by `policy`; returns the filled map and how many samples were filled.
pub fn fill_nodata(
    hm: &Heightmap,
    policy: NodataPolicy,
    file: &Path,
) -> Result<(Heightmap, usize)> {
    let n = hm.nodata_count();
    if n == 0 {
        return Ok((hm.clone(), 0));
    }
    let (lo, _) = hm.z_range().ok_or_else(|| {
        Error::input(
            file,
            "",
            "the DEM has no valid sample",
            "give a DEM with elevation data",
        )
    })?;
    let mut out = hm.clone();
    match policy {
        NodataPolicy::Error => {
            return Err(Error::input(
                file,
                "",
                format!("{n} of {} samples are nodata", hm.z.len()),
                "set nodata = \"nearest\" or \"lowest\" in the terrain entry, or crop to the valid area",
            ))
        }
        NodataPolicy::Lowest => {
            for k in 0..out.z.len() {
                if !out.valid[k] {
                    out.z[k] = lo;
                    out.valid[k] = true;
                }
            }
        }
        NodataPolicy::Nearest => {
            let mut q: VecDeque<usize> = (0..hm.z.len()).filter(|&k| hm.valid[k]).collect();
            while let Some(k) = q.pop_front() {
                let (i, j) = (k % hm.nx, k / hm.nx);
                let mut nb = [usize::MAX; 4];
                if i > 0 {
                    nb[0] = k - 1;
                }
                if i + 1 < hm.nx {
                    nb[1] = k + 1;
                }
                if j > 0 {
                    nb[2] = k - hm.nx;
                }
                if j + 1 < hm.ny {
                    nb[3] = k + hm.nx;
                }
                for m in nb.into_iter().filter(|&m| m != usize::MAX) {
                    if !out.valid[m] {
                        out.valid[m] = true;
                        out.z[m] = out.z[k];
                        q.push_back(m);
                    }
                }
            }
        }
    }
    Ok((out, n))
}

/// Metres per degree of latitude and of longitude at latitude `lat` (WGS84 series).
pub fn metres_per_degree(lat_deg: f64) -> (f64, f64) {
    let p = lat_deg.to_radians();
    let lat = 111_132.92 - 559.82 * (2.0 * p).cos() + 1.175 * (4.0 * p).cos();
    let lon = 111_412.84 * p.cos() - 93.5 * (3.0 * p).cos();
    (lat, lon)
}

/// Convert a geographic map to local metres at its central latitude (origin moved to 0, 0).
/// Maps already in metres are returned unchanged.
pub fn to_metric(hm: &Heightmap) -> Heightmap {
    if hm.crs != Crs::Geographic {
        return hm.clone();
    }
    let lat = hm.y0 + 0.5 * (hm.ny - 1) as f64 * hm.dy;
    let (mlat, mlon) = metres_per_degree(lat);
    let mut out = hm.clone();
    out.dx = hm.dx * mlon;
    out.dy = hm.dy * mlat;
    out.x0 = 0.0;
    out.y0 = 0.0;
    out.crs = Crs::Local;
    out
}

/// A crop window.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Crop {
    /// [from, to] along x (east), measured from the first (western) sample.
    pub x: [f64; 2],
    /// [from, to] along y (north), measured from the first (southern) sample.
    pub y: [f64; 2],
    /// `"m"` (distances in the map's units) or `"cells"` (sample indices, inclusive).
    #[serde(default)]
    pub unit: CropUnit,
}

/// Unit of a [`Crop`] window.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CropUnit {
    /// Map units (metres after geographic conversion).
    #[default]
    M,
    /// Sample indices.
    Cells,
}

/// Crop to a window; the result keeps the samples inside it (at least 2 × 2).
pub fn crop(hm: &Heightmap, c: &Crop, file: &Path) -> Result<Heightmap> {
    let to_idx = |v: f64, d: f64, up: bool| -> f64 {
        match c.unit {
            CropUnit::Cells => v,
            CropUnit::M if up => (v / d + 1e-9).floor(),
            CropUnit::M => (v / d - 1e-9).ceil(),
        }
    };
    let i0 = to_idx(c.x[0], hm.dx, false).max(0.0) as usize;
    let i1 = (to_idx(c.x[1], hm.dx, true).min((hm.nx - 1) as f64)).max(0.0) as usize;
    let j0 = to_idx(c.y[0], hm.dy, false).max(0.0) as usize;
    let j1 = (to_idx(c.y[1], hm.dy, true).min((hm.ny - 1) as f64)).max(0.0) as usize;
    if i1 <= i0 || j1 <= j0 {
        return Err(Error::input(
            file,
            "crop",
            format!(
                "window x {:?} y {:?} ({:?}) keeps fewer than 2 x 2 of the {} x {} samples",
                c.x, c.y, c.unit, hm.nx, hm.ny
            ),
            "give from < to inside the map's extent",
        ));
    }
    let (nx, ny) = (i1 - i0 + 1, j1 - j0 + 1);
    let mut out = hm.clone();
    out.nx = nx;
    out.ny = ny;
    out.x0 = hm.x0 + i0 as f64 * hm.dx;
    out.y0 = hm.y0 + j0 as f64 * hm.dy;
    out.z = Vec::with_capacity(nx * ny);
    out.valid = Vec::with_capacity(nx * ny);
    for j in j0..=j1 {
        out.z
            .extend_from_slice(&hm.z[hm.idx(i0, j)..=hm.idx(i1, j)]);
        out.valid
            .extend_from_slice(&hm.valid[hm.idx(i0, j)..=hm.idx(i1, j)]);
    }
    Ok(out)
}

/// Bilinear resample onto sample spacing `cell` (same extent, rounded down to whole cells).
/// A new sample is nodata if any of its four source samples is.
pub fn resample(hm: &Heightmap, cell: f64) -> Heightmap {
    let (ex, ey) = hm.extent();
    let nx = ((ex / cell + 1e-6).floor() as usize + 1).max(2);
    let ny = ((ey / cell + 1e-6).floor() as usize + 1).max(2);
    let mut z = Vec::with_capacity(nx * ny);
    let mut valid = Vec::with_capacity(nx * ny);
    for j in 0..ny {
        let fy = (j as f64 * cell / hm.dy).min((hm.ny - 1) as f64);
        let jb = (fy.floor() as usize).min(hm.ny - 2);
        let ty = (fy - jb as f64) as f32;
        for i in 0..nx {
            let fx = (i as f64 * cell / hm.dx).min((hm.nx - 1) as f64);
            let ib = (fx.floor() as usize).min(hm.nx - 2);
            let tx = (fx - ib as f64) as f32;
            let k = [
                hm.idx(ib, jb),
                hm.idx(ib + 1, jb),
                hm.idx(ib, jb + 1),
                hm.idx(ib + 1, jb + 1),
            ];
            let v = k.iter().all(|&k| hm.valid[k]);
            let (a, b, c, d) = (hm.z[k[0]], hm.z[k[1]], hm.z[k[2]], hm.z[k[3]]);
            z.push((a * (1.0 - tx) + b * tx) * (1.0 - ty) + (c * (1.0 - tx) + d * tx) * ty);
            valid.push(v);
        }
    }
    Heightmap {
        nx,
        ny,
        dx: cell,
        dy: cell,
        x0: hm.x0,
        y0: hm.y0,
        z,
        valid,
        crs: hm.crs,
    }
}

/// Vertical exaggeration about the lowest valid elevation: `z' = z_min + k·(z − z_min)`.
pub fn exaggerate(hm: &Heightmap, k: f64) -> Heightmap {
    let lo = hm.z_range().map(|r| r.0).unwrap_or(0.0);
    let mut out = hm.clone();
    for z in &mut out.z {
        *z = lo + (k as f32) * (*z - lo);
    }
    out
}

/// Where and how large the terrain is placed in the scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fit {
    /// Target horizontal size [x, y] in metres (the paper: 10 m × 10 m).
    pub size: [f64; 2],
    /// Scene position of the south-west sample [x, y].
    #[serde(default)]
    pub origin: [f64; 2],
    /// Scene z of the lowest valid sample.
    #[serde(default)]
    pub base: f64,
    /// Target relief (max − min) in metres; default: scaled like the horizontal axes
    /// (geometric similarity, mean of the two horizontal factors).
    #[serde(default)]
    pub relief: Option<f64>,
}

/// Scale and move a (metric) map so that it covers `fit.size` from `fit.origin`, lowest
/// point at `fit.base`.
pub fn fit(hm: &Heightmap, f: &Fit) -> Heightmap {
    let (ex, ey) = hm.extent();
    let (sx, sy) = (f.size[0] / ex, f.size[1] / ey);
    let (lo, hi) = hm.z_range().unwrap_or((0.0, 0.0));
    let sz = match f.relief {
        Some(r) if hi > lo => r / (hi - lo) as f64,
        Some(_) => 1.0,
        None => 0.5 * (sx + sy),
    };
    let mut out = hm.clone();
    out.dx = hm.dx * sx;
    out.dy = hm.dy * sy;
    out.x0 = f.origin[0];
    out.y0 = f.origin[1];
    for z in &mut out.z {
        *z = (f.base + (*z - lo) as f64 * sz) as f32;
    }
    out.crs = Crs::Local;
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ramp(nx: usize, ny: usize) -> Heightmap {
        let z = (0..nx * ny)
            .map(|k| (k % nx) as f32 + 10.0 * (k / nx) as f32)
            .collect();
        Heightmap::new(nx, ny, 1.0, 1.0, z)
    }

    #[test]
    fn fill_policies() {
        let mut h = ramp(4, 3);
        let k = h.idx(3, 2);
        h.valid[k] = false;
        h.valid[0] = false;
        let p = Path::new("x");
        let (f, n) = fill_nodata(&h, NodataPolicy::Nearest, p).unwrap();
        assert_eq!(n, 2);
        assert_eq!(f.nodata_count(), 0);
        assert!(f.z[k] == 22.0 || f.z[k] == 13.0);
        let (f, _) = fill_nodata(&h, NodataPolicy::Lowest, p).unwrap();
        assert_eq!(f.z[k], 1.0);
        let e = fill_nodata(&h, NodataPolicy::Error, p)
            .unwrap_err()
            .to_string();
        assert!(e.contains("2 of 12 samples are nodata"), "{e}");
    }

    #[test]
    fn metric_cells_at_latitude() {
        let (lat, lon) = metres_per_degree(0.0);
        assert!((lat - 110_574.0).abs() < 2.0 && (lon - 111_319.0).abs() < 2.0);
        let (lat, lon) = metres_per_degree(60.0);
        assert!((lat - 111_412.0).abs() < 2.0 && (lon - 55_800.0).abs() < 20.0);
        let mut h = ramp(3, 3);
        h.crs = Crs::Geographic;
        h.dx = 1.0 / 3600.0;
        h.dy = 1.0 / 3600.0;
        h.y0 = 45.0;
        let m = to_metric(&h);
        assert!(
            (m.dy - 30.87).abs() < 0.05 && (m.dx - 21.86).abs() < 0.05,
            "{} {}",
            m.dx,
            m.dy
        );
    }

    #[test]
    fn crop_resample_exaggerate_fit() {
        let h = ramp(10, 8);
        let c = crop(
            &h,
            &Crop {
                x: [2.0, 5.0],
                y: [1.0, 3.0],
                unit: CropUnit::M,
            },
            Path::new("x"),
        )
        .unwrap();
        assert_eq!((c.nx, c.ny, c.at(0, 0), c.x0, c.y0), (4, 3, 12.0, 2.0, 1.0));
        let c2 = crop(
            &h,
            &Crop {
                x: [2.0, 5.0],
                y: [1.0, 3.0],
                unit: CropUnit::Cells,
            },
            Path::new("x"),
        )
        .unwrap();
        assert_eq!(c, c2);
        assert!(crop(
            &h,
            &Crop {
                x: [5.0, 5.0],
                y: [0.0, 3.0],
                unit: CropUnit::M
            },
            Path::new("x")
        )
        .is_err());
        let r = resample(&h, 0.5);
        assert_eq!((r.nx, r.ny), (19, 15));
        assert!((r.at(1, 1) - 5.5).abs() < 1e-5); // (0.5, 0.5) on the ramp z = x + 10 y
        let e = exaggerate(&h, 2.0);
        assert_eq!(e.z_range(), Some((0.0, 158.0)));
        let f = fit(
            &h,
            &Fit {
                size: [4.5, 3.5],
                origin: [1.0, 2.0],
                base: -1.0,
                relief: Some(2.0),
            },
        );
        assert_eq!((f.dx, f.dy, f.x0, f.y0), (0.5, 0.5, 1.0, 2.0));
        let (lo, hi) = f.z_range().unwrap();
        assert!((lo + 1.0).abs() < 1e-6 && (hi - 1.0).abs() < 1e-6);
    }
}
