//! `pcsph sdf`.

use clap::Args;

/// Arguments of `pcsph sdf`.
#[derive(Debug, Args)]
pub struct SdfArgs {
    /// Input path.
    pub input: std::path::PathBuf,
}

/// Run `pcsph sdf`.
pub fn run(args: &SdfArgs) -> crate::Result<()> {
    Err(crate::Error::input(
        &args.input,
        "",
        "not implemented yet",
        "wait for the next version",
    ))
}
