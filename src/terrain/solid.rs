//! A heightmap as a solid: everything below the surface is solid.
//!
//! The surface is the heightmap triangulated (each cell split along its (i, j)–(i+1, j+1)
//! diagonal). The sign comes from comparing z with the surface height at (x, y); the
//! distance is the exact Euclidean distance to the triangles, searched only over the cells
//! whose horizontal distance is below the current best (the vertical gap is the first bound).
//! parry's `HeightField` is not used: it never reports a point below the surface.

use glam::Vec3A;
use sha2::{Digest, Sha256};

use super::heightmap::Heightmap;
use crate::boundary::SignedDistance;
use crate::geometry::tri::dist2_point_triangle;

/// A metric heightmap (scene coordinates, no nodata) as a signed-distance solid.
#[derive(Debug, Clone)]
pub struct HeightmapSolid {
    hm: Heightmap,
    key: String,
}

impl HeightmapSolid {
    /// Wrap a filled, metric heightmap already placed in scene coordinates.
    pub fn new(hm: Heightmap) -> Self {
        let mut sha = Sha256::new();
        for z in &hm.z {
            sha.update(z.to_le_bytes());
        }
        let d = sha.finalize();
        let hex: String = d[..12].iter().map(|b| format!("{b:02x}")).collect();
        let key = format!(
            "heightmap[{}x{} d{:.6}x{:.6} o{:.6},{:.6} z{hex}]",
            hm.nx, hm.ny, hm.dx, hm.dy, hm.x0, hm.y0
        );
        HeightmapSolid { hm, key }
    }

    /// The heightmap.
    pub fn heightmap(&self) -> &Heightmap {
        &self.hm
    }

    #[inline]
    fn vertex(&self, i: usize, j: usize) -> Vec3A {
        Vec3A::new(
            (self.hm.x0 + i as f64 * self.hm.dx) as f32,
            (self.hm.y0 + j as f64 * self.hm.dy) as f32,
            self.hm.at(i, j),
        )
    }

    /// Height of the triangulated surface at (x, y) (clamped to the map).
    pub fn surface_height(&self, x: f32, y: f32) -> f32 {
        let h = &self.hm;
        let fx = ((x as f64 - h.x0) / h.dx).clamp(0.0, (h.nx - 1) as f64);
        let fy = ((y as f64 - h.y0) / h.dy).clamp(0.0, (h.ny - 1) as f64);
        let i = (fx.floor() as usize).min(h.nx - 2);
        let j = (fy.floor() as usize).min(h.ny - 2);
        let (tx, ty) = ((fx - i as f64) as f32, (fy - j as f64) as f32);
        let a = h.at(i, j);
        let b = h.at(i + 1, j);
        let c = h.at(i, j + 1);
        let d = h.at(i + 1, j + 1);
        if tx >= ty {
            a + tx * (b - a) + ty * (d - b)
        } else {
            a + ty * (c - a) + tx * (d - c)
        }
    }

    /// Signed distance, exact whenever |φ| < `cap`; otherwise a value of the right sign with
    /// |value| ≥ min(true |φ|, ...) ≥ cap.
    pub fn distance_capped(&self, x: Vec3A, cap: f32) -> f32 {
        let h = &self.hm;
        let dz = x.z - self.surface_height(x.x, x.y);
        let sign = if dz < 0.0 { -1.0 } else { 1.0 };
        let mut best2 = dz * dz;
        let r = dz.abs().min(cap);
        let (px, py) = (x.x as f64 - h.x0, x.y as f64 - h.y0);
        let cell = |v: f64, d: f64, n: usize| ((v / d).floor().max(0.0) as usize).min(n - 2);
        let (lo_i, hi_i) = (
            cell(px - r as f64, h.dx, h.nx),
            cell(px + r as f64, h.dx, h.nx),
        );
        let (lo_j, hi_j) = (
            cell(py - r as f64, h.dy, h.ny),
            cell(py + r as f64, h.dy, h.ny),
        );
        for j in lo_j..=hi_j {
            let cy0 = j as f64 * h.dy;
            let gy = (cy0 - py).max(py - cy0 - h.dy).max(0.0) as f32;
            if gy * gy >= best2 {
                continue;
            }
            for i in lo_i..=hi_i {
                let cx0 = i as f64 * h.dx;
                let gx = (cx0 - px).max(px - cx0 - h.dx).max(0.0) as f32;
                if gx * gx + gy * gy >= best2 {
                    continue;
                }
                let a = self.vertex(i, j);
                let b = self.vertex(i + 1, j);
                let c = self.vertex(i, j + 1);
                let d = self.vertex(i + 1, j + 1);
                best2 = best2
                    .min(dist2_point_triangle(x, a, b, d))
                    .min(dist2_point_triangle(x, a, d, c));
            }
        }
        sign * best2.sqrt()
    }
}

impl SignedDistance for HeightmapSolid {
    fn distance(&self, x: Vec3A) -> f32 {
        self.distance_capped(x, f32::INFINITY)
    }

    fn distance_bounded(&self, x: Vec3A, max: f32) -> f32 {
        self.distance_capped(x, max)
    }

    fn bounds(&self) -> Option<(Vec3A, Vec3A)> {
        let (ex, ey) = self.hm.extent();
        let (lo, hi) = self.hm.z_range().unwrap_or((0.0, 0.0));
        Some((
            Vec3A::new(self.hm.x0 as f32, self.hm.y0 as f32, lo),
            Vec3A::new((self.hm.x0 + ex) as f32, (self.hm.y0 + ey) as f32, hi),
        ))
    }

    fn cache_key(&self) -> String {
        self.key.clone()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sloped_plane_is_exact() {
        // z = 0.3 x + 0.1 y on a 2 m × 2 m map with 0.1 m cells.
        let n = 21;
        let z = (0..n * n)
            .map(|k| 0.3 * (k % n) as f32 * 0.1 + 0.1 * (k / n) as f32 * 0.1)
            .collect();
        let s = HeightmapSolid::new(Heightmap::new(n, n, 0.1, 0.1, z));
        let nrm = Vec3A::new(-0.3, -0.1, 1.0).normalize();
        for p in [
            Vec3A::new(1.0, 1.0, 0.9),
            Vec3A::new(0.7, 1.3, 0.1),
            Vec3A::new(1.2, 0.8, 0.5),
        ] {
            let exact = (p - Vec3A::ZERO).dot(nrm);
            let d = s.distance(p);
            assert!((d - exact).abs() < 1e-5, "{p}: {d} vs {exact}");
        }
        // Capped: right sign, and at least the cap when far.
        let far = s.distance_capped(Vec3A::new(1.0, 1.0, 5.0), 0.2);
        assert!(far >= 0.2);
        assert!(s.distance(Vec3A::new(1.0, 1.0, -0.2)) < 0.0);
    }
}
