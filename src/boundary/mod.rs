//! Solid boundaries as signed-distance fields.
//!
//! Every solid (analytic box or plane, terrain heightfield, obstacle mesh) implements
//! [`SignedDistance`]. The union of all solids is baked once into a [`grid::BoundaryGrid`] that
//! also stores the wall kernel integral Ψ(x) = ∫_solid W(x − y) dy and its gradient (a density
//! map in the sense of Koschier & Bender 2017). The solver only ever calls
//! [`grid::BoundaryGrid::sample`].

pub mod cache;
pub mod dense;
pub mod grid;
pub mod shapes;

use glam::Vec3A;

/// A solid described by its signed distance: negative inside the solid, positive in the fluid.
///
/// 2D scenes live in the z = 0 plane and ignore the z components.
pub trait SignedDistance: Send + Sync {
    /// Signed distance at `x` (metres; negative inside the solid).
    fn distance(&self, x: Vec3A) -> f32;

    /// Signed distance that must be exact only where |φ| < `max`; elsewhere any value with the
    /// right sign and magnitude ≥ `max` (lets the grid skip expensive exact queries far from
    /// the surface). Default: [`SignedDistance::distance`].
    fn distance_bounded(&self, x: Vec3A, max: f32) -> f32 {
        let _ = max;
        self.distance(x)
    }

    /// Axis-aligned bounds of the solid's surface, if finite (used to size grids and caches).
    fn bounds(&self) -> Option<(Vec3A, Vec3A)> {
        None
    }

    /// A short text that identifies the solid and all its inputs (for cache keys).
    fn cache_key(&self) -> String;
}

/// Union of several solids: the minimum of their distances.
pub struct Union(pub Vec<Box<dyn SignedDistance>>);

impl SignedDistance for Union {
    fn distance(&self, x: Vec3A) -> f32 {
        self.0
            .iter()
            .map(|s| s.distance(x))
            .fold(f32::INFINITY, f32::min)
    }

    fn distance_bounded(&self, x: Vec3A, max: f32) -> f32 {
        self.0
            .iter()
            .map(|s| s.distance_bounded(x, max))
            .fold(f32::INFINITY, f32::min)
    }

    fn bounds(&self) -> Option<(Vec3A, Vec3A)> {
        let mut acc: Option<(Vec3A, Vec3A)> = None;
        for s in &self.0 {
            let (a, b) = s.bounds()?;
            acc = Some(match acc {
                None => (a, b),
                Some((lo, hi)) => (lo.min(a), hi.max(b)),
            });
        }
        acc
    }

    fn cache_key(&self) -> String {
        let keys: Vec<String> = self.0.iter().map(|s| s.cache_key()).collect();
        format!("union[{}]", keys.join(";"))
    }
}
