//! The smoothing kernel: the cubic B-spline (Monaghan 1992) with support radius 2h.
//!
//! `W(r, h) = σ_d / h^d · f(q)`, `q = r/h`, with
//! `f = 1 − 1.5q² + 0.75q³` for `q < 1`, `f = 0.25(2 − q)³` for `1 ≤ q < 2`, else 0, and
//! `σ_1 = 2/3`, `σ_2 = 10/(7π)`, `σ_3 = 1/π`. The default smoothing length is `h = 1.3 dx`
//! (about 21 neighbours in 2D and 92 in 3D within 2h), which reproduces the shape of the
//! paper's Table 1 (see `validate divergence`).

use glam::Vec3A;

/// Cubic spline kernel for a given dimension and smoothing length.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CubicSpline {
    h: f32,
    inv_h: f32,
    sigma: f32,
    dim: usize,
}

impl CubicSpline {
    /// Kernel with smoothing length `h` (support radius `2h`) in `dim` = 1, 2 or 3 dimensions.
    pub fn new(h: f32, dim: usize) -> Self {
        let s = match dim {
            1 => 2.0 / 3.0,
            2 => 10.0 / (7.0 * std::f32::consts::PI),
            _ => 1.0 / std::f32::consts::PI,
        };
        CubicSpline {
            h,
            inv_h: 1.0 / h,
            sigma: s / h.powi(dim as i32),
            dim,
        }
    }

    /// Smoothing length h.
    pub fn h(&self) -> f32 {
        self.h
    }

    /// Support radius 2h.
    pub fn support(&self) -> f32 {
        2.0 * self.h
    }

    /// Dimension the kernel is normalised for.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// W(r).
    #[inline(always)]
    pub fn w(&self, r: f32) -> f32 {
        let q = r * self.inv_h;
        if q < 1.0 {
            self.sigma * (1.0 - 1.5 * q * q + 0.75 * q * q * q)
        } else if q < 2.0 {
            let t = 2.0 - q;
            self.sigma * 0.25 * t * t * t
        } else {
            0.0
        }
    }

    /// (dW/dr)/r, so that ∇_i W_ij = grad_factor(r_ij) · (x_i − x_j). Finite at r = 0.
    #[inline(always)]
    pub fn grad_factor(&self, r: f32) -> f32 {
        let q = r * self.inv_h;
        let s = self.sigma * self.inv_h * self.inv_h;
        if q < 1.0 {
            s * (-3.0 + 2.25 * q)
        } else if q < 2.0 {
            let t = 2.0 - q;
            -s * 0.75 * t * t / q.max(1e-12)
        } else {
            0.0
        }
    }

    /// ∇_i W(x_i − x_j) for `rij = x_i − x_j`.
    #[inline(always)]
    pub fn grad(&self, rij: Vec3A) -> Vec3A {
        rij * self.grad_factor(rij.length())
    }

    /// The Hessian ∇∇W(x_ij) applied to `d`, for `rij = x_i − x_j` at distance `r`:
    /// `F d + ((W'' − F)/r²)(x_ij·d) x_ij` with F = W'/r. Even in x_ij. Finite at r = 0.
    #[inline(always)]
    pub fn hessian_dot(&self, rij: Vec3A, r: f32, d: Vec3A) -> Vec3A {
        self.hessian_dot_and_grad_factor(rij, r, d).0
    }

