//! Measures of a triangle surface: roughness (how far each vertex normal turns from the mean of
//! its one-ring neighbours' normals), enclosed volume (divergence theorem), open edges; and an
//! icosphere, the analytic reference for them (also the droplets in exported meshes).
//!
//! The normals here are the geometry's own (area-weighted triangle normals summed at each
//! vertex), not the smoothed shading normals a renderer gets, so smoothing the normals alone
//! does not make a mesh "smoother" by this measure.

use std::collections::HashMap;

use glam::{DVec3, Vec3A};
use serde::Serialize;

/// Roughness, volume and size of one surface.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SurfaceStats {
    /// Vertices.
    pub vertices: usize,
    /// Triangles.
    pub triangles: usize,
    /// Mean over vertices of the angle (degrees) between the vertex normal and the mean of its
    /// one-ring neighbours' normals.
    pub roughness_mean_deg: f64,
    /// 90th percentile of that angle (degrees).
    pub roughness_p90_deg: f64,
    /// Enclosed volume Σ v0 · (v1 × v2) / 6 over the triangles (m³; exact for a closed mesh).
    pub volume: f64,
    /// Edges used by one triangle only (0 for a closed mesh).
    pub open_edges: usize,
    /// Connected pieces (by shared vertices).
    pub components: usize,
    /// Handles summed over the pieces, C − χ/2 with χ = V − E + F (exact for closed
    /// manifold pieces): a hole through a sheet adds one.
    pub genus: i64,
}

/// Area-weighted vertex normals (unit, or zero where all triangles are degenerate).
pub fn vertex_normals(v: &[Vec3A], t: &[[u32; 3]]) -> Vec<DVec3> {
    let mut n = vec![DVec3::ZERO; v.len()];
    for tri in t {
        let [a, b, c] = tri.map(|i| v[i as usize].as_dvec3());
        let face = (b - a).cross(c - a);
        for &i in tri {
            n[i as usize] += face;
        }
    }
    n.iter().map(|x| x.normalize_or_zero()).collect()
}

/// Each vertex's neighbours along the triangle edges.
fn one_rings(nv: usize, t: &[[u32; 3]]) -> Vec<Vec<u32>> {
    let mut ring: Vec<Vec<u32>> = vec![Vec::new(); nv];
    for tri in t {
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            if !ring[a as usize].contains(&b) {
                ring[a as usize].push(b);
            }
            if !ring[b as usize].contains(&a) {
                ring[b as usize].push(a);
            }
        }
    }
    ring
}

/// Per-vertex roughness angles in degrees (vertices without a normal or neighbours skipped).
pub fn roughness_angles(v: &[Vec3A], t: &[[u32; 3]]) -> Vec<f64> {
    let n = vertex_normals(v, t);
    one_rings(v.len(), t)
        .iter()
        .enumerate()
        .filter_map(|(i, ring)| {
            let mean: DVec3 = ring.iter().map(|&j| n[j as usize]).sum();
            let mean = mean.normalize_or_zero();
            if n[i] == DVec3::ZERO || mean == DVec3::ZERO {
                return None;
            }
            Some(n[i].dot(mean).clamp(-1.0, 1.0).acos().to_degrees())
        })
        .collect()
}

/// Volume enclosed by the triangles (divergence theorem; f64 sums about the centroid).
pub fn enclosed_volume(v: &[Vec3A], t: &[[u32; 3]]) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    let c = v.iter().map(|p| p.as_dvec3()).sum::<DVec3>() / v.len() as f64;
    t.iter()
        .map(|tri| {
            let [a, b, d] = tri.map(|i| v[i as usize].as_dvec3() - c);
            a.dot(b.cross(d)) / 6.0
        })
        .sum()
}

/// (edges, edges that only one triangle uses).
fn edge_counts(t: &[[u32; 3]]) -> (usize, usize) {
    let mut uses: HashMap<(u32, u32), u32> = HashMap::with_capacity(t.len() * 2);
    for tri in t {
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            *uses.entry((a.min(b), a.max(b))).or_default() += 1;
        }
    }
    (uses.len(), uses.values().filter(|&&u| u == 1).count())
}

/// Connected pieces of the triangles' vertices (vertices in no triangle not counted).
fn components(nv: usize, t: &[[u32; 3]], used: &[bool]) -> usize {
    let t: Vec<[usize; 3]> = t.iter().map(|tri| tri.map(|i| i as usize)).collect();
    let comp = super::surface::mesh_components(nv, &t);
    (0..nv).filter(|&i| used[i] && comp[i] == i).count()
}

/// The `q` quantile (0–1) of `x` (nearest rank; 0 for no values).
fn quantile(x: &mut [f64], q: f64) -> f64 {
    if x.is_empty() {
        return 0.0;
    }
    x.sort_by(f64::total_cmp);
    let k = ((q * x.len() as f64).ceil() as usize).clamp(1, x.len()) - 1;
    x[k]
}

