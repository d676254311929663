//! Surface tension: the colour-field (continuum surface force) model of Müller et al. (2003) /
//! Morris (2000), as Bao et al. (2009) use it (eqs 16 and 17).
//!
//! Per particle, in three gathers over the neighbour list (W_ij is computed from r_ij on the
//! fly; the lists store j and F_ij with ∇_i W_ij = F_ij (x_i − x_j)):
//! 1. colour `c_i = Σ_j (m/ρ_j) W_ij` (i included, so an interior particle has c ≈ 1) and
//!    normal `n_i = ∇c_i = Σ_j (m/ρ_j) ∇_i W_ij` (i excluded: ∇W(0) = 0). n points into the
//!    fluid.
//! 2. Laplacian in Morris' difference form `∇²c_i = 2 Σ_j (m/ρ_j) (c_i − c_j) F_ij`
//!    (F_ij = W'(r)/r < 0; exact for quadratic fields on a full neighbourhood: for
//!    c = |x|², 2 Σ V r² (−F) → 2d), then eq 16 `f_s,i = −σ (∇²c_i/|n_i|) n_i`, only where
//!    `|n_i| > threshold / h` (surface particles; `threshold` = 0.1 by default, interior
//!    particles on a disordered lattice have |n| h ≈ 0.01–0.05), zero elsewhere.
//! 3. Eq 17 smoothing `f_i ← Σ_j f_s,j W_ij / Σ_j W_ij` (i included), then the acceleration
//!    `f_i / ρ_i` is added to the forces.
//!
//! f_s is a force per volume (N/m³): σ [N/m] · ∇²c [1/m²] / |n| [1/m] · n [1/m].
//! Every pass is a gather, so results do not depend on the thread count.

use glam::Vec3A;
use rayon::prelude::*;

use super::kernel::CubicSpline;
use super::terms::PairCtx;

/// |n| h below which a particle is treated as interior (no surface force).
pub const NORMAL_THRESHOLD: f32 = 0.1;

/// Reusable per-particle buffers.
#[derive(Debug, Clone, Default)]
pub struct SurfaceScratch {
    /// Colour c_i.
    pub colour: Vec<f32>,
    /// Normal n_i = ∇c_i.
    pub normal: Vec<Vec3A>,
    /// Unsmoothed eq-16 force per volume.
    pub force: Vec<Vec3A>,
}

/// Pass 1: colour and normal of every particle into `s.colour`, `s.normal`.
pub fn colour_field(ctx: &PairCtx, rho: &[f32], kernel: &CubicSpline, s: &mut SurfaceScratch) {
    let n = ctx.x.len();
    let m = ctx.params.mass;
    let w0 = kernel.w(0.0);
    s.colour.resize(n, 0.0);
    s.normal.resize(n, Vec3A::ZERO);
    s.colour
        .par_iter_mut()
        .zip(s.normal.par_iter_mut())
        .enumerate()
        .for_each(|(i, (c, nv))| {
            let (js, fs) = ctx.nl.of(i);
            let xi = ctx.x[i];
            let mut cs = w0 / rho[i];
            let mut g = Vec3A::ZERO;
            for (&j, &f) in js.iter().zip(fs) {
                let j = j as usize;
                let xij = xi - ctx.x[j];
                let vj = 1.0 / rho[j];
                cs += vj * kernel.w(xij.length());
                g += (vj * f) * xij;
            }
            *c = m * cs;
            *nv = m * g;
        });
}

/// The smoothed surface-tension acceleration (eqs 16, 17) for coefficient `sigma` (N/m),
/// added to `acc`.
pub fn add_acceleration(
    ctx: &PairCtx,
    rho: &[f32],
    kernel: &CubicSpline,
    sigma: f32,
    s: &mut SurfaceScratch,
    acc: &mut [Vec3A],
) {
    colour_field(ctx, rho, kernel, s);
    let n = ctx.x.len();
    let m = ctx.params.mass;
    let min_n = NORMAL_THRESHOLD / ctx.params.h;
    s.force.resize(n, Vec3A::ZERO);
    let (colour, normal) = (&s.colour, &s.normal);
    s.force.par_iter_mut().enumerate().for_each(|(i, f)| {
        let nv = normal[i];
        let len = nv.length();
        if len <= min_n {
            *f = Vec3A::ZERO;
            return;
        }
        let (js, fs) = ctx.nl.of(i);
        let ci = colour[i];
        let mut lap = 0.0f32;
        for (&j, &fij) in js.iter().zip(fs) {
            let j = j as usize;
            lap += (ci - colour[j]) * fij / rho[j];
        }
        let lap = 2.0 * m * lap;
        *f = (-sigma * lap / len) * nv;
    });
    let force = &s.force;
    let w0 = kernel.w(0.0);
    acc.par_iter_mut().enumerate().for_each(|(i, a)| {
        let (js, _) = ctx.nl.of(i);
        let xi = ctx.x[i];
        let (mut num, mut den) = (w0 * force[i], w0);
        for &j in js {
            let j = j as usize;
            let w = kernel.w((xi - ctx.x[j]).length());
            num += w * force[j];
            den += w;
        }
        *a += num / (den * rho[i]);
    });
}
