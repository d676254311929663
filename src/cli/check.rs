//! `pcsph check`.

use clap::Args;

/// Arguments of `pcsph check`.
#[derive(Debug, Args)]
pub struct CheckArgs {
    /// The run directory (with run.json).
    pub input: std::path::PathBuf,
}

/// Run `pcsph check`: re-read the run directory, print a summary, or fail (exit 1) naming the
/// files and their problems.
pub fn run(args: &CheckArgs) -> crate::Result<()> {
    let report = crate::export::check::check_run(&args.input)?;
    print!("{report}");
    Ok(())
}
