//! The paper's experiments and physics checks as library functions behind `pcsph validate`.

pub mod all;
pub mod boundary;
pub mod dambreak;
pub mod divergence;
pub mod drop;
pub mod failure;
pub mod hydrostatic;
pub mod measure;
pub mod reference;
pub mod spheric2;
pub mod sweep;
pub mod sweep_cells;
pub mod variants;
