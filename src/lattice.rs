//! The scene's seed lattice: where particles are seeded and where the walls' ghost particles
//! sit, one type for both sides.
//!
//! Every fluid block is filled with the points `origin + (k + ½) dx` of one lattice per scene
//! (k ∈ ℤ^dim, k_z = 0 in 2D), and a lattice point belongs to the first block that covers
//! it. The points the seeding leaves out next to a solid ([`SeedLattice::is_ghost`]) are the
//! ghost particles behind the walls' Ψ, ∇Ψ and G (`boundary::grid`): a seeded lattice at rest
//! then sees a complete lattice of fluid and ghosts, as in the bulk, whatever block it came
//! from. A block whose corner is off the lattice is filled with the lattice points inside it,
//! not with a lattice of its own.

use glam::Vec3A;

/// Lattice points closer than `SEED_CLEARANCE · dx` to a solid (or inside it) are ghosts, the
/// rest are fluid seeds.
pub const SEED_CLEARANCE: f32 = 0.25;

/// The lattice `origin + (k + ½) dx`, k ∈ ℤ^dim (k_z = 0 in 2D).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeedLattice {
    /// Corner of lattice cell k = 0.
    pub origin: Vec3A,
    /// Spacing (m).
    pub dx: f32,
    /// 2 or 3.
    pub dim: usize,
}

impl SeedLattice {
    /// The lattice with cell corner `origin`, spacing `dx`, in `dim` dimensions.
    pub fn new(origin: Vec3A, dx: f32, dim: usize) -> Self {
        SeedLattice { origin, dx, dim }
    }

    /// Position of lattice point `k`.
    #[inline]
    pub fn pos(&self, k: [i64; 3]) -> Vec3A {
        let mut p = Vec3A::ZERO;
        for a in 0..self.dim {
            p[a] = self.origin[a] + (k[a] as f32 + 0.5) * self.dx;
        }
        p
    }

    /// Index of the lattice point nearest to `x`.
    #[inline]
    pub fn nearest(&self, x: Vec3A) -> [i64; 3] {
        let mut k = [0i64; 3];
        for a in 0..self.dim {
            k[a] = ((x[a] - self.origin[a]) / self.dx - 0.5).round() as i64;
        }
        k
    }

    /// Lattice steps around the nearest point that cover a kernel support.
    pub fn reach(&self, support: f32) -> i64 {
        (support / self.dx).ceil() as i64 + 1
    }

    /// The lattice indices of the box `[min, max)`: first index and count per axis (count 1
    /// beyond the dimension). The box's faces are rounded to the nearest cell faces, so a
    /// block spanning whole cells from the origin gets exactly its cells.
    pub fn index_box(&self, min: Vec3A, max: Vec3A) -> ([i64; 3], [usize; 3]) {
        let mut first = [0i64; 3];
        let mut count = [1usize; 3];
        for a in 0..self.dim {
            let lo = ((min[a] - self.origin[a]) / self.dx).round() as i64;
            let hi = ((max[a] - self.origin[a]) / self.dx).round() as i64;
            first[a] = lo;
            count[a] = (hi - lo).max(0) as usize;
        }
        (first, count)
    }

    /// The rule both sides follow: a lattice point at signed distance `phi` from the solid is
    /// a ghost (left to the walls), not a fluid seed.
    #[inline]
    pub fn is_ghost(&self, phi: f32) -> bool {
        phi < SEED_CLEARANCE * self.dx
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_block_off_the_lattice_gets_the_lattice_points_inside_it() {
        let lat = SeedLattice::new(Vec3A::ZERO, 0.006, 3);
        // The wet bed's bed starts at x = 0.32 m = 53.33 dx: its first point is the lattice
        // point 53.5 dx, one dx after the first block's last (52.5 dx).
        let (first, count) = lat.index_box(Vec3A::new(0.32, 0.0, 0.0), Vec3A::new(2.5, 0.4, 0.018));
        assert_eq!(first, [53, 0, 0]);
        assert_eq!(count, [417 - 53, 67, 3]);
        let (f0, c0) = lat.index_box(Vec3A::ZERO, Vec3A::new(0.32, 0.4, 0.45));
        assert_eq!((f0[0], c0[0]), (0, 53));
        assert!((lat.pos([53, 0, 0]).x - 53.5 * 0.006).abs() < 1e-6);
        assert_eq!(lat.nearest(lat.pos([53, 7, 2])), [53, 7, 2]);
    }

    #[test]
    fn ghosts_are_the_points_within_the_clearance() {
        let lat = SeedLattice::new(Vec3A::ZERO, 0.01, 2);
        assert!(lat.is_ghost(-0.01));
        assert!(lat.is_ghost(0.0024));
        assert!(!lat.is_ghost(0.0025));
        assert_eq!(lat.pos([1, 2, 5]).z, 0.0);
    }
}
