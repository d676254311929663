//! Surface tension: the choice of model ([`Model`]) and the colour-field (continuum surface
//! force) model of Müller et al. (2003) / Morris (2000), as Bao et al. (2009) use it (eqs 16
//! and 17). The other model, a pairwise cohesion potential, is `sph::pair_potential`.
//!
//! Per particle, in three gathers over the neighbour list (W_ij is computed from r_ij on the
//! fly where needed; the lists store j and F_ij with ∇_i W_ij = F_ij (x_i − x_j)):
//! 1. colour `c_i = Σ_j (m/ρ_j) W_ij` (i included, so an interior particle has c ≈ 1) and
//!    normal `n_i = ∇c_i = Σ_j (m/ρ_j) ∇_i W_ij` (i excluded: ∇W(0) = 0). n points into the
//!    fluid.
//! 2. the curvature and eq 16 `f_s,i = σ κ_i n_i` with `κ = −∇²c/|n|`, only where
//!    `|n_i| > threshold / h` (surface particles; threshold 0.1; interior particles on a
//!    disordered lattice have |n| h ≈ 0.01–0.05), zero elsewhere. Two discretisations
//!    ([`Curvature`]):
//!    * as printed, with Morris' Laplacian `∇²c_i = 2 Σ_j (m/ρ_j) (c_i − c_j) F_ij`
//!      (F_ij = W'(r)/r < 0; exact for quadratic fields on a full neighbourhood: for c = |x|²,
//!      2 Σ V r² (−F) → 2d);
//!    * **used by the solver**: `κ = −∇·n̂`, `∇·n̂_i = Σ_j (m/ρ_j)(n̂_j − n̂_i)·∇_i W_ij` over
//!      neighbours with a defined normal. Since `∇²c/|n| = ∇·n̂ + n̂·∇|n|/|n|`, this drops the
//!      normal-gradient term. With a one-sided colour field (no air particles) that term does
//!      not average out across the interface: it is positive on the outer half of the
//!      transition and pushes the outermost particles off. Measured on the cube drop at
//!      dx = 0.5 mm: with the Laplacian form a corner particle was ejected and left the domain
//!      at t = 0.074 s; the divergence form ran stably to 0.1 s. The sum is normalised as
//!      Adami, Hu & Adams (2010) do, `∇·n̂_i = d Σ_j V_j (n̂_j − n̂_i)·∇_i W_ij / Σ_j V_j |x_ij|
//!      |∇_i W_ij|` over the same neighbours: the denominator is d on a full neighbourhood and
//!      makes up for the missing half of it at the surface, where the plain sum gave about half
//!      the curvature (the preview drop's inside pressure −60 % off Laplace's 2σ/R, now −33 %;
//!      its l = 4 period 2.7× Lamb's, now 1.7×).
//!
//!    The force then uses the colour gradient divided by the colour, `σ κ n_i / c_i`
//!    ([`NormalScale::Shepard`]): without particles outside a free surface the colour falls
//!    only to about ½ on the fluid's side, and the plain gradient carried only part of the
//!    jump (the drop's inside pressure −22 to −30 % off 2σ/R, now −1 to −5 %).
//! 3. Eq 17 smoothing `f_i ← Σ_j f_s,j W_ij / Σ_j W_ij` (i included), then the acceleration
//!    `f_i / ρ_i` is added to the forces.
//!
//! f_s is a force per volume (N/m³): σ [N/m] · ∇²c [1/m²] / |n| [1/m] · n [1/m].
//! Every pass is a gather, so results do not depend on the thread count.

use glam::{DMat3, DVec3, Vec3A};
use rayon::prelude::*;

use serde::{Deserialize, Serialize};

use super::pair_potential::PairPotential;
use super::surface_energy::{EnergyScratch, SurfaceEnergy, CORE_STIFFNESS};
use super::surface_energy_grid::{shifted_origin, GridScratch, GridSurfaceEnergy, Lattice};
use super::surface_energy_normalised::{
    NormalisedScratch, NormalisedSurfaceEnergy, NORMALISATION_EXPONENT,
};
use super::terms::PairCtx;
use crate::kernel::CubicSpline;

