//! The `pcsph` command line. Parsing only: every command is a library call.

use clap::{Parser, Subcommand};

mod cli;

#[derive(Parser)]
#[command(
    name = "pcsph",
    version,
    about = "Pressure-corrected SPH water shots over real terrain"
)]
struct Cli {
    /// Worker threads (default: all cores).
    #[arg(long, global = true)]
    threads: Option<usize>,
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Run a scene into a run directory.
    Run(cli::run::RunArgs),
    /// The paper's experiments and physics checks.
    Validate(cli::validate::ValidateArgs),
    /// Inspect or convert a DEM file.
    Terrain(cli::terrain::TerrainArgs),
    /// Bake a scene's signed-distance boundary and write it for ParaView.
    Sdf(cli::sdf::SdfArgs),
    /// Make a scene from a DEM, estimate its cost, draw its preview.
    Scene(cli::scene::SceneArgs),
    /// Re-read a run directory and check it.
    Check(cli::check::CheckArgs),
    /// Write a run's frames again in other formats or render settings, without re-running.
    Export(cli::export::ExportArgs),
    /// Roughness and volume of a run's fluid surface, splashsurf alone against post-processed.
    SurfaceStats(cli::surface_stats::SurfaceStatsArgs),
    /// Write the "CASA 2009" obstacle heightmap (experiment 6) as an ESRI ASCII grid.
    Casa2009(cli::casa2009::Casa2009Args),
    /// Speed against accuracy: run a scene over a grid of methods and settings.
    Sweep(cli::sweep::SweepArgs),
    /// Time the solver on a scene (seconds per step, stages, pairs/s, memory).
    Bench(cli::bench::BenchArgs),
}

/// A reader that closes the pipe early (`pcsph validate ... | head`) ends the output quietly, as
/// Unix tools do, instead of a panic at the next print.
#[cfg(unix)]
fn restore_default_sigpipe() {
    // SAFETY: called first thing in main, before any other thread exists; SIG_DFL is a valid
    // disposition for SIGPIPE.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

fn main() {
    #[cfg(unix)]
    restore_default_sigpipe();
    let args = Cli::parse();
    if let Some(n) = args.threads {
        if n == 0 {
            eprintln!("error: --threads: must be at least 1. Fix: give a positive thread count");
            std::process::exit(1);
        }
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
            .expect("thread pool is set once");
    }
    let res = match &args.cmd {
        Cmd::Run(a) => cli::run::run(a),
        Cmd::Validate(a) => cli::validate::run(a),
        Cmd::Terrain(a) => cli::terrain::run(a),
        Cmd::Sdf(a) => cli::sdf::run(a),
        Cmd::Check(a) => cli::check::run(a),
        Cmd::Export(a) => cli::export::run(a),
        Cmd::Scene(a) => cli::scene::run(a),
        Cmd::SurfaceStats(a) => cli::surface_stats::run(a),
        Cmd::Casa2009(a) => cli::casa2009::run(a),
        Cmd::Sweep(a) => cli::sweep::run(a),
        Cmd::Bench(a) => cli::bench::run(a),
    };
    if let Err(e) = res {
        eprintln!("error: {e}");
        std::process::exit(e.exit_code());
    }
}
