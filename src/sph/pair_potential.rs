//! Surface tension from a pairwise cohesion potential: the force is `−∇E` of a discrete energy
//! `E = Σ_{i<j} φ(r_ij)`, so it is pairwise, antisymmetric and central (it conserves linear
//! and angular momentum exactly, without corrections) and it can only trade energy with the
//! flow, never make it.
//!
//! The pair force has the shape of Akinci, Akinci & Teschner's (2013) cohesion spline on the
//! kernel's support s = 2h, with `u = r/s`:
//! `C(u) = 2(1−u)³u³ − b_d` for `u ≤ ½`, `(1−u)³u³` for `½ < u ≤ 1`, 0 beyond; the pair
//! attracts where C > 0 and repels at short range where C < 0. Akinci's offset is b = 1/64.
//! Here it is chosen so that the force has **no virial in the bulk**,
//! `∫₀¹ C(u) u^d du = 0` (b₃ = 5/56, b₂ = 107/1792): a pair force with a net virial adds a
//! uniform cohesive pressure to the bulk that the equation of state has to balance, so the
//! inside pressure of a drop would be 2σ/R minus that pressure (with Akinci's b it is
//! −8.2 σ/s in 3D and −7.5 σ/s in 2D at the same σ: −1,150 Pa at the paper's 0.2 mm, against the
//! drop's 47 Pa Laplace jump). With no virial the pressure inside is the Laplace jump alone.
//!
//! Strength. For particles of number density n = 1/V and a pair force of magnitude
//! `A C(r/s)` (attractive), the work to part a bulk along a plane, per unit area and halved,
//! is the surface tension (the Kirkwood–Buff sum for a step density):
//! `σ = (π/8) n² A s⁵ M₃` in 3D and `σ = (1/3) n² A s⁴ M₂` in 2D, with the moments
//! `M_d = ∫₀¹ C(u) u^{d+1} du` (M₃ = 45/157696, M₂ = 53/114688). So A follows from σ
//! analytically: it is Akinci's γ m² times his kernel's normalisation, which is not σ. The
//! discrete lattice ball (unit tests) checks it against Laplace's 2σ/R (3D) and σ/R (2D).
//!
//! The potential is `φ(r) = −A s ∫_u^1 C(u') du'` (zero at the support's edge), a polynomial
//! summed exactly for the energy report. Akinci's symmetric factor `K_ij = 2ρ0/(ρ_i + ρ_j)`
//! is not applied: it makes the pair force depend on the densities, so it is no longer the
//! gradient of an energy; the solver's densities come from the continuity equation and do not
//! drop at a free surface, which is the deficiency K_ij makes up for.

use glam::Vec3A;
use rayon::prelude::*;

use super::solver::det_sum;
use super::terms::PairCtx;

/// The cohesion potential for one run (dimension, support and strength fixed).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairPotential {
    /// Support s = 2h (m).
    support: f32,
    /// Short-range offset b_d of the shape.
    offset: f32,
    /// A/m: pair force per unit C over the particle mass (m/s²).
    accel: f32,
    /// A s: pair potential per unit ∫C (J).
    energy: f64,
}

/// `∫ (1−u)³u³ du = u⁴/4 − 3u⁵/5 + u⁶/2 − u⁷/7`.
fn spline_integral(u: f64) -> f64 {
    let u4 = u.powi(4);
    u4 * (0.25 + u * (-0.6 + u * (0.5 - u / 7.0)))
}

impl PairPotential {
    /// The potential that gives surface tension `sigma` (N/m) to particles of mass `mass`
    /// and rest density `rest_density` in `dim` dimensions, on a support of `support` (2h).
    pub fn new(sigma: f32, mass: f32, rest_density: f32, support: f32, dim: usize) -> Self {
        let volume = (mass / rest_density) as f64;
        let s = support as f64;
        let (offset, amplitude) = if dim == 3 {
            let moment = 45.0 / 157_696.0;
            let a = 8.0 * sigma as f64 * volume * volume / (std::f64::consts::PI * s.powi(5));
            (5.0 / 56.0, a / moment)
        } else {
            let moment = 53.0 / 114_688.0;
            let a = 3.0 * sigma as f64 * volume * volume / s.powi(4);
            (107.0 / 1792.0, a / moment)
        };
        PairPotential {
            support,
            offset: offset as f32,
            accel: (amplitude / mass as f64) as f32,
            energy: amplitude * s,
        }
    }