/// Which surface-tension force a run uses (`[physics] surface_tension_model`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Model {
    /// Eqs 16–17 of the paper: σ κ n from the colour field, smoothed, its net force and torque
    /// removed. Not derived from an energy: on the plain-lattice cube drop at α = 0.02 it feeds
    /// the l = 2 mode until the drop breaks up (docs/surface_tension.md). The default: the
    /// best measured so far.
    #[default]
    ColourField,
    /// The gradient of a pairwise cohesion energy ([`PairPotential`]): momentum- and
    /// energy-consistent, but on the particle lattice its bulk virial is not zero and the
    /// static ball holds 8–21× Laplace's jump (docs/surface_tension.md).
    PairPotential,
    /// The gradient of a colour-gradient area energy σ ∫|∇c| dV ([`SurfaceEnergy`]):
    /// momentum- and energy-consistent, no bulk pressure, runs the cube without injecting
    /// energy; but its discrete energy is lowered by stretching the surface layers apart, and
    /// the drop's interior ends in tension (docs/surface_tension.md).
    SurfaceEnergy,
    /// The gradient of the same area energy with the colour normalised by the local number
    /// density ([`NormalisedSurfaceEnergy`]), so that a uniform compression or expansion of
    /// the drop does not change it (docs/surface_tension.md).
    SurfaceEnergyNormalised,
    /// The gradient of the same normalised area energy integrated on a background grid fixed
    /// in space ([`GridSurfaceEnergy`]), so that its quadrature does not move with the
    /// particles (docs/surface_tension.md).
    SurfaceEnergyGrid,
    /// The grid energy with the grid shifted at every step along a low-discrepancy sequence
    /// ([`shifted_origin`]), so that the quadrature's ripple cannot pin a deformed drop
    /// (docs/surface_tension.md).
    SurfaceEnergyShiftedGrid,
}

impl Model {
    /// The name used in scene files, `--model` and the JSON reports.
    pub fn name(self) -> &'static str {
        match self {
            Model::ColourField => "colour_field",
            Model::PairPotential => "pair_potential",
            Model::SurfaceEnergy => "surface_energy",
            Model::SurfaceEnergyNormalised => "surface_energy_normalised",
            Model::SurfaceEnergyGrid => "surface_energy_grid",
            Model::SurfaceEnergyShiftedGrid => "surface_energy_shifted_grid",
        }
    }

    /// Every model, the default first.
    pub const ALL: [Model; 6] = [
        Model::ColourField,
        Model::PairPotential,
        Model::SurfaceEnergy,
        Model::SurfaceEnergyNormalised,
        Model::SurfaceEnergyGrid,
        Model::SurfaceEnergyShiftedGrid,
    ];

    /// The model of `name` (as in [`Model::name`]).
    pub fn from_name(name: &str) -> Option<Model> {
        Model::ALL.into_iter().find(|m| m.name() == name)
    }

    /// Every model's name, quoted and comma-separated, for error messages.
    pub fn names() -> String {
        let names: Vec<String> = Model::ALL
            .iter()
            .map(|m| format!("\"{}\"", m.name()))
            .collect();
        names.join(", ")
    }
}

