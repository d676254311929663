//! Surface tension as the exact gradient of a discrete surface energy: the energy of the
//! normalised colour gradient, in the spirit of He, Wang, Zhang, Liu & Wang (2014), who take
//! the surface energy from |∇c|² so that the force is its derivative.
//!
//! Per particle, with the kernel sums (j over neighbours, i itself included in d_i)
//! `d_i = Σ_j W_ij` (number density, 1/m^d) and `g_i = Σ_j ∇_i W_ij`, the normal is the
//! Shepard-normalised colour gradient `n_i = g_i / d_i` and the particle's volume `1/d_i`. The
//! energy is
//!
//! `E = (k/2) Σ_i |n_i|² / d_i = (k/2) Σ_i |g_i|² / d_i³ ≈ (k/2) ∫ |n|² dV`.
//!
//! In the bulk n = 0, so the bulk holds no energy and feels no force (no virial, no cohesive
//! pressure); n and the volume 1/d are unchanged by a uniform compression, so E is σ × area
//! for a fixed k, with σ = (k/2) ∫|n|² dz across the surface. That integral, for the cubic
//! spline at the run's h/dx, is summed on the lattice's flat face ([`flat_face_integral`]), so
//! `k = 2σ / ∫|n|² dz`; the static ball (unit test) checks the Laplace jump it gives.
//!
//! The force is `F_k = −∂E/∂x_k`. With `a_i = g_i/d_i³`, `b_i = (3/2)|g_i|²/d_i⁴` and the
//! kernel's Hessian H_kj = ∇∇W(x_k − x_j) (even in x_kj, while ∇W is odd):
//!
//! `F_k = −k Σ_j [ H_kj (a_k − a_j) − (b_k + b_j) ∇_k W_kj ]`.
//!
//! Each pair's term is antisymmetric, so the forces sum to zero; E does not change under a
//! rotation, so neither does the angular momentum. The H term is the energy-consistent form of
//! Akinci et al.'s (2013) curvature force `−γ m (n_k − n_j)` (there with the identity in place
//! of H, which is no energy's gradient); the b term, a negative pressure ∝ |n|² in the surface
//! layer, is the tangential tension. Two gathers over the neighbour lists, so the result does
//! not depend on the thread count.

use glam::Vec3A;
use rayon::prelude::*;

use super::solver::det_sum;
use super::terms::PairCtx;
use crate::kernel::CubicSpline;

/// Lower bound on d̂ = V0 Σ_j W_ij in the energy: a flat surface has d̂ ≈ 0.5, a cube's edge
/// and corner 0.3–0.4 and less (as [`super::surface_tension::SHEPARD_FLOOR`] for the colour);
/// a sparser particle's volume 1/d̂, and with it its energy share, is not let grow further.
pub const DENSITY_FLOOR: f32 = 0.3;

/// Per-particle sums of the first gather, in units of the particle volume V0 = m/ρ0 (the
/// sums d and g scaled by V0, ĝ = V0 g and d̂ = V0 d ≈ 1 in the bulk; d⁴ itself overflows f32
/// in 3D).
#[derive(Debug, Clone, Default)]
pub struct EnergyScratch {
    /// â_i = ĝ_i / d̂_i³ = a_i / V0².
    pub a: Vec<Vec3A>,
    /// b̂_i = (3/2)|ĝ_i|² / d̂_i⁴ = b_i / V0².
    pub b: Vec<f32>,
    /// |ĝ_i|² / d̂_i³: particle i's share of E/(k V0/2).
    pub share: Vec<f32>,
}

impl EnergyScratch {
    /// Bytes held.
    pub fn bytes(&self) -> usize {
        use super::vec_bytes;
        vec_bytes(&self.a) + vec_bytes(&self.b) + vec_bytes(&self.share)
    }
}

/// `∫ |n|² dz` across a flat free surface of the lattice (1/m): the sum over the lattice's
/// layers parallel to a face, `Σ_layers |n_l|² / (d_l dx^(d−1))`, each layer's particles
/// carrying the area dx^(d−1) and the volume 1/d_l.
pub fn flat_face_integral(kernel: &CubicSpline, dx: f32) -> f64 {
    let dim = kernel.dim();
    let reach = (kernel.support() / dx).ceil() as i32;
    let zr = if dim == 3 { reach } else { 0 };
    let mut total = 0.0f64;
    // Layer l lies l spacings inside; the half space is the layers at depth ≥ 0, along y.
    for l in 0..=reach {
        let (mut d, mut g) = (kernel.w(0.0) as f64, 0.0f64);
        for z in -zr..=zr {
            for y in -reach..=reach {
                for x in -reach..=reach {
                    let depth = l + y;
                    if depth < 0 || (x, y, z) == (0, 0, 0) {
                        continue;
                    }
                    let r = Vec3A::new(x as f32, y as f32, z as f32) * dx;
                    d += kernel.w(r.length()) as f64;
                    // ∇_i W(x_i − x_j) with x_i at the origin: the y component (the rest cancel).
                    g += (kernel.grad_factor(r.length()) * -r.y) as f64;
                }
            }
        }
        total += g * g / (d * d * d);
    }
    total / (dx as f64).powi(dim as i32 - 1)
}

/// The energy model for one run: k and the kernel.
#[derive(Debug, Clone, Copy)]
pub struct SurfaceEnergy {
    /// Stiffness k (N): σ = (k/2) ∫|n|² dz.
    pub k: f32,
    kernel: CubicSpline,
}

