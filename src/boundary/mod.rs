//! Solid boundaries as signed-distance fields.
//!
//! Every solid (analytic box or plane, terrain heightfield, obstacle mesh) implements
//! [`SignedDistance`]. The union of all solids is baked once into a [`grid::BoundaryGrid`] that
//! also stores the wall kernel integral Ψ(x) = ∫_solid W(x − y) dy and its gradient (a density
//! map in the sense of Koschier & Bender 2017). The solver only ever calls
//! [`grid::BoundaryGrid::sample`].

pub mod grid;
pub mod shapes;

use glam::Vec3A;

/// A solid described by its signed distance: negative inside the solid, positive in the fluid.
///
/// 2D scenes live in the z = 0 plane and ignore the z components.
pub trait SignedDistance: Send + Sync {
    /// Signed distance at `x` (metres; negative inside the solid).
    fn distance(&self, x: Vec3A) -> f32;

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

    fn cache_key(&self) -> String {
        let keys: Vec<String> = self.0.iter().map(|s| s.cache_key()).collect();
        format!("union[{}]", keys.join(";"))
    }
}