/// Add the surface-tension acceleration of `model` for coefficient `sigma` (N/m) to `acc` at
/// step `step` of the run (the shifted grid's origin); a grid model on `lattice`.
#[allow(clippy::too_many_arguments)]
pub fn add_model_acceleration(
    (model, lattice): (Model, Lattice),
    step: u64,
    sigma: f32,
    ctx: &PairCtx,
    rho: &[f32],
    kernel: &CubicSpline,
    s: &mut SurfaceScratch,
    acc: &mut [Vec3A],
) {
    match model {
        Model::ColourField => {
            let form = (sigma, Curvature::default(), NormalScale::default());
            add_acceleration(ctx, rho, kernel, form, s, acc);
        }
        Model::PairPotential => pair_potential(sigma, ctx, kernel).add_acceleration(ctx, acc),
        Model::SurfaceEnergy => {
            surface_energy(sigma, ctx, kernel).add_acceleration(ctx, &mut s.energy, acc)
        }
        Model::SurfaceEnergyNormalised => surface_energy_normalised(sigma, ctx, kernel)
            .add_acceleration(ctx, &mut s.normalised, acc),
        Model::SurfaceEnergyGrid => {
            surface_energy_grid(lattice, sigma, ctx, kernel).add_acceleration(ctx, &mut s.grid, acc)
        }
        Model::SurfaceEnergyShiftedGrid => {
            let m = surface_energy_grid(lattice, sigma, ctx, kernel);
            let origin = shifted_origin(step, ctx.params.dim, m.delta);
            m.with_origin(origin)
                .add_acceleration(ctx, &mut s.grid, acc)
        }
    }
}

/// The [`GridSurfaceEnergy`] of a run on `lattice` with surface tension `sigma` on `kernel`,
/// its grid unshifted.
pub fn surface_energy_grid(
    lattice: Lattice,
    sigma: f32,
    ctx: &PairCtx,
    kernel: &CubicSpline,
) -> GridSurfaceEnergy {
    let p = ctx.params;
    let v0 = p.mass / p.rest_density;
    GridSurfaceEnergy::new(sigma, *kernel, (p.spacing, v0), CORE_STIFFNESS, lattice)
}

/// The [`NormalisedSurfaceEnergy`] of a run with surface tension `sigma` on `kernel`.
pub fn surface_energy_normalised(
    sigma: f32,
    ctx: &PairCtx,
    kernel: &CubicSpline,
) -> NormalisedSurfaceEnergy {
    let p = ctx.params;
    let v0 = p.mass / p.rest_density;
    let alpha = NORMALISATION_EXPONENT;
    NormalisedSurfaceEnergy::new(sigma, *kernel, (p.spacing, v0), alpha, CORE_STIFFNESS)
}

/// The [`SurfaceEnergy`] of a run with surface tension `sigma` on `kernel`.
pub fn surface_energy(sigma: f32, ctx: &PairCtx, kernel: &CubicSpline) -> SurfaceEnergy {
    let p = ctx.params;
    SurfaceEnergy::new(sigma, *kernel, p.spacing, p.mass / p.rest_density)
}

/// The [`PairPotential`] of a run with surface tension `sigma` on `kernel`'s support.
pub fn pair_potential(sigma: f32, ctx: &PairCtx, kernel: &CubicSpline) -> PairPotential {
    let p = ctx.params;
    PairPotential::new(sigma, p.mass, p.rest_density, kernel.support(), p.dim)
}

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
    /// Smoothed (eq 17) surface acceleration, net force and torque removed.
    pub accel: Vec<Vec3A>,
    /// The sums of [`Model::SurfaceEnergy`].
    pub energy: EnergyScratch,
    /// The sums of [`Model::SurfaceEnergyNormalised`].
    pub normalised: NormalisedScratch,
    /// The sums of [`Model::SurfaceEnergyGrid`].
    pub grid: GridScratch,
}

impl SurfaceScratch {
    /// Bytes held.
    pub fn bytes(&self) -> usize {
        use super::vec_bytes;
        vec_bytes(&self.colour)
            + vec_bytes(&self.normal)
            + vec_bytes(&self.force)
            + vec_bytes(&self.accel)
            + self.energy.bytes()
            + self.normalised.bytes()
            + self.grid.bytes()
    }
}

