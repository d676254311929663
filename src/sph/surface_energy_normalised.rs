//! Surface tension as the exact gradient of a surface energy whose colour is normalised by the
//! local number density, so that the colour is ≈ 1 inside whatever the compression and the
//! energy measures the interface's area alone.
//!
//! `sph::surface_energy` sums `∫ |∇c| dV` with the colour `c = V0 Σ W`: at a fixed h its jump
//! is the bulk number density × V0, so expanding the whole drop lowers the energy (on the
//! lattice ball d ln E / d ln λ = −1.69 under a dilation λ, instead of the area's 2), a
//! negative pressure of the order of 3σ/R. Here, with
//! (j over neighbours, i itself included in d_i) the number density `d_i = V0 Σ_j W_ij`
//! (dimensionless with V0 = m/ρ0: ≈ 1 in the bulk of the lattice), the Shepard colour
//! `c(x) = V0 Σ_j W(x − x_j)/d_j` and its gradient `g_i = V0 Σ_j ∇_i W_ij / d_j` (1/m, into the
//! fluid), the energy is
//!
//! `E = k Σ_i φ(|g_i|) / d_i + k_core Σ_pairs w(r_ij)`, `φ(s) = √(s² + ε²) − ε`,
//!
//! with φ, ε and the core as in `sph::surface_energy`. Σ_i φ(|g_i|)/d_i ≈ ∫ |∇c| dV / V0 is the
//! area times the colour's jump, and the jump does not change when the particles move apart:
//! compressing or expanding the drop at a fixed shape changes E only through its area.
//! `k = σ V0 / I` with I = Σ φ(|g|) dx / d through the layers of the lattice's flat face
//! ([`normalised_flat_face_integral`]), so that a flat face holds σ per area.
//!
//! The force. With `n_i = ∂E/∂g_i = k φ'(|g_i|) ĝ_i / d_i`, the direct `a_i = ∂E/∂d_i =
//! −k φ(|g_i|)/d_i²`, the kernel's Hessian H_ij = ∇∇W(x_i − x_j) (even in x_ij; ∇W is odd):
//!
//! * `dg_i = V0 Σ_j [H_ij (dx_i − dx_j)/d_j − ∇_i W_ij dd_j / d_j²]`,
//! * `dd_j = V0 Σ_k ∇_j W_jk · (dx_j − dx_k)`,
//!
//! so with `b_j = a_j − (V0/d_j²) Σ_i n_i · ∇_i W_ij` (over the neighbours i of j)
//!
//! `dE = V0 Σ_i Σ_j n_i · H_ij (dx_i − dx_j)/d_j + Σ_j b_j dd_j`, and
//!
//! `F_p = −∂E/∂x_p = −V0 Σ_j [ H_pj (n_p/d_j − n_j/d_p) + (b_p + b_j) ∇_p W_pj ]`
//! `− k_core Σ_j w'(r_pj) x̂_pj`.
//!
//! Each pair's term is antisymmetric (swap p and j: H and the sum b_p + b_j are even, ∇W is
//! odd), so the forces sum to zero; E does not change under a rotation, so the torques do not
//! either. Four gathers over the neighbour lists (d; g, n, a; b; F), each a function of the
//! positions alone, so the result does not depend on the thread count.
//!
//! The code carries a general exponent α ([`NORMALISATION_EXPONENT`]),
//! `g_i = V0 Σ_j ∇_i W_ij d_i^(−α) d_j^(α−1)` (α = 0 above; still invariant under a uniform
//! compression). With `m_i = d_i^(−α) n_i` and `p_j = d_j^(α−1)`, the direct term becomes
//! `a_i = −k φ_i/d_i² − α n_i·g_i/d_i`, `b_j = a_j + (α − 1) V0 (p_j/d_j) Σ_i m_i·∇_i W_ij`, and
//! `F_p = −V0 Σ_j [H_pj (m_p p_j − m_j p_p) + (b_p + b_j) ∇_p W_pj]`.
//!
//! What it does not do (docs/surface_tension.md): the sum sees only the fluid's side of the
//! colour's transition, and how much of it depends on the outer layers' arrangement: a flat
//! face's energy falls when its outer layer moves out, and the drop's surface layers rearrange
//! to an energy below σ per area, so the drop's inside pressure is not Laplace's (−42 % at
//! 0.33 mm, +23 % at 0.2 mm, −23 % in 2D).