    /// The force shape C(u), u = r/s (positive: attraction).
    #[inline(always)]
    pub fn shape(&self, u: f32) -> f32 {
        if u >= 1.0 {
            return 0.0;
        }
        let t = (1.0 - u) * u;
        let c = t * t * t;
        if u <= 0.5 {
            2.0 * c - self.offset
        } else {
            c
        }
    }

    /// `∫_u^1 C(u') du'`.
    fn shape_tail(&self, u: f64) -> f64 {
        if u >= 1.0 {
            return 0.0;
        }
        let outer = spline_integral(1.0) - spline_integral(u.max(0.5));
        if u > 0.5 {
            return outer;
        }
        let inner =
            2.0 * (spline_integral(0.5) - spline_integral(u)) - self.offset as f64 * (0.5 - u);
        outer + inner
    }

    /// The pair potential φ(r) (J; negative where the pair binds).
    pub fn potential(&self, r: f32) -> f64 {
        -self.energy * self.shape_tail((r / self.support) as f64)
    }

    /// Add the cohesion acceleration `a_i = −(A/m) Σ_j C(r_ij/s) x_ij/r_ij` to `acc`. A gather
    /// over each full neighbour list: every pair is summed from both ends with the same r_ij,
    /// so the pair forces cancel exactly in the sum, whatever the thread count.
    pub fn add_acceleration(&self, ctx: &PairCtx, acc: &mut [Vec3A]) {
        let inv_s = 1.0 / self.support;
        acc.par_iter_mut().enumerate().for_each(|(i, a)| {
            let xi = ctx.x[i];
            let mut sum = Vec3A::ZERO;
            for &j in ctx.nl.of(i).j {
                let xij = xi - ctx.x[j as usize];
                let r = xij.length();
                if r > 0.0 {
                    sum += (self.shape(r * inv_s) / r) * xij;
                }
            }
            *a -= self.accel * sum;
        });
    }

    /// The discrete energy `Σ_{i<j} φ(r_ij)` (J) over the neighbour pairs.
    pub fn energy(&self, ctx: &PairCtx) -> f64 {
        let half = det_sum(ctx.x.len(), |i| {
            let xi = ctx.x[i];
            ctx.nl
                .of(i)
                .j
                .iter()
                .map(|&j| self.potential((xi - ctx.x[j as usize]).length()))
                .sum()
        });
        0.5 * half
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The bulk virial `∫₀¹ C u^d du` vanishes and the potential is the force's integral.
    #[test]
    fn the_shape_has_no_bulk_virial_and_its_potential_integrates_it() {
        for dim in [2, 3] {
            let p = PairPotential::new(0.07, 1e-6, 1000.0, 1e-3, dim);
            let n = 200_000;
            let (mut virial, mut scale) = (0.0f64, 0.0f64);
            for k in 0..n {
                let u = (k as f64 + 0.5) / n as f64;
                let c = p.shape(u as f32) as f64;
                virial += c * u.powi(dim as i32) / n as f64;
                scale += c.abs() * u.powi(dim as i32) / n as f64;
            }
            assert!(
                virial.abs() < 1e-4 * scale,
                "{dim}D virial {virial} of {scale}"
            );
            // −dφ/dr = −A C: central difference of the potential.
            for r in [0.1e-3f32, 0.3e-3, 0.49e-3, 0.51e-3, 0.8e-3] {
                let dr = 1e-7;
                let slope = (p.potential(r + dr) - p.potential(r - dr)) / (2.0 * dr as f64);
                let force = p.energy / 1e-3 * p.shape(r / 1e-3) as f64;
                assert!(
                    (slope - force).abs() < 1e-3 * force.abs().max(1e-12),
                    "{r}: {slope} {force}"
                );
            }
            assert_eq!(p.potential(1e-3), 0.0);
        }
    }
}
