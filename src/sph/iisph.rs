//! Implicit incompressible SPH (IISPH, Ihmsen, Cornelis, Solenthaler, Horvath & Teschner 2014,
//! IEEE TVCG 20(3)) as a projection reference for the pressure correction: relaxed Jacobi on
//! the pressure Poisson equation with the density-invariance source term, on the same
//! neighbour lists, kernel and walls as WCSPH and `bao2009`.
//!
//! Per step, with positions fixed:
//! * summation density `ρ_i = m (W(0) + Σ_j W_ij) + ρ0 Ψ_i` (the wall completes the kernel
//!   sum, as the continuity equation's `ρ0 v_i·∇Ψ_i` term does);
//! * advected velocity `v*_i = v_i + δt (g + ν∇²v − ρ0/ρ_i G_i)`: gravity, viscosity and the
//!   pressure-independent hydrostatic part of the wall pressure (see
//!   [`PairCtx::acceleration`](super::terms::PairCtx::acceleration));
//! * source `s_i = ρ0 − ρ_i − δt q_i(v*)` with `q_i` the compression of
//!   [`PairCtx::compression`](super::terms::PairCtx::compression);
//! * pressure acceleration `a^p_i = −Σ_j m (p_i/ρ_i² + p_j/ρ_j²) ∇W_ij − ρ0/ρ_i² (p_i + p_w) ∇Ψ_i`
//!   with the wall pressure mirrored, `p_w = p_i` (the implicit solve needs the wall value as a
//!   function of p_i; the Shepard value of WCSPH would make the operator non-local);
//! * `(A p)_i = δt² q_i(a^p)`, diagonal `a_ii = δt² [Σ_j m (D_i − m/ρ_i² ∇W_ij)·∇W_ij + ρ0 D_i·∇Ψ_i]`,
//!   `D_i = −Σ_j m/ρ_i² ∇W_ij − 2ρ0/ρ_i² ∇Ψ_i`;
//! * relaxed Jacobi `p_i ← max(0, p_i + ω (s_i − (A p)_i)/a_ii)`, warm-started from half the
//!   previous step's pressure, until the mean compression `⟨max(0, ρ*_i/ρ0 − 1)⟩` is below the
//!   tolerance (after at least two sweeps) or the iteration limit is reached;
//! * `v_i = v*_i + δt a^p_i`. The particle density is set to `max(ρ_i, ρ0)` (free-surface
//!   particles lack neighbours, not mass), and the solver then integrates positions and the
//!   continuity density as for the other methods, so the reported density is the predicted
//!   one at the new positions, comparable with WCSPH's.
//!
//! Settings come from `[solver.iisph]` (`max_iterations`, `tolerance`, `relaxation`), carried in
//! [`IisphSettings`].

use glam::Vec3A;
use rayon::prelude::*;

use super::bao2009_correction::LoopReport;
use super::params::{IisphSettings, SimParams};
use super::terms::PairCtx;
use crate::kernel::CubicSpline;

/// Scratch space kept between steps (the warm start follows the particles by id).
#[derive(Debug, Default, Clone)]
pub struct Scratch {
    p_prev_by_id: Vec<f32>,
    v_adv: Vec<Vec3A>,
    a_p: Vec<Vec3A>,
    source: Vec<f32>,
    diag: Vec<f32>,
    p_next: Vec<f32>,
    rho: Vec<f32>,
    /// Mean compression error of the last solve.
    pub last_error: f64,
}

impl Scratch {
    /// Warm-start the next solve from pressures `p` of particles `id` (a resumed run: at the
    /// end of a step the pressures are exactly the ones the next solve starts from).
    pub fn warm_start_from(&mut self, p: &[f32], id: &[u32]) {
        let max_id = id.iter().copied().max().map_or(0, |v| v as usize + 1);
        self.p_prev_by_id.clear();
        self.p_prev_by_id.resize(max_id, 0.0);
        for (&pi, &k) in p.iter().zip(id) {
            self.p_prev_by_id[k as usize] = pi;
        }
    }

    /// Bytes held.
    pub fn bytes(&self) -> usize {
        use super::vec_bytes;
        vec_bytes(&self.p_prev_by_id)
            + vec_bytes(&self.v_adv)
            + vec_bytes(&self.a_p)
            + vec_bytes(&self.source)
            + vec_bytes(&self.diag)
            + vec_bytes(&self.p_next)
            + vec_bytes(&self.rho)
    }
}

/// Pressure acceleration `a^p` for pressures `p` (mirrored wall pressure).
fn pressure_acceleration(ctx: &PairCtx, p: &[f32], rho: &[f32], out: &mut [Vec3A]) {
    let rho0 = ctx.params.rest_density;
    out.par_iter_mut().enumerate().for_each(|(i, a)| {
        let ai = p[i] / (rho[i] * rho[i]);
        *a = -ctx.symmetric_gradient(i, p, rho) - (2.0 * rho0 * ai) * ctx.wall(i).grad_psi;
    });
}

