//! The SPH solver: kernel, neighbour search, physics terms, Bao et al. (2009) pressure
//! correction, time stepping and the stability guard.

pub mod kernel;
