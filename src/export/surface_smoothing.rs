//! Vertex smoothing of the fluid surface and the volume it keeps.
//!
//! - **Laplacian** (splashsurf's own, β = 1): each vertex moves to its one-ring's mean. It
//!   removes the marching-cubes facets fastest but shrinks the surface by ~(edge/R)² per
//!   iteration, so thin sheets and small drops lose much of their volume.
//! - **Taubin** (Taubin 1995, "A signal processing approach to fair surface design"): each
//!   iteration is a shrinking step λ > 0 followed by an inflating step μ < −λ, a low-pass filter
//!   that leaves the low frequencies (the flow's shape) in place. Both steps are splashsurf's
//!   own smoothing step with β = λ and β = μ, so the feature weights act on both.
//!
//! After either, the mesh can be moved along its vertex normals by one uniform distance so
//! that it encloses a chosen volume ([`MeshVolume`]): the marching-cubes mesh's own, or the
//! particles' Σ m/ρ.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use splashsurf_lib::mesh::TriMesh3d;
use splashsurf_lib::nalgebra::Vector3;

/// Taubin's shrinking factor. λ = 0.5 with μ = −0.53 gives the pass-band frequency
/// k = 1/λ + 1/μ ≈ 0.11, in the range Taubin recommends (0.01–0.1 up to ~0.1).
pub const TAUBIN_LAMBDA: f32 = 0.5;
/// Taubin's inflating factor (|μ| slightly larger than λ).
pub const TAUBIN_MU: f32 = -0.53;

/// How the vertices are smoothed (`[output] mesh_smoothing`).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "lowercase")]
pub enum MeshSmoothing {
    /// splashsurf's Laplacian smoothing (β = 1): shrinks, but removes the particle-scale
    /// bumps of thin flows that Taubin's filter keeps (docs/renders.md).
    #[default]
    Laplacian,
    /// Taubin's λ|μ smoothing: a low-pass filter that keeps the shape and, nearly, the volume.
    Taubin,
}

/// Which volume the smoothed mesh is moved to enclose (`[output] mesh_volume`).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "lowercase")]
pub enum MeshVolume {
    /// No correction: whatever the smoothing leaves.
    Free,
    /// The marching-cubes mesh's volume before post-processing.
    Raw,
    /// The particles' volume Σ m/ρ (the frame's, where the run records it; otherwise
    /// particles × spacing³), less the droplet spheres'.
    #[default]
    Particles,
}

/// The vertex-vertex connectivity in one flat array (compressed rows): the smoothing passes
/// read it 35 times per frame, and one array of `u32` is less memory traffic than a `Vec` of
/// `usize` per vertex.
#[derive(Debug, Clone, PartialEq)]
pub struct Neighbours {
    starts: Vec<u32>,
    list: Vec<u32>,
}

impl Neighbours {
    /// From splashsurf's per-vertex lists (the order within each list is kept).
    pub fn new(connectivity: &[Vec<usize>]) -> Self {
        let mut starts = Vec::with_capacity(connectivity.len() + 1);
        let mut list = Vec::with_capacity(connectivity.iter().map(Vec::len).sum());
        starts.push(0);
        for c in connectivity {
            list.extend(c.iter().map(|&j| j as u32));
            starts.push(list.len() as u32);
        }
        Neighbours { starts, list }
    }

    /// The neighbours of vertex `i`.
    fn of(&self, i: usize) -> &[u32] {
        &self.list[self.starts[i] as usize..self.starts[i + 1] as usize]
    }
}

/// splashsurf's `par_laplacian_smoothing_inplace` on [`Neighbours`], with the same results
/// bit for bit: each iteration moves vertex i to (1 − β wᵢ) xᵢ + β wᵢ (mean of its
/// neighbours), where xᵢ comes from the buffer splashsurf swaps in (the position two
/// iterations back, or the start), the neighbours from the last iteration.
fn laplacian_steps(
    vertices: &mut Vec<Vector3<f32>>,
    neighbours: &Neighbours,
    iterations: usize,
    beta: f32,
    weights: &[f32],
) {
    let mut buffer = vertices.clone();
    for _ in 0..iterations {
        std::mem::swap(&mut buffer, vertices);
        vertices.par_iter_mut().enumerate().for_each(|(i, x)| {
            let b = beta * weights[i];
            let js = neighbours.of(i);
            let mut mean = Vector3::zeros();
            for &j in js {
                mean += buffer[j as usize];
            }
            if !js.is_empty() {
                mean /= js.len() as f32;
            }
            *x = x.scale(1.0 - b) + mean.scale(b);
        });
    }
}

