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
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Inspect or convert a DEM file.
    Terrain(cli::terrain::TerrainArgs),
    /// Bake a scene's signed-distance boundary and write it for ParaView.
    Sdf(cli::sdf::SdfArgs),
    /// Re-read a run directory and check it.
    Check(cli::check::CheckArgs),
}

fn main() {
    let args = Cli::parse();
    let res = match &args.cmd {
        Cmd::Terrain(a) => cli::terrain::run(a),
        Cmd::Sdf(a) => cli::sdf::run(a),
        Cmd::Check(a) => cli::check::run(a),
    };
    if let Err(e) = res {
        eprintln!("error: {e}");
        std::process::exit(e.exit_code());
    }
}
