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
//!
//! **Wall pressure** (`wall_pressure`, beyond the paper). Eq 15's wall term mirrors the
//! particle's own δp_i into the wall. With the density term the loop carries most of the
//! water's weight, and the particles next to a wall then hold it by their own δp alone: at a
//! tank's corners, where ∇Ψ is diagonal, that feeds a slow circulation (2D tank at rest, β = 1:
//! largest drift 2.8 dx, kinetic energy 10× WCSPH's). `shepard` mirrors the neighbourhood's
//! Shepard average instead, as the explicit wall force does (`PairCtx::acceleration`); it is
//! the default with β > 0, the paper's mirror without (docs/pressure.md).
//!
//! **No tension** (`no_tension = true`, beyond the paper). The loop's pressure is a pressure
//! like any other: where the velocity field separates (∇·v > 0: a jet leaving a wall, spray)
//! δp is negative, and through the mirrored wall term `2ρ0 δp_i/ρ_i² ∇Ψ_i` of eq 15 it pulls
//! the particle back onto the wall, which the explicit wall force never does ("the wall only
//! pushes", `PairCtx::acceleration`). With the option each particle's applied pressure
//! `Ω Σ δp` is kept at or above zero within the step (a step that would take it below is
//! cut), so the correction resists compression only, as IISPH's projected solve `max(0, p)`
//! does. The EOS pressure is left as it is.
//!
//! **Stopping** (beyond the paper, which runs a fixed count): with `density_tolerance` the
//! loop stops after at least `min_iterations` once the predicted density error of the step,
//! `max_i |δp_i| / (c² ρ0) = max_i |δt ∇·v_i + β (ρ_i − ρ0)/ρ0|` (δp before the iteration's
//! update), is below it; `iterations` is then the maximum. The older `tolerance` does the same
//! on max |∇·v| in 1/s.
//!
//! **Chebyshev semi-iteration** (`acceleration = "chebyshev"`, beyond the paper). The loop is
//! a Richardson iteration `e ← (I − K) e` whose operator K has its spectrum in (0, κ_max],
//! κ_max = Ω c² δt² λ_max (`sph::stability`). Chebyshev's three-term recurrence applies
//! `s_k = α_k s_{k−1} + β_k δp_k` instead of δp_k, so that after k iterations the error is
//! the Chebyshev polynomial of degree k on [κ_max/[`CHEBYSHEV_SPECTRUM_RATIO`], κ_max] instead
//! of (1 − κ)^k: the long waves (small κ), which plain iterations hardly reach, decay about
//! like `exp(−2k √(κ/κ_max))` instead of `exp(−k κ)`. The polynomial grows fast above its
//! interval, so the upper end is the lattice bound times [`CHEBYSHEV_BOUND_MARGIN`] (the
//! density floor and disorder lift the real spectrum above the lattice's). The recurrence needs
//! no iteration count in advance, so it combines with the tolerances. Ω only enters through
//! κ_max and cancels: the accelerated loop does not depend on it.

use glam::Vec3A;
use rayon::prelude::*;

use super::params::{Acceleration, Correction, WallPressure};
use super::stability::correction_eigen_bound;
use super::terms::PairCtx;
use crate::kernel::CubicSpline;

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

/// κ_max over the lower end of the spectrum interval Chebyshev semi-iteration is tuned for.
/// Modes below the lower end still decay, more slowly; the divergence test's error after 8
/// iterations is lowest near this ratio (docs/performance_correction.md).
pub const CHEBYSHEV_SPECTRUM_RATIO: f64 = 20.0;

/// Upper end of the Chebyshev interval over the lattice's κ_max at the start of a run. The
/// density floor lifts a particle's coupling by up to 1/0.9² = 1.23, a disordered or
/// free-surface neighbourhood and the walls lift it further; the loop widens the interval by
/// [`CHEBYSHEV_WIDEN`] whenever the residual grows above the first iteration's and keeps the
/// wider interval for the following steps.
pub const CHEBYSHEV_BOUND_MARGIN: f64 = 1.0;

/// Growth of max |δp| from one iteration to the next (and above the first iteration's) that
/// marks a mode above the Chebyshev interval: such a mode grows by a factor 1.5 or more per
/// iteration within a few iterations, while a residual that only creeps up (modes the walls
/// make slightly negative, which no interval holds) must not widen it.
pub const CHEBYSHEV_GROWTH: f32 = 1.2;

