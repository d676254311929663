//! Command implementations behind `main.rs` (each subcommand: a clap `Args` struct and `run`).

pub mod check;
pub mod sdf;
pub mod terrain;