use glam::Vec3A;
use rayon::prelude::*;

use super::solver::det_sum;
use super::surface_energy::{
    density_and_core, face_sums, pair_force_sum, rounded_norm, CORE_REACH, EPSILON_H,
};
use super::terms::PairCtx;
use crate::kernel::CubicSpline;

/// α of the normalisation `g_i = V0 Σ_j ∇_i W_ij d_i^(−α) d_j^(α−1)`: 0, the Shepard colour
/// `c = V0 Σ W/d_j`. With α = ½ (symmetric in i and j) a flat face's energy hardly changes when
/// its outer layer moves (test `a_flat_face_with_its_outer_layer_moved_out_measured`; with 0
/// it falls by 20 % at 0.3 dx), but the drop came out worse: with this constant at ½ the 2D
/// square's inside pressure was −65 % off σ/R (−23 % at 0) and the 0.5 mm cube's −150 %
/// (−125 % at 0), the model's energy ending at the same 0.6–0.7 of σ × the round shape's area.
pub const NORMALISATION_EXPONENT: f32 = 0.0;

/// Per-particle results of the gathers (k factored out: E/k, m/k, b/k).
#[derive(Debug, Clone, Default)]
pub struct NormalisedScratch {
    /// d_i = V0 Σ_j W_ij, i included.
    pub d: Vec<f32>,
    /// d_i^(α−1), the weight of particle i in its neighbours' g.
    pub p: Vec<f32>,
    /// m_i / k = d_i^(−α) φ'(|g_i|) ĝ_i / d_i, with the rounded-off normal g/√(|g|² + ε²).
    pub m: Vec<Vec3A>,
    /// The direct a_i / k = −φ(|g_i|)/d_i² − α (n_i·g_i)/d_i after the second gather, b_i / k
    /// after the third (1/m).
    pub b: Vec<f32>,
    /// φ(|g_i|)/d_i plus half its core sum (1/m): particle i's share of E/k.
    pub share: Vec<f32>,
}

impl NormalisedScratch {
    /// Bytes held.
    pub fn bytes(&self) -> usize {
        use super::vec_bytes;
        vec_bytes(&self.d)
            + vec_bytes(&self.p)
            + vec_bytes(&self.m)
            + vec_bytes(&self.b)
            + vec_bytes(&self.share)
    }
}

/// I = Σ_layers φ(|g_l|) dx / d_l across a flat free surface of the lattice with the normalised
/// colour of exponent `alpha`: d_l from the half space's kernel sums, then g_l with each
/// neighbour weighted by d_l^(−α) d_j^(α−1) (dimensionless).
pub fn normalised_flat_face_integral(kernel: &CubicSpline, dx: f32, alpha: f32) -> f64 {
    let reach = (kernel.support() / dx).ceil() as usize;
    let v0 = (dx as f64).powi(kernel.dim() as i32);
    let eps = EPSILON_H / kernel.h();
    let alpha = alpha as f64;
    // d differs from the bulk's above depth `reach`, so g does above 2 reach; the g sums reach
    // `reach` deeper still.
    let d: Vec<f64> = face_sums(kernel, dx, 3 * reach + 1, |_| 1.0)
        .into_iter()
        .map(|(d, _)| v0 * d)
        .collect();
    face_sums(kernel, dx, 2 * reach + 1, |l| d[l].powf(alpha - 1.0))
        .into_iter()
        .enumerate()
        .map(|(l, (_, g))| {
            let g = (v0 * g * d[l].powf(-alpha)) as f32;
            rounded_norm(g * g, eps).0 as f64 / d[l] * dx as f64
        })
        .sum()
}

