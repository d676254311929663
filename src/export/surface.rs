//! The fluid's surface for renderers and mesh tools: splashsurf_lib's reconstruction followed by
//! its own post-processing, in the order the splashsurf command line applies it (marching-cubes
//! cleanup, barnacle decimation, Laplacian smoothing with feature weights after Löschner et al.
//! 2023, area-weighted vertex normals, normal smoothing), plus the particles that are shown as
//! spheres instead of mesh fragments:
//!
//! - **droplets**: clusters of at most `droplet_max` particles (connected within the kernel
//!   support) leave the mesh; marching cubes turns them into faceted lumps a cell or two wide,
//!   a sphere of the particle radius reads as a drop;
//! - **foam**: particles faster than `foam_speed` with fewer than `foam_neighbours` neighbours
//!   in the kernel support (spray, sheet edges, wave crests; the neighbour-count class of Ihmsen
//!   et al. 2012), drawn white by the shot templates. Off unless `foam_speed > 0`.

use glam::Vec3A;
use rayon::prelude::*;
use splashsurf_lib::mesh::{Mesh3d, TriMesh3d};
use splashsurf_lib::nalgebra::Vector3;
use splashsurf_lib::Aabb3d;

use std::sync::{Arc, Mutex};

use super::frame::{FieldData, FrameView};
use super::spec::OutputSpec;
use crate::{Error, Result};

/// Foam spheres are this fraction of the particle radius: flecks on the surface, not lumps.
pub const FOAM_SCALE: f32 = 0.7;

/// splashsurf's post-processing steps (all off in [`PostProcess::NONE`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PostProcess {
    /// Laplacian smoothing iterations of the vertex positions (β = 1).
    pub smoothing_iters: usize,
    /// Feature weights for the smoothing: vertices near few particles (sheets, drops) move less.
    pub smoothing_weights: bool,
    /// Distance-weighted neighbour count at which a vertex gets the full smoothing weight.
    pub weights_normalization: f32,
    /// Laplacian smoothing iterations of the vertex normals.
    pub normal_smoothing_iters: usize,
    /// Marching-cubes cleanup (vertex snapping to grid points, Moore & Warren).
    pub cleanup: bool,
    /// Decimation of the "barnacle" triangle configurations that smoothing would raise.
    pub decimate: bool,
}

impl PostProcess {
    /// The raw marching-cubes mesh with area-weighted normals.
    pub const NONE: PostProcess = PostProcess {
        smoothing_iters: 0,
        smoothing_weights: false,
        weights_normalization: 13.0,
        normal_smoothing_iters: 0,
        cleanup: false,
        decimate: false,
    };
}

/// Everything that shapes the surface, in metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceParams {
    /// Particle radius.
    pub radius: f32,
    /// Kernel compact support.
    pub support: f32,
    /// Marching-cubes cell.
    pub cube: f32,
    /// Iso level (fraction of the rest density).
    pub iso: f32,
    /// Post-processing of the mesh.
    pub post: PostProcess,
    /// Clusters of at most this many particles are droplets (0: none).
    pub droplet_max: usize,
    /// Foam: minimum speed in m/s (0: no foam).
    pub foam_speed: f32,
    /// Foam: fewer neighbours than this within the support.
    pub foam_neighbours: usize,
}

impl SurfaceParams {
    /// The `[output]` mesh keys of `spec`, lengths resolved with the particle `spacing`.
    pub fn new(spec: &OutputSpec, spacing: f32) -> Self {
        let r = spec.mesh_radius * spacing;
        SurfaceParams {
            radius: r,
            support: spec.mesh_support * r,
            cube: spec.mesh_cube * r,
            iso: spec.mesh_iso,
            post: PostProcess {
                smoothing_iters: spec.mesh_smoothing_iters,
                smoothing_weights: spec.mesh_smoothing_weights,
                weights_normalization: spec.mesh_weights_normalization,
                normal_smoothing_iters: spec.mesh_normal_smoothing_iters,
                cleanup: spec.mesh_cleanup,
                decimate: spec.mesh_decimate,
            },
            droplet_max: spec.mesh_droplets,
            foam_speed: spec.foam_speed,
            foam_neighbours: spec.foam_neighbours,
        }
    }
}

/// The last frame's surface, shared by the sinks that need it (POV-Ray mesh, mesh files), so
/// each frame is reconstructed once. Cloning shares the cache.
#[derive(Debug, Clone, Default)]
pub struct SurfaceCache(Arc<Mutex<Option<(usize, u64, usize, Arc<FluidSurface>)>>>);

