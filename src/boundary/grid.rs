//! The baked boundary: signed distance φ, its gradient, and the wall kernel integral
//! Ψ(x) = ∫_solid W(x − y) dy with ∇Ψ, on one regular grid over the domain.
//!
//! Ψ is a discrete convolution of a smoothed solid indicator `H = clamp(½ − φ/Δ, 0, 1)` with
//! the SPH kernel on the grid itself (Δ = grid cell), normalised so that a node deep inside
//! solid gets exactly Ψ = 1. It is computed only in the narrow band |φ| < 2h + Δ; outside it
//! Ψ = 0 (fluid) or 1 (solid) with zero gradient. This handles corners and curved walls alike,
//! where a single nearest-plane value of φ would not.

use glam::Vec3A;
use rayon::prelude::*;

use super::SignedDistance;
use crate::sph::kernel::CubicSpline;

/// What the solver needs from the walls at one point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoundarySample {
    /// Signed distance (negative in solid).
    pub phi: f32,
    /// Unit outward normal of the solid (∇φ, pointing into the fluid).
    pub normal: Vec3A,
    /// Ψ = ∫_solid W(x − y) dy (dimensionless, 0 far from walls, ½ on a flat wall).
    pub psi: f32,
    /// ∇Ψ (1/m), pointing into the solid.
    pub grad_psi: Vec3A,
    /// `G = ∫_solid ((y − x)·g) ∇_x W(x − y) dy` (m/s² per m): the wall pressure term of a
    /// hydrostatically extrapolated wall pressure `p_b(y) = p_i + ρ_i g·(y − x_i)`.
    pub hydro: Vec3A,
}

/// φ, ∇φ, Ψ and ∇Ψ on a regular grid (nz = 1 in 2D), sampled (bi/tri)linearly.
#[derive(Debug, Clone)]
pub struct BoundaryGrid {
    /// 2 or 3.
    pub dim: usize,
    /// Position of node (0, 0, 0).
    pub origin: Vec3A,
    /// Node spacing.
    pub cell: f32,
    /// Nodes per axis.
    pub dims: [usize; 3],
    /// Signed distance per node, x fastest.
    pub phi: Vec<f32>,
    /// ∇φ per node.
    pub grad_phi: Vec<Vec3A>,
    /// Ψ per node.
    pub psi: Vec<f32>,
    /// ∇Ψ per node.
    pub grad_psi: Vec<Vec3A>,
    /// G per node (see [`BoundarySample::hydro`]).
    pub hydro: Vec<Vec3A>,
}

impl BoundaryGrid {
    /// Bake `solid` over the box `[lo, hi]` (enlarged by the kernel support) with node spacing
    /// `cell`, using `kernel` for Ψ.
    #[allow(clippy::too_many_arguments)]
    pub fn build(
        solid: &dyn SignedDistance,
        lo: Vec3A,
        hi: Vec3A,
        cell: f32,
        kernel: &CubicSpline,
        lattice_origin: Vec3A,
        dx: f32,
        gravity: Vec3A,
    ) -> Self {
        let dim = kernel.dim();
        let pad = kernel.support() + 2.0 * cell;
        // Nodes sit on the seed lattice's particle positions (lattice_origin + (k + ½) dx), so
        // particles at rest sample Ψ and ∇Ψ exactly where the ghost sums were taken.
        let anchor = lattice_origin + Vec3A::splat(0.5 * dx);
        let mut origin = anchor + ((lo - Vec3A::splat(pad) - anchor) / cell).floor() * cell;
        let mut dims = [1usize; 3];
        for (a, d) in dims.iter_mut().enumerate().take(dim) {
            *d = ((hi[a] + pad - origin[a]) / cell).ceil() as usize + 1;
        }
        if dim == 2 {
            origin.z = 0.0;
        }
        let n = dims[0] * dims[1] * dims[2];
        let node = |i: usize| -> Vec3A {
            let (x, y, z) = (
                i % dims[0],
                (i / dims[0]) % dims[1],
                i / (dims[0] * dims[1]),
            );
            origin + Vec3A::new(x as f32, y as f32, z as f32) * cell
        };
        let phi: Vec<f32> = (0..n)
            .into_par_iter()
            .map(|i| solid.distance(node(i)))
            .collect();
        let mut g = BoundaryGrid {
            dim,
            origin,
            cell,
            dims,
            phi,
            grad_phi: vec![Vec3A::ZERO; n],
            psi: vec![0.0; n],
            grad_psi: vec![Vec3A::ZERO; n],
            hydro: vec![Vec3A::ZERO; n],
        };
        g.grad_phi = (0..n).into_par_iter().map(|i| g.node_gradient(i)).collect();
        g.bake_psi(solid, kernel, lattice_origin, dx, gravity);
        g
    }