/// splashsurf's `par_laplacian_smoothing_normals_inplace` on [`Neighbours`], bit for bit:
/// each iteration sets every normal to the normalised sum of its neighbours' (NaN where they
/// cancel).
pub fn smooth_normals(normals: &mut Vec<Vector3<f32>>, neighbours: &Neighbours, iterations: usize) {
    let mut old = vec![Vector3::zeros(); normals.len()];
    for _ in 0..iterations {
        std::mem::swap(&mut old, normals);
        normals.par_iter_mut().enumerate().for_each(|(i, n)| {
            *n = Vector3::zeros();
            for &j in neighbours.of(i) {
                *n += old[j as usize];
            }
            n.normalize_mut();
        });
    }
}

/// Smooth the vertices of `mesh` over `neighbours` for `iterations` iterations of `mode`;
/// `weights` (one per vertex, 0–1) scale each vertex's step.
///
/// Taubin's pair is applied with unit weights and each vertex then moves the fraction w of
/// the way to the result: scaling λ and μ themselves by w would move the pass band
/// k = 1/λ + 1/μ up by 1/w, so lightly weighted vertices (sheets, w ≪ 1) would get no
/// smoothing at all, or a slight inflation.
pub fn smooth_vertices(
    mesh: &mut TriMesh3d<f32>,
    neighbours: &Neighbours,
    iterations: usize,
    mode: MeshSmoothing,
    weights: &[f32],
) {
    match mode {
        MeshSmoothing::Laplacian => {
            laplacian_steps(&mut mesh.vertices, neighbours, iterations, 1.0, weights)
        }
        MeshSmoothing::Taubin => {
            let ones = vec![1.0; mesh.vertices.len()];
            for _ in 0..iterations {
                let before = mesh.vertices.clone();
                laplacian_steps(&mut mesh.vertices, neighbours, 1, TAUBIN_LAMBDA, &ones);
                laplacian_steps(&mut mesh.vertices, neighbours, 1, TAUBIN_MU, &ones);
                mesh.vertices
                    .par_iter_mut()
                    .zip(before.par_iter().zip(weights.par_iter()))
                    .for_each(|(x, (x0, &w))| *x = x0 + (*x - x0) * w);
            }
        }
    }
}

/// Enclosed volume of `mesh` (divergence theorem, f64 sums about the first vertex).
pub fn mesh_volume(mesh: &TriMesh3d<f32>) -> f64 {
    let Some(o) = mesh.vertices.first().map(|v| v.cast::<f64>()) else {
        return 0.0;
    };
    mesh.triangles
        .par_iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| mesh.vertices[i].cast::<f64>() - o);
            a.dot(&b.cross(&c)) / 6.0
        })
        .sum()
}

/// Surface area of `mesh`.
fn mesh_area(mesh: &TriMesh3d<f32>) -> f64 {
    mesh.triangles
        .par_iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| mesh.vertices[i].cast::<f64>());
            0.5 * (b - a).cross(&(c - a)).norm()
        })
        .sum()
}

