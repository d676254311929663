//! `pcsph sweep --boundary`: the bisection brackets the stability boundary, and failures are
//! classified as blow-ups, κ refusals or accuracy limits in every file that records them.
//! About 3 s on one thread (a 100-particle tank).

use std::path::Path;

mod common;
use common::TINY_TANK;

use pcsph::pipeline::{self, RunOptions};
use pcsph::scene;
use pcsph::sph::params::{Eos, Method};
use pcsph::validate::boundary::{self, BoundarySpec, Setting};
use pcsph::validate::failure::{AccuracyLimits, EnergyBudget, FailureClass};
use pcsph::validate::sweep::{self, CellChecks, Config};

/// The shared tiny tank (ρ0 g H / c² = 0.5 % compression at c = 30 m/s) run to 0.2 s.
fn tank() -> scene::Setup {
    let mut s = scene::parse(Path::new("tiny_tank.toml"), TINY_TANK).unwrap();
    s.end = 0.2;
    s
}

const LIMITS: AccuracyLimits = AccuracyLimits {
    density_error: Some(0.05),
    volume_drift: Some(0.02),
};

fn spec(settings: &[&str], c: &[f32]) -> BoundarySpec {
    BoundarySpec {
        settings: settings
            .iter()
            .map(|s| Setting::parse(s).unwrap())
            .collect(),
        c: c.to_vec(),
        eos: Eos::IdealGas,
        tolerance: 0.05,
        checks: CellChecks {
            skip_kappa_check: false,
            accuracy: LIMITS,
        },
        guard_density_error: Some(10.0),
        spacing: None,
        until: None,
        jobs: 1,
    }
}

fn config(method: Method, c: f32, dt: f64, iterations: Option<u32>) -> Config {
    Config {
        method,
        eos: Some(Eos::IdealGas),
        c: Some(c),
        dt,
        iterations,
        density_error: None,
        density_diffusion: None,
    }
}

/// The bisection ends with a passing dt and a failing one within 5 %, and running those two
/// configurations again (outside the bisection) completes below and fails above.
#[test]
fn bisection_brackets_the_stability_boundary() {
    let setup = tank();
    let spec = spec(&["wcsph"], &[30.0]);
    let r = boundary::run(&setup, &spec, |_, _, _, _| {}).unwrap();
    let r = &r[0];
    let (lo, hi) = (r.stable.passed_dt.unwrap(), r.stable.failed_dt.unwrap());
    eprintln!(
        "wcsph c30: stable {lo:.4e}, fails {hi:.4e} ({:?}, {:?}), {} runs",
        r.stable.failure_class,
        r.stable.failed_check,
        r.trials.len()
    );
    assert!(hi > lo && hi / lo <= 1.05 + 1e-12, "{lo} {hi}");
    // Far above the CFL step 0.4 h / c (h = 0.065 m): an explicit scheme cannot go beyond
    // c·δt/h of a few.
    assert!(
        lo > r.cfl_dt && lo < 10.0 * r.cfl_dt,
        "{lo} vs CFL {}",
        r.cfl_dt
    );
    let base = boundary::boundary_setup(&setup, &spec).unwrap();
    let base = base.with_density_options(Some(0.0), Some(0.0));
    let run = |dt| {
        sweep::run_config_with(
            &base,
            config(Method::Wcsph, 30.0, dt, None),
            None,
            &spec.checks,
        )
    };
    let below = run(lo);
    let above = run(hi);
    assert_eq!(below.status, "completed", "{below:?}");
    assert_eq!(above.status, "failed", "{above:?}");
    assert_eq!(above.failure_class, r.stable.failure_class);
    assert_eq!(above.failed_check, r.stable.failed_check);
    // The tank at rest at c = 30 is accurate right up to the stable boundary.
    assert_eq!(r.accurate, r.stable);
}

