//! `pcsph surface-stats RUN_DIR [--frame K] [--scene S] [--json F]`.

use std::path::PathBuf;

use clap::Args;

use pcsph::surface_report::{surface_stats_run, SurfaceStatsOptions, VariantStats};

/// Arguments of `pcsph surface-stats`.
#[derive(Debug, Args)]
pub struct SurfaceStatsArgs {
    /// The run directory (3D, with .vtu or .ply frames).
    pub input: PathBuf,
    /// Frame to measure (repeat or comma-separate for several; default: every frame).
    #[arg(long, value_delimiter = ',')]
    pub frame: Vec<usize>,
    /// Scene for the [output] mesh settings (default: the scene recorded in run.json).
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// Write the measurements as JSON.
    #[arg(long)]
    pub json: Option<PathBuf>,
}

fn row(name: &str, v: &VariantStats) -> String {
    format!(
        "  {name:<9} {:>9} {:>9} {:>8.3} {:>8.2} {:>8} {:>+8.2} % {:>+7.3} {:>7} {:>6} {:>7.3}",
        v.mesh.vertices,
        v.mesh.triangles,
        v.mesh.roughness_mean_deg,
        v.mesh.roughness_p90_deg,
        v.droplets,
        100.0 * v.volume_error,
        v.volume_offset_dx,
        v.mesh.components,
        v.mesh.genus,
        v.seconds
    )
}

/// Run `pcsph surface-stats`: print raw against processed per frame.
pub fn run(args: &SurfaceStatsArgs) -> pcsph::Result<()> {
    let stats = surface_stats_run(
        &args.input,
        &SurfaceStatsOptions {
            frames: args.frame.clone(),
            scene: args.scene.clone(),
        },
    )?;
    println!(
        "roughness: angle between each vertex normal and its one-ring's mean normal; volume: \
         mesh + droplet spheres against Σ m/ρ; dV/A: the volume correction's offset along \
         the normals in spacings; pieces and genus (handles) of the mesh ({} threads)",
        rayon::current_num_threads()
    );
    println!(
        "  {:<9} {:>9} {:>9} {:>8} {:>8} {:>8} {:>10} {:>7} {:>7} {:>6} {:>7}",
        "mesh",
        "vertices",
        "triangles",
        "mean °",
        "p90 °",
        "droplets",
        "volume",
        "dV/A dx",
        "pieces",
        "genus",
        "s"
    );
    for f in &stats {
        println!(
            "frame {} at t = {:.3} s: {} particles, Σ m/ρ = {:.6} m³",
            f.frame, f.time, f.particles, f.particle_volume
        );
        println!("{}", row("raw", &f.raw));
        println!("{}", row("laplacian", &f.laplacian));
        println!("{}", row("taubin", &f.taubin));
    }
    if let Some(p) = &args.json {
        let text = serde_json::to_string_pretty(&stats).expect("report serialises");
        std::fs::write(p, text).map_err(|e| pcsph::Error::io(p, e))?;
    }
    Ok(())
}