    /// [`CubicSpline::hessian_dot`] and F = [`CubicSpline::grad_factor`] (r > 0 in its outer
    /// branch), from one evaluation of the branch.
    #[inline(always)]
    pub fn hessian_dot_and_grad_factor(&self, rij: Vec3A, r: f32, d: Vec3A) -> (Vec3A, f32) {
        let q = r * self.inv_h;
        let s = self.sigma * self.inv_h * self.inv_h;
        // (W'' − F)/r², per branch, written so that it stays finite as r → 0.
        let (f, radial) = if q < 1.0 {
            // At r = 0 the radial part multiplies x_ij = 0: 1/r would overflow f32 first.
            let radial = if r > 0.0 {
                s * 2.25 * self.inv_h / r
            } else {
                0.0
            };
            (s * (-3.0 + 2.25 * q), radial)
        } else if q < 2.0 {
            let t = 2.0 - q;
            let f = -s * 0.75 * t * t / q;
            (f, (s * 1.5 * t - f) / (r * r))
        } else {
            return (Vec3A::ZERO, 0.0);
        };
        (f * d + (radial * rij.dot(d)) * rij, f)
    }
}

/// F(r) = [`CubicSpline::grad_factor`] tabulated as a function of u = r², linear in u on
/// each of [`GradFactorTable::SEGMENTS`] equal segments of [0, (2h)²]. Its gradient `F(u) r`
/// and Hessian `F d + 2 F'(u) (r·d) r` need neither a square root, a division nor a branch,
/// and the Hessian is the exact derivative of the tabulated gradient, so a force built from
/// them is still the exact gradient of an energy built from it (`sph::surface_energy_grid`).
#[derive(Debug, Clone)]
pub struct GradFactorTable {
    inv_du: f32,
    /// (intercept, slope) of F on each segment; the last entry, past the support, is zero.
    segments: Vec<(f32, f32)>,
}

impl GradFactorTable {
    /// Segments over the support. F bends as √u near 0, so its error is 0.6 % of its largest
    /// value on the first segment (within 0.04 h of a node), below 5e-4 on the others and below
    /// 1e-6 beyond h/2.
    pub const SEGMENTS: usize = 4096;

    /// The table of `kernel`.
    pub fn new(kernel: &CubicSpline) -> Self {
        let n = Self::SEGMENTS;
        let du = kernel.support() * kernel.support() / n as f32;
        let f = |k: usize| kernel.grad_factor(((k as f64 * du as f64).sqrt()) as f32);
        let mut segments: Vec<(f32, f32)> = (0..n)
            .map(|k| {
                let (u0, f0, f1) = (k as f32 * du, f(k), if k + 1 < n { f(k + 1) } else { 0.0 });
                let slope = (f1 - f0) / du;
                (f0 - slope * u0, slope)
            })
            .collect();
        segments.push((0.0, 0.0));
        GradFactorTable {
            inv_du: 1.0 / du,
            segments,
        }
    }

    /// Bytes held.
    pub fn bytes(&self) -> usize {
        self.segments.capacity() * std::mem::size_of::<(f32, f32)>()
    }

    /// (intercept, slope) of the segment holding u ≥ 0.
    #[inline(always)]
    fn segment(&self, u: f32) -> (f32, f32) {
        let k = ((u * self.inv_du) as usize).min(self.segments.len() - 1);
        self.segments[k]
    }

    /// F at u = r² (0 beyond the support).
    #[inline(always)]
    pub fn factor(&self, u: f32) -> f32 {
        let (a, b) = self.segment(u);
        a + b * u
    }