impl SurfaceCache {
    /// The surface of `frame` with `p`, reconstructed unless it is the cached frame's.
    pub fn get(
        &self,
        path: &std::path::Path,
        frame: &FrameView,
        p: &SurfaceParams,
    ) -> Result<Arc<FluidSurface>> {
        let key = (frame.index, frame.time.to_bits(), frame.positions.len());
        // A poisoned lock only means another sink panicked: recompute.
        let mut slot = self.0.lock().unwrap_or_else(|e| e.into_inner());
        if let Some((i, t, n, s)) = slot.as_ref() {
            if (*i, *t, *n) == key {
                return Ok(s.clone());
            }
        }
        let velocities = match frame.field("velocity") {
            Some(FieldData::Vector(v)) => Some(v),
            _ => None,
        };
        let s = Arc::new(reconstruct(path, frame.positions, velocities, p)?);
        *slot = Some((key.0, key.1, key.2, s.clone()));
        Ok(s)
    }
}

/// A frame's fluid as drawn: a closed triangle mesh plus spheres.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FluidSurface {
    /// Mesh vertices (simulation coordinates).
    pub vertices: Vec<Vec3A>,
    /// Unit vertex normals.
    pub normals: Vec<Vec3A>,
    /// Triangles (counter-clockwise seen from outside).
    pub triangles: Vec<[u32; 3]>,
    /// Centres of the droplet spheres (radius: the particle radius).
    pub droplets: Vec<Vec3A>,
    /// Centres of the foam spheres.
    pub foam: Vec<Vec3A>,
}

/// Which particles are droplets, which foam, and which are meshed.
struct Classes {
    droplet: Vec<bool>,
    foam: Vec<bool>,
    /// Distance-weighted neighbour count Σ (1 − r²/R²) per particle (feature weights).
    weighted_count: Vec<f32>,
}

fn to_na(p: &Vec3A) -> Vector3<f32> {
    Vector3::new(p.x, p.y, p.z)
}

fn from_na(p: &Vector3<f32>) -> Vec3A {
    Vec3A::new(p.x, p.y, p.z)
}

