//! `pcsph check`.

use clap::Args;

/// Arguments of `pcsph check`.
#[derive(Debug, Args)]
pub struct CheckArgs {
    /// The run directory (with run.json).
    pub input: std::path::PathBuf,
    /// Also check every frame against this scene's solids (terrain, meshes, tank): report the
    /// deepest particle inside them and fail if one is deeper than `--solid-tolerance`.
    #[arg(long)]
    pub scene: Option<std::path::PathBuf>,
    /// Allowed depth inside a solid with `--scene`, in particle spacings of the run.
    #[arg(long, default_value_t = 0.1)]
    pub solid_tolerance: f32,
}

/// Run `pcsph check`: re-read the run directory, print a summary, or fail (exit 1) naming the
/// files and their problems.
pub fn run(args: &CheckArgs) -> pcsph::Result<()> {
    use pcsph::run_dir::check::{check_run, check_run_with_solid};
    use pcsph::run_dir::read_manifest;
    let solid = match &args.scene {
        Some(scene) => pcsph::pipeline::build_solid(&pcsph::scene::load(scene)?)?,
        None => None,
    };
    let report = match solid {
        None => check_run(&args.input)?,
        Some(solid) => {
            let spacing = read_manifest(&args.input)?.spacing as f32;
            check_run_with_solid(
                &args.input,
                &|x| solid.distance(x),
                args.solid_tolerance * spacing,
            )?
        }
    };
    print!("{report}");
    Ok(())
}
