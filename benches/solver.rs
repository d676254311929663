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

    let mut t = Vec::new();
    for _ in 0..reps {
        let s = Instant::now();
        solver.rebuild_neighbors();
        t.push(s.elapsed().as_secs_f64());
    }
    report("full rebuild + walls", t);

    let mut t = Vec::new();
    for _ in 0..reps {
        let s = Instant::now();
        solver.refresh_neighbors();
        t.push(s.elapsed().as_secs_f64());
    }
    report("skin refresh + walls", t);

    let mut cfg = setup.params.correction;
    cfg.iterations = 1;
    let mut scratch = Scratch::default();
    let (mut v, mut p) = (solver.particles.v.clone(), solver.particles.p.clone());
    let mut t = Vec::new();
    for _ in 0..reps {
        let ctx = solver.ctx();
        let s = Instant::now();
        bao2009_correction::correct(
            &ctx,
            &cfg,
            dt as f32,
            &mut v,
            &solver.particles.rho,
            &mut p,
            &mut scratch,
            |_, _| {},
        );
        t.push(s.elapsed().as_secs_f64());
    }
    report("one correction iteration", t);

    let mut t = Vec::new();
    for _ in 0..reps {
        let s = Instant::now();
        solver.step(dt).expect("step");
        t.push(s.elapsed().as_secs_f64());
    }
    report("full step", t);
}