/// The normalised energy model for one run: k, ε, α and the kernel.
#[derive(Debug, Clone, Copy)]
pub struct NormalisedSurfaceEnergy {
    /// k = σ V0 / I (J m): E = k Σ φ(|g|)/d.
    pub k: f32,
    eps: f32,
    v0: f32,
    alpha: f32,
    /// Repulsive core: k_core / k (1/m) and its reach r_c (m).
    core_ratio: f32,
    rc: f32,
    kernel: CubicSpline,
}

impl NormalisedSurfaceEnergy {
    /// The model that gives surface tension `sigma` (N/m) for particles of volume `v0` on a
    /// lattice of spacing `dx`, with the normalisation exponent `alpha` and the core
    /// `core_stiffness` k/h (0: none).
    pub fn new(
        sigma: f32,
        kernel: CubicSpline,
        (dx, v0): (f32, f32),
        alpha: f32,
        core_stiffness: f32,
    ) -> Self {
        let k = sigma as f64 * v0 as f64 / normalised_flat_face_integral(&kernel, dx, alpha);
        NormalisedSurfaceEnergy {
            k: k as f32,
            eps: EPSILON_H / kernel.h(),
            core_ratio: core_stiffness / kernel.h(),
            rc: CORE_REACH * dx,
            alpha,
            v0,
            kernel,
        }
    }

    /// The first two gathers: d, d^(α−1), m, a (in `b`) and the energy shares.
    pub fn gather(&self, ctx: &PairCtx, s: &mut NormalisedScratch) {
        let n = ctx.x.len();
        let alpha = self.alpha;
        let dc = density_and_core(ctx, &self.kernel, self.v0, self.rc);
        s.d = dc.iter().map(|t| t.0).collect();
        s.p = s.d.iter().map(|d| d.powf(alpha - 1.0)).collect();
        let (d, pw) = (&s.d, &s.p);
        let mut sums = vec![(Vec3A::ZERO, 0.0f32, 0.0f32); n];
        sums.par_iter_mut().enumerate().for_each(|(i, out)| {
            let xi = ctx.x[i];
            let mut h = Vec3A::ZERO;
            for &j in ctx.nl.of(i).j {
                let j = j as usize;
                let xij = xi - ctx.x[j];
                h += (self.kernel.grad_factor(xij.length()) * pw[j]) * xij;
            }
            let di = d[i];
            // d_i^(−α) = 1 / (d_i^(α−1) d_i).
            let own = 1.0 / (pw[i] * di);
            let g = (self.v0 * own) * h;
            let (phi, scale) = rounded_norm(g.length_squared(), self.eps);
            let n_i = g * (scale / di);
            *out = (
                own * n_i,
                -phi / (di * di) - alpha * n_i.dot(g) / di,
                phi / di + 0.5 * self.core_ratio * dc[i].1,
            );
        });
        s.m = sums.iter().map(|t| t.0).collect();
        s.b = sums.iter().map(|t| t.1).collect();
        s.share = sums.iter().map(|t| t.2).collect();
    }

    /// The energy E (J) of the last [`NormalisedSurfaceEnergy::gather`].
    pub fn energy(&self, s: &NormalisedScratch) -> f64 {
        self.k as f64 * det_sum(s.share.len(), |i| s.share[i] as f64)
    }