    fn idx(&self, x: usize, y: usize, z: usize) -> usize {
        x + self.dims[0] * (y + self.dims[1] * z)
    }

    /// Central-difference gradient of φ at node i (one-sided at the border), normalised.
    fn node_gradient(&self, i: usize) -> Vec3A {
        let c = [
            i % self.dims[0],
            (i / self.dims[0]) % self.dims[1],
            i / (self.dims[0] * self.dims[1]),
        ];
        let mut g = Vec3A::ZERO;
        for a in 0..self.dim {
            let mut lo = c;
            let mut hi = c;
            lo[a] = lo[a].saturating_sub(1);
            hi[a] = (hi[a] + 1).min(self.dims[a] - 1);
            let span = (hi[a] - lo[a]) as f32 * self.cell;
            g[a] = (self.phi[self.idx(hi[0], hi[1], hi[2])]
                - self.phi[self.idx(lo[0], lo[1], lo[2])])
                / span;
        }
        g.normalize_or_zero()
    }

    /// Ψ and ∇Ψ in the narrow band as sums over "ghost" particles: the particle lattice
    /// (spacing dx, through `lattice_origin`) continued into the solid, each weighted by a
    /// smoothed inside indicator `clamp(½ − φ/dx, 0, 1)`. Against a wall aligned with the seed
    /// lattice this is exactly what fixed dummy particles would give, so a lattice at rest is in
    /// equilibrium at t = 0 (a continuous integral leaves ~10 m/s² spurious forces on the first
    /// rows); elsewhere it is a quadrature of the integral with the particles' own resolution.
    fn bake_psi(
        &mut self,
        solid: &dyn SignedDistance,
        kernel: &CubicSpline,
        lattice_origin: Vec3A,
        dx: f32,
        gravity: Vec3A,
    ) {
        let dim = self.dim;
        let support = kernel.support();
        let band = support + self.cell;
        // Ghost lattice over the grid box plus the support.
        let lo = self.origin - Vec3A::splat(support + dx);
        let mut first = [0i64; 3];
        let mut count = [1usize; 3];
        for a in 0..dim {
            first[a] = ((lo[a] - lattice_origin[a]) / dx - 0.5).floor() as i64;
            let span = (self.dims[a] - 1) as f32 * self.cell + 2.0 * (support + dx);
            count[a] = (span / dx).ceil() as usize + 2;
        }
        let lat_pos = |k: [usize; 3]| -> Vec3A {
            let mut p = Vec3A::ZERO;
            for a in 0..dim {
                p[a] = lattice_origin[a] + ((first[a] + k[a] as i64) as f32 + 0.5) * dx;
            }
            p
        };
        let nlat = count[0] * count[1] * count[2];
        let chi: Vec<f32> = (0..nlat)
            .into_par_iter()
            .map(|i| {
                let k = [
                    i % count[0],
                    (i / count[0]) % count[1],
                    i / (count[0] * count[1]),
                ];
                (0.5 - solid.distance(lat_pos(k)) / dx).clamp(0.0, 1.0)
            })
            .collect();
        let vol = dx.powi(dim as i32);
        let reach = (support / dx).ceil() as i64 + 1;
        let dims = self.dims;
        let (origin, cell) = (self.origin, self.cell);
        let phi = &self.phi;
        let out: Vec<(f32, Vec3A, Vec3A)> = (0..phi.len())
            .into_par_iter()
            .map(|i| {
                if phi[i] > band {
                    return (0.0, Vec3A::ZERO, Vec3A::ZERO);
                }
                let c = [
                    i % dims[0],
                    (i / dims[0]) % dims[1],
                    i / (dims[0] * dims[1]),
                ];
                let x = origin + Vec3A::new(c[0] as f32, c[1] as f32, c[2] as f32) * cell;
                // Nearest ghost lattice index and the range within the support.
                let mut kr = [(0i64, 0i64); 3];
                for a in 0..3 {
                    if a >= dim {
                        continue;
                    }
                    let f = ((x[a] - lattice_origin[a]) / dx - 0.5).round() as i64 - first[a];
                    kr[a] = ((f - reach).max(0), (f + reach).min(count[a] as i64 - 1));
                }
                let (mut s, mut gs, mut hy) = (0.0f32, Vec3A::ZERO, Vec3A::ZERO);
                for kz in kr[2].0..=kr[2].1 {
                    for ky in kr[1].0..=kr[1].1 {
                        for kx in kr[0].0..=kr[0].1 {
                            let k = [kx as usize, ky as usize, kz as usize];
                            let h = chi[k[0] + count[0] * (k[1] + count[1] * k[2])];
                            if h == 0.0 {
                                continue;
                            }
                            let rij = x - lat_pos(k);
                            let r = rij.length();
                            if r < support {
                                s += h * kernel.w(r);
                                let gw = (h * kernel.grad_factor(r)) * rij;
                                gs += gw;
                                hy += (-rij).dot(gravity) * gw;
                            }
                        }
                    }
                }
                (s * vol, gs * vol, hy * vol)
            })
            .collect();
        for (i, (s, gs, hy)) in out.into_iter().enumerate() {
            self.psi[i] = s;
            self.grad_psi[i] = gs;
            self.hydro[i] = hy;
        }
    }