/// Root of `i` with path halving.
fn find(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

/// Sizes of the connected components of the neighbour graph, per particle.
fn component_sizes(neighbours: &[Vec<usize>]) -> Vec<usize> {
    let n = neighbours.len();
    let mut parent: Vec<usize> = (0..n).collect();
    for (i, nl) in neighbours.iter().enumerate() {
        for &j in nl {
            let (a, b) = (find(&mut parent, i), find(&mut parent, j));
            if a != b {
                parent[a.max(b)] = a.min(b);
            }
        }
    }
    let roots: Vec<usize> = (0..n).map(|i| find(&mut parent, i)).collect();
    let mut size = vec![0usize; n];
    for &r in &roots {
        size[r] += 1;
    }
    roots.iter().map(|&r| size[r]).collect()
}

fn classify(pts: &[Vector3<f32>], velocities: Option<&[Vec3A]>, p: &SurfaceParams) -> Classes {
    let n = pts.len();
    let needs_graph = p.droplet_max > 0 || p.post.smoothing_weights || p.foam_speed > 0.0;
    if !needs_graph {
        return Classes {
            droplet: vec![false; n],
            foam: vec![false; n],
            weighted_count: Vec::new(),
        };
    }
    let mut domain = Aabb3d::from_points(pts);
    domain.grow_uniformly(p.support);
    let mut nl = Vec::new();
    splashsurf_lib::neighborhood_search::neighborhood_search_spatial_hashing_parallel::<i64, f32>(
        &domain, pts, p.support, &mut nl,
    );
    let r2 = p.support * p.support;
    let weighted_count = nl
        .par_iter()
        .enumerate()
        .map(|(i, js)| {
            js.iter()
                .map(|&j| 1.0 - ((pts[i] - pts[j]).norm_squared() / r2).clamp(0.0, 1.0))
                .sum()
        })
        .collect();
    let droplet = if p.droplet_max > 0 {
        component_sizes(&nl)
            .into_iter()
            .map(|s| s <= p.droplet_max)
            .collect()
    } else {
        vec![false; n]
    };
    let foam = match velocities {
        Some(v) if p.foam_speed > 0.0 && v.len() == n => nl
            .par_iter()
            .zip(v.par_iter())
            .map(|(js, v)| js.len() < p.foam_neighbours && v.length() >= p.foam_speed)
            .collect(),
        _ => vec![false; n],
    };
    Classes {
        droplet,
        foam,
        weighted_count,
    }
}

/// splashsurf's feature weights: the distance-weighted neighbour count interpolated to the
/// vertices, normalised and put through the quintic smooth step.
fn feature_weights(
    mesh: &TriMesh3d<f32>,
    pts: &[Vector3<f32>],
    densities: &[f32],
    counts: &[f32],
    p: &SurfaceParams,
) -> Vec<f32> {
    let mass = 4.0 / 3.0 * std::f32::consts::PI * p.radius.powi(3) * 1000.0;
    let interp =
        splashsurf_lib::sph_interpolation::SphInterpolator::new(pts, densities, mass, p.support);
    interp
        .interpolate_scalar_quantity(counts, &mesh.vertices, true)
        .into_par_iter()
        .map(|c| {
            let x = (c.max(0.0) / p.post.weights_normalization).min(1.0);
            x * x * x * (x * (6.0 * x - 15.0) + 10.0)
        })
        .collect()
}

/// The surface of the particles at `positions` (velocities for the foam criterion), with the
/// post-processing and droplets of `p`. `path` names the file being written, for errors.
pub fn reconstruct(
    path: &std::path::Path,
    positions: &[Vec3A],
    velocities: Option<&[Vec3A]>,
    p: &SurfaceParams,
) -> Result<FluidSurface> {
    let all: Vec<Vector3<f32>> = positions.iter().map(to_na).collect();
    let classes = classify(&all, velocities, p);
    let mut out = FluidSurface::default();
    let mut bulk = Vec::with_capacity(all.len());
    let mut bulk_counts = Vec::new();
    for (i, x) in all.iter().enumerate() {
        if classes.foam[i] {
            out.foam.push(positions[i]);
        }
        if classes.droplet[i] {
            if !classes.foam[i] {
                out.droplets.push(positions[i]);
            }
        } else {
            bulk.push(*x);
            if let Some(c) = classes.weighted_count.get(i) {
                bulk_counts.push(*c);
            }
        }
    }
    if bulk.is_empty() {
        return Ok(out);
    }
    let sp = splashsurf_lib::Parameters {
        iso_surface_threshold: p.iso,
        ..splashsurf_lib::Parameters::new(p.radius, p.support, p.cube)
    };
    let rec = splashsurf_lib::reconstruct_surface::<i64, f32>(&bulk, &sp).map_err(|e| {
        Error::input(
            path,
            "surface reconstruction",
            format!("splashsurf failed: {e}"),
            "check mesh_radius / mesh_support / mesh_cube in [output], or use pov_fluid = \"blob\"",
        )
    })?;
    let mut mesh = rec.mesh.clone();
    let mut connectivity = None;
    if p.post.cleanup {
        connectivity = Some(splashsurf_lib::postprocessing::marching_cubes_cleanup(
            &mut mesh, &rec.grid, None, 5, false,
        ));
    }
    if p.post.decimate {
        connectivity = Some(splashsurf_lib::postprocessing::decimation(&mut mesh, false));
    }
    let smoothing = p.post.smoothing_iters > 0;
    if connectivity.is_none() && (smoothing || p.post.normal_smoothing_iters > 0) {
        connectivity = Some(mesh.vertex_vertex_connectivity());
    }
    if smoothing {
        let weights = match (&rec.particle_densities, p.post.smoothing_weights) {
            (Some(d), true) if d.len() == bulk.len() => {
                feature_weights(&mesh, &bulk, d, &bulk_counts, p)
            }
            _ => vec![1.0; mesh.vertices.len()],
        };
        if let Some(c) = &connectivity {
            splashsurf_lib::postprocessing::par_laplacian_smoothing_inplace(
                &mut mesh,
                c,
                p.post.smoothing_iters,
                1.0,
                &weights,
            );
        }
    }
    // A vertex whose triangles all have zero area gets a NaN normal from splashsurf (seen at
    // 318k particles): POV-Ray cannot parse it, so such vertices point up (+z) instead.
    let mut normals: Vec<Vector3<f32>> = mesh
        .par_vertex_normals()
        .into_iter()
        .map(|n| {
            if n.iter().all(|c| c.is_finite()) {
                n.into_inner()
            } else {
                Vector3::z()
            }
        })
        .collect();
    if let (Some(c), k) = (&connectivity, p.post.normal_smoothing_iters) {
        if k > 0 {
            splashsurf_lib::postprocessing::par_laplacian_smoothing_normals_inplace(
                &mut normals,
                c,
                k,
            );
            for n in normals.iter_mut() {
                if !n.iter().all(|c| c.is_finite()) {
                    *n = Vector3::z();
                }
            }
        }
    }
    out.vertices = mesh.vertices.iter().map(from_na).collect();
    out.normals = normals.iter().map(from_na).collect();
    out.triangles = mesh
        .triangles
        .iter()
        .map(|t| [t[0] as u32, t[1] as u32, t[2] as u32])
        .collect();
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn components_are_counted_per_particle() {
        // 0-1-2 chained, 3 alone, 4-5 a pair.
        let nl = vec![vec![1], vec![0, 2], vec![1], vec![], vec![5], vec![4]];
        assert_eq!(component_sizes(&nl), vec![3, 3, 3, 1, 2, 2]);
    }
}
