//! The correction loop's stopping rule and Chebyshev semi-iteration, on the paper's divergence
//! test (Table 1's lattice), and the scene keys that set them. About 1 s in all.

use std::path::Path;

use glam::Vec3A;
use pcsph::sph::bao2009_correction::{correct, divergence_stats, LoopReport, Scratch};
use pcsph::sph::params::{Acceleration, Correction, WallPressure};
use pcsph::sph::terms::PairCtx;
use pcsph::validate::divergence::{self, DivergenceSetup};

/// max |∇·v| and Σ (∇·v)² after `k` iterations of `acceleration` on example `ex`.
fn after(ex: char, k: u32, acceleration: Acceleration) -> (f64, f64) {
    let r = divergence::run(&DivergenceSetup {
        example: ex,
        iterations: vec![0, k],
        acceleration,
        ..Default::default()
    });
    (r.max_div[1], r.sum_sq_div[1])
}

/// Chebyshev semi-iteration reaches the paper's 20 plain iterations within 8. Measured
/// (2026-12-17): example a, plain 20: max 0.332, Σ 30.97; Chebyshev 8: max 0.321, Σ 18.77;
/// example b, plain 20: 0.513, 58.21; Chebyshev 8: 0.335, 29.54 (deterministic up to the
/// summation order of the threads: ±0.1 %).
#[test]
fn chebyshev_reaches_twenty_plain_iterations_in_eight() {
    for (ex, max8, sum8) in [('a', 0.321, 18.77), ('b', 0.335, 29.54)] {
        let plain = after(ex, 20, Acceleration::None);
        let fast = after(ex, 8, Acceleration::Chebyshev);
        assert!(
            fast.0 <= plain.0 && fast.1 <= plain.1,
            "{ex}: Chebyshev 8 {fast:?} vs plain 20 {plain:?}"
        );
        assert!((fast.0 / max8 - 1.0).abs() < 0.01, "{ex}: {fast:?}");
        assert!((fast.1 / sum8 - 1.0).abs() < 0.01, "{ex}: {fast:?}");
        // Plain 8 iterations fall well short (measured a: 0.976, b: 1.38).
        let plain8 = after(ex, 8, Acceleration::None);
        assert!(plain8.0 > 2.0 * plain.0, "{ex}: {plain8:?}");
    }
}

/// Iterations the loop runs on example `ex` (None: every velocity zero) with
/// `density_tolerance` and 1..=20 iterations, and the divergence it leaves.
fn iterations_to(ex: Option<char>, tolerance: f32, acceleration: Acceleration) -> (u32, f64) {
    let s = DivergenceSetup {
        example: ex.unwrap_or('a'),
        ..Default::default()
    };
    let mut l = divergence::lattice(&s);
    if ex.is_none() {
        l.v.iter_mut().for_each(|v| *v = Vec3A::ZERO);
    }
    let cfg = Correction {
        density_tolerance: tolerance,
        acceleration,
        ..Correction::paper(20)
    };
    let (rep, _) = loop_on(&mut l, &cfg, s.dt);
    (
        rep.iterations,
        divergence_stats(&ctx_of(&l), &l.v, &l.rho).max_div,
    )
}

/// The pair context of a lattice without walls.
fn ctx_of(l: &divergence::Lattice) -> PairCtx<'_> {
    PairCtx {
        x: &l.x,
        nl: &l.nl,
        walls: &[],
        params: &l.params,
    }
}

/// Run the loop `cfg` once on the lattice's velocities with the step `dt`, from zero
/// pressure; its report and the pressures it accumulated.
fn loop_on(l: &mut divergence::Lattice, cfg: &Correction, dt: f64) -> (LoopReport, Vec<f32>) {
    let ctx = PairCtx {
        x: &l.x,
        nl: &l.nl,
        walls: &[],
        params: &l.params,
    };
    let mut p = vec![0.0; l.x.len()];
    let rep = correct(
        &ctx,
        cfg,
        dt as f32,
        &mut l.v,
        &l.rho,
        &mut p,
        &mut Scratch::default(),
        |_, _| {},
    );
    (rep, p)
}