    /// Interpolated φ, normal, Ψ and ∇Ψ at `x`. Points beyond the grid are clamped to it.
    #[inline]
    pub fn sample(&self, x: Vec3A) -> BoundarySample {
        let f = (x - self.origin) / self.cell;
        let mut base = [0usize; 3];
        let mut t = [0.0f32; 3];
        for a in 0..3 {
            if self.dims[a] == 1 {
                continue;
            }
            let fa = f[a].clamp(0.0, (self.dims[a] - 1) as f32 - 1e-4);
            let b = fa.floor();
            base[a] = b as usize;
            t[a] = fa - b;
        }
        let (nx, nxy) = (self.dims[0], self.dims[0] * self.dims[1]);
        let i0 = base[0] + nx * base[1] + nxy * base[2];
        let corners: &[(usize, f32)] = &if self.dim == 2 {
            [
                (i0, (1.0 - t[0]) * (1.0 - t[1])),
                (i0 + 1, t[0] * (1.0 - t[1])),
                (i0 + nx, (1.0 - t[0]) * t[1]),
                (i0 + nx + 1, t[0] * t[1]),
                (i0, 0.0),
                (i0, 0.0),
                (i0, 0.0),
                (i0, 0.0),
            ]
        } else {
            let (a, b, c) = (t[0], t[1], t[2]);
            [
                (i0, (1.0 - a) * (1.0 - b) * (1.0 - c)),
                (i0 + 1, a * (1.0 - b) * (1.0 - c)),
                (i0 + nx, (1.0 - a) * b * (1.0 - c)),
                (i0 + nx + 1, a * b * (1.0 - c)),
                (i0 + nxy, (1.0 - a) * (1.0 - b) * c),
                (i0 + nxy + 1, a * (1.0 - b) * c),
                (i0 + nxy + nx, (1.0 - a) * b * c),
                (i0 + nxy + nx + 1, a * b * c),
            ]
        };
        let mut s = BoundarySample {
            phi: 0.0,
            normal: Vec3A::ZERO,
            psi: 0.0,
            grad_psi: Vec3A::ZERO,
            hydro: Vec3A::ZERO,
        };
        for &(i, w) in corners {
            s.phi += w * self.phi[i];
            s.normal += w * self.grad_phi[i];
            s.psi += w * self.psi[i];
            s.grad_psi += w * self.grad_psi[i];
            s.hydro += w * self.hydro[i];
        }
        s.normal = s.normal.normalize_or_zero();
        s
    }

    /// Memory held by the grid, in bytes.
    pub fn bytes(&self) -> usize {
        self.phi.len() * (2 * 4 + 3 * std::mem::size_of::<Vec3A>())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::boundary::shapes::Tank;

    #[test]
    fn flat_wall_psi_is_half_and_corner_quarter_in_2d() {
        let dx = 0.02;
        let k = CubicSpline::new(1.3 * dx, 2);
        let tank = Tank {
            min: Vec3A::ZERO,
            max: Vec3A::new(1.0, 1.0, 0.0),
            dim: 2,
            open_top: false,
        };
        let g = BoundaryGrid::build(
            &tank,
            Vec3A::ZERO,
            Vec3A::new(1.0, 1.0, 0.0),
            dx / 2.0,
            &k,
            Vec3A::ZERO,
            dx,
            Vec3A::new(0.0, -9.81, 0.0),
        );
        let wall = g.sample(Vec3A::new(0.5, 0.0, 0.0));
        assert!((wall.psi - 0.5).abs() < 0.02, "{}", wall.psi);
        // Ghost-lattice quadrature between grid nodes: tangential part within 1 % of the normal one.
        assert!(
            wall.grad_psi.y < 0.0 && wall.grad_psi.x.abs() < 0.01 * wall.grad_psi.y.abs(),
            "{:?}",
            wall.grad_psi
        );
        let corner = g.sample(Vec3A::new(0.0, 0.0, 0.0));
        assert!((corner.psi - 0.75).abs() < 0.02, "{}", corner.psi);
        let far = g.sample(Vec3A::new(0.5, 0.5, 0.0));
        assert_eq!(far.psi, 0.0);
        assert!((far.phi - 0.5).abs() < 0.006, "{}", far.phi); // ridge of a min(): within half a cell
        let near = g.sample(Vec3A::new(0.5, 0.013, 0.0));
        assert!((near.phi - 0.013).abs() < 1e-4 && (near.normal - Vec3A::Y).length() < 1e-3);
    }
}
