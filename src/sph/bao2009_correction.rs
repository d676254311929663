//! The pressure correction of Bao, Zhang, Zheng & Wu (2009), eqs 11, 12 and 15.
//!
//! With positions fixed, each iteration n computes
//! * (11) `δp_i = c² δt [Σ_j m (v_i − v_j)·∇_i W_ij + ρ0 v_i·∇Ψ_i]` (the wall's velocity enters the divergence),
//! * (12) `p_i += ω δp_i`,
//! * (15) `v_i −= Ω δt [Σ_j m (δp_i/ρ_i² + δp_j/ρ_j²) ∇_i W_ij + ρ0 (2 δp_i/ρ_i²) ∇Ψ_i]`,
//!   with ρ_i taken as at least 0.9 ρ0 (see [`DENSITY_FLOOR`]).
//!
//! Eq 15 is printed in the paper as a difference form without the volume factor; the
//! symmetric form used here is dimensionally consistent and, unlike the difference form,
//! keeps a mirrored wall term (the paper allows "other form of the gradient of pressure").
//! The correction depends on c and δt only through `c² δt²`.
//!
//! **Density-invariant form** (`[solver.correction] density_error = β > 0`, beyond the paper).
//! Eq 11 drives ∇·v to zero but has no term for density error already accumulated, so the
//! water keeps the compression it took (an impact's pockets, and the ideal gas's g H/c² at the
//! bottom of a column, released as the column spreads: +2.5–3.4 % volume in the shots at the
//! paper's c and δt). The loop then solves for the predicted density `ρ*_i = ρ_i + δt q_i(v)`
//! reaching `ρ0 + (1 − β)(ρ_i − ρ0)` instead of `ρ_i`, as PCISPH and DFSPH's density solve do:
//! `δp_i = c² [δt q_i(v) + β (ρ_i − ρ0)]`, the same operator, so the same κ bound, and
//! `p_i += Ω δp_i` (the pressure the step applied). Nothing is carried between steps: a
//! pressure carried as state would integrate the density error, and an integral term grows
//! the long, slow modes that a few iterations cannot reach (docs/pressure.md). For those modes the term acts as an equation of state
//! `Ω k β c²` times stiffer than the ideal gas (k iterations): water then holds its weight
//! nearly uncompressed, so it starts at ρ0 rather than hydrostatically compressed
//! ([`SimParams::density_invariant`](super::params::SimParams::density_invariant)).

use glam::Vec3A;
use rayon::prelude::*;

use super::params::Correction;
use super::terms::PairCtx;

/// Lower bound on ρ_i/ρ0 in the velocity update's δp_i/ρ_i². A light surface or splash
/// particle beside a wall couples to itself with κ_i ≈ Ω c²δt² |G_i|² / ρ_i² (G_i = Σ m∇W +
/// ρ0∇Ψ, one-sided there), which passes 2 for ρ_i ≲ 0.7 ρ0: without a floor the CASA 2009
/// preview's loop diverged locally at t = 4.26 s. A floor of 1 weakens the correction of every
/// surface particle and made the terrain preview fail its density guard at 0.83 s; 0.9 runs
/// both (and bounds κ_i at 1.23× its value at ρ0).
pub const DENSITY_FLOOR: f32 = 0.9;

/// Per-iteration record of the divergence field before the iteration's velocity update.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IterationStats {
    /// max_i |∇·v_i| (1/s).
    pub max_div: f64,
    /// Σ_i (∇·v_i)² (1/s²).
    pub sum_sq_div: f64,
}

/// Divergence statistics `∇·v_i = −q_i/ρ_i` of a velocity field.
pub fn divergence_stats(ctx: &PairCtx, v: &[Vec3A], rho: &[f32]) -> IterationStats {
    let div: Vec<f64> = (0..v.len())
        .into_par_iter()
        .map(|i| -(ctx.compression(i, v) / rho[i]) as f64)
        .collect();
    IterationStats {
        max_div: div.iter().fold(0.0f64, |m, d| m.max(d.abs())),
        sum_sq_div: div.iter().map(|d| d * d).sum(),
    }
}

