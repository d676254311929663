//! Surface tension as the exact gradient of a discrete surface energy: σ times the area that
//! the colour gradient measures, so that the force is the energy's derivative (in the spirit of
//! He, Wang, Zhang, Liu & Wang 2014, who take the surface energy from the colour gradient).
//!
//! Per particle, with the kernel sums (j over neighbours, i itself included in d_i)
//! `d_i = V0 Σ_j W_ij` (≈ 1 in the bulk, ≈ ½ on a face) and `g_i = V0 Σ_j ∇_i W_ij` (1/m, the
//! colour gradient, pointing into the fluid), V0 = m/ρ0, the energy is
//!
//! `E = k Σ_i φ(|g_i|) / d_i + k_core Σ_pairs w(r_ij)`, `φ(s) = √(s² + ε²) − ε`.
//!
//! * `Σ_i V0 |g_i| / d_i` is `∫ |∇c| dV` with each particle's volume V0/d_i. By the co-area
//!   formula that is the interface's area times the colour's jump, whatever the interface's
//!   width: the energy is homogeneous of degree one in the gradient, so spreading the surface
//!   over more particles does not lower it. (The earlier form of this model,
//!   `Σ |g|² / d³`, fell as 1/width, and the drop lowered it that way instead of by rounding
//!   off; its 1/d³ also made the cube's corners 10× stiffer than its faces.)
//! * `k = σ V0 / I`, with I = `Σ φ(|g|) dx / d` summed through the layers of the lattice's flat
//!   face ([`flat_face_integral`]; 0.57 in 2D at h = 1.3 dx).
//! * ε = [`EPSILON_H`]/h rounds |g| off in the bulk, where g is only the lattice's disorder
//!   (|g| h ≈ 0.01–0.05, against 0.59 in a flat face's outer layer and 0.06–0.07 in the next):
//!   φ is smooth there, and the normal `u = g/√(|g|² + ε²)` fades to 0 instead of being a unit
//!   vector of noise.
//! * The core `w(r) = (1 − r/r_c)³` for r < r_c = [`CORE_REACH`] dx, with
//!   `k_core = `[`CORE_STIFFNESS`]` k/h`: zero on the lattice, it stops the pairing of
//!   particles that the colour energy otherwise drives (a merged pair raises d and so lowers
//!   |g|/d), against which the cubic spline's pressure force, zero at r = 0, does not push back.
//!
//! The force is `F_k = −∂E/∂x_k`. With `a_i = u_i/d_i`, `b_i = φ(|g_i|)/d_i²`, the kernel's
//! Hessian H_kj = ∇∇W(x_k − x_j) (even in x_kj, while ∇W is odd),
//! `∂g_i/∂x_k = V0 (δ_ik Σ_j H_ij − H_ik)` and `∂d_i/∂x_k = V0 (δ_ik Σ_j ∇_k W_kj + ∇_k W_ki)`:
//!
//! `F_k = −k V0 Σ_j [ H_kj (a_k − a_j) − (b_k + b_j) ∇_k W_kj ] − k_core Σ_j w'(r_kj) x̂_kj`.
//!
//! Each pair's term is antisymmetric, so the forces sum to zero; E does not change under a
//! rotation, so neither does the angular momentum. The H term is the energy-consistent form of
//! Akinci et al.'s (2013) curvature force `−γ m (n_k − n_j)` (there with the identity in place
//! of H, which is no energy's gradient). In the bulk u ≈ 0 and d ≈ 1: no bulk pressure or
//! virial. Two gathers over the neighbour lists, so the result does not depend on the thread
//! count.
//!
//! What it does not yet do (docs/surface_tension.md): on a flat lattice face the energy's
//! derivative by each layer's normal position is not zero (≈ σ/dx per layer, outward on the
//! second layer and inward on the third and fourth), so the surface layers stretch apart, the
//! drop's interior goes into tension and the discrete energy falls below σ × the sphere's area.

use glam::Vec3A;
use rayon::prelude::*;

use super::solver::det_sum;
use super::terms::PairCtx;
use crate::kernel::CubicSpline;

/// ε h: where |g| h is well below this, the energy is a smooth quadratic in g and the normal
/// fades to 0.
pub const EPSILON_H: f32 = 0.05;

/// The core's stiffness k_core h / k. Without the core the 3D cube at 0.5 mm tripped the
/// density guard at t = 0.085 s; with 2 it runs (docs/surface_tension.md).
pub const CORE_STIFFNESS: f32 = 2.0;
/// The core's reach r_c / dx: inside the lattice's nearest-neighbour distance, so that the
/// core holds no energy on the lattice.
pub const CORE_REACH: f32 = 0.75;

/// The repulsive core `w(r) = (1 − r/r_c)³` (r < r_c) and −dw/dr.
pub(crate) fn core(r: f32, rc: f32) -> (f32, f32) {
    if r >= rc {
        return (0.0, 0.0);
    }
    let t = 1.0 - r / rc;
    (t * t * t, 3.0 * t * t / rc)
}