/// Pass 1: the normal of every particle into `s.normal` and, when `with_colour`, its colour
/// into `s.colour` (only eq 16's Laplacian form needs c; the normal needs no W_ij, so the
/// default form skips a square root and a kernel evaluation per pair).
pub fn colour_field(
    ctx: &PairCtx,
    rho: &[f32],
    kernel: &CubicSpline,
    s: &mut SurfaceScratch,
    with_colour: bool,
) {
    let n = ctx.x.len();
    let m = ctx.params.mass;
    s.colour.resize(if with_colour { n } else { 0 }, 0.0);
    s.normal.resize(n, Vec3A::ZERO);
    s.normal.par_iter_mut().enumerate().for_each(|(i, nv)| {
        let row = ctx.nl.of(i);
        let xi = ctx.x[i];
        let mut g = Vec3A::ZERO;
        for (j, f) in row.iter() {
            g += ((1.0 / rho[j]) * f) * (xi - ctx.x[j]);
        }
        *nv = m * g;
    });
    if with_colour {
        s.colour
            .par_iter_mut()
            .enumerate()
            .for_each(|(i, c)| *c = colour_at(ctx, rho, kernel, i));
    }
}

/// The colour `c_i = Σ_j (m/ρ_j) W_ij` of particle i, i included.
#[inline]
fn colour_at(ctx: &PairCtx, rho: &[f32], kernel: &CubicSpline, i: usize) -> f32 {
    let xi = ctx.x[i];
    let mut cs = kernel.w(0.0) / rho[i];
    for &j in ctx.nl.of(i).j {
        let j = j as usize;
        cs += (1.0 / rho[j]) * kernel.w((xi - ctx.x[j]).length());
    }
    ctx.params.mass * cs
}

/// How the curvature `κ = −∇²c/|n|` of eq 16 is discretised.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Curvature {
    /// `κ = −∇·n̂ = −d Σ_j V_j (n̂_j − n̂_i)·∇_i W_ij / Σ_j V_j |x_ij| |∇_i W_ij|` over
    /// neighbours with |n_j| h above half the threshold (Morris 2000, normalised as Adami et
    /// al. 2010). The solver's choice.
    #[default]
    NormalDivergence,
    /// Eq 16 as printed with Morris' Laplacian `∇²c_i = 2 Σ_j (m/ρ_j)(c_i − c_j) F_ij`.
    Laplacian,
}

/// Which colour gradient eq 16's force `σ κ n` uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum NormalScale {
    /// `n_i / max(c_i, SHEPARD_FLOOR)`, the gradient divided by the colour (the Shepard sum
    /// Σ_j V_j W_ij, i included). A free surface has no particles outside it, so the colour
    /// only falls from 1 to about ½ across the fluid's side and Σ V |n| through the interface
    /// holds only part of the unit jump; dividing by c_i, which is ½ there, restores it. The
    /// solver's choice: the cube drop's inside pressure is −5 % off 2σ/R at dx = 0.5 mm and
    /// −1 % at 0.33 mm (−30 % and −26 % with [`NormalScale::Gradient`]).
    #[default]
    Shepard,
    /// `n_i` as in eq 16.
    Gradient,
}

/// Lower bound on the colour in [`NormalScale::Shepard`]: a flat surface has c ≈ 0.5, an
/// edge or corner 0.3–0.4; a particle with fewer neighbours than that is spray, whose force
/// is not amplified further (a lone particle has c ≈ 0.15).
pub const SHEPARD_FLOOR: f32 = 0.3;