/// Factor by which the Chebyshev interval's upper end grows when a mode above it grew.
pub const CHEBYSHEV_WIDEN: f64 = 1.25;

/// Scratch space of the loop, kept between steps to avoid reallocation.
#[derive(Debug, Default, Clone)]
pub struct Scratch {
    dp: Vec<f32>,
    /// δp_i/ρ_i², computed once per iteration instead of once per pair.
    a: Vec<f32>,
    /// The δp applied by the last accelerated iteration (empty without acceleration).
    applied: Vec<f32>,
    /// Ω Σ δp applied so far this step (the no-tension form's running pressure).
    held: Vec<f32>,
    /// λ_max of the lattice and the (h, dx) it was computed for.
    lambda_max: Option<(f32, f32, f64)>,
    /// Upper end of the Chebyshev interval over the lattice's κ_max (0 = not yet set).
    bound_scale: f64,
    /// The Shepard weights of the wall term (`wall_pressure = "shepard"`).
    wall_average: WallAverage,
}

/// Shepard weights `W_ij / Σ_k W_ik` (i itself first, then its row) of the particles within
/// reach of a wall, built once per step: positions do not move within the loop, so each
/// iteration's wall average is one multiply-add per pair instead of a kernel evaluation.
#[derive(Debug, Default, Clone)]
struct WallAverage {
    /// Where particle i's weights start in `w` (n + 1 entries; an empty range off the walls).
    start: Vec<u32>,
    /// The weights, particle by particle.
    w: Vec<f32>,
}

impl WallAverage {
    fn build(&mut self, ctx: &PairCtx, kernel: &CubicSpline) {
        let n = ctx.x.len();
        let near_wall = |i: usize| ctx.wall(i).grad_psi != Vec3A::ZERO;
        self.start.clear();
        self.start.push(0);
        let mut total = 0u32;
        for i in 0..n {
            if near_wall(i) {
                total += ctx.nl.of(i).len() as u32 + 1;
            }
            self.start.push(total);
        }
        self.w.clear();
        let w0 = kernel.w(0.0);
        self.w.par_extend(
            (0..n)
                .into_par_iter()
                .filter(|&i| near_wall(i))
                .flat_map_iter(|i| {
                    let row = ctx.nl.of(i);
                    let xi = ctx.x[i];
                    let w = move |j: usize| kernel.w((xi - ctx.x[j]).length());
                    let den = w0 + row.iter().map(|(j, _)| w(j)).sum::<f32>();
                    std::iter::once(w0 / den).chain(row.iter().map(move |(j, _)| w(j) / den))
                }),
        );
    }

    /// Particle i's weights (empty off the walls).
    fn of(&self, i: usize) -> &[f32] {
        &self.w[self.start[i] as usize..self.start[i + 1] as usize]
    }
}

impl Scratch {
    /// Bytes held.
    pub fn bytes(&self) -> usize {
        super::vec_bytes(&self.dp)
            + super::vec_bytes(&self.a)
            + super::vec_bytes(&self.applied)
            + super::vec_bytes(&self.held)
            + super::vec_bytes(&self.wall_average.start)
            + super::vec_bytes(&self.wall_average.w)
    }

    /// δp of the last iteration run.
    pub fn last_dp(&self) -> &[f32] {
        &self.dp
    }

    /// Upper end of the Chebyshev interval over the lattice's κ_max, as learnt so far.
    pub fn chebyshev_bound_scale(&self) -> f64 {
        if self.bound_scale > 0.0 {
            self.bound_scale
        } else {
            CHEBYSHEV_BOUND_MARGIN
        }
    }

    /// The Chebyshev recurrence for a loop whose lattice κ_max is `kappa`.
    fn chebyshev(&mut self, kappa: f64) -> Chebyshev {
        self.bound_scale = self.chebyshev_bound_scale();
        let hi = self.bound_scale * kappa;
        Chebyshev::new(hi / CHEBYSHEV_SPECTRUM_RATIO, hi)
    }