/// Per particle, the number density `V0 Σ_j W_ij` (i included) and the core sum `Σ_j w(r_ij)`
/// over its row: the first gather of the normalised and grid energy models.
pub(crate) fn density_and_core(
    ctx: &PairCtx,
    kernel: &CubicSpline,
    v0: f32,
    rc: f32,
) -> Vec<(f32, f32)> {
    let w0 = kernel.w(0.0);
    (0..ctx.x.len())
        .into_par_iter()
        .map(|i| {
            let xi = ctx.x[i];
            let (mut d, mut c) = (w0, 0.0f32);
            for &j in ctx.nl.of(i).j {
                let r = (xi - ctx.x[j as usize]).length();
                d += kernel.w(r);
                c += core(r, rc).0;
            }
            (v0 * d, c)
        })
        .collect()
}

/// The repulsive core's term of the pair k, j in the energy models' force sums,
/// `scale (−w'(r)) x̂_kj` (to be subtracted); None outside the core's reach.
#[inline(always)]
pub(crate) fn core_push(xkj: Vec3A, r: f32, rc: f32, scale: f32) -> Option<Vec3A> {
    let push = core(r, rc).1;
    (push > 0.0).then(|| (scale * push / r.max(1e-30)) * xkj)
}

/// The pair sum of particle k's force in the energy models: `Σ_j term(j, x_kj, r)` over k's
/// row, less the repulsive core's push ([`core_push`]) of each pair within its reach. The
/// models differ only in `term`.
#[inline(always)]
pub(crate) fn pair_force_sum(
    ctx: &PairCtx,
    k: usize,
    rc: f32,
    core_scale: f32,
    term: impl Fn(usize, Vec3A, f32) -> Vec3A,
) -> Vec3A {
    let xk = ctx.x[k];
    let mut f = Vec3A::ZERO;
    for &j in ctx.nl.of(k).j {
        let j = j as usize;
        let xkj = xk - ctx.x[j];
        let r = xkj.length();
        f += term(j, xkj, r);
        if let Some(push) = core_push(xkj, r, rc, core_scale) {
            f -= push;
        }
    }
    f
}

/// Per-particle results of the first gather.
#[derive(Debug, Clone, Default)]
pub struct EnergyScratch {
    /// a_i = u_i / d_i, with the rounded-off normal u_i = g_i / √(|g_i|² + ε²) (|u| < 1).
    pub a: Vec<Vec3A>,
    /// b_i = φ(|g_i|) / d_i² (1/m).
    pub b: Vec<f32>,
    /// φ(|g_i|) / d_i (1/m): particle i's share of E/k.
    pub share: Vec<f32>,
}

impl EnergyScratch {
    /// Bytes held.
    pub fn bytes(&self) -> usize {
        use super::vec_bytes;
        vec_bytes(&self.a) + vec_bytes(&self.b) + vec_bytes(&self.share)
    }
}

/// φ(s) = √(s² + ε²) − ε and the normal's scale 1/√(s² + ε²), for s² = `s2`.
pub(crate) fn rounded_norm(s2: f32, eps: f32) -> (f32, f32) {
    let root = (s2 + eps * eps).sqrt();
    // s²/(root + ε) = root − ε without the cancellation at small s.
    (s2 / (root + eps), 1.0 / root)
}

/// The kernel sums of a flat lattice face, layer by layer: for the layer at depth l spacings
/// (l = 0 the outer one, the half space at depth ≥ 0 along y), `(Σ_j w_j W_lj, Σ_j w_j ∇_l W_lj·ŷ)`
/// over the half space's particles with the weight `w_j = weight(depth of j)` (the layer's own
/// particle included in the first sum with its own weight, not in the second: ∇W(0) = 0).
pub(crate) fn face_sums(
    kernel: &CubicSpline,
    dx: f32,
    layers: usize,
    weight: impl Fn(usize) -> f64,
) -> Vec<(f64, f64)> {
    let reach = (kernel.support() / dx).ceil() as i32;
    let zr = if kernel.dim() == 3 { reach } else { 0 };
    (0..layers as i32)
        .map(|l| {
            let (mut d, mut g) = (weight(l as usize) * kernel.w(0.0) as f64, 0.0f64);
            for z in -zr..=zr {
                for y in -reach..=reach {
                    for x in -reach..=reach {
                        if l + y < 0 || (x, y, z) == (0, 0, 0) {
                            continue;
                        }
                        let r = Vec3A::new(x as f32, y as f32, z as f32) * dx;
                        let w = weight((l + y) as usize);
                        d += w * kernel.w(r.length()) as f64;
                        // ∇_l W(x_l − x_j) with x_l at the origin: the y component (the rest
                        // cancel).
                        g += w * (kernel.grad_factor(r.length()) * -r.y) as f64;
                    }
                }
            }
            (d, g)
        })
        .collect()
}

