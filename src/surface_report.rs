//! `pcsph surface-stats`: how smooth a run's fluid surface is and whether it holds the fluid's
//! volume, per frame, for splashsurf alone (`raw`: marching cubes, no post-processing, every
//! particle meshed) and with the scene's `[output]` post-processing and droplets under each
//! vertex smoothing (`laplacian`, `taubin`; the scene's `mesh_volume` for both), side by side
//! in one run.

use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::Serialize;

use crate::error::{Error, Result};
use crate::export::frame::FieldValues;
use crate::export::surface::{
    reconstruct, FluidParticles, MeshSmoothing, PostProcess, SurfaceParams,
};
use crate::export::surface_stats::{surface_stats, SurfaceStats};
use crate::run_dir::read_manifest;

/// One reconstruction of one frame, measured.
#[derive(Debug, Clone, Serialize)]
pub struct VariantStats {
    /// Mesh measures (roughness, volume, size).
    pub mesh: SurfaceStats,
    /// Particles drawn as droplet spheres.
    pub droplets: usize,
    /// Particles drawn as foam.
    pub foam: usize,
    /// Mesh volume plus the droplet spheres' (m³).
    pub volume_with_droplets: f64,
    /// `volume_with_droplets` / Σ m/ρ − 1.
    pub volume_error: f64,
    /// Distance the volume correction moved the mesh along its normals, in particle spacings.
    pub volume_offset_dx: f64,
    /// Wall time of reconstruction and post-processing (s).
    pub seconds: f64,
}

/// Both variants of one frame.
#[derive(Debug, Clone, Serialize)]
pub struct FrameSurfaceStats {
    /// Frame index.
    pub frame: usize,
    /// Frame time (s).
    pub time: f64,
    /// Particles.
    pub particles: usize,
    /// Σ m/ρ of the frame from run.json (m³).
    pub particle_volume: f64,
    /// The scene's `mesh_smoothing`: which of `laplacian` and `taubin` its renders get.
    pub scene_smoothing: MeshSmoothing,
    /// splashsurf's marching cubes alone.
    pub raw: VariantStats,
    /// The scene's post-processing and droplets with Laplacian smoothing.
    pub laplacian: VariantStats,
    /// The same with Taubin smoothing.
    pub taubin: VariantStats,
}

/// Options of [`surface_stats_run`].
#[derive(Debug, Clone, Default)]
pub struct SurfaceStatsOptions {
    /// Frames to measure (default: all).
    pub frames: Vec<usize>,
    /// Scene whose `[output]` mesh settings are used (default: the one in run.json).
    pub scene: Option<PathBuf>,
}

fn measure(path: &Path, fluid: &FluidParticles, p: &SurfaceParams) -> Result<VariantStats> {
    let particle_volume = fluid.volume.unwrap_or(f64::NAN);
    let t = Instant::now();
    let s = reconstruct(path, fluid, p)?;
    let seconds = t.elapsed().as_secs_f64();
    let mesh = surface_stats(&s.vertices, &s.triangles);
    let balls: f64 = s
        .droplet_radii
        .iter()
        .map(|&r| 4.0 / 3.0 * std::f64::consts::PI * (r as f64).powi(3))
        .sum();
    let volume_with_droplets = mesh.volume + balls;
    Ok(VariantStats {
        mesh,
        droplets: s.droplets.len(),
        foam: s.foam.len(),
        volume_with_droplets,
        volume_error: volume_with_droplets / particle_volume - 1.0,
        volume_offset_dx: (s.volume_offset / p.particle_volume.cbrt()) as f64,
        seconds,
    })
}

/// Measure the surfaces of the run in `dir` (see the module docs).
pub fn surface_stats_run(dir: &Path, opts: &SurfaceStatsOptions) -> Result<Vec<FrameSurfaceStats>> {
    let manifest = read_manifest(dir)?;
    if manifest.dim != 3 {
        return Err(Error::input(
            dir.join("run.json"),
            "dim",
            "surface statistics need a 3D run",
            "give a 3D run directory",
        ));
    }
    let setup = match &opts.scene {
        Some(path) => crate::scene::load(path)?,
        None => crate::scene::parse(Path::new(&manifest.scene_file), &manifest.scene)?,
    };
    let processed = SurfaceParams::new(&setup.output, manifest.spacing as f32);
    let raw = SurfaceParams {
        post: PostProcess::NONE,
        droplet_max_volume: 0.0,
        foam_speed: 0.0,
        ..processed
    };
    let with = |smoothing| SurfaceParams {
        post: PostProcess {
            smoothing,
            ..processed.post
        },
        ..processed
    };
    let (laplacian, taubin) = (with(MeshSmoothing::Laplacian), with(MeshSmoothing::Taubin));
    let frames: Vec<usize> = if opts.frames.is_empty() {
        (0..manifest.frames.len()).collect()
    } else {
        opts.frames.clone()
    };
    let last = manifest.frames.len().saturating_sub(1);
    frames
        .iter()
        .map(|&k| {
            let rec = manifest.frames.get(k).ok_or_else(|| {
                Error::input(
                    "--frame",
                    "",
                    format!("frame {k} asked, the run has 0..={last}"),
                    format!("give a frame within 0..={last}"),
                )
            })?;
            let frame = crate::reexport::source_frame(dir, k, rec, &[])?;
            let velocities = match frame.field("velocity") {
                Some(FieldValues::Vector(v)) => Some(v.as_slice()),
                _ => None,
            };
            let path = dir.join(format!("frame {k}"));
            let fluid = FluidParticles {
                positions: &frame.positions,
                velocities,
                volume: Some(rec.total_volume),
            };
            Ok(FrameSurfaceStats {
                frame: k,
                time: rec.time,
                particles: frame.positions.len(),
                particle_volume: rec.total_volume,
                scene_smoothing: processed.post.smoothing,
                raw: measure(&path, &fluid, &raw)?,
                laplacian: measure(&path, &fluid, &laplacian)?,
                taubin: measure(&path, &fluid, &taubin)?,
            })
        })
        .collect()
}
