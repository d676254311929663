//! `pcsph terrain`.

use clap::Args;

/// Arguments of `pcsph terrain`.
#[derive(Debug, Args)]
pub struct TerrainArgs {
    /// Input path.
    pub input: std::path::PathBuf,
}

/// Run `pcsph terrain`.
pub fn run(args: &TerrainArgs) -> crate::Result<()> {
    Err(crate::Error::input(
        &args.input,
        "",
        "not implemented yet",
        "wait for the next version",
    ))
}
