//! # pcsph
//!
//! Pressure-corrected SPH (Bao, Zhang, Zheng & Wu 2009) for water shots over real terrain.
//!
//! Stages (see docs/architecture.md): [`scene`] → [`terrain`] / [`geometry`] →
//! [`boundary`] → [`sph`] → [`export`]; [`pipeline`] wires them, [`validate`] holds the
//! paper's experiments; [`workflow`] makes scenes from DEMs and estimates their cost, and
//! [`run_dir`] reads and checks finished runs (for users' own tests), and [`reexport`] writes
//! a run's frames again in other formats. The `pcsph` command line (argument parsing, the
//! progress bar) is the binary's own; long work reports through [`progress::Progress`].
//!
//! Conventions: SI units; particle state in `f32`, reductions in `f64`. 2D runs live in the
//! z = 0 plane of the same 3D code path (gravity along −y); 3D runs have z up (gravity along −z).
#![warn(missing_docs)]

pub mod bench;
pub mod bench_shot;
pub mod boundary;
pub mod checkpoint;
pub mod error;
pub mod export;
pub mod geometry;
pub mod interrupt;
pub mod kernel;
pub mod lattice;
pub mod pipeline;
pub mod probes;
pub mod progress;
pub mod reexport;
pub mod run_dir;
pub mod run_lock;
pub mod scene;
pub mod sph;
pub mod stats_csv;
pub mod surface_report;
pub mod terrain;
pub mod validate;
pub mod walls;
pub mod workflow;

pub use error::{Diagnostic, Error, Result};
