//! `pcsph sdf`: bake a signed-distance boundary and write it as .vti for ParaView.
//!
//! Until the scene loader lands, the input is a DEM or a mesh file taken as it is (box =
//! its bounds plus a margin); a `.toml` scene is reported as not yet supported.

use std::path::{Path, PathBuf};

use clap::Args;
use glam::Vec3A;

use crate::boundary::{self, SignedDistance};
use crate::geometry::MeshSpec;
use crate::sph::kernel::CubicSpline;
use crate::terrain::TerrainSpec;
use crate::{Error, Result};

/// Arguments of `pcsph sdf`.
#[derive(Debug, Args)]
pub struct SdfArgs {
    /// Scene (.toml), DEM (.asc/.hgt/.tif/.png) or mesh (.obj/.stl/.ply).
    pub input: PathBuf,
    /// Write the grid here (.vti).
    #[arg(long)]
    pub vti: Option<PathBuf>,
    /// Node spacing (default: 1/64 of the largest box side).
    #[arg(long)]
    pub cell: Option<f32>,
    /// Kernel smoothing length (default 2.6 × cell).
    #[arg(long)]
    pub h: Option<f32>,
    /// Fit a DEM to this horizontal size in metres: `SX,SY`.
    #[arg(long, value_name = "SX,SY")]
    pub fit: Option<String>,
    /// Elevation range of a PNG DEM: `LO,HI`.
    #[arg(long, value_name = "LO,HI")]
    pub z_range: Option<String>,
    /// Write every N-th node only.
    #[arg(long, default_value_t = 1)]
    pub stride: usize,
    /// Cache directory (default `$PCSPH_CACHE_DIR` or out/cache).
    #[arg(long)]
    pub cache: Option<PathBuf>,
}

/// Bake (or load from `cache_dir`) the boundary of `solid` over `[lo, hi]` and optionally write
/// it as .vti. Returns the grid and whether it was cached.
#[allow(clippy::too_many_arguments)]
pub fn bake(
    solid: &dyn SignedDistance,
    lo: Vec3A,
    hi: Vec3A,
    cell: f32,
    kernel: &CubicSpline,
    cache_dir: &Path,
    vti: Option<&Path>,
    stride: usize,
) -> Result<(boundary::sparse::SparseGrid, bool)> {
    let (g, cached) = boundary::cache::load_or_build(cache_dir, solid, lo, hi, cell, kernel)?;
    if let Some(p) = vti {
        boundary::vti::write_vti(p, &g, stride)?;
    }
    Ok((g, cached))
}

/// Run `pcsph sdf`.
pub fn run(args: &SdfArgs) -> Result<()> {
    let ext = args
        .input
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    let dir = Path::new("");
    let file = args.input.to_string_lossy().to_string();
    let solid: Box<dyn SignedDistance> = match ext.as_str() {
        "toml" => {
            return Err(Error::input(
                &args.input,
                "",
                "scene files are not wired into `pcsph sdf` yet",
                "give a DEM or mesh file directly",
            ))
        }
        "obj" | "stl" | "ply" => MeshSpec::new(file).solid(dir)?,
        _ => {
            let mut s = TerrainSpec::new(file);
            s.fit = args
                .fit
                .as_deref()
                .map(|f| -> Result<_> {
                    let v: Vec<f64> = f.split(',').filter_map(|t| t.trim().parse().ok()).collect();
                    if v.len() != 2 {
                        return Err(Error::input(
                            "--fit",
                            "",
                            format!("'{f}' is not SX,SY"),
                            "give e.g. --fit 10,10",
                        ));
                    }
                    Ok(crate::terrain::Fit {
                        size: [v[0], v[1]],
                        origin: [0.0, 0.0],
                        base: 0.0,
                        relief: None,
                    })
                })
                .transpose()?;
            if let Some(z) = &args.z_range {
                let v: Vec<f64> = z.split(',').filter_map(|t| t.trim().parse().ok()).collect();
                if v.len() == 2 {
                    s.z_range = Some([v[0], v[1]]);
                }
            }
            s.solid(dir)?
        }
    };
    let (mut lo, mut hi) = solid
        .bounds()
        .unwrap_or((Vec3A::splat(-1.0), Vec3A::splat(1.0)));
    let side = (hi - lo).max_element().max(1e-6);
    lo -= Vec3A::splat(0.05 * side);
    hi += Vec3A::splat(0.05 * side);
    let cell = args.cell.unwrap_or(side / 64.0);
    let kernel = CubicSpline::new(args.h.unwrap_or(2.6 * cell), 3);
    let cache = args
        .cache
        .clone()
        .unwrap_or_else(boundary::cache::default_dir);
    let t = std::time::Instant::now();
    let (g, cached) = bake(
        solid.as_ref(),
        lo,
        hi,
        cell,
        &kernel,
        &cache,
        args.vti.as_deref(),
        args.stride,
    )?;
    let (band, all) = g.block_counts();
    eprintln!(
        "{} boundary grid {:?} nodes, {band}/{all} band blocks, {:.1} MB, {:.2} s",
        if cached { "cached" } else { "built" },
        g.dims,
        g.bytes() as f64 / 1e6,
        t.elapsed().as_secs_f64()
    );
    Ok(())
}
