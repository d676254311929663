//! The SPH solver: neighbour search, physics terms, Bao et al. (2009) pressure
//! correction, time stepping and the stability guard.
//!
//! One code path serves 2D and 3D: 2D particles live in the z = 0 plane, the kernel is
//! normalised for the run's dimension and the cell grid has a single layer in z.

pub mod advance;
pub mod bao2009_correction;
pub mod iisph;
pub mod neighbors;
pub mod pair_potential;
pub mod params;
pub mod pressure_solver;
pub mod solver;
pub mod stability;
pub mod stages;
pub mod surface_energy;
pub mod surface_energy_grid;
pub mod surface_energy_normalised;
pub mod surface_tension;
pub mod terms;

/// Bytes a vector holds (its capacity), for the memory breakdown.
pub(crate) fn vec_bytes<T>(v: &Vec<T>) -> usize {
    v.capacity() * std::mem::size_of::<T>()
}