/// The density guard is an accuracy limit, non-finite values and energy from nowhere are
/// blow-ups, the κ bound is a refusal; the classes reach sweep.csv, run.json, boundary.csv,
/// trials.csv and boundary.json.
#[test]
fn failures_are_classified_and_recorded() {
    let setup = tank();
    let checks = CellChecks {
        skip_kappa_check: false,
        accuracy: LIMITS,
    };
    // c = 1 m/s: the hydrostatic start is compressed by g H / c² ≈ 5, beyond the scene's
    // default guard (0.1) at the first step.
    let guard = sweep::run_config_with(
        &setup,
        config(Method::Wcsph, 1.0, 2e-4, None),
        None,
        &checks,
    );
    assert_eq!(guard.failed_check.as_deref(), Some("density"), "{guard:?}");
    assert_eq!(guard.failure_class.as_deref(), Some("accuracy_limit"));
    // c = 1000 m/s, dt = 2e-4 s: κ = Ω c² δt² λ_max ≫ 2.
    let bao = config(Method::Bao2009, 1000.0, 2e-4, Some(5));
    let refused = sweep::run_config_with(&setup, bao, None, &checks);
    assert_eq!(refused.status, "rejected", "{refused:?}");
    assert_eq!(refused.failure_class.as_deref(), Some("kappa_refused"));
    // Past the bound the loop runs and blows up.
    let past = CellChecks {
        skip_kappa_check: true,
        ..checks
    };
    let diverged = sweep::run_config_with(&setup, bao, Some(0.05), &past);
    assert_eq!(diverged.status, "failed", "{diverged:?}");
    assert_eq!(
        diverged.failure_class.as_deref(),
        Some("blow_up"),
        "{diverged:?}"
    );
    // c = 30 m/s at the scene's dt: completed, accurate.
    let fine = sweep::run_config_with(
        &setup,
        config(Method::Wcsph, 30.0, 2e-4, None),
        Some(0.06),
        &checks,
    );
    assert_eq!(
        (fine.status.as_str(), fine.failure_class.as_deref()),
        ("completed", None),
        "{fine:?}"
    );
    // c = 10 m/s at 2e-4: completed, but the static compression g H / c² = 4.9 % plus the
    // starting transient exceeds the 5 % limit.
    let loose = sweep::run_config_with(
        &setup,
        config(Method::Wcsph, 10.0, 2e-4, None),
        Some(0.06),
        &checks,
    );
    assert_eq!(loose.status, "completed", "{loose:?}");
    assert_eq!(
        loose.failure_class.as_deref(),
        Some("accuracy_limit"),
        "{loose:?}"
    );
    assert_eq!(loose.failed_check.as_deref(), Some("density_error"));
    assert!(loose.max_density_error.unwrap() > 0.05);

    // A NaN velocity: the solver's guard says non_finite, a blow-up.
    let s = sweep::configure(&setup, &config(Method::Wcsph, 30.0, 2e-4, None)).unwrap();
    let mut solver = pipeline::build_solver(&s).unwrap();
    let budget = EnergyBudget::new(&solver);
    assert!(budget.check(&solver).is_ok());
    solver.particles.v[3].x = f32::NAN;
    let d = solver.step(2e-4).unwrap_err();
    assert_eq!(d.check, "non_finite");
    assert_eq!(FailureClass::of_check(&d.check), FailureClass::BlowUp);
    // 2 m/s everywhere: ½ v² = 2 J/kg from a tank at rest, whose budget is the initial
    // compression (≈ 0.003 J/kg at c = 30) plus the margin, 1/4 of the potential energy above
    // the lowest particle (g (H − dx)/2 / 4 ≈ 0.55 J/kg): energy from nowhere. 0.5 m/s
    // (0.125 J/kg) is within the margin.
    let mut solver = pipeline::build_solver(&s).unwrap();
    for v in solver.particles.v.iter_mut() {
        v.y = 2.0;
    }
    let d = budget.check(&solver).unwrap_err();
    assert_eq!(d.check, "energy_growth");
    assert_eq!(FailureClass::of_check(&d.check), FailureClass::BlowUp);
    for v in solver.particles.v.iter_mut() {
        v.y = 0.5;
    }
    assert!(budget.check(&solver).is_ok());

    // sweep.csv: the class in its column.
    let text = sweep::csv(&[
        guard.clone(),
        refused.clone(),
        diverged.clone(),
        fine.clone(),
    ]);
    let lines: Vec<&str> = text.lines().collect();
    let column = lines[0]
        .split(',')
        .position(|h| h == "failure_class")
        .unwrap_or_else(|| panic!("no failure_class column: {}", lines[0]));
    let classes: Vec<&str> = lines[1..]
        .iter()
        .map(|l| l.split(',').nth(column).unwrap())
        .collect();
    assert_eq!(classes, ["accuracy_limit", "kappa_refused", "blow_up", ""]);

    // run.json of a run the density guard stopped.
    let dir = tempfile::tempdir().unwrap();
    let mut low_c = s.clone();
    low_c.params.sound_speed = 1.0;
    let opts = RunOptions {
        out: Some(dir.path().join("run")),
        cache_dir: Some(dir.path().join("cache")),
        ..Default::default()
    };
    let e = pipeline::run(&low_c, &opts).unwrap_err();
    assert_eq!(e.exit_code(), 3);
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("run/run.json")).unwrap())
            .unwrap();
    assert_eq!(manifest["status"], "unstable");
    assert_eq!(manifest["failure"]["check"], "density");
    assert_eq!(manifest["failure_class"], "accuracy_limit");

    // boundary.csv, trials.csv and boundary.json of a bisection that meets a blow-up above and
    // the accuracy limit below (c = 10: 4.9 % static compression plus the transient).
    let spec = spec(&["wcsph"], &[10.0]);
    let results = boundary::run(&setup, &spec, |_, _, _, _| {}).unwrap();
    let out = dir.path().join("boundary");
    boundary::write(&out, &setup.name, &spec, &results).unwrap();
    let r = &results[0];
    assert!(
        r.stable.passed_dt.is_some() && r.stable.failed_dt.is_some(),
        "{r:?}"
    );
    assert_eq!(
        r.accurate.passed_dt, None,
        "no accurate dt at c = 10: {r:?}"
    );
    assert_eq!(r.accurate.failure_class.as_deref(), Some("accuracy_limit"));
    let csv = std::fs::read_to_string(out.join("boundary.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let row: Vec<&str> = csv.lines().nth(1).unwrap().split(',').collect();
    assert_eq!(header.len(), row.len());
    let col = |name: &str| row[header.iter().position(|h| *h == name).unwrap()];
    assert_eq!(col("setting"), "wcsph");
    assert_eq!(col("c"), "10");
    assert_eq!(
        col("unstable_class"),
        r.stable.failure_class.as_deref().unwrap()
    );
    assert_eq!(col("inaccurate_class"), "accuracy_limit");
    assert_eq!(col("accurate_dt"), "");
    let stable: f64 = col("stable_dt").parse().unwrap();
    assert!((stable / r.stable.passed_dt.unwrap() - 1.0).abs() < 1e-3);
    let trials = std::fs::read_to_string(out.join("trials.csv")).unwrap();
    assert_eq!(trials.lines().count(), 1 + r.trials.len());
    assert!(trials
        .lines()
        .skip(1)
        .any(|l| l.split(',').any(|cell| cell == "accuracy_limit")));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("boundary.json")).unwrap()).unwrap();
    assert_eq!(
        json["results"][0]["accurate"]["failure_class"],
        "accuracy_limit"
    );
    assert_eq!(
        json["results"][0]["stable"]["failure_class"].as_str(),
        r.stable.failure_class.as_deref()
    );
    assert!(out.join("boundary.png").metadata().unwrap().len() > 10_000);
}

/// The bisection itself against a known threshold: brackets it within the tolerance, finds
/// none above the ceiling or below the floor, and calls each dt once.
#[test]
fn bisection_of_a_known_threshold() {
    let mut calls = Vec::new();
    let (lo, hi) = boundary::bisect(1e-3, 0.02, 0.05, 8, |dt| {
        calls.push(dt);
        dt <= 3.3e-3
    });
    let (lo, hi) = (lo.unwrap(), hi.unwrap());
    assert!(lo <= 3.3e-3 && hi > 3.3e-3 && hi / lo <= 1.05, "{lo} {hi}");
    let mut sorted = calls.clone();
    sorted.sort_by(f64::total_cmp);
    sorted.dedup();
    assert_eq!(sorted.len(), calls.len(), "{calls:?}");
    assert_eq!(
        boundary::bisect(1e-3, 0.02, 0.05, 8, |_| true),
        (Some(0.02), None)
    );
    assert_eq!(
        boundary::bisect(1e-3, 0.02, 0.05, 3, |_| false),
        (None, Some(1.25e-4))
    );
}