/// One IISPH pressure solve and velocity update on `ps` (positions fixed). Replaces the
/// EOS-pressure force of WCSPH. The report's `first_max_dp` and
/// `last_max_dp` are max |Δp| of the first and last Jacobi sweep. `v`, `rho`, `p` and `id` are
/// the particle arrays belonging to `ctx.x`.
#[allow(clippy::too_many_arguments)]
pub fn advance(
    ctx: &PairCtx,
    kernel: &CubicSpline,
    cfg: &IisphSettings,
    dt: f32,
    v: &mut [Vec3A],
    rho: &mut [f32],
    p: &mut [f32],
    id: &[u32],
    scratch: &mut Scratch,
) -> LoopReport {
    let n = v.len();
    let params: &SimParams = ctx.params;
    let (m, rho0) = (params.mass, params.rest_density);
    let w0 = kernel.w(0.0);
    // Summation density.
    scratch.rho.resize(n, 0.0);
    scratch.rho.par_iter_mut().enumerate().for_each(|(i, r)| {
        let row = ctx.nl.of(i);
        let xi = ctx.x[i];
        let s: f32 = row
            .j
            .iter()
            .map(|&j| kernel.w((xi - ctx.x[j as usize]).length()))
            .sum();
        *r = m * (w0 + s) + rho0 * ctx.wall(i).psi;
    });
    let rho_out = rho;
    let rho: &[f32] = &scratch.rho;
    // Advected velocity (everything but pressure).
    let g = params.gravity_vec();
    let nu = params.effective_viscosity();
    scratch.v_adv.resize(n, Vec3A::ZERO);
    let vi: &[Vec3A] = v;
    scratch
        .v_adv
        .par_iter_mut()
        .enumerate()
        .for_each(|(i, va)| {
            let mut a = g;
            if nu > 0.0 {
                a += ctx.viscosity(i, vi, rho, nu);
            }
            if !ctx.walls.is_empty() {
                a -= (rho0 / rho[i]) * ctx.wall(i).hydro;
            }
            *va = vi[i] + dt * a;
        });
    // Source term and diagonal.
    let v_adv: &[Vec3A] = &scratch.v_adv;
    scratch.source.resize(n, 0.0);
    scratch.diag.resize(n, 0.0);
    scratch
        .source
        .par_iter_mut()
        .zip(scratch.diag.par_iter_mut())
        .enumerate()
        .for_each(|(i, (s, d))| {
            *s = rho0 - rho[i] - dt * ctx.compression(i, v_adv);
            let row = ctx.nl.of(i);
            let xi = ctx.x[i];
            let k = m / (rho[i] * rho[i]);
            let gpsi = ctx.wall(i).grad_psi;
            let mut sum_grad = Vec3A::ZERO;
            for (j, f) in row.iter() {
                sum_grad += f * (xi - ctx.x[j]);
            }
            let di = -k * sum_grad - (2.0 * rho0 / (rho[i] * rho[i])) * gpsi;
            let mut a = 0.0;
            for (j, f) in row.iter() {
                let gw = f * (xi - ctx.x[j]);
                a += m * (di - k * gw).dot(gw);
            }
            *d = dt * dt * (a + rho0 * di.dot(gpsi));
        });
    // Warm start from half the previous pressure (by particle id).
    let max_id = id.iter().copied().max().map_or(0, |v| v as usize + 1);
    if scratch.p_prev_by_id.len() < max_id {
        scratch.p_prev_by_id.resize(max_id, 0.0);
    }
    let prev = &scratch.p_prev_by_id;
    p.par_iter_mut()
        .zip(id.par_iter())
        .for_each(|(p, &id)| *p = 0.5 * prev[id as usize]);
    scratch.a_p.resize(n, Vec3A::ZERO);
    scratch.p_next.resize(n, 0.0);
    let omega = cfg.relaxation;
    let mut report = LoopReport {
        iterations: 0,
        first_max_dp: 0.0,
        last_max_dp: 0.0,
    };
    for l in 0..cfg.max_iterations.max(1) {
        pressure_acceleration(ctx, p, rho, &mut scratch.a_p);
        let a_p: &[Vec3A] = &scratch.a_p;
        let (src, diag, pc) = (&scratch.source, &scratch.diag, &*p);
        let (err_sum, max_dp) = scratch
            .p_next
            .par_iter_mut()
            .enumerate()
            .map(|(i, pn)| {
                let ap = dt * dt * ctx.compression(i, a_p);
                let resid = src[i] - ap;
                *pn = if diag[i] < -1e-12 {
                    (pc[i] + omega * resid / diag[i]).max(0.0)
                } else {
                    0.0
                };
                ((-resid).max(0.0) as f64 / rho0 as f64, (*pn - pc[i]).abs())
            })
            .reduce(|| (0.0, 0.0f32), |a, b| (a.0 + b.0, a.1.max(b.1)));
        let err = err_sum / n.max(1) as f64;
        scratch.last_error = err;
        if l >= 2 && err < cfg.tolerance as f64 {
            break;
        }
        p.copy_from_slice(&scratch.p_next);
        if l == 0 {
            report.first_max_dp = max_dp;
        }
        report.last_max_dp = max_dp;
        report.iterations = l + 1;
    }
    pressure_acceleration(ctx, p, rho, &mut scratch.a_p);
    v.par_iter_mut()
        .zip(scratch.v_adv.par_iter().zip(scratch.a_p.par_iter()))
        .for_each(|(v, (va, a))| *v = *va + dt * *a);
    rho_out
        .par_iter_mut()
        .zip(scratch.rho.par_iter())
        .for_each(|(r, &s)| *r = s.max(rho0));
    for (&pi, &k) in p.iter().zip(id) {
        scratch.p_prev_by_id[k as usize] = pi;
    }
    report
}
