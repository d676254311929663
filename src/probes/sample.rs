//! Probe values from the particle state (see the module docs of [`crate::probes`] for the rules).

use glam::Vec3A;
use rayon::prelude::*;

use super::{Probe, ProbeKind};
use crate::kernel::CubicSpline;
use crate::sph::solver::Solver;

/// Steps of the downward scan of a level gauge, in particle spacings.
const LEVEL_SCAN_STEP_DX: f32 = 0.25;
/// Bisections of the bracketed crossing (dx/4 / 2^10 = dx/4096).
const LEVEL_BISECTIONS: usize = 10;
/// The colour that marks the free surface (a half-filled kernel).
pub const LEVEL_THRESHOLD: f64 = 0.5;

/// The value of `probe` in the solver's current state (Pa or m).
pub fn sample(probe: &Probe, solver: &Solver) -> f64 {
    let ps = &solver.particles;
    match probe.kind {
        ProbeKind::Pressure => pressure_at(probe.point, &ps.x, &ps.p, &solver.kernel),
        ProbeKind::Level => {
            let up = solver.params.up_axis();
            let volumes = Volumes {
                mass: solver.params.mass,
                rho: &ps.rho,
            };
            level_at(
                probe.point,
                up,
                &ps.x,
                volumes,
                &solver.kernel,
                solver.params.spacing,
            )
        }
    }
}

/// Indices (ascending) of the positions for which `near` holds: a parallel filter that keeps
/// the array order, so the sums over them do not depend on the thread count.
fn candidates(x: &[Vec3A], near: impl Fn(Vec3A) -> bool + Sync) -> Vec<u32> {
    x.par_iter()
        .enumerate()
        .filter(|(_, &xi)| near(xi))
        .map(|(i, _)| i as u32)
        .collect()
}

/// Σ p_j W / Σ W over the particles within the support of `point`; 0 when there is none.
pub fn pressure_at(point: Vec3A, x: &[Vec3A], p: &[f32], kernel: &CubicSpline) -> f64 {
    let r2 = kernel.support() * kernel.support();
    let (mut num, mut den) = (0.0f64, 0.0f64);
    for j in candidates(x, |xj| (xj - point).length_squared() < r2) {
        let w = kernel.w((x[j as usize] - point).length()) as f64;
        num += w * p[j as usize] as f64;
        den += w;
    }
    if den > 0.0 {
        num / den
    } else {
        0.0
    }
}

/// Particle volumes m / ρ_j.
#[derive(Debug, Clone, Copy)]
pub struct Volumes<'a> {
    /// Particle mass (kg).
    pub mass: f32,
    /// Densities.
    pub rho: &'a [f32],
}

/// The highest elevation along axis `up` above `gauge` (its bottom as the `up` coordinate)
/// where the colour Σ V_j W reaches [`LEVEL_THRESHOLD`]; the bottom when it does nowhere.
pub fn level_at(
    gauge: Vec3A,
    up: usize,
    x: &[Vec3A],
    volumes: Volumes,
    kernel: &CubicSpline,
    dx: f32,
) -> f64 {
    let support = kernel.support();
    let horizontal = |v: Vec3A| {
        let mut v = v;
        v[up] = 0.0;
        v
    };
    let column = candidates(x, |xj| {
        horizontal(xj - gauge).length_squared() < support * support
    });
    let bottom = gauge[up];
    let Some(top) = column
        .iter()
        .map(|&j| x[j as usize][up])
        .fold(None, |m: Option<f32>, z| Some(m.map_or(z, |m| m.max(z))))
    else {
        return bottom as f64;
    };
    let colour = |z: f32| -> f64 {
        let mut at = gauge;
        at[up] = z;
        column
            .iter()
            .map(|&j| {
                let j = j as usize;
                (volumes.mass / volumes.rho[j]) as f64 * kernel.w((x[j] - at).length()) as f64
            })
            .sum()
    };
    let step = LEVEL_SCAN_STEP_DX * dx;
    // Above `top + support` the colour is 0; walk down until it reaches the threshold.
    let mut above = top + support;
    let mut z = above - step;
    loop {
        if z <= bottom {
            return if colour(bottom) >= LEVEL_THRESHOLD {
                bisect(&colour, bottom, above) as f64
            } else {
                bottom as f64
            };
        }
        if colour(z) >= LEVEL_THRESHOLD {
            return bisect(&colour, z, above) as f64;
        }
        above = z;
        z -= step;
    }
}

/// The threshold crossing between `wet` (colour ≥ threshold) and `dry` (below), bisected.
fn bisect(colour: &impl Fn(f32) -> f64, wet: f32, dry: f32) -> f32 {
    let (mut wet, mut dry) = (wet, dry);
    for _ in 0..LEVEL_BISECTIONS {
        let mid = 0.5 * (wet + dry);
        if colour(mid) >= LEVEL_THRESHOLD {
            wet = mid;
        } else {
            dry = mid;
        }
    }
    0.5 * (wet + dry)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 2D lattice of unit-density water filling [0, 1] × [0, depth] at spacing dx.
    fn lattice(dx: f32, depth: f32) -> Vec<Vec3A> {
        let (nx, ny) = ((1.0 / dx).round() as usize, (depth / dx).round() as usize);
        (0..nx * ny)
            .map(|c| {
                Vec3A::new(
                    ((c % nx) as f32 + 0.5) * dx,
                    ((c / nx) as f32 + 0.5) * dx,
                    0.0,
                )
            })
            .collect()
    }

    #[test]
    fn a_linear_pressure_field_is_interpolated_exactly_in_the_bulk_and_air_reads_zero() {
        let dx = 0.02;
        let x = lattice(dx, 0.5);
        let k = CubicSpline::new(1.3 * dx, 2);
        // p = 1000 g (0.5 − y): the symmetric lattice makes the Shepard mean exact.
        let p: Vec<f32> = x.iter().map(|v| 9810.0 * (0.5 - v.y)).collect();
        let at = pressure_at(Vec3A::new(0.5, 0.25, 0.0), &x, &p, &k);
        assert!((at - 9810.0 * 0.25).abs() < 1.0, "{at}");
        assert_eq!(pressure_at(Vec3A::new(0.5, 0.9, 0.0), &x, &p, &k), 0.0);
    }

    #[test]
    fn the_level_of_a_lattice_at_rest_is_its_depth_and_a_dry_gauge_reads_its_bottom() {
        let dx = 0.02;
        let x = lattice(dx, 0.3);
        let rho = vec![1000.0f32; x.len()];
        let v = Volumes {
            mass: 1000.0 * dx * dx,
            rho: &rho,
        };
        let k = CubicSpline::new(1.3 * dx, 2);
        let level = level_at(Vec3A::new(0.5, 0.0, 0.0), 1, &x, v, &k, dx);
        // The lattice's colour crosses ½ within 0.05 dx of the block's top (measured: 0.3006).
        assert!((level - 0.3).abs() < 0.05 * dx as f64, "{level}");
        let dry = level_at(Vec3A::new(1.5, -0.1, 0.0), 1, &x, v, &k, dx);
        assert_eq!(dry, -0.1f32 as f64);
    }
}
