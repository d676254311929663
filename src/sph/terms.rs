//! Physics terms, each a gather over the neighbour list (particle i writes only its own
//! entry, so results do not depend on the number of threads).
//!
//! Walls enter through the boundary integral Ψ_i = ∫_solid W(x_i − y) dy and its gradient
//! ∇Ψ_i (pointing into the solid), with the wall's density taken as ρ0 and its pressure
//! mirrored (p_b = p_i, ρ_b = ρ_i).

use glam::Vec3A;
use rayon::prelude::*;

use super::neighbors::NeighborList;
use super::params::SimParams;
use crate::walls::WallSample;

/// The data every term reads.
pub struct PairCtx<'a> {
    /// Sorted positions.
    pub x: &'a [Vec3A],
    /// Neighbour lists for `x`.
    pub nl: &'a NeighborList,
    /// Wall samples at `x` (empty when the scene has no walls).
    pub walls: &'a [WallSample],
    /// Run parameters.
    pub params: &'a SimParams,
}

impl PairCtx<'_> {
    /// Wall sample of particle i (a zero sample without walls).
    #[inline(always)]
    pub fn wall(&self, i: usize) -> WallSample {
        self.walls.get(i).copied().unwrap_or(WallSample {
            phi: f32::INFINITY,
            normal: Vec3A::ZERO,
            psi: 0.0,
            grad_psi: Vec3A::ZERO,
            hydro: Vec3A::ZERO,
        })
    }

    /// `q_i = Σ_j m (v_i − v_j)·∇_i W_ij + ρ0 v_i·∇Ψ_i`, which is `−ρ_i ∇·v_i` (eq 5's right-hand
    /// side, and eq 11's sum; static walls).
    #[inline(always)]
    pub fn compression(&self, i: usize, v: &[Vec3A]) -> f32 {
        let row = self.nl.of(i);
        let (xi, vi) = (self.x[i], v[i]);
        let mut s = 0.0f32;
        for (j, f) in row.iter() {
            s += f * (vi - v[j]).dot(xi - self.x[j]);
        }
        self.params.mass * s + self.params.rest_density * vi.dot(self.wall(i).grad_psi)
    }

    /// Acceleration of particle i from pressure, viscosity and gravity in one pass over its
    /// neighbours (eq 4): `g − Σ_j m (p_i/ρ_i² + p_j/ρ_j²) ∇_i W_ij + 2(d+2) ν Σ_j (m/ρ_j)
    /// (v_ij·x_ij)/(r² + 0.01h²) ∇_i W_ij` (Monaghan's laminar viscosity, momentum-conserving,
    /// free slip at walls) minus the wall's
    /// `ρ0/ρ_i² ∫_solid (p_i + p_b(y)) ∇W dy = ρ0/ρ_i² ((p_i + p_w,i) ∇Ψ_i + ρ_i G_i)`, where the
    /// wall pressure `p_w,i` is the Shepard average of the neighbourhood's pressure carried
    /// hydrostatically to x_i, `Σ_j W_ij (p_j + ρ0 g·(x_i − x_j)) / Σ_j W_ij` (i included;
    /// Adami et al. 2012), and extrapolated on into the wall, `p_b(y) = p_w,i + ρ_i g·(y − x_i)`
    /// (Adami et al. do the same for wall particles). Without the carry the average is the
    /// pressure at the neighbourhood's centroid, which next to a floor lies above x_i: the wall
    /// then pushes too weakly (measured at t = 0 in the bowl: −1.4 m/s² along the normal within
    /// dx/2 of the wall). Mirroring the particle's own p_i instead feeds its pressure straight
    /// back into its wall force and grows a wall-layer instability (measured: kinetic
    /// energy ×100 every 0.05 s in a closed compressed tank). The wall only
    /// pushes: negative pressures would glue free-surface particles to it.
    ///
    /// `p_over_rho2` holds `p_j/ρ_j²` per particle. `VISC` selects the viscosity term and
    /// `WALL` the wall term (a particle with Ψ_i > 0) at compile time, so that inviscid runs and
    /// particles away from walls pay nothing for them; the Shepard sums share the force pass's
    /// loop over the row.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub fn acceleration<const VISC: bool, const WALL: bool>(
        &self,
        i: usize,
        v: &[Vec3A],
        rho: &[f32],
        p: &[f32],
        p_over_rho2: &[f32],
        kernel: &crate::kernel::CubicSpline,
    ) -> Vec3A {
        let row = self.nl.of(i);
        let (xi, vi) = (self.x[i], v[i]);
        // p_i/ρ_i² from the same table as p_j/ρ_j²: the pair terms of i and j are then exact
        // opposites.
        let ai = p_over_rho2[i];
        let eps = 0.01 * self.params.h * self.params.h;
        let kv = 2.0 * (self.params.dim as f32 + 2.0) * self.params.effective_viscosity();
        let rho_g = self.params.rest_density * self.params.gravity_vec();
        let w0 = kernel.w(0.0);
        let (mut num, mut den) = (w0 * p[i], w0);
        let mut s = Vec3A::ZERO;
        for (j, fij) in row.iter() {
            let xij = xi - self.x[j];
            let mut c = -(ai + p_over_rho2[j]);
            if VISC {
                c += kv * monaghan(vi - v[j], xij, rho[j], eps);
            }
            s += (fij * c) * xij;
            if WALL {
                let w = kernel.w(xij.length());
                num += w * (p[j] + rho_g.dot(xij));
                den += w;
            }
        }
        let mut out = self.params.gravity_vec() + self.params.mass * s;
        if WALL {
            let pw = num / den;
            let w = self.wall(i);
            out -= (self.params.rest_density / (rho[i] * rho[i]))
                * ((p[i] + pw).max(0.0) * w.grad_psi + rho[i] * w.hydro);
        }
        out
    }

    /// Fluid part of the symmetric gradient `Σ_j m (q_i/ρ_i² + q_j/ρ_j²) ∇_i W_ij` of a
    /// scalar field q (a pressure increment for the correction loop, the IISPH pressure).
    #[inline(always)]
    pub fn symmetric_gradient(&self, i: usize, q: &[f32], rho: &[f32]) -> Vec3A {
        let row = self.nl.of(i);
        let xi = self.x[i];
        let ai = q[i] / (rho[i] * rho[i]);
        let mut s = Vec3A::ZERO;
        for (j, f) in row.iter() {
            s += (f * (ai + q[j] / (rho[j] * rho[j]))) * (xi - self.x[j]);
        }
        self.params.mass * s
    }

    /// δ-SPH density diffusion (Molteni & Colagrossi 2009) with the hydrostatic correction of
    /// Fourtakas et al. (2019), as DualSPHysics' DDT type 2:
    /// `D_i = 2 δ h c Σ_j (m/ρ_j) (ρ_j − ρ_i − ρ^H_ji) (x_ji·∇_i W_ij) / |x_ij|²`
    /// `= −2 δ h c Σ_j (m/ρ_j) (ρ_j − ρ_i − ρ^H_ji) F_ij`. Plain diffusion would pull the
    /// hydrostatic density gradient flat and so push the water up; the hydrostatic density
    /// difference `ρ^H_ji = (ρ0/c²) g·(x_j − x_i)` is taken from the EOS's slope at ρ0
    /// (exact for the ideal gas; for Tait it differs from Fourtakas' exponent form by
    /// (ρ0 g 2h/B)² of the term, under 1e-5 in every shipped scene), divided by the stiffness
    /// with which the density-invariant loop holds the water at rest
    /// ([`SimParams::hydrostatic_density_gradient`]): that water is compressed S times less,
    /// and a ρ^H S times too large keeps feeding density into the lower layers, which the loop
    /// then has to push out again. Only fluid pairs take part: the wall's density is ρ0
    /// through Ψ and needs no smoothing.
    #[inline(always)]
    pub fn density_diffusion(&self, i: usize, rho: &[f32]) -> f32 {
        let p = self.params;
        let row = self.nl.of(i);
        let (xi, ri) = (self.x[i], rho[i]);
        // ρ^H_ji = k·(x_j − x_i) = −k·x_ij.
        let k = p.hydrostatic_density_gradient();
        let mut s = 0.0f32;
        for (j, f) in row.iter() {
            let xij = xi - self.x[j];
            let rj = rho[j];
            s += f * (rj - ri + k.dot(xij)) / rj;
        }
        -2.0 * p.density_diffusion * p.h * p.sound_speed * p.mass * s
    }

    /// [`PairCtx::compression`] plus [`PairCtx::density_diffusion`] in one pass over the row
    /// (the same sums in the same order, so the same value as the two calls). `k` is
    /// [`SimParams::hydrostatic_density_gradient`](super::params::SimParams::hydrostatic_density_gradient),
    /// computed once per pass by the caller.
    #[inline(always)]
    pub fn compression_with_diffusion(&self, i: usize, v: &[Vec3A], rho: &[f32], k: Vec3A) -> f32 {
        let p = self.params;
        let row = self.nl.of(i);
        let (xi, vi, ri) = (self.x[i], v[i], rho[i]);
        let (mut sc, mut sd) = (0.0f32, 0.0f32);
        for (j, f) in row.iter() {
            let xij = xi - self.x[j];
            sc += f * (vi - v[j]).dot(xij);
            let rj = rho[j];
            sd += f * (rj - ri + k.dot(xij)) / rj;
        }
        let compression = p.mass * sc + p.rest_density * vi.dot(self.wall(i).grad_psi);
        compression + -2.0 * p.density_diffusion * p.h * p.sound_speed * p.mass * sd
    }

    /// Laminar viscosity `2(d+2) ν Σ_j (m/ρ_j) (v_ij·x_ij)/(r² + 0.01h²) ∇_i W_ij` (Monaghan's
    /// form, momentum-conserving; free slip at walls).
    #[inline(always)]
    pub fn viscosity(&self, i: usize, v: &[Vec3A], rho: &[f32], nu: f32) -> Vec3A {
        let row = self.nl.of(i);
        let (xi, vi) = (self.x[i], v[i]);
        let eps = 0.01 * self.params.h * self.params.h;
        let mut s = Vec3A::ZERO;
        for (j, f) in row.iter() {
            let xij = xi - self.x[j];
            s += (f * monaghan(vi - v[j], xij, rho[j], eps)) * xij;
        }
        (2.0 * (self.params.dim as f32 + 2.0) * nu * self.params.mass) * s
    }
}

