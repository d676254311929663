//! `cargo bench --bench surface_tension`: the surface-tension force of each model, side by side
//! in one run, on the shipped cube drop (scenes/drop.toml, 15,625 particles at its 0.2 mm;
//! `PCSPH_BENCH_DX` overrides the spacing, `PCSPH_BENCH_REPS` the repetitions) after one step.
//! Prints min and median per model and their ratios to the paper's colour field's; the shifted
//! grid also on the face-centred lattice.

use std::path::Path;
use std::time::Instant;

use glam::Vec3A;
use pcsph::sph::surface_energy_grid::Lattice;
use pcsph::sph::surface_tension::{add_model_acceleration, Model, SurfaceScratch};

fn main() {
    let env = |k: &str| std::env::var(k).ok();
    let reps: usize = env("PCSPH_BENCH_REPS")
        .and_then(|s| s.parse().ok())
        .unwrap_or(20);
    let mut setup =
        pcsph::scene::parse(Path::new("scenes/drop.toml"), pcsph::validate::drop::SCENE)
            .expect("shipped scene");
    if let Some(dx) = env("PCSPH_BENCH_DX").and_then(|s| s.parse().ok()) {
        setup = setup.with_spacing(dx).expect("spacing");
    }
    let mut solver = pcsph::pipeline::build_solver(&setup).expect("solver");
    solver.step(setup.max_dt()).expect("warm-up step");
    println!(
        "{} particles, {} threads",
        solver.particles.len(),
        rayon::current_num_threads()
    );
    let ctx = solver.ctx();
    let sigma = solver.surface_tension;
    let mut base = (f64::NAN, f64::NAN);
    // The shifted grid on the cubic lattice and on the face-centred one.
    for (model, lattice) in [
        (Model::ColourField, None),
        (Model::SurfaceEnergy, None),
        (Model::SurfaceEnergyNormalised, None),
        (Model::SurfaceEnergyGrid, None),
        (Model::SurfaceEnergyShiftedGrid, None),
        (Model::SurfaceEnergyShiftedGrid, Some(Lattice::FaceCentred)),
    ] {
        let mut scratch = SurfaceScratch::default();
        let mut acc = vec![Vec3A::ZERO; solver.particles.len()];
        let mut t: Vec<f64> = (0..reps)
            .map(|_| {
                let s = Instant::now();
                add_model_acceleration(
                    (model, lattice.unwrap_or_default()),
                    solver.steps,
                    sigma,
                    &ctx,
                    &solver.particles.rho,
                    &solver.kernel,
                    &mut scratch,
                    &mut acc,
                );
                s.elapsed().as_secs_f64()
            })
            .collect();
        std::hint::black_box(&acc);
        t.sort_by(f64::total_cmp);
        let (min, med) = (t[0], t[t.len() / 2]);
        if model == Model::ColourField {
            base = (min, med);
        }
        println!(
            "{:<40} min {:9.3} ms  median {:9.3} ms  ({:5.2}x, {:5.2}x colour_field's)",
            match lattice {
                Some(l) => format!("{} ({})", model.name(), l.name()),
                None => model.name().to_string(),
            },
            min * 1e3,
            med * 1e3,
            min / base.0,
            med / base.1
        );
    }
}
