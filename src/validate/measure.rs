//! Measurements shared by the validation cases.

use glam::Vec3A;
use rayon::prelude::*;

use crate::sph::solver::Solver;

/// RMS over particles of `p_i − ⟨p⟩_i`, where ⟨p⟩_i is the Shepard-smoothed pressure of i's
/// neighbourhood (i included), divided by `scale` (e.g. ρ0 g H).
pub fn pressure_noise(solver: &Solver, scale: f64) -> f64 {
    let ps = &solver.particles;
    let k = &solver.kernel;
    let nl = solver.neighbors();
    let w0 = k.w(0.0);
    let sq: Vec<f64> = (0..ps.len())
        .into_par_iter()
        .map(|i| {
            let (js, _) = nl.of(i);
            let (mut num, mut den) = (w0 * ps.p[i], w0);
            for &j in js {
                let w = k.w((ps.x[i] - ps.x[j as usize]).length());
                num += w * ps.p[j as usize];
                den += w;
            }
            let d = (ps.p[i] - num / den) as f64 / scale;
            d * d
        })
        .collect();
    (sq.iter().sum::<f64>() / sq.len().max(1) as f64).sqrt()
}

/// Number of neighbours of each particle.
pub fn neighbor_counts(solver: &Solver) -> Vec<usize> {
    (0..solver.particles.len())
        .map(|i| solver.neighbors().of(i).0.len())
        .collect()
}

/// Surge front: the largest coordinate along `axis` among particles with at least
/// `min_neighbors` neighbours (so that lone splash particles do not count).
pub fn front_position(solver: &Solver, axis: usize, min_neighbors: usize) -> f32 {
    let counts = neighbor_counts(solver);
    solver
        .particles
        .x
        .iter()
        .zip(&counts)
        .filter(|(_, &c)| c >= min_neighbors)
        .map(|(x, _)| x[axis])
        .fold(f32::MIN, f32::max)
}

/// Positions sorted by particle id.
pub fn positions_by_id(solver: &Solver) -> Vec<Vec3A> {
    let ps = &solver.particles;
    let mut out = vec![Vec3A::ZERO; ps.len()];
    for (x, &id) in ps.x.iter().zip(&ps.id) {
        out[id as usize] = *x;
    }
    out
}

/// Linear interpolation of the series (xs ascending) at x; None outside.
pub fn interpolate(xs: &[f64], ys: &[f64], x: f64) -> Option<f64> {
    if xs.is_empty() || x < xs[0] || x > *xs.last()? {
        return None;
    }
    let k = xs.partition_point(|&v| v <= x).clamp(1, xs.len() - 1);
    let t = (x - xs[k - 1]) / (xs[k] - xs[k - 1]).max(1e-300);
    Some(ys[k - 1] + t * (ys[k] - ys[k - 1]))
}
