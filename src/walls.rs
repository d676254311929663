//! What the solver sees of the walls: a plain sample per particle and the trait a wall model
//! implements. The solver (`sph`) and the wall model (`boundary`) both depend on this module
//! and not on each other.

use glam::Vec3A;

/// What the solver needs from the walls at one point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallSample {
    /// Signed distance (negative in solid).
    pub phi: f32,
    /// Unit outward normal of the solid (∇φ, pointing into the fluid).
    pub normal: Vec3A,
    /// Ψ = ∫_solid W(x − y) dy (dimensionless, 0 far from walls, ½ on a flat wall).
    pub psi: f32,
    /// ∇Ψ (1/m), pointing into the solid.
    pub grad_psi: Vec3A,
    /// `G = ∫_solid ((y − x)·g) ∇_x W(x − y) dy` (m/s² per m): the wall pressure term of a
    /// hydrostatically extrapolated wall pressure `p_b(y) = p_i + ρ_i g·(y − x_i)`.
    pub hydro: Vec3A,
}

/// A wall model the solver can sample at particle positions.
pub trait Walls: Send + Sync {
    /// The walls' sample at `x`.
    fn sample(&self, x: Vec3A) -> WallSample;

    /// Bytes the model holds (for the memory breakdown).
    fn bytes(&self) -> usize;
}
