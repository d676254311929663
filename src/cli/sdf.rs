//! `pcsph sdf`: bake a signed-distance boundary and write it as .vti for ParaView.
//!
//! A scene (`.toml`) is baked exactly as `pcsph run` bakes it (same solid, grid and cache
//! entry; `--preview`/`--spacing` as for `run`). A DEM or mesh file is taken as it is, over
//! its bounds plus a margin.

use pcsph::boundary::grid::GridSpec;
use std::path::{Path, PathBuf};

use clap::Args;
use glam::Vec3A;

use pcsph::boundary::grid::BoundaryGrid;
use pcsph::boundary::{self, SignedDistance};
use pcsph::geometry::MeshSpec;
use pcsph::kernel::CubicSpline;
use pcsph::terrain::TerrainSpec;
use pcsph::{Error, Result};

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
    /// Kernel smoothing length (default 1.3 × cell; the seed lattice spacing is the cell).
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
    /// Scene only: bake at the scene's preview spacing.
    #[arg(long)]
    pub preview: bool,
    /// Scene only: override the particle spacing (m).
    #[arg(long)]
    pub spacing: Option<f32>,
}

fn report(g: &BoundaryGrid, cached: bool, seconds: f64) {
    let (band, all) = g.block_counts();
    eprintln!(
        "{} boundary grid {:?} nodes, {band}/{all} band blocks, {:.1} MB, {seconds:.2} s",
        if cached { "cached" } else { "built" },
        g.dims,
        g.bytes() as f64 / 1e6,
    );
}

fn run_scene(args: &SdfArgs, cache: &Path) -> Result<()> {
    let setup = pcsph::scene::load(&args.input)?;
    let setup = match (args.spacing, args.preview) {
        (Some(dx), _) => setup.with_spacing(dx)?,
        (None, true) => setup.with_spacing(setup.preview_spacing)?,
        _ => setup,
    };
    let Some((pcsph::pipeline::Boundary { grid: g, .. }, b)) =
        pcsph::pipeline::cached_boundary(&setup, cache)?
    else {
        return Err(Error::input(
            &args.input,
            "[[boundary]]",
            "the scene has no solid boundary",
            "add a [[boundary]] entry (tank, box, plane, terrain or mesh)",
        ));
    };
    report(&g, b.cached, b.seconds);
    if let Some(p) = &args.vti {
        pcsph::export::vtk::write_vti(p, &g.to_dense(args.stride))?;
    }
    Ok(())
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
    let cache = args
        .cache
        .clone()
        .unwrap_or_else(boundary::cache::default_dir);
    let file = args.input.to_string_lossy().to_string();
    let solid: Box<dyn SignedDistance> = match ext.as_str() {
        "toml" => return run_scene(args, &cache),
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
                    Ok(pcsph::terrain::Fit {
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
    let kernel = CubicSpline::new(args.h.unwrap_or(1.3 * cell), 3);
    let t = std::time::Instant::now();
    let (g, cached) = boundary::cache::load_or_build(
        &cache,
        solid.as_ref(),
        &GridSpec {
            lo,
            hi,
            cell,
            kernel,
            lattice_origin: lo,
            dx: cell,
            gravity: Vec3A::new(0.0, 0.0, -9.81),
        },
    )?;
    report(&g, cached, t.elapsed().as_secs_f64());
    if let Some(p) = &args.vti {
        pcsph::export::vtk::write_vti(p, &g.to_dense(args.stride))?;
    }
    Ok(())
}
