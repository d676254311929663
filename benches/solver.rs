//! `cargo bench`: plain timing loops for the parts of a step (neighbour build, the cell sort and
//! the exact rows' scan alone, one correction iteration, wall sampling, a full step, sampling 8
//! pressure and 4 level probes) on the built-in ~100k-particle block (`PCSPH_BENCH_SCENE` names
//! another scene file, `PCSPH_BENCH_DX` overrides the spacing, `PCSPH_BENCH_REPS` the
//! repetitions; `PCSPH_BENCH_FRAME`, a frame of a run of that scene, gives the positions of the
//! sort and scan, e.g. a fast phase). Prints min and median per part.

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
        scene: env("PCSPH_BENCH_SCENE").map(Into::into),
        spacing: env("PCSPH_BENCH_DX").and_then(|s| s.parse().ok()),
        ..Default::default()
    };
    let reps: usize = env("PCSPH_BENCH_REPS")
        .and_then(|s| s.parse().ok())
        .unwrap_or(5);
    let setup = load_setup(&opts).expect("built-in scene");
    let (mut solver, _) =
        pcsph::pipeline::build_solver_cached(&setup, &pcsph::boundary::cache::default_dir())
            .expect("solver");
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

    let frame = env("PCSPH_BENCH_FRAME").map(|f| {
        pcsph::run_dir::read_frame(std::path::Path::new(&f))
            .expect("PCSPH_BENCH_FRAME: a frame file")
            .positions
    });
    let (sort, scan) = sort_and_scan(
        frame.as_deref().unwrap_or(&solver.particles.x),
        &solver.kernel,
        setup.params.dim,
        &time,
    );
    report("cell sort", sort);
    report("exact rows (scan + F)", scan);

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
    if let Some(b) = solver.boundary.clone() {
        use rayon::prelude::*;
        let x = &solver.particles.x;
        let near = x.iter().filter(|&&p| b.sample(p).psi > 0.0).count();
        println!(
            "wall sampling: {near} of {} particles see the wall (psi > 0)",
            x.len()
        );
        let mut out = vec![b.sample(x[0]); x.len()];
        report(
            "wall sampling (all)",
            time(&mut || {
                out.par_iter_mut()
                    .zip(x.par_iter())
                    .for_each(|(o, &p)| *o = b.sample(p))
            }),
        );
    }
    report(
        "full step",
        time(&mut || {
            solver.step(dt).expect("step");
        }),
    );
    report(
        "12 probes (8 p, 4 level)",
        time(&mut || sample_probes(&solver)),
    );
}

/// The cell sort of `x` and the exact rows' rebuild on the sorted positions, timed apart, on a
/// grid for the solver's default candidate radius (2h + skin) over `x`'s bounding box.
fn sort_and_scan(
    x: &[glam::Vec3A],
    kernel: &pcsph::kernel::CubicSpline,
    dim: usize,
    time: &dyn Fn(&mut dyn FnMut()) -> Vec<f64>,
) -> (Vec<f64>, Vec<f64>) {
    use pcsph::sph::neighbors::{CellGrid, NeighborList};
    let radius = kernel.support() + pcsph::sph::solver::SKIN_RATIO * kernel.h();
    let pad = glam::Vec3A::splat(radius);
    let lo = x
        .iter()
        .fold(glam::Vec3A::splat(f32::MAX), |a, &p| a.min(p))
        - pad;
    let hi = x
        .iter()
        .fold(glam::Vec3A::splat(f32::MIN), |a, &p| a.max(p))
        + pad;
    let mut grid = CellGrid::new(lo, hi, radius, dim);
    let sort = time(&mut || {
        grid.sort(x);
    });
    // The grid's cells and columns are now those of x[perm], the sorted positions.
    let sorted: Vec<glam::Vec3A> = grid.sort(x).iter().map(|&k| x[k as usize]).collect();
    let mut rows = NeighborList::default();
    let scan = time(&mut || rows.rebuild(&sorted, &grid, kernel));
    (sort, scan)
}

/// 8 pressure probes inside the water and 4 level gauges over it, as a SPHERIC Test 2 scene has.
fn sample_probes(solver: &pcsph::sph::solver::Solver) {
    use pcsph::probes::{sample::sample, Probe, ProbeKind};
    let x = &solver.particles.x;
    let (lo, hi) = x
        .iter()
        .fold((x[0], x[0]), |(a, b), &p| (a.min(p), b.max(p)));
    let up = solver.params.up_axis();
    let probes = (0..12).map(|k| {
        let f = (k % 4) as f32 / 4.0 + 0.125;
        let mut point = lo + (hi - lo) * f;
        let kind = if k < 8 {
            ProbeKind::Pressure
        } else {
            point[up] = lo[up];
            ProbeKind::Level
        };
        Probe {
            name: format!("probe{k}"),
            kind,
            point,
        }
    });
    let total: f64 = probes.map(|p| sample(&p, solver)).sum();
    std::hint::black_box(total);
}
