use glam::Vec3A;
use pcsph::boundary::{grid::BoundaryGrid, shapes::Tank};
use pcsph::sph::{kernel::CubicSpline, params::*, solver::*};
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let g: f32 = a[1].parse().unwrap();
    let walls: bool = a[2] == "1";
    let method = if a[3] == "1" {
        Method::Bao2009
    } else {
        Method::Wcsph
    };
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
        artificial_viscosity: 0.02,
        gravity: [0.0, -g, 0.0],
        method,
        correction: Correction {
            iterations: 5,
            tolerance: 0.0,
            relax_pressure: 0.5,
            relax_velocity: 0.5,
        },
        time_step: TimeStep::Fixed { dt: 2e-4 },
        guard: GuardLimits {
            max_density_error: 0.3,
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
                .push(p.density_for_pressure(1000.0 * g * (0.5 - x.y)));
            ps.x.push(x);
            ps.v.push(Vec3A::ZERO);
            ps.p.push(0.0);
        }
    }
    let mut s = Solver::new(
        p,
        ps,
        if walls {
            Some(std::sync::Arc::new(grid))
        } else {
            None
        },
        (Vec3A::splat(-1.0), Vec3A::splat(2.0)),
    );
    for step in 0..10000 {
        if let Err(d) = s.step(2e-4) {
            println!("{d}");
            break;
        }
        if step % 1000 == 0 {
            let sm = s.summary();
            let i = (0..s.particles.len())
                .max_by(|&a, &b| {
                    s.particles.v[a]
                        .length()
                        .partial_cmp(&s.particles.v[b].length())
                        .unwrap()
                })
                .unwrap();
            println!(
                "t {:.2} KE {:.4e} vmax {:.3} at {:?} rho_err {:.4}",
                s.time, sm.kinetic_energy, sm.max_speed, s.particles.x[i], sm.max_density_error
            );
        }
    }
}
