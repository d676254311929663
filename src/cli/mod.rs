//! Command implementations behind `main.rs` (each subcommand: a clap `Args` struct and `run`),
//! part of the binary only: the library has no argument parsing or terminal output of its own.

pub mod bench;
pub mod casa2009;
pub mod check;
pub mod export;
pub mod progress;
pub mod run;
pub mod scene;
pub mod sdf;
pub mod surface_stats;
pub mod sweep;
pub mod terrain;
pub mod validate;
