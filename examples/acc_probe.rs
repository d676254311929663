use glam::Vec3A;
use pcsph::boundary::{grid::BoundaryGrid, shapes::Tank};
use pcsph::sph::{kernel::CubicSpline, params::*, solver::*, terms};
fn main() {
    let dx = 0.02f32;
    let p = SimParams {
        dim: 2,
        spacing: dx,
        h: 1.3 * dx,
        rest_density: 1000.0,
        mass: 1000.0 * dx * dx,
        sound_speed: 30.0,
        eos: Eos::IdealGas,
        tait_gamma: 7.0,
        viscosity: 0.0,
        artificial_viscosity: 0.0,
        gravity: [0.0, -9.81, 0.0],
        method: Method::Wcsph,
        correction: Correction {
            iterations: 5,
            tolerance: 0.0,
            relax_pressure: 0.5,
            relax_velocity: 0.5,
        },
        time_step: TimeStep::Fixed { dt: 2e-4 },
        guard: GuardLimits {
            max_density_error: 0.1,
            max_speed: 60.0,
            max_penetration_dx: 1.0,
        },
    };
    let hi = Vec3A::new(0.5, 1.0, 0.0);
    let tank = Tank {
        min: Vec3A::ZERO,
        max: hi,
        dim: 2,
        open_top: true,
    };
    let k = CubicSpline::new(p.h, 2);
    let grid = BoundaryGrid::build(
        &tank,
        Vec3A::ZERO,
        hi,
        0.5 * dx,
        &k,
        Vec3A::ZERO,
        dx,
        Vec3A::from(p.gravity),
    );
    let mut ps = Particles::default();
    for j in 0..25 {
        for i in 0..25 {
            let x = Vec3A::new(i as f32 + 0.5, j as f32 + 0.5, 0.0) * dx;
            ps.id.push(ps.x.len() as u32);
            ps.rho
                .push(p.density_for_pressure(1000.0 * 9.81 * (0.5 - x.y)));
            ps.x.push(x);
            ps.v.push(Vec3A::ZERO);
            ps.p.push(0.0);
        }
    }
    let s = Solver::new(
        p,
        ps,
        Some(std::sync::Arc::new(grid.clone())),
        (Vec3A::ZERO, hi),
    );
    let ctx = s.ctx();
    let mut a = vec![Vec3A::ZERO; s.particles.len()];
    terms::accelerations(
        &ctx,
        &s.particles.v,
        &s.particles.rho,
        &s.particles.p,
        &mut a,
    );
    for row in [0usize, 1, 2, 5, 12, 23, 24] {
        for col in [0usize, 1, 2, 12] {
            let target = Vec3A::new(col as f32 + 0.5, row as f32 + 0.5, 0.0) * dx;
            let i = s
                .particles
                .x
                .iter()
                .position(|x| (*x - target).length() < 1e-5)
                .unwrap();
            let w = grid.sample(target);
            println!("row {row} col {col}: a = ({:.3}, {:.3}) psi {:.3} gpsi ({:.2},{:.2}) phi {:.4} p {:.1}", a[i].x, a[i].y, w.psi, w.grad_psi.x, w.grad_psi.y, w.phi, s.particles.p[i]);
        }
    }
}