/// All of [`SurfaceStats`] for one mesh.
pub fn surface_stats(v: &[Vec3A], t: &[[u32; 3]]) -> SurfaceStats {
    let mut a = roughness_angles(v, t);
    let mean = if a.is_empty() {
        0.0
    } else {
        a.iter().sum::<f64>() / a.len() as f64
    };
    let (edges, open_edges) = edge_counts(t);
    let mut used = vec![false; v.len()];
    t.iter().flatten().for_each(|&i| used[i as usize] = true);
    let pieces = components(v.len(), t, &used);
    let used_count = used.iter().filter(|&&x| x).count();
    let euler = used_count as i64 - edges as i64 + t.len() as i64;
    SurfaceStats {
        vertices: v.len(),
        triangles: t.len(),
        roughness_mean_deg: mean,
        roughness_p90_deg: quantile(&mut a, 0.9),
        volume: enclosed_volume(v, t),
        open_edges,
        components: pieces,
        genus: pieces as i64 - euler / 2,
    }
}

/// A unit icosphere: the icosahedron with each triangle split `subdivisions` times into four,
/// new vertices pushed onto the sphere. Counter-clockwise seen from outside.
pub fn icosphere(subdivisions: u32) -> (Vec<Vec3A>, Vec<[u32; 3]>) {
    let g = (1.0 + 5f32.sqrt()) / 2.0;
    let mut v: Vec<Vec3A> = [
        [-1.0, g, 0.0],
        [1.0, g, 0.0],
        [-1.0, -g, 0.0],
        [1.0, -g, 0.0],
        [0.0, -1.0, g],
        [0.0, 1.0, g],
        [0.0, -1.0, -g],
        [0.0, 1.0, -g],
        [g, 0.0, -1.0],
        [g, 0.0, 1.0],
        [-g, 0.0, -1.0],
        [-g, 0.0, 1.0],
    ]
    .iter()
    .map(|&p| Vec3A::from(p).normalize())
    .collect();
    let mut t: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..subdivisions {
        let mut mid: HashMap<(u32, u32), u32> = HashMap::new();
        let mut split = |a: u32, b: u32, v: &mut Vec<Vec3A>| -> u32 {
            *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                v.push((v[a as usize] + v[b as usize]).normalize());
                (v.len() - 1) as u32
            })
        };
        let mut next = Vec::with_capacity(t.len() * 4);
        for [a, b, c] in t {
            let ab = split(a, b, &mut v);
            let bc = split(b, c, &mut v);
            let ca = split(c, a, &mut v);
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        t = next;
    }
    (v, t)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_icosphere_is_closed_round_and_encloses_its_volume() {
        let (v, t) = icosphere(4);
        let r = 0.3f32;
        let v: Vec<Vec3A> = v
            .iter()
            .map(|&p| p * r + Vec3A::new(1.0, 2.0, 3.0))
            .collect();
        let s = surface_stats(&v, &t);
        assert_eq!((s.vertices, s.triangles, s.open_edges), (2562, 5120, 0));
        assert_eq!((s.components, s.genus), (1, 0));
        let exact = 4.0 / 3.0 * std::f64::consts::PI * (r as f64).powi(3);
        // Inscribed polyhedron: short of the sphere by ~(edge/r)²/4 ≈ 0.2 % at 5120 triangles.
        let rel = s.volume / exact - 1.0;
        assert!((-0.004..=-0.0005).contains(&rel), "volume {rel:+.5}");
        // Neighbouring normals turn by ~one edge's angle (≈ 3.6° at this level); their mean
        // by almost nothing: measured 0.091° mean, 0.231° p90 (uneven valences and edges).
        assert!(s.roughness_mean_deg < 0.12, "{s:?}");
        assert!(s.roughness_p90_deg < 0.3, "{s:?}");
    }

    #[test]
    fn noise_on_a_sphere_raises_the_roughness() {
        let (v, t) = icosphere(4);
        let noisy: Vec<Vec3A> = v
            .iter()
            .enumerate()
            .map(|(i, &p)| p * (1.0 + 0.01 * (((i * 7919) % 13) as f32 / 6.0 - 1.0)))
            .collect();
        let smooth = surface_stats(&v, &t);
        let rough = surface_stats(&noisy, &t);
        // ±1 % radial noise on 0.036-radian edges tilts normals by ~±0.3 rad.
        assert!(rough.roughness_mean_deg > 10.0 * smooth.roughness_mean_deg.max(0.1));
        assert!(rough.roughness_mean_deg > 2.0, "{rough:?}");
        assert!((rough.volume / smooth.volume - 1.0).abs() < 0.02);
    }

    #[test]
    fn an_open_mesh_has_open_edges_and_the_quantile_is_by_rank() {
        let v = [Vec3A::ZERO, Vec3A::X, Vec3A::Y];
        assert_eq!(surface_stats(&v, &[[0, 1, 2]]).open_edges, 3);
        let mut x = vec![5.0, 1.0, 4.0, 2.0, 3.0, 6.0, 7.0, 8.0, 9.0, 10.0];
        assert_eq!(quantile(&mut x, 0.9), 9.0);
        assert_eq!(quantile(&mut [], 0.9), 0.0);
    }
}
