//! The `pcsph` command line. Parsing only: every command is a library call.

use clap::{Parser, Subcommand};
use pcsph::cli;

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
    /// Re-read a run directory and check it.
    Check(cli::check::CheckArgs),
    /// Time the solver on a scene (seconds per step, stages, pairs/s, memory).
    Bench(cli::bench::BenchArgs),
}

fn main() {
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
        Cmd::Bench(a) => cli::bench::run(a),
    };
    if let Err(e) = res {
        eprintln!("error: {e}");
        std::process::exit(e.exit_code());
    }
}