/// I = Σ_layers φ(|g_l|) dx / d_l across a flat free surface of the lattice (dimensionless, ≈ ½):
/// the layers parallel to a face, each layer's particles carrying the area dx^(d−1) and the
/// volume dx^d.
pub fn flat_face_integral(kernel: &CubicSpline, dx: f32) -> f64 {
    let reach = (kernel.support() / dx).ceil() as usize;
    let v0 = (dx as f64).powi(kernel.dim() as i32);
    let eps = EPSILON_H / kernel.h();
    // Deeper than `reach` a layer's neighbourhood is full and g = 0.
    face_sums(kernel, dx, reach + 1, |_| 1.0)
        .into_iter()
        .map(|(d, g)| {
            let g = (v0 * g) as f32;
            rounded_norm(g * g, eps).0 as f64 / (v0 * d) * dx as f64
        })
        .sum()
}

/// The energy model for one run: k, ε and the kernel.
#[derive(Debug, Clone, Copy)]
pub struct SurfaceEnergy {
    /// k = σ V0 / I (J m): E = k Σ φ(|g|).
    pub k: f32,
    eps: f32,
    v0: f32,
    /// Repulsive core: k_core / k (1/m) and its reach r_c (m).
    core_ratio: f32,
    rc: f32,
    kernel: CubicSpline,
}

impl SurfaceEnergy {
    /// The model that gives surface tension `sigma` (N/m) for particles of volume `v0` on a
    /// lattice of spacing `dx`.
    pub fn new(sigma: f32, kernel: CubicSpline, dx: f32, v0: f32) -> Self {
        let k = sigma as f64 * v0 as f64 / flat_face_integral(&kernel, dx);
        SurfaceEnergy {
            k: k as f32,
            eps: EPSILON_H / kernel.h(),
            core_ratio: CORE_STIFFNESS / kernel.h(),
            rc: CORE_REACH * dx,
            v0,
            kernel,
        }
    }

    /// First gather: a, b and the energy shares of every particle.
    pub fn gather(&self, ctx: &PairCtx, s: &mut EnergyScratch) {
        let n = ctx.x.len();
        let w0 = self.kernel.w(0.0);
        let mut sums = vec![(Vec3A::ZERO, 0.0f32, 0.0f32); n];
        sums.par_iter_mut().enumerate().for_each(|(i, out)| {
            let xi = ctx.x[i];
            let (mut g, mut d, mut c) = (Vec3A::ZERO, w0, 0.0f32);
            // F_ij from r here rather than the list's: E is then a function of the positions
            // alone, whatever state the list's factors are in.
            for &j in ctx.nl.of(i).j {
                let xij = xi - ctx.x[j as usize];
                let r = xij.length();
                g += self.kernel.grad_factor(r) * xij;
                d += self.kernel.w(r);
                c += core(r, self.rc).0;
            }
            let (g, d) = (self.v0 * g, self.v0 * d);
            let (phi, scale) = rounded_norm(g.length_squared(), self.eps);
            *out = (
                g * (scale / d),
                phi / (d * d),
                phi / d + 0.5 * self.core_ratio * c,
            );
        });
        s.a = sums.iter().map(|t| t.0).collect();
        s.b = sums.iter().map(|t| t.1).collect();
        s.share = sums.iter().map(|t| t.2).collect();
    }

    /// The energy E (J) of the last [`SurfaceEnergy::gather`].
    pub fn energy(&self, s: &EnergyScratch) -> f64 {
        self.k as f64 * det_sum(s.share.len(), |i| s.share[i] as f64)
    }

    /// Add `F_k / m` to `acc` (runs [`SurfaceEnergy::gather`] first).
    pub fn add_acceleration(&self, ctx: &PairCtx, s: &mut EnergyScratch, acc: &mut [Vec3A]) {
        self.gather(ctx, s);
        let scale = self.k * self.v0 / ctx.params.mass;
        let core_scale = self.core_ratio / self.v0;
        let (a, b) = (&s.a, &s.b);
        acc.par_iter_mut().enumerate().for_each(|(k, out)| {
            let f = pair_force_sum(ctx, k, self.rc, core_scale, |j, xkj, r| {
                let fkj = self.kernel.grad_factor(r);
                self.kernel.hessian_dot(xkj, r, a[k] - a[j]) - ((b[k] + b[j]) * fkj) * xkj
            });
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
            ball.jitter();
            let v0 = ball.params.mass / ball.params.rest_density;
            let model = SurfaceEnergy::new(0.0728, ball.kernel, ball.params.spacing, v0);
            let mut acc = vec![Vec3A::ZERO; ball.x.len()];
            model.add_acceleration(&ball.ctx(), &mut EnergyScratch::default(), &mut acc);
            let energy = |b: &LatticeBall| {
                let mut s = EnergyScratch::default();
                model.gather(&b.ctx(), &mut s);
                model.energy(&s)
            };
            ball.assert_minus_gradient(&acc, &energy, &format!("{dim}D"));
        }
    }
}