/// The smoothed surface-tension acceleration (eqs 16, 17) for coefficient `sigma` (N/m), with
/// its net force and torque removed ([`remove_net_force_and_torque`]), added to `acc`.
pub fn add_acceleration(
    ctx: &PairCtx,
    rho: &[f32],
    kernel: &CubicSpline,
    (sigma, form, scale): (f32, Curvature, NormalScale),
    s: &mut SurfaceScratch,
    acc: &mut [Vec3A],
) {
    let div_form = form == Curvature::NormalDivergence;
    let shepard = scale == NormalScale::Shepard;
    colour_field(ctx, rho, kernel, s, !div_form);
    let n = ctx.x.len();
    let m = ctx.params.mass;
    let min_n = NORMAL_THRESHOLD / ctx.params.h;
    let dim = ctx.params.dim as f32;
    s.force.resize(n, Vec3A::ZERO);
    let (colour, normal) = (&s.colour, &s.normal);
    s.force.par_iter_mut().enumerate().for_each(|(i, f)| {
        let nv = normal[i];
        let len = nv.length();
        if len <= min_n {
            *f = Vec3A::ZERO;
            return;
        }
        let row = ctx.nl.of(i);
        let xi = ctx.x[i];
        // × 1 for the plain gradient is exact: that form's results are unchanged. The colour
        // is summed here, for surface particles only, unless the Laplacian form has it.
        let sc = if shepard {
            let ci = if div_form {
                colour_at(ctx, rho, kernel, i)
            } else {
                colour[i]
            };
            1.0 / ci.max(SHEPARD_FLOOR)
        } else {
            1.0
        };
        if div_form {
            let ni = nv / len;
            let (mut div, mut full) = (0.0f32, 0.0f32);
            for (j, fij) in row.iter() {
                let nj = normal[j];
                let lj = nj.length();
                if lj > 0.5 * min_n {
                    let xij = xi - ctx.x[j];
                    div += (fij / rho[j]) * (nj / lj - ni).dot(xij);
                    full -= (fij / rho[j]) * xij.length_squared();
                }
            }
            // ∇·n̂ = d Σ V (n̂_j − n̂_i)·∇W / Σ V |x_ij| |∇W| (Adami et al. 2010): the
            // denominator is d/m on a full neighbourhood and corrects the truncated one at the
            // surface. f = σ κ n with κ = −∇·n̂.
            *f = if full > 0.0 {
                (-sigma * dim * div / full * sc) * nv
            } else {
                Vec3A::ZERO
            };
            return;
        }
        let ci = colour[i];
        let mut lap = 0.0f32;
        for (j, fij) in row.iter() {
            lap += (ci - colour[j]) * fij / rho[j];
        }
        let lap = 2.0 * m * lap;
        *f = (-sigma * lap / len * sc) * nv;
    });
    let force = &s.force;
    let w0 = kernel.w(0.0);
    s.accel.resize(n, Vec3A::ZERO);
    s.accel.par_iter_mut().enumerate().for_each(|(i, a)| {
        let row = ctx.nl.of(i);
        // Deep inside (no surface particle in reach) the smoothed force is exactly zero.
        let zero = |k: usize| force[k] == Vec3A::ZERO;
        if zero(i) && row.j.iter().all(|&j| zero(j as usize)) {
            *a = Vec3A::ZERO;
            return;
        }
        let xi = ctx.x[i];
        let (mut num, mut den) = (w0 * force[i], w0);
        for &j in row.j {
            let j = j as usize;
            let w = kernel.w((xi - ctx.x[j]).length());
            num += w * force[j];
            den += w;
        }
        *a = num / (den * rho[i]);
    });
    remove_net_force_and_torque(&mut s.accel, ctx.x);
    acc.par_iter_mut()
        .zip(s.accel.par_iter())
        .for_each(|(a, st)| *a += *st);
}

