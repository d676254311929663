//! `pcsph check`.

use clap::Args;

/// Arguments of `pcsph check`.
#[derive(Debug, Args)]
pub struct CheckArgs {
    /// Input path.
    pub input: std::path::PathBuf,
}

/// Run `pcsph check`.
pub fn run(args: &CheckArgs) -> crate::Result<()> {
    Err(crate::Error::input(
        &args.input,
        "",
        "not implemented yet",
        "wait for the next version",
    ))
}
