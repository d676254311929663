//! The paper's experiments and physics checks as library functions behind `pcsph validate`.

pub mod dambreak;
pub mod divergence;
pub mod hydrostatic;
pub mod measure;
pub mod reference;
