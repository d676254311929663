//! `cargo bench`: plain timing loops for the parts of a step (neighbour build, one correction
//! iteration, a full step) on the built-in ~100k-particle block (`PCSPH_BENCH_DX` overrides
//! the spacing, `PCSPH_BENCH_REPS` the repetitions). Prints min and median per part.

use std::time::Instant;

use pcsph::bench::{load_setup, BenchOptions};
use pcsph::sph::bao2009_correction::{self, Scratch};

fn stats(mut t: Vec<f64>) -> (f64, f64) {
    t.sort_by(|a, b| a.total_cmp(b));
    (t[0], t[t.len() / 2])
}

fn report(name: &str, t: Vec<f64>) {
    let (min, med) = stats(t);
    println!(
        "{name:<28} min {:9.3} ms  median {:9.3} ms",
        min * 1e3,
        med * 1e3
    );
}

fn main() {
    let env = |k: &str| std::env::var(k).ok();
    let opts = BenchOptions {
        spacing: env("PCSPH_BENCH_DX").and_then(|s| s.parse().ok()),
        ..Default::default()
    };
    let reps: usize = env("PCSPH_BENCH_REPS")
        .and_then(|s| s.parse().ok())
        .unwrap_or(5);
    let setup = load_setup(&opts).expect("built-in scene");
    let mut solver = pcsph::pipeline::build_solver(&setup).expect("solver");
    let dt = solver.preferred_dt();
    solver.step(dt).expect("warm-up step");
    println!(
        "{} particles, {} threads",
        solver.particles.len(),
        rayon::current_num_threads()
    );

    let time = |f: &mut dyn FnMut()| -> Vec<f64> {
        (0..reps)
            .map(|_| {
                let s = Instant::now();
                f();
                s.elapsed().as_secs_f64()
            })
            .collect()
    };
    report(
        "full rebuild + walls",
        time(&mut || solver.rebuild_neighbors()),
    );
    report(
        "skin refresh + walls",
        time(&mut || solver.refresh_neighbors()),
    );

    let mut cfg = setup.params.correction;
    cfg.iterations = 1;
    let mut scratch = Scratch::default();
    let (mut v, mut p) = (solver.particles.v.clone(), solver.particles.p.clone());
    let ctx = solver.ctx();
    let rho = &solver.particles.rho;
    let t = time(&mut || {
        bao2009_correction::correct(
            &ctx,
            &cfg,
            dt as f32,
            &mut v,
            rho,
            &mut p,
            &mut scratch,
            |_, _| {},
        );
    });
    report("one correction iteration", t);
    report(
        "full step",
        time(&mut || {
            solver.step(dt).expect("step");
        }),
    );
}