impl SurfaceEnergy {
    /// The model that gives surface tension `sigma` (N/m) on a lattice of spacing `dx`.
    pub fn new(sigma: f32, kernel: CubicSpline, dx: f32) -> Self {
        let k = 2.0 * sigma as f64 / flat_face_integral(&kernel, dx);
        SurfaceEnergy {
            k: k as f32,
            kernel,
        }
    }

    /// First gather: a, b and the energy shares of every particle.
    pub fn gather(&self, ctx: &PairCtx, s: &mut EnergyScratch) {
        let n = ctx.x.len();
        let v0 = ctx.params.mass / ctx.params.rest_density;
        let w0 = self.kernel.w(0.0);
        let mut sums = vec![(Vec3A::ZERO, 0.0f32, 0.0f32); n];
        sums.par_iter_mut().enumerate().for_each(|(i, out)| {
            let xi = ctx.x[i];
            let (mut g, mut d) = (Vec3A::ZERO, w0);
            // F_ij from r here rather than the list's: E is then a function of the positions
            // alone, whatever state the list's factors are in.
            for &j in ctx.nl.of(i).j {
                let xij = xi - ctx.x[j as usize];
                let r = xij.length();
                g += self.kernel.grad_factor(r) * xij;
                d += self.kernel.w(r);
            }
            let (g, d) = (v0 * g, v0 * d);
            let g2 = g.length_squared();
            // Below the floor the volume 1/d̂ stops growing: E = |ĝ|²/floor³ there, whose
            // derivative has no d term (b = 0). Continuous in the positions.
            let (d, bd) = if d > DENSITY_FLOOR {
                (d, 1.0)
            } else {
                (DENSITY_FLOOR, 0.0)
            };
            let d3 = d * d * d;
            *out = (g / d3, bd * 1.5 * g2 / (d3 * d), g2 / d3);
        });
        s.a = sums.iter().map(|t| t.0).collect();
        s.b = sums.iter().map(|t| t.1).collect();
        s.share = sums.iter().map(|t| t.2).collect();
    }

    /// The energy E (J) of the last [`SurfaceEnergy::gather`] for particle volume `v0`.
    pub fn energy(&self, s: &EnergyScratch, v0: f32) -> f64 {
        0.5 * self.k as f64 * v0 as f64 * det_sum(s.share.len(), |i| s.share[i] as f64)
    }

    /// Add `F_k / m` to `acc` (runs [`SurfaceEnergy::gather`] first).
    pub fn add_acceleration(&self, ctx: &PairCtx, s: &mut EnergyScratch, acc: &mut [Vec3A]) {
        self.gather(ctx, s);
        let v0 = ctx.params.mass / ctx.params.rest_density;
        let scale = self.k * v0 * v0 / ctx.params.mass;
        let (a, b) = (&s.a, &s.b);
        acc.par_iter_mut().enumerate().for_each(|(k, out)| {
            let xk = ctx.x[k];
            let mut f = Vec3A::ZERO;
            for &j in ctx.nl.of(k).j {
                let j = j as usize;
                let xkj = xk - ctx.x[j];
                let r = xkj.length();
                let fkj = self.kernel.grad_factor(r);
                f += self.kernel.hessian_dot(xkj, r, a[k] - a[j]) - ((b[k] + b[j]) * fkj) * xkj;
            }
            *out -= scale * f;
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sph::surface_tension::tests::LatticeBall;

    /// The force is minus the gradient of the energy: a central difference of E against each
    /// coordinate of a few surface and interior particles of a jittered lattice ball.
    #[test]
    fn the_force_is_minus_the_energy_gradient() {
        for dim in [2, 3] {
            let mut ball = LatticeBall::new(dim, 4.0);
            let dx = ball.params.spacing;
            for (i, p) in ball.x.iter_mut().enumerate() {
                let h = (i as f32 * 0.618_034).fract() - 0.5;
                let g = (i as f32 * 0.414_213).fract() - 0.5;
                *p += Vec3A::new(h, g, if dim == 3 { h * g } else { 0.0 }) * (0.2 * dx);
            }
            let model = SurfaceEnergy::new(0.0728, ball.kernel, dx);
            let mut s = EnergyScratch::default();
            let mut acc = vec![Vec3A::ZERO; ball.x.len()];
            model.add_acceleration(&ball.ctx(), &mut s, &mut acc);
            let m = ball.params.mass;
            // Pairwise antisymmetric: the forces cancel (to f32 rounding of the sums).
            let net = acc.iter().fold(Vec3A::ZERO, |s, a| s + *a);
            let total = acc.iter().map(|a| a.length()).sum::<f32>();
            assert!(net.length() < 1e-5 * total, "{dim}D: net {net} of {total}");
            let e = 1e-3 * dx;
            for i in [0, ball.x.len() / 2, ball.x.len() - 1] {
                for axis in 0..dim {
                    let mut energy_at = |shift: f32| {
                        let keep = ball.x[i];
                        ball.x[i][axis] += shift;
                        let mut s = EnergyScratch::default();
                        model.gather(&ball.ctx(), &mut s);
                        ball.x[i] = keep;
                        model.energy(&s, m / ball.params.rest_density)
                    };
                    let fd = -(energy_at(e) - energy_at(-e)) / (2.0 * e as f64);
                    let f = (m * acc[i][axis]) as f64;
                    let scale = (m * acc[i].length()) as f64;
                    assert!(
                        (fd - f).abs() < 0.01 * scale,
                        "{dim}D particle {i} axis {axis}: -dE/dx {fd:.4e} vs F {f:.4e}"
                    );
                }
            }
        }
    }
}
