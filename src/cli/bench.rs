//! `pcsph bench [SCENE]`: solver throughput on a scene.

use std::path::PathBuf;

use clap::Args;

use crate::bench::{self, BenchOptions};

/// Arguments of `pcsph bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Scene file (TOML); default: a built-in 3D block of about 100k particles in a tank.
    pub scene: Option<PathBuf>,
    /// Timed steps (after 2 warm-up steps).
    #[arg(long, default_value_t = 10)]
    pub steps: usize,
    /// Particle spacing in metres (overrides the scene).
    #[arg(long)]
    pub spacing: Option<f32>,
    /// Also write the report as JSON.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Do not time the one-frame export.
    #[arg(long)]
    pub no_export: bool,
    /// Correction iterations (overrides a `bao2009` scene's `[solver.correction] iterations`).
    #[arg(long)]
    pub iterations: Option<u32>,
    /// Verlet skin in units of h (overrides the scene's `[solver] verlet_skin`; 0: no
    /// candidate lists, the exact lists are rebuilt every step).
    #[arg(long)]
    pub verlet_skin: Option<f32>,
    /// Start from a frame of a run (`.vtu`/`.ply` with velocities; same scene and spacing)
    /// instead of the initial state, to time a fast phase (splashes rebuild the lists often).
    #[arg(long)]
    pub from_frame: Option<PathBuf>,
}

/// Run the benchmark and print its table.
pub fn run(a: &BenchArgs) -> crate::Result<()> {
    if a.steps == 0 {
        return Err(crate::Error::input(
            "--steps",
            "",
            "must be at least 1",
            "give a positive step count, e.g. --steps 10",
        ));
    }
    super::run::check_spacing(a.spacing)?;
    if let Some((problem, fix)) = a
        .verlet_skin
        .and_then(|s| crate::sph::solver::verlet_skin_problem(s as f64))
    {
        return Err(crate::Error::input("--verlet-skin", "", problem, fix));
    }
    let opts = BenchOptions {
        scene: a.scene.clone(),
        steps: a.steps,
        spacing: a.spacing,
        no_export: a.no_export,
        iterations: a.iterations,
        verlet_skin: a.verlet_skin,
        from_frame: a.from_frame.clone(),
        ..Default::default()
    };
    // Threads: the global `--threads` flag (also accepted after `bench`) sizes the pool.
    let report = bench::run(&opts)?;
    print!("{}", bench::table(&report));
    if let Some(p) = &a.json {
        let text = serde_json::to_string_pretty(&report).expect("report serialises");
        std::fs::write(p, text).map_err(|e| crate::Error::io(p, e))?;
    }
    Ok(())
}