    /// λ_max (1/m²) of the correction operator on the lattice of `ctx`'s spacing, computed
    /// once per smoothing length and spacing.
    fn lambda_max(&mut self, ctx: &PairCtx) -> f64 {
        let (h, dx) = (ctx.params.h, ctx.params.spacing);
        match self.lambda_max {
            Some((h0, dx0, l)) if h0 == h && dx0 == dx => l,
            _ => {
                let l = correction_eigen_bound(&CubicSpline::new(h, ctx.params.dim), dx);
                self.lambda_max = Some((h, dx, l));
                l
            }
        }
    }
}

/// Weights of Chebyshev semi-iteration (Golub & Varga 1961; Saad, *Iterative Methods for
/// Sparse Linear Systems*, alg. 12.1) for a Richardson iteration whose operator has its
/// spectrum in [lo, hi]: iteration k applies `α_k s_{k−1} + β_k r_k`, r_k the plain step.
#[derive(Debug, Clone, Copy)]
pub struct Chebyshev {
    theta: f64,
    delta: f64,
    sigma: f64,
    rho: f64,
    k: u32,
}

impl Chebyshev {
    /// The recurrence on the interval [lo, hi] (0 < lo < hi).
    pub fn new(lo: f64, hi: f64) -> Self {
        let theta = 0.5 * (hi + lo);
        let delta = 0.5 * (hi - lo);
        Chebyshev {
            theta,
            delta,
            sigma: theta / delta,
            rho: delta / theta,
            k: 0,
        }
    }