/// The pair factor of Monaghan's laminar viscosity, `(v_ij·x_ij) / ((r² + ε) ρ_j)` (one
/// division per pair), shared by the fused force pass and [`PairCtx::viscosity`].
#[inline(always)]
fn monaghan(vij: Vec3A, xij: Vec3A, rho_j: f32, eps: f32) -> f32 {
    vij.dot(xij) / ((xij.length_squared() + eps) * rho_j)
}

/// Pressure from density for every particle (eq 6 or 7).
pub fn equation_of_state(params: &SimParams, rho: &[f32], p: &mut [f32]) {
    p.par_iter_mut()
        .zip(rho.par_iter())
        .for_each(|(p, &r)| *p = params.pressure(r));
}

/// Acceleration from pressure (eq 4), viscosity, gravity and walls ([`PairCtx::acceleration`]).
/// `p_over_rho2` is scratch for `p_j/ρ_j²`, computed once per step instead of once per pair.
pub fn accelerations(
    ctx: &PairCtx,
    v: &[Vec3A],
    rho: &[f32],
    p: &[f32],
    kernel: &crate::kernel::CubicSpline,
    p_over_rho2: &mut Vec<f32>,
    a: &mut [Vec3A],
) {
    let visc = ctx.params.effective_viscosity() > 0.0;
    let n = rho.len();
    p_over_rho2.resize(n, 0.0);
    p_over_rho2
        .par_iter_mut()
        .zip(p.par_iter().zip(rho.par_iter()))
        .for_each(|(f, (&p, &r))| *f = p / (r * r));
    let f: &[f32] = p_over_rho2;
    a.par_iter_mut().enumerate().for_each(|(i, a)| {
        let wall = ctx.walls.get(i).is_some_and(|w| w.psi > 0.0);
        *a = match (visc, wall) {
            (true, true) => ctx.acceleration::<true, true>(i, v, rho, p, f, kernel),
            (true, false) => ctx.acceleration::<true, false>(i, v, rho, p, f, kernel),
            (false, true) => ctx.acceleration::<false, true>(i, v, rho, p, f, kernel),
            (false, false) => ctx.acceleration::<false, false>(i, v, rho, p, f, kernel),
        };
    });
}

/// Continuity (eq 5) with the wall term: `dρ_i/dt = Σ_j m (v_i − v_j)·∇_i W_ij + ρ0 v_i·∇Ψ_i`,
/// plus the density diffusion of [`PairCtx::density_diffusion`] when `[physics]
/// density_diffusion` δ > 0.
pub fn density_rate(ctx: &PairCtx, v: &[Vec3A], rho: &[f32], drho: &mut [f32]) {
    if ctx.params.density_diffusion > 0.0 {
        let k = ctx.params.hydrostatic_density_gradient();
        drho.par_iter_mut()
            .enumerate()
            .for_each(|(i, d)| *d = ctx.compression_with_diffusion(i, v, rho, k));
    } else {
        drho.par_iter_mut()
            .enumerate()
            .for_each(|(i, d)| *d = ctx.compression(i, v));
    }
}
