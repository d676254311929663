//! Analytic solids: a tank (fluid inside an axis-aligned box, optionally open at the top),
//! a solid box obstacle and a half-space (plane).

use glam::Vec3A;

use super::SignedDistance;

/// The inside of an axis-aligned box holds the fluid; everything outside it is solid.
/// With `open_top`, the face at the top of the vertical axis (y in 2D, z in 3D) is absent.
#[derive(Debug, Clone)]
pub struct Tank {
    /// Inner minimum corner.
    pub min: Vec3A,
    /// Inner maximum corner.
    pub max: Vec3A,
    /// Dimension (2 or 3): in 2D only the x and y walls exist.
    pub dim: usize,
    /// No wall at the top.
    pub open_top: bool,
}

impl SignedDistance for Tank {
    fn distance(&self, x: Vec3A) -> f32 {
        // Each wall is a half-space; d_k > 0 on the fluid side. Inside all of them the distance
        // is the nearest wall; outside, the Euclidean distance to the inner box (exact for
        // orthogonal walls).
        let mut inside_min = f32::INFINITY;
        let mut outside_sq = 0.0f32;
        let up = self.dim - 1;
        for axis in 0..self.dim {
            for (d, is_top) in [
                (x[axis] - self.min[axis], false),
                (self.max[axis] - x[axis], axis == up),
            ] {
                if is_top && self.open_top {
                    continue;
                }
                if d >= 0.0 {
                    inside_min = inside_min.min(d);
                } else {
                    outside_sq += d * d;
                }
            }
        }
        if outside_sq > 0.0 {
            -outside_sq.sqrt()
        } else {
            inside_min
        }
    }

    fn bounds(&self) -> Option<(Vec3A, Vec3A)> {
        Some((self.min, self.max))
    }

    fn cache_key(&self) -> String {
        format!(
            "tank{:?}{:?}{}{}",
            self.min, self.max, self.dim, self.open_top
        )
    }
}

/// A solid axis-aligned box (an obstacle).
#[derive(Debug, Clone)]
pub struct SolidBox {
    /// Minimum corner.
    pub min: Vec3A,
    /// Maximum corner.
    pub max: Vec3A,
    /// Dimension (2 or 3).
    pub dim: usize,
}

impl SignedDistance for SolidBox {
    fn distance(&self, x: Vec3A) -> f32 {
        let c = (self.min + self.max) * 0.5;
        let mut e = (self.max - self.min) * 0.5;
        let mut p = x - c;
        if self.dim == 2 {
            p.z = 0.0;
            e.z = 1.0;
        }
        let q = p.abs() - e;
        q.max(Vec3A::ZERO).length() + q.max_element().min(0.0)
    }

    fn bounds(&self) -> Option<(Vec3A, Vec3A)> {
        Some((self.min, self.max))
    }

    fn cache_key(&self) -> String {
        format!("box{:?}{:?}{}", self.min, self.max, self.dim)
    }
}

/// A half-space: solid on the side opposite to `normal`.
#[derive(Debug, Clone)]
pub struct HalfSpace {
    /// A point on the plane.
    pub point: Vec3A,
    /// Unit normal pointing into the fluid.
    pub normal: Vec3A,
}

impl SignedDistance for HalfSpace {
    fn distance(&self, x: Vec3A) -> f32 {
        (x - self.point).dot(self.normal)
    }

    fn cache_key(&self) -> String {
        format!("plane{:?}{:?}", self.point, self.normal)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tank_distances() {
        let t = Tank {
            min: Vec3A::ZERO,
            max: Vec3A::new(2.0, 1.0, 0.0),
            dim: 2,
            open_top: true,
        };
        assert!((t.distance(Vec3A::new(0.5, 0.2, 0.0)) - 0.2).abs() < 1e-6);
        assert!((t.distance(Vec3A::new(0.1, 0.9, 0.0)) - 0.1).abs() < 1e-6);
        // open top: far above the tank the nearest wall is the side wall
        assert!((t.distance(Vec3A::new(1.0, 5.0, 0.0)) - 1.0).abs() < 1e-6);
        // corner outside: Euclidean
        assert!((t.distance(Vec3A::new(-0.3, -0.4, 0.0)) + 0.5).abs() < 1e-6);
        let b = SolidBox {
            min: Vec3A::ZERO,
            max: Vec3A::ONE,
            dim: 3,
        };
        assert!((b.distance(Vec3A::splat(0.5)) + 0.5).abs() < 1e-6);
        assert!((b.distance(Vec3A::new(2.0, 0.5, 0.5)) - 1.0).abs() < 1e-6);
    }
}