    /// Add `F_p / m` to `acc` (runs [`NormalisedSurfaceEnergy::gather`] first).
    pub fn add_acceleration(&self, ctx: &PairCtx, s: &mut NormalisedScratch, acc: &mut [Vec3A]) {
        self.gather(ctx, s);
        let (d, pw, mv) = (&s.d, &s.p, &s.m);
        // Third gather: b_j = a_j + (α − 1) V0 d_j^(α−2) Σ_i m_i · ∇W(x_i − x_j).
        let b: Vec<f32> = (0..ctx.x.len())
            .into_par_iter()
            .map(|j| {
                let xj = ctx.x[j];
                let mut t = 0.0f32;
                for &i in ctx.nl.of(j).j {
                    let i = i as usize;
                    let xij = ctx.x[i] - xj;
                    t += self.kernel.grad_factor(xij.length()) * mv[i].dot(xij);
                }
                s.b[j] + (self.alpha - 1.0) * self.v0 * pw[j] / d[j] * t
            })
            .collect();
        s.b = b;
        let b = &s.b;
        let scale = self.k * self.v0 / ctx.params.mass;
        let core_scale = self.core_ratio / self.v0;
        acc.par_iter_mut().enumerate().for_each(|(p, out)| {
            let (mp, pp, bp) = (mv[p], pw[p], b[p]);
            let f = pair_force_sum(ctx, p, self.rc, core_scale, |j, xpj, r| {
                let h_term = mp * pw[j] - mv[j] * pp;
                self.kernel.hessian_dot(xpj, r, h_term)
                    + ((bp + b[j]) * self.kernel.grad_factor(r)) * xpj
            });
            *out -= scale * f;
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sph::surface_energy::{EnergyScratch, SurfaceEnergy, CORE_STIFFNESS};
    use crate::sph::surface_tension::tests::LatticeBall;

    /// The force is minus the gradient of the energy (central differences of E at four
    /// particles of a jittered ball), with no net force or torque; at α = 0 without the core
    /// and at α = ½ with it.
    #[test]
    fn the_normalised_force_is_minus_the_energy_gradient() {
        for dim in [2, 3] {
            let mut ball = LatticeBall::new(dim, 4.0);
            ball.jitter();
            let v0 = ball.params.mass / ball.params.rest_density;
            for (alpha, stiffness) in [(0.0, 0.0), (0.5, CORE_STIFFNESS)] {
                let dx_v0 = (ball.params.spacing, v0);
                let model =
                    NormalisedSurfaceEnergy::new(0.0728, ball.kernel, dx_v0, alpha, stiffness);
                let mut acc = vec![Vec3A::ZERO; ball.x.len()];
                model.add_acceleration(&ball.ctx(), &mut NormalisedScratch::default(), &mut acc);
                let energy = |b: &LatticeBall| {
                    let mut s = NormalisedScratch::default();
                    model.gather(&b.ctx(), &mut s);
                    model.energy(&s)
                };
                let label = format!("{dim}D α {alpha} core {stiffness}");
                ball.assert_minus_gradient(&acc, &energy, &label);
            }
        }
    }

    /// Under a uniform dilation x → λx (h fixed) the energy scales with the area, d ln E /
    /// d ln λ = 2 in 3D and 1 in 2D, where the unnormalised colour's falls (its jump is the
    /// number density). Measured on the lattice ball (3D R = 8 dx, 2D R = 10 dx) over λ =
    /// 0.99–1.01: normalised 1.797 (3D) and 1.093 (2D); unnormalised −1.688 and −1.489.
    #[test]
    fn the_normalised_energy_scales_with_the_area() {
        for (dim, radius, normalised, unnormalised) in
            [(3, 8.0, 1.797, -1.688), (2, 10.0, 1.093, -1.489)]
        {
            let mut ball = LatticeBall::new(dim, radius);
            let p = ball.params;
            let v0 = p.mass / p.rest_density;
            let model =
                NormalisedSurfaceEnergy::new(0.0728, ball.kernel, (p.spacing, v0), 0.0, 0.0);
            let old = SurfaceEnergy::new(0.0728, ball.kernel, p.spacing, v0);
            let keep = ball.x.clone();
            let mut energies_at = |lambda: f32| {
                for (x, k) in ball.x.iter_mut().zip(&keep) {
                    *x = *k * lambda;
                }
                let mut s = NormalisedScratch::default();
                model.gather(&ball.ctx(), &mut s);
                let mut so = EnergyScratch::default();
                old.gather(&ball.ctx(), &mut so);
                (model.energy(&s), old.energy(&so))
            };
            let (hi, lo) = (energies_at(1.01), energies_at(0.99));
            let step = (1.01f64 / 0.99).ln();
            let slopes = ((hi.0 / lo.0).ln() / step, (hi.1 / lo.1).ln() / step);
            assert!(
                (slopes.0 - normalised).abs() < 0.01 && (slopes.1 - unnormalised).abs() < 0.01,
                "{dim}D: d ln E / d ln λ normalised {:.3}, unnormalised {:.3}",
                slopes.0,
                slopes.1
            );
        }
    }

    /// The energy per area of a flat lattice face (brute-force kernel sums over its layers,
    /// spacing 1, h = 1.3) when its outer layer alone moves outward by δ spacings, relative to
    /// δ = 0. Measured: normalised (α = 0) 0.940 and 0.800 at δ = 0.15 and 0.3 in 2D, 0.919 and
    /// 0.784 in 3D: the face lowers its energy by letting the outer layer drift off; with
    /// α = ½ 0.998 and 1.004 (2D), 0.980 and 0.989 (3D); unnormalised (`sph::surface_energy`)
    /// 1.000 and 1.002 (2D), 0.995 and 0.998 (3D).
    #[test]
    fn a_flat_face_with_its_outer_layer_moved_out_measured() {
        let layer_energy = |dim: usize, alpha: Option<f64>, delta: f64| -> f64 {
            let kernel = CubicSpline::new(1.3, dim);
            let eps = (EPSILON_H / 1.3) as f64;
            let depth: Vec<f64> = (0..14)
                .map(|l| l as f64 - if l == 0 { delta } else { 0.0 })
                .collect();
            let zr = if dim == 3 { 3 } else { 0 };
            let sum = |l: usize, f: &dyn Fn(usize, f64, f64) -> f64| {
                let mut t = 0.0;
                for (m, ym) in depth.iter().enumerate() {
                    for z in -zr..=zr {
                        for x in -3i32..=3 {
                            let dy = depth[l] - ym;
                            let r = ((x * x + z * z) as f64 + dy * dy).sqrt();
                            t += f(m, r, dy);
                        }
                    }
                }
                t
            };
            let d: Vec<f64> = (0..depth.len())
                .map(|l| sum(l, &|_, r, _| kernel.w(r as f32) as f64))
                .collect();
            // The layers deeper than 9 have the bulk's g = 0.
            (0..10)
                .map(|l| {
                    let g = sum(l, &|m, r, dy| {
                        let weight = alpha.map_or(1.0, |a| d[l].powf(-a) * d[m].powf(a - 1.0));
                        if r > 0.0 {
                            weight * kernel.grad_factor(r as f32) as f64 * dy
                        } else {
                            0.0
                        }
                    });
                    ((g * g + eps * eps).sqrt() - eps) / d[l]
                })
                .sum()
        };
        for (dim, alpha, measured) in [
            (2, Some(0.0), [0.940, 0.800]),
            (3, Some(0.0), [0.919, 0.784]),
            (2, Some(0.5), [0.998, 1.004]),
            (3, Some(0.5), [0.980, 0.989]),
            (2, None, [1.000, 1.002]),
            (3, None, [0.995, 0.998]),
        ] {
            let at_rest = layer_energy(dim, alpha, 0.0);
            for (delta, want) in [0.15, 0.3].into_iter().zip(measured) {
                let ratio = layer_energy(dim, alpha, delta) / at_rest;
                assert!(
                    (ratio - want).abs() < 0.002,
                    "{dim}D α {alpha:?}: δ = {delta}: {ratio:.4} of the face at rest"
                );
            }
        }
    }
}