/// Scratch space of the loop, kept between steps to avoid reallocation.
#[derive(Debug, Default, Clone)]
pub struct Scratch {
    dp: Vec<f32>,
    /// δp_i/ρ_i², computed once per iteration instead of once per pair.
    a: Vec<f32>,
}

impl Scratch {
    /// Bytes held.
    pub fn bytes(&self) -> usize {
        super::vec_bytes(&self.dp) + super::vec_bytes(&self.a)
    }

    /// δp of the last iteration run.
    pub fn last_dp(&self) -> &[f32] {
        &self.dp
    }
}

/// Outcome of one correction loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopReport {
    /// Iterations run.
    pub iterations: u32,
    /// max |δp| of the first iteration.
    pub first_max_dp: f32,
    /// max |δp| of the last iteration.
    pub last_max_dp: f32,
}

/// Run the correction loop on `v` (and accumulate into `p`) with step `dt`.
///
/// `on_iteration(n, v)` is called before each iteration's update and once after the last
/// (n = iterations), for diagnostics; pass a no-op in production.
///
/// With `cfg.density_error` β > 0 each δp_i also holds `c² β (ρ_i − ρ0)`: the density
/// error the step should remove (the density-invariant form, see the module notes).
#[allow(clippy::too_many_arguments)]
pub fn correct(
    ctx: &PairCtx,
    cfg: &Correction,
    dt: f32,
    v: &mut [Vec3A],
    rho: &[f32],
    p: &mut [f32],
    scratch: &mut Scratch,
    mut on_iteration: impl FnMut(u32, &[Vec3A]),
) -> LoopReport {
    let c2 = ctx.params.sound_speed * ctx.params.sound_speed;
    let c2dt = c2 * dt;
    let (omega, big_omega) = (cfg.relax_pressure, cfg.relax_velocity);
    let rho0 = ctx.params.rest_density;
    let c2beta = c2 * cfg.density_error;
    // The density-invariant form's pressure comes mostly from the loop: report what the step
    // applied (Ω Σ δp), not the paper's ω-relaxed sum.
    let accumulate = if c2beta > 0.0 { big_omega } else { omega };
    let floor = DENSITY_FLOOR * rho0;
    scratch.dp.resize(v.len(), 0.0);
    scratch.a.resize(v.len(), 0.0);
    let mut report = LoopReport {
        iterations: 0,
        first_max_dp: 0.0,
        last_max_dp: 0.0,
    };
    for n in 0..cfg.iterations {
        on_iteration(n, v);
        // (11) and (12): pressure correction from the current velocity field.
        let dp = &mut scratch.dp;
        let vv: &[Vec3A] = v;
        let max_dp = dp
            .par_iter_mut()
            .zip(p.par_iter_mut())
            .zip(scratch.a.par_iter_mut())
            .enumerate()
            .map(|(i, ((dpi, pi), ai))| {
                *dpi = c2dt * ctx.compression(i, vv);
                if c2beta > 0.0 {
                    *dpi += c2beta * (rho[i] - rho0);
                }
                *pi += accumulate * *dpi;
                let r = rho[i].max(floor);
                *ai = *dpi / (r * r);
                dpi.abs()
            })
            .reduce(|| 0.0, f32::max);
        if n == 0 {
            report.first_max_dp = max_dp;
        }
        report.last_max_dp = max_dp;
        report.iterations = n + 1;
        // (15): velocity correction, symmetric gradient of δp.
        let a: &[f32] = &scratch.a;
        v.par_iter_mut().enumerate().for_each(|(i, vi)| {
            let row = ctx.nl.of(i);
            let xi = ctx.x[i];
            let ai = a[i];
            let mut s = Vec3A::ZERO;
            for (j, f) in row.iter() {
                s += (f * (ai + a[j])) * (xi - ctx.x[j]);
            }
            let grad = ctx.params.mass * s + (rho0 * 2.0 * ai) * ctx.wall(i).grad_psi;
            *vi -= (big_omega * dt) * grad;
        });
        if cfg.tolerance > 0.0 {
            // δp = c²δt ρ |∇·v|: stop once the divergence is below the tolerance.
            let max_div = max_dp / (c2dt * rho0);
            if max_div < cfg.tolerance {
                break;
            }
        }
    }
    on_iteration(report.iterations, v);
    report
}