    /// The tabulated Hessian applied to `d` at `r` (u = r²), and F.
    #[inline(always)]
    pub fn hessian_dot_and_factor(&self, r: Vec3A, u: f32, d: Vec3A) -> (Vec3A, f32) {
        let (a, b) = self.segment(u);
        let f = a + b * u;
        (f * d + (2.0 * b * r.dot(d)) * r, f)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Integrate W over a fine lattice: Σ W dV must be 1 in every dimension.
    #[test]
    fn normalised_in_1d_2d_3d() {
        for dim in 1..=3 {
            let k = CubicSpline::new(0.1, dim);
            let d = 0.004f32;
            let n = (0.2 / d) as i32 + 1;
            let mut sum = 0.0f64;
            let zr = if dim == 3 { n } else { 0 };
            let yr = if dim >= 2 { n } else { 0 };
            for i in -n..=n {
                for j in -yr..=yr {
                    for l in -zr..=zr {
                        let r = Vec3A::new(i as f32, j as f32, l as f32) * d;
                        sum += k.w(r.length()) as f64;
                    }
                }
            }
            let vol = (d as f64).powi(dim as i32);
            assert!((sum * vol - 1.0).abs() < 2e-3, "dim {dim}: {}", sum * vol);
        }
    }

    #[test]
    fn gradient_is_antisymmetric_and_matches_finite_difference() {
        let k = CubicSpline::new(0.026, 3);
        for &(x, y, z) in &[
            (0.01, 0.003, -0.002),
            (0.03, -0.01, 0.02),
            (0.001, 0.0, 0.0),
        ] {
            let r = Vec3A::new(x, y, z);
            let g = k.grad(r);
            let gm = k.grad(-r);
            assert!((g + gm).length() < 1e-6 * g.length().max(1.0));
            let e = 1e-5;
            let fd =
                (k.w((r + Vec3A::X * e).length()) - k.w((r - Vec3A::X * e).length())) / (2.0 * e);
            assert!(
                (fd - g.x).abs() < 1e-3 * g.length().max(1.0),
                "{fd} vs {}",
                g.x
            );
        }
        // The Hessian against a central difference of the gradient.
        for &(x, y, z) in &[(0.01, 0.003, -0.002), (0.03, -0.01, 0.02)] {
            let r = Vec3A::new(x, y, z);
            let d = Vec3A::new(0.3, -0.5, 0.8);
            let e = 1e-5;
            let fd = (k.grad(r + d * e) - k.grad(r - d * e)) / (2.0 * e);
            let h = k.hessian_dot(r, r.length(), d);
            assert!((fd - h).length() < 2e-3 * h.length(), "{fd} vs {h}");
        }
        assert_eq!(k.w(0.0521), 0.0);
        assert_eq!(k.grad_factor(0.0521), 0.0);
    }

    /// The table follows the kernel: F within 1e-6 of its largest value beyond h/2 and 5e-4
    /// beyond the first segment (2D and 3D), zero past the support. Its Hessian agrees with
    /// the analytic one within 1e-3 of its length away from the kink at h, and with the
    /// central difference of its own gradient within 2e-3.
    #[test]
    fn the_grad_factor_table_follows_the_kernel_and_its_own_derivative() {
        for dim in [2, 3] {
            let k = CubicSpline::new(1.3, dim);
            let t = GradFactorTable::new(&k);
            let top = k.grad_factor(0.0).abs();
            let du = k.support() * k.support() / GradFactorTable::SEGMENTS as f32;
            for i in 2..2000 {
                let r = i as f32 * k.support() / 2000.0;
                if r * r < du {
                    continue;
                }
                let err = (t.factor(r * r) - k.grad_factor(r)).abs() / top;
                let bound = if r > 0.5 * k.h() { 1e-6 } else { 5e-4 };
                assert!(err < bound, "{dim}D r = {r}: {err:e}");
            }
            assert_eq!(t.factor(k.support() * k.support() * 1.01), 0.0);
            let d = Vec3A::new(0.3, -0.7, 0.2);
            for r in [Vec3A::new(0.5, 0.4, 0.3), Vec3A::new(1.2, -0.9, 0.6)] {
                let (hd, f) = t.hessian_dot_and_factor(r, r.length_squared(), d);
                assert_eq!(f, t.factor(r.length_squared()));
                let exact = k.hessian_dot(r, r.length(), d);
                let rel = (hd - exact).length() / exact.length();
                assert!(rel < 1e-3, "{dim}D {r}: {rel:e}");
                let e = 1e-3;
                let grad = |x: Vec3A| x * t.factor(x.length_squared());
                let fd = (grad(r + e * d) - grad(r - e * d)) / (2.0 * e);
                assert!(
                    (hd - fd).length() < 2e-3 * hd.length(),
                    "{dim}D {r}: {hd} vs {fd}"
                );
            }
        }
    }
}