#[test]
fn tolerance_stops_at_rest_and_runs_to_the_maximum_when_out_of_reach() {
    // Water at rest: the first residual is zero, the loop stops after one iteration.
    assert_eq!(iterations_to(None, 1e-4, Acceleration::None).0, 1);
    // The moving block: δt max|∇·v| starts at 0.0113 and is 3.3e-4 after 20 plain
    // iterations, so 1e-6 is out of reach and the loop runs its maximum.
    assert_eq!(iterations_to(Some('a'), 1e-6, Acceleration::None).0, 20);
    // A reachable tolerance (δt max|∇·v| = 1e-3, i.e. max|∇·v| = 1/s): the plain loop needs
    // 11 iterations (measured), Chebyshev fewer; both leave max|∇·v| near 1/s.
    let (plain, div_plain) = iterations_to(Some('a'), 1e-3, Acceleration::None);
    let (fast, div_fast) = iterations_to(Some('a'), 1e-3, Acceleration::Chebyshev);
    assert!((5..20).contains(&plain), "{plain}");
    assert!(fast < plain, "Chebyshev {fast} vs plain {plain}");
    for d in [div_plain, div_fast] {
        assert!(d < 1.0, "{d}");
    }
}

const SCENE: &str = include_str!("../scenes/dambreak2d.toml");

/// The dam-break scene with `keys` replacing its `[solver.correction]` table's body.
fn with_correction(keys: &str) -> pcsph::Result<pcsph::scene::Setup> {
    let text = SCENE.replace(
        "[solver.correction]\niterations = 5\n",
        &format!("[solver.correction]\n{keys}\n"),
    );
    assert_ne!(text, SCENE);
    pcsph::scene::parse(Path::new("dambreak2d.toml"), &text)
}

#[test]
fn correction_keys_are_read_and_bad_values_refused() {
    let s = with_correction(
        "density_tolerance = 1e-3\nmin_iterations = 2\nmax_iterations = 12\nacceleration = \"chebyshev\"",
    )
    .unwrap();
    let c = s.params.correction;
    assert_eq!(
        (
            c.density_tolerance,
            c.min_iterations,
            c.iterations,
            c.acceleration
        ),
        (1e-3, 2, 12, Acceleration::Chebyshev)
    );
    // The paper's form stays the default.
    let paper = with_correction("iterations = 20")
        .unwrap()
        .params
        .correction;
    assert_eq!(paper, Correction::paper(20));
    assert_eq!(paper.wall_pressure(), WallPressure::Mirrored);
    // The density term brings the neighbourhood's wall pressure unless the scene says otherwise.
    for (keys, wall) in [
        ("density_error = 1.0", WallPressure::Shepard),
        (
            "density_error = 1.0\nwall_pressure = \"mirrored\"",
            WallPressure::Mirrored,
        ),
        ("wall_pressure = \"shepard\"", WallPressure::Shepard),
    ] {
        let c = with_correction(keys).unwrap().params.correction;
        assert_eq!(c.wall_pressure(), wall, "{keys}");
    }
    for (keys, place, says) in [
        (
            "density_tolerance = 0.0",
            "density_tolerance",
            "must be positive",
        ),
        (
            "density_tolerance = -1e-3",
            "density_tolerance",
            "must be positive",
        ),
        ("tolerance = -1.0", "tolerance", "must be positive"),
        (
            "density_tolerance = 1e-3\nmin_iterations = 9\nmax_iterations = 8",
            "min_iterations",
            "must be in 1..=8",
        ),
        (
            "acceleration = \"anderson\"",
            "acceleration",
            "unknown acceleration 'anderson'",
        ),
        (
            "wall_pressure = \"average\"",
            "wall_pressure",
            "unknown wall pressure 'average'",
        ),
        (
            "max_iterations = 8",
            "max_iterations",
            "only applies with a tolerance",
        ),
        (
            "density_tolerance = 1e-3\niterations = 5\nmax_iterations = 8",
            "iterations",
            "both iterations and max_iterations",
        ),
    ] {
        let err = with_correction(keys).err().unwrap().to_string();
        assert!(
            err.contains(&format!(
                "dambreak2d.toml: solver.correction.{place}: {says}"
            )) && err.contains("Fix: "),
            "{keys}: {err}"
        );
    }
}