/// Remove the net force and the net torque from the surface accelerations `a` of particles at
/// `x` (equal masses: Σ a ∝ Σ F), spread over the particles that carry one: a uniform shift,
/// then a rigid angular acceleration `ω̇ × (x − c)` about their centroid c.
///
/// For a closed surface the surface tension exerts neither a net force (∮ κ n dA = 0) nor a
/// net torque, but eqs 16–17 are neither pairwise antisymmetric nor central: their discrete
/// sums leave residuals. Unchecked, the force accelerated the full-size free cube drop as a
/// whole (its centroid moved 0.3 mm by t = 0.05 s in zero gravity, out of its ±6 mm domain by
/// 0.1 s), and the torque spun it up (angular momentum per particle 1e-6 → 3e-6 m²/s from
/// 0.05 to 0.3 s; 5e-9 with the removal). The sums run in index order in f64, so the result
/// does not depend on the thread count. With several separate bodies the correction is shared between them (it is a
/// global momentum fix).
pub(crate) fn remove_net_force_and_torque(a: &mut [Vec3A], x: &[Vec3A]) {
    let carriers: Vec<usize> = (0..a.len()).filter(|&i| a[i] != Vec3A::ZERO).collect();
    if carriers.is_empty() {
        return;
    }
    let n = carriers.len() as f64;
    let mean = |v: &dyn Fn(usize) -> Vec3A| {
        let s = carriers
            .iter()
            .fold(DVec3::ZERO, |s, &i| s + v(i).as_dvec3());
        (s / n).as_vec3a()
    };
    let shift = mean(&|i| a[i]);
    let c = mean(&|i| x[i]);
    let (mut torque, mut inertia) = (DVec3::ZERO, DMat3::ZERO);
    for &i in &carriers {
        a[i] -= shift;
        let r = (x[i] - c).as_dvec3();
        torque += r.cross(a[i].as_dvec3());
        inertia += DMat3::from_diagonal(DVec3::splat(r.length_squared()))
            - DMat3::from_cols(r * r.x, r * r.y, r * r.z);
    }
    // A line of carriers (or one) has a singular inertia: nothing to spin.
    if inertia.determinant().abs() <= 1e-12 * inertia.col(0).length().powi(3) {
        return;
    }
    let spin = (inertia.inverse() * torque).as_vec3a();
    for &i in &carriers {
        a[i] -= spin.cross(x[i] - c);
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::sph::neighbors::{CellGrid, NeighborList};
    use crate::sph::params::SimParams;

    /// A ball (3D) or disc (2D) of the drop scene's lattice at rest, R = `radius_dx` spacings.
    pub(crate) struct LatticeBall {
        pub x: Vec<Vec3A>,
        pub nl: NeighborList,
        pub rho: Vec<f32>,
        pub params: SimParams,
        pub kernel: CubicSpline,
        /// Radius of the ball whose volume is the particles' volume.
        pub r_eq: f64,
    }

    impl LatticeBall {
        pub fn new(dim: usize, radius_dx: f32) -> Self {
            let scene = if dim == 3 {
                "scenes/drop.toml"
            } else {
                "scenes/drop2d.toml"
            };
            let setup = crate::scene::load(std::path::Path::new(scene)).unwrap();
            let p = setup.params;
            let dx = p.spacing;
            let radius = radius_dx * dx;
            let n = radius_dx.ceil() as i32 + 2;
            let nz = if dim == 3 { n } else { 0 };
            let mut x0 = Vec::new();
            for i in -n..=n {
                for j in -n..=n {
                    for k in -nz..=nz {
                        let q = Vec3A::new(i as f32, j as f32, k as f32) * dx;
                        if q.length() < radius {
                            x0.push(q);
                        }
                    }
                }
            }
            // The lattice ball's volume is its particles' volume: its surface is a sphere of that.
            let vol = x0.len() as f64 * (dx as f64).powi(dim as i32);
            let r_eq = if dim == 3 {
                (vol * 3.0 / (4.0 * std::f64::consts::PI)).cbrt()
            } else {
                (vol / std::f64::consts::PI).sqrt()
            };
            let kernel = CubicSpline::new(p.h, dim);
            let mut lo = Vec3A::splat(-(n as f32 + 3.0) * dx);
            if dim == 2 {
                lo.z = 0.0;
            }
            let mut grid = CellGrid::new(lo, -lo, kernel.support(), dim);
            let perm = grid.sort(&x0).to_vec();
            let x: Vec<Vec3A> = perm.iter().map(|&k| x0[k as usize]).collect();
            let nl = NeighborList::build(&x, &grid, &kernel);
            let rho = vec![p.rest_density; x.len()];
            LatticeBall {
                x,
                nl,
                rho,
                params: p,
                kernel,
                r_eq,
            }
        }

        pub fn ctx(&self) -> PairCtx<'_> {
            PairCtx {
                x: &self.x,
                nl: &self.nl,
                walls: &[],
                params: &self.params,
            }
        }

        /// Δp = ∫ f·(−r̂) dr from the accelerations `acc`: each particle's inward force over its
        /// own shell's area (4πr² in 3D, 2πr in 2D).
        pub fn pressure_jump(&self, acc: &[Vec3A]) -> f64 {
            let (x, m) = (&self.x, self.params.mass as f64);
            (0..x.len())
                .filter(|&i| x[i] != Vec3A::ZERO)
                .map(|i| {
                    let inward = -m * acc[i].dot(x[i].normalize()) as f64;
                    let r = x[i].length() as f64;
                    let shell = if self.params.dim == 3 { 2.0 * r * r } else { r };
                    inward / (2.0 * std::f64::consts::PI * shell)
                })
                .sum::<f64>()
        }

        /// Move every particle by up to ±0.1 dx per axis (a fixed pseudo-random pattern).
        pub fn jitter(&mut self) {
            let (dx, dim) = (self.params.spacing, self.params.dim);
            for (i, p) in self.x.iter_mut().enumerate() {
                let h = (i as f32 * 0.618_034).fract() - 0.5;
                let g = (i as f32 * 0.414_213).fract() - 0.5;
                *p += Vec3A::new(h, g, if dim == 3 { h * g } else { 0.0 }) * (0.2 * dx);
            }
        }

        /// Assert that the accelerations `acc` are −∇E/m for the energy `energy` of the
        /// ball's positions: no net force or torque (to f32 rounding), and central differences
        /// of E at four particles within 1 % of |F|.
        pub fn assert_minus_gradient(
            &mut self,
            acc: &[Vec3A],
            energy: &dyn Fn(&LatticeBall) -> f64,
            label: &str,
        ) {
            // Pairwise antisymmetric: the forces cancel.
            let net = acc.iter().fold(Vec3A::ZERO, |s, a| s + *a);
            let total = acc.iter().map(|a| a.length()).sum::<f32>();
            assert!(net.length() < 1e-5 * total, "{label}: net {net} of {total}");
            // E is unchanged by a rotation, so the forces have no net torque either.
            let torque = (self.x.iter().zip(acc)).fold(Vec3A::ZERO, |s, (x, a)| s + x.cross(*a));
            let arm = (self.x.iter().zip(acc))
                .map(|(x, a)| x.length() * a.length())
                .sum::<f32>();
            assert!(
                torque.length() < 1e-5 * arm,
                "{label}: torque {torque} of {arm}"
            );
            self.assert_gradient(acc, energy, label);
        }

        /// Assert that central differences of `energy` at four particles are within 1 % of
        /// |F| = m |acc| (the forces need not sum to zero).
        pub fn assert_gradient(
            &mut self,
            acc: &[Vec3A],
            energy: &dyn Fn(&LatticeBall) -> f64,
            label: &str,
        ) {
            let (m, dim) = (self.params.mass, self.params.dim);
            let e = 1e-3 * self.params.spacing;
            let n = self.x.len();
            for i in [0, n / 3, n / 2, n - 1] {
                for axis in 0..dim {
                    let mut energy_at = |shift: f32| {
                        let keep = self.x[i];
                        self.x[i][axis] += shift;
                        let value = energy(self);
                        self.x[i] = keep;
                        value
                    };
                    let fd = -(energy_at(e) - energy_at(-e)) / (2.0 * e as f64);
                    let f = (m * acc[i][axis]) as f64;
                    let scale = (m * acc[i].length()) as f64;
                    assert!(
                        (fd - f).abs() < 0.01 * scale,
                        "{label} particle {i} axis {axis}: -dE/dx {fd:.4e} vs F {f:.4e}"
                    );
                }
            }
        }

        /// Laplace's jump for the ball: 2σ/R in 3D, σ/R in 2D.
        pub fn laplace(&self, sigma: f64) -> f64 {
            (self.params.dim as f64 - 1.0) * sigma / self.r_eq
        }

        /// The pressure jump that `model` holds on the ball.
        pub fn model_jump(&self, model: Model, sigma: f32) -> f64 {
            let mut acc = vec![Vec3A::ZERO; self.x.len()];
            let mut s = SurfaceScratch::default();
            let ctx = self.ctx();
            add_model_acceleration(
                (model, Lattice::default()),
                0,
                sigma,
                &ctx,
                &self.rho,
                &self.kernel,
                &mut s,
                &mut acc,
            );
            self.pressure_jump(&acc)
        }
    }

    /// The inward surface force on a ball of water at rest, integrated through its surface
    /// layer, is the Laplace jump 2σ/R: the pressure that must hold it. At
    /// R = 8 dx the Shepard-scaled normal gives it within 3 % (measured −0.5 %); the plain
    /// gradient of eq 16 gives less than 80 % of it (measured 71 %).
    #[test]
    fn surface_force_on_a_ball_holds_the_laplace_jump() {
        let ball = LatticeBall::new(3, 8.0);
        let sigma = 0.0728f32;
        let laplace = |scale| {
            let mut acc = vec![Vec3A::ZERO; ball.x.len()];
            let mut s = SurfaceScratch::default();
            let model = (sigma, Curvature::NormalDivergence, scale);
            add_acceleration(
                &ball.ctx(),
                &ball.rho,
                &ball.kernel,
                model,
                &mut s,
                &mut acc,
            );
            ball.pressure_jump(&acc)
        };
        let exact = ball.laplace(sigma as f64);
        let (shepard, plain) = (
            laplace(NormalScale::Shepard),
            laplace(NormalScale::Gradient),
        );
        assert!(
            (shepard / exact - 1.0).abs() < 0.03,
            "Shepard: {shepard:.2} Pa vs 2σ/R = {exact:.2} Pa"
        );
        assert!(
            plain / exact < 0.8,
            "plain gradient: {plain:.2} Pa vs 2σ/R = {exact:.2} Pa"
        );
    }

    /// The energy-based models on the same ball (R = 8 dx). Measured: the colour-gradient area
    /// energy holds 1.225× Laplace's jump (R = 6, 8, 10 dx: 1.243, 1.225, 1.217×; in 2D at 8,
    /// 12, 20 dx: 1.201, 1.213, 1.190×; the colour field on the same balls 1.056, 0.995, 0.974×
    /// and 1.066, 1.039, 1.163×), although its stiffness is summed exactly on the lattice's
    /// flat face; the pair potential holds 11.6× (R = 6, 8, 10 dx: 9.0, 11.6, 14.2×), nearly
    /// the same 1,000–1,100 Pa at every radius: the lattice's bulk virial, which the continuum
    /// offset does not cancel (docs/surface_tension.md).
    #[test]
    fn energy_models_on_a_ball_measured() {
        let ball = LatticeBall::new(3, 8.0);
        let exact = ball.laplace(0.0728);
        let energy = ball.model_jump(Model::SurfaceEnergy, 0.0728) / exact;
        assert!(
            energy > 1.20 && energy < 1.25,
            "surface energy: {energy}× Laplace"
        );
        let pair = ball.model_jump(Model::PairPotential, 0.0728) / exact;
        assert!(
            pair > 11.0 && pair < 12.2,
            "pair potential: {pair}× Laplace"
        );
    }

    /// The normalised area energy on the static lattice balls: the jump it holds over Laplace's
    /// (2σ/R in 3D, σ/R in 2D). Measured: 3D R = 6, 8, 10 dx 0.446, 0.955, 0.992×; 2D R = 8,
    /// 12, 20 dx 0.881, 0.942, 0.944×. R = 6 dx, with 3 spacings of bulk inside the surface
    /// layer, is below the scale the model resolves.
    #[test]
    fn the_normalised_energy_on_a_ball_measured() {
        for (dim, radius, measured) in [
            (3, 6.0, 0.446),
            (3, 8.0, 0.955),
            (3, 10.0, 0.992),
            (2, 8.0, 0.881),
            (2, 12.0, 0.942),
            (2, 20.0, 0.944),
        ] {
            let ball = LatticeBall::new(dim, radius);
            let held =
                ball.model_jump(Model::SurfaceEnergyNormalised, 0.0728) / ball.laplace(0.0728);
            assert!(
                (held - measured).abs() < 0.005,
                "{dim}D R = {radius} dx: {held:.4}× Laplace"
            );
        }
    }
}