    /// (α_k, β_k) of the next iteration.
    pub fn next_weights(&mut self) -> (f64, f64) {
        self.k += 1;
        if self.k == 1 {
            return (0.0, 1.0 / self.theta);
        }
        let rho = 1.0 / (2.0 * self.sigma - self.rho);
        let w = (rho * self.rho, 2.0 * rho / self.delta);
        self.rho = rho;
        w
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
    let mut chebyshev = match cfg.acceleration {
        Acceleration::None => None,
        Acceleration::Chebyshev => {
            scratch.applied.clear();
            scratch.applied.resize(v.len(), 0.0);
            let kappa =
                big_omega as f64 * (c2 as f64 * dt as f64 * dt as f64) * scratch.lambda_max(ctx);
            Some((kappa, scratch.chebyshev(kappa)))
        }
    };
    scratch.dp.resize(v.len(), 0.0);
    scratch.a.resize(v.len(), 0.0);
    let no_tension = cfg.no_tension;
    // Only the no-tension form writes `held`; the paper's form leaves it at zero, so it is
    // reset per step only when it is used.
    if no_tension {
        scratch.held.clear();
    }
    scratch.held.resize(v.len(), 0.0);
    let mut report = LoopReport {
        iterations: 0,
        first_max_dp: 0.0,
        last_max_dp: 0.0,
    };
    // δp_i of eq 11 (plus the density term) from the current velocity field.
    let residual = |i: usize, vv: &[Vec3A]| {
        let mut dpi = c2dt * ctx.compression(i, vv);
        if c2beta > 0.0 {
            dpi += c2beta * (rho[i] - rho0);
        }
        dpi
    };
    // Eq 12 with the δp the iteration applies; returns δp_i/ρ_i² for eq 15. Without tension
    // the step is cut where it would take the applied Ω Σ δp below zero (a projected
    // iteration, as IISPH's max(0, p)).
    let apply = |i: usize, step: f32, pi: &mut f32, held: &mut f32| {
        let step = if no_tension {
            let step = step.max(-*held / big_omega);
            *held += big_omega * step;
            step
        } else {
            step
        };
        *pi += accumulate * step;
        let r = rho[i].max(floor);
        step / (r * r)
    };
    let shepard_wall = cfg.wall_pressure() == WallPressure::Shepard;
    if shepard_wall {
        let kernel = CubicSpline::new(ctx.params.h, ctx.params.dim);
        scratch.wall_average.build(ctx, &kernel);
    }
    let mut growths = 0;
    for n in 0..cfg.iterations {
        on_iteration(n, v);
        // (11) and (12): pressure correction from the current velocity field.
        let dp = &mut scratch.dp;
        let vv: &[Vec3A] = v;
        let max_dp = match chebyshev.as_mut().map(|(_, c)| c.next_weights()) {
            None => dp
                .par_iter_mut()
                .zip(p.par_iter_mut())
                .zip(scratch.a.par_iter_mut())
                .zip(scratch.held.par_iter_mut())
                .enumerate()
                .map(|(i, (((dpi, pi), ai), held))| {
                    *dpi = residual(i, vv);
                    *ai = apply(i, *dpi, pi, held);
                    dpi.abs()
                })
                .reduce(|| 0.0, f32::max),
            Some((alpha, beta)) => {
                let (alpha, beta) = (alpha as f32, beta as f32);
                dp.par_iter_mut()
                    .zip(p.par_iter_mut())
                    .zip(scratch.a.par_iter_mut())
                    .zip(scratch.applied.par_iter_mut())
                    .zip(scratch.held.par_iter_mut())
                    .enumerate()
                    .map(|(i, ((((dpi, pi), ai), si), held))| {
                        *dpi = residual(i, vv);
                        *si = alpha * *si + beta * *dpi;
                        *ai = apply(i, *si, pi, held);
                        dpi.abs()
                    })
                    .reduce(|| 0.0, f32::max)
            }
        };
        if n == 0 {
            report.first_max_dp = max_dp;
        }
        let last_max_dp = std::mem::replace(&mut report.last_max_dp, max_dp);
        report.iterations = n + 1;
        if let Some((kappa, ch)) = chebyshev.as_mut() {
            let grew = n > 0 && max_dp > CHEBYSHEV_GROWTH * last_max_dp;
            growths = if grew { growths + 1 } else { 0 };
            if growths == 2 {
                growths = 0;
                // A mode above the interval grew: widen it for this and later steps and
                // restart the recurrence from the current field.
                scratch.bound_scale *= CHEBYSHEV_WIDEN;
                *ch = scratch.chebyshev(*kappa);
            }
        }
        // (15): velocity correction, symmetric gradient of δp.
        let a: &[f32] = &scratch.a;
        let wall_average = &scratch.wall_average;
        v.par_iter_mut().enumerate().for_each(|(i, vi)| {
            let grad_psi = ctx.wall(i).grad_psi;
            let grad = if shepard_wall && grad_psi != Vec3A::ZERO {
                velocity_correction::<true>(ctx, wall_average.of(i), a, i, grad_psi)
            } else {
                velocity_correction::<false>(ctx, &[], a, i, grad_psi)
            };
            *vi -= (big_omega * dt) * grad;
        });
        if report.iterations >= cfg.min_iterations && converged(cfg, max_dp, c2, dt, rho0) {
            break;
        }
    }
    on_iteration(report.iterations, v);
    report
}

/// Eq 15's gradient for particle i, `Σ_j m (a_i + a_j) ∇_i W_ij + ρ0 (a_i + a_w) ∇Ψ_i` with
/// `a = δp/ρ²`: the wall's `a_w` is a_i itself (the paper's mirror) or, with `SHEPARD`, the
/// Shepard average over i and its row with the step's `weights` ([`WallAverage`]).
#[inline(always)]
fn velocity_correction<const SHEPARD: bool>(
    ctx: &PairCtx,
    weights: &[f32],
    a: &[f32],
    i: usize,
    grad_psi: Vec3A,
) -> Vec3A {
    let row = ctx.nl.of(i);
    let xi = ctx.x[i];
    let ai = a[i];
    let mut s = Vec3A::ZERO;
    let a_wall = if SHEPARD {
        let mut avg = weights[0] * ai;
        for ((j, f), w) in row.iter().zip(&weights[1..]) {
            s += (f * (ai + a[j])) * (xi - ctx.x[j]);
            avg += w * a[j];
        }
        avg
    } else {
        for (j, f) in row.iter() {
            s += (f * (ai + a[j])) * (xi - ctx.x[j]);
        }
        ai
    };
    ctx.params.mass * s + (ctx.params.rest_density * (ai + a_wall)) * grad_psi
}

/// Whether the iteration's max |δp| (before its update) meets a tolerance of `cfg`.
fn converged(cfg: &Correction, max_dp: f32, c2: f32, dt: f32, rho0: f32) -> bool {
    // δp = c²δt ρ |∇·v| (+ c²β (ρ − ρ0)).
    (cfg.tolerance > 0.0 && max_dp / (c2 * dt * rho0) < cfg.tolerance)
        || (cfg.density_tolerance > 0.0 && max_dp / (c2 * rho0) < cfg.density_tolerance)
}