/// With a tolerance the loop's count varies from step to step; run.json's `mean_iterations`
/// is the mean over the whole run, equal to stats.csv's `iterations` column, also after a
/// `--resume`. Measured (2026-12-17): 9.83 over 500 steps, 1 to 10 per step.
#[test]
fn mean_iterations_cover_the_whole_run_through_a_resume() {
    let setup =
        with_correction("density_tolerance = 3e-4\nmin_iterations = 1\nmax_iterations = 10")
            .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let run = |name: &str, until: f64, resume: bool| {
        let opts = pcsph::pipeline::RunOptions {
            out: Some(dir.path().join(name)),
            until: Some(until),
            resume,
            cache_dir: Some(dir.path().join("cache")),
            ..Default::default()
        };
        pcsph::pipeline::run(&setup, &opts).unwrap()
    };
    let straight = run("straight", 0.1, false);
    run("resumed", 0.06, false);
    let resumed = run("resumed", 0.1, true);
    let stats = std::fs::read_to_string(dir.path().join("straight/stats.csv")).unwrap();
    let counts: Vec<f64> = stats
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(6).unwrap().parse().unwrap())
        .collect();
    let mean = counts.iter().sum::<f64>() / counts.len() as f64;
    eprintln!(
        "mean iterations: straight {}, resumed {}, stats.csv {mean} over {} steps (min {}, max {})",
        straight.mean_iterations,
        resumed.mean_iterations,
        counts.len(),
        counts.iter().cloned().fold(f64::MAX, f64::min),
        counts.iter().cloned().fold(0.0, f64::max)
    );
    assert_eq!(counts.len() as u64, straight.steps);
    assert!(mean.fract() != 0.0, "the count should vary: {mean}");
    assert!((straight.mean_iterations - mean).abs() < 1e-12);
    assert_eq!(resumed.mean_iterations, straight.mean_iterations);
}

/// (min p, max p, largest compression −∇·v, largest expansion ∇·v) after `iterations` plain
/// iterations on example a (a block moving right: compressing ahead of itself, expanding
/// behind).
fn block_after_loop(iterations: u32, no_tension: bool) -> (f32, f32, f64, f64) {
    let s = DivergenceSetup::default();
    let mut l = divergence::lattice(&s);
    let cfg = Correction {
        no_tension,
        ..Correction::paper(iterations)
    };
    let (_, p) = loop_on(&mut l, &cfg, s.dt);
    let ctx = ctx_of(&l);
    let div: Vec<f64> = (0..l.x.len())
        .map(|i| -(ctx.compression(i, &l.v) / l.rho[i]) as f64)
        .collect();
    let (lo, hi) = p
        .iter()
        .fold((f32::MAX, f32::MIN), |(a, b), &q| (a.min(q), b.max(q)));
    let comp = div.iter().fold(0.0f64, |m, &d| m.max(-d));
    let exp = div.iter().fold(0.0f64, |m, &d| m.max(d));
    (lo, hi, comp, exp)
}

/// Without tension the loop's pressure is never negative: it removes the compression ahead of
/// the moving block as the paper's loop does, and leaves the expansion behind it (where the
/// paper's loop pulls the water together with a negative pressure).
#[test]
fn no_tension_keeps_the_pressure_non_negative_and_removes_compression_only() {
    let start = block_after_loop(0, false);
    let paper = block_after_loop(20, false);
    let free = block_after_loop(20, true);
    // Measured (2026-12-17): start max compression = max expansion = 11.26 1/s; the paper's
    // loop: p in [−24616, 24616] Pa, both left at 0.332 1/s; without tension p in [0, 27368]
    // Pa, compression 0.463 1/s, expansion 10.38 1/s.
    assert!((start.2 / 11.26 - 1.0).abs() < 0.01, "{start:?}");
    assert!(
        paper.0 < -0.9 * paper.1,
        "the paper's loop pulls: {paper:?}"
    );
    assert!(paper.2 < 0.34 && paper.3 < 0.34, "{paper:?}");
    assert!(
        free.0 >= 0.0,
        "a negative pressure without tension: {free:?}"
    );
    assert!((free.1 / 27368.0 - 1.0).abs() < 0.01, "{free:?}");
    assert!(free.2 < 0.47, "compression left: {free:?}");
    assert!(
        free.3 > 0.9 * start.3,
        "the expansion is left alone: {free:?}"
    );
}