/// Move every vertex of `mesh` by one distance d along its area-weighted normal so that the
/// mesh encloses `target` (m³); |d| is capped at `max_offset`, so a thin sheet is never pushed
/// through itself. Newton steps d += (target − V) / area; returns the total d (m).
pub fn correct_volume(mesh: &mut TriMesh3d<f32>, target: f64, max_offset: f32) -> f32 {
    let normals: Vec<Vector3<f32>> = mesh
        .par_vertex_normals()
        .into_iter()
        .map(|n| n.into_inner())
        .map(|n| {
            if n.iter().all(|c| c.is_finite()) {
                n
            } else {
                Vector3::zeros()
            }
        })
        .collect();
    let base = mesh.vertices.clone();
    let mut d = 0.0f64;
    for _ in 0..4 {
        let (v, a) = (mesh_volume(mesh), mesh_area(mesh));
        if a <= 0.0 || (v - target).abs() <= 1e-6 * target.abs() {
            break;
        }
        d = (d + (target - v) / a).clamp(-max_offset as f64, max_offset as f64);
        let df = d as f32;
        mesh.vertices
            .par_iter_mut()
            .zip(base.par_iter().zip(normals.par_iter()))
            .for_each(|(x, (x0, n))| *x = x0 + n * df);
    }
    d as f32
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::export::surface_stats::icosphere;
    use splashsurf_lib::mesh::Mesh3d;

    fn sphere(r: f32) -> TriMesh3d<f32> {
        let (v, t) = icosphere(3);
        TriMesh3d {
            vertices: v.iter().map(|p| Vector3::new(p.x, p.y, p.z) * r).collect(),
            triangles: t.iter().map(|t| t.map(|i| i as usize)).collect(),
        }
    }

    #[test]
    fn the_volume_correction_reaches_the_target_by_a_uniform_offset() {
        let mut m = sphere(1.0);
        let v0 = mesh_volume(&m);
        // A sphere of radius 1.05 encloses 1.05³ of the volume: d ≈ 0.05.
        let d = correct_volume(&mut m, v0 * 1.05f64.powi(3), 0.2);
        assert!((mesh_volume(&m) / (v0 * 1.05f64.powi(3)) - 1.0).abs() < 1e-5);
        assert!((d - 0.05).abs() < 2e-3, "offset {d}");
        // The cap holds: asked for twice the volume, the sphere grows by 0.1 only.
        let mut m = sphere(1.0);
        assert_eq!(correct_volume(&mut m, 2.0 * v0, 0.1), 0.1);
        assert!((mesh_volume(&m) / v0 - 1.1f64.powi(3)).abs() < 0.01);
    }

    #[test]
    fn taubin_keeps_a_spheres_volume_where_laplacian_shrinks_it() {
        let connectivity = Neighbours::new(&sphere(1.0).vertex_vertex_connectivity());
        let w = vec![1.0; sphere(1.0).vertices.len()];
        let v0 = mesh_volume(&sphere(1.0));
        let mut lap = sphere(1.0);
        smooth_vertices(&mut lap, &connectivity, 25, MeshSmoothing::Laplacian, &w);
        let mut tau = sphere(1.0);
        smooth_vertices(&mut tau, &connectivity, 25, MeshSmoothing::Taubin, &w);
        let (l, t) = (mesh_volume(&lap) / v0 - 1.0, mesh_volume(&tau) / v0 - 1.0);
        // Measured on the 642-vertex icosphere: Laplacian −57.5 %, Taubin +2.31 % (|μ| > λ
        // lifts the lowest frequencies, the sphere's own, by ~(−λ − μ) k per iteration).
        assert!((-0.62..-0.52).contains(&l), "Laplacian {l:+.4}");
        assert!((0.018..0.028).contains(&t), "Taubin {t:+.4}");
    }

    #[test]
    fn the_flat_smoothing_passes_are_splashsurfs_bit_for_bit() {
        let mut m = sphere(1.0);
        // A rough sphere and uneven weights, so every term of the update matters.
        for (i, v) in m.vertices.iter_mut().enumerate() {
            *v *= 1.0 + 0.05 * ((i * 7919) % 13) as f32 / 13.0;
        }
        let connectivity = m.vertex_vertex_connectivity();
        let neighbours = Neighbours::new(&connectivity);
        let w: Vec<f32> = (0..m.vertices.len())
            .map(|i| (i % 5) as f32 / 4.0)
            .collect();
        let mut ours = m.clone();
        laplacian_steps(&mut ours.vertices, &neighbours, 7, 0.9, &w);
        let mut theirs = m.clone();
        splashsurf_lib::postprocessing::par_laplacian_smoothing_inplace(
            &mut theirs,
            &connectivity,
            7,
            0.9,
            &w,
        );
        assert_eq!(ours.vertices, theirs.vertices);
        assert_ne!(ours.vertices, m.vertices);
        let normals: Vec<Vector3<f32>> = m.vertices.iter().map(|v| v.normalize()).collect();
        let (mut ours, mut theirs) = (normals.clone(), normals.clone());
        smooth_normals(&mut ours, &neighbours, 3);
        splashsurf_lib::postprocessing::par_laplacian_smoothing_normals_inplace(
            &mut theirs,
            &connectivity,
            3,
        );
        assert_eq!(ours, theirs);
        assert_ne!(ours, normals);
    }
}
