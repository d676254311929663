//! Command implementations behind `main.rs` (each subcommand: a clap `Args` struct and `run`).

pub mod bench;
pub mod check;
pub mod run;
pub mod sdf;
pub mod terrain;
pub mod validate;
