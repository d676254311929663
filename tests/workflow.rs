//! User workflows end to end: `pcsph scene from-dem` on the shipped DEMs, its error cases, the
//! cost estimate against a measured preview run, `pcsph scene preview`, and `RunDir` checks.

use std::path::{Path, PathBuf};
use std::process::Command;

mod common;

use common::run_ok;
use pcsph::run_dir::RunDir;
use pcsph::workflow::cost::{estimate, CostOptions};

use common::pcsph as bin;

fn dem(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/dem")
        .join(name)
}

fn run_fails(cmd: &mut Command, want: &str) {
    let out = cmd.output().expect("pcsph runs");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{cmd:?}: {err}");
    assert!(err.contains(want) && err.contains("Fix:"), "{cmd:?}: {err}");
}

#[test]
fn from_dem_reads_every_format_and_loads_back() {
    let dir = tempfile::tempdir().unwrap();
    let cases: [(&str, &[&str]); 4] = [
        ("landlab_SRTMGL3_boulder_co.asc", &[]),
        ("gz_dem_nodata_mtsthelens_int16.tif", &[]),
        (
            "gz_dem_squared_float32.tif",
            &["--crop", "500,500,3000,3000"],
        ),
        (
            "alps-montblanc_16bit.png",
            &["--z-range", "454,4810", "--png-cell", "92.7"],
        ),
    ];
    for (name, extra) in cases {
        let out = dir.path().join(format!("{name}.toml"));
        let text = run_ok(
            bin()
                .args(["scene", "from-dem"])
                .arg(dem(name))
                .arg("--out")
                .arg(&out)
                .args([
                    "--water",
                    "inflow:4,3,5,4,0.2",
                    "--until",
                    "0.5",
                    "--no-cost",
                ])
                .args(extra),
        );
        assert!(text.contains("wrote"), "{text}");
        let setup = pcsph::scene::load(&out).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(setup.params.dim, 3);
        let toml = std::fs::read_to_string(&out).unwrap();
        for key in [
            "type = \"terrain\"",
            "shot = \"terrain\"",
            "method = \"bao2009\"",
            "# The DEM:",
        ] {
            assert!(toml.contains(key), "{name}: no {key} in\n{toml}");
        }
        // The domain holds the water and is not bigger than the terrain.
        let f = &setup.fluids[0];
        assert!(f.min.cmpge(setup.domain.0).all() && f.max.cmple(setup.domain.1).all());
        assert!(setup.domain.1.x <= 10.0 + 1e-3 && setup.domain.1.y <= 10.0 + 1e-3);
    }
}

#[test]
fn from_dem_refuses_bad_combinations() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("bad.toml");
    let base = |water: &str| {
        let mut c = bin();
        c.args(["scene", "from-dem"])
            .arg(dem("landlab_hugo_site.asc"))
            .arg("--out")
            .arg(&out)
            .args(["--water", water, "--no-cost"]);
        c
    };
    run_fails(&mut base("box:1,1,-1,2,2,-0.5"), "inside the terrain");
    run_fails(
        base("fill-below:0.2").args(["--spacing", "0.5"]),
        "larger than the water",
    );
    run_fails(
        base("fill-below:0.2").args(["--crop", "0,0,900,300"]),
        "not inside the DEM",
    );
    run_fails(&mut base("fill-below:-1"), "not above the lowest terrain");
    run_fails(&mut base("lake:3"), "unknown water body");
    run_fails(
        bin()
            .args(["scene", "from-dem"])
            .arg(dem("alps-montblanc_16bit.png"))
            .arg("--out")
            .arg(&out)
            .args(["--water", "fill-below:1"]),
        "--z-range",
    );
    assert!(!out.exists(), "a refused scene must not be written");
}

/// The shipped workflow: from-dem → run --preview → RunDir checks, and the cost estimate
/// against the measured run (a ratio, measured side by side on the same machine).
#[test]
fn dem_shot_end_to_end_with_cost_estimate() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("hugo_drop.toml");
    let until = "0.4";
    let text = run_ok(
        bin()
            .args(["scene", "from-dem"])
            .arg(dem("landlab_hugo_site.asc"))
            .arg("--out")
            .arg(&scene)
            .args(["--water", "box:5.5,2.5,0.3,7,4,0.6", "--spacing", "0.03"])
            .args(["--velocity", "0.5,0,0", "--until", until]),
    );
    assert!(
        text.contains("particles:") && text.contains("per step:"),
        "{text}"
    );
    let png = dir.path().join("preview.png");
    run_ok(
        bin()
            .args(["scene", "preview"])
            .arg(&scene)
            .arg("--png")
            .arg(&png),
    );
    let img = image::open(&png).unwrap();
    assert_eq!((img.width(), img.height()), (900, 700));

    let setup = pcsph::scene::load(&scene).unwrap();
    let preview = pcsph::pipeline::preview_setup(&setup).unwrap();
    let est = estimate(
        &preview,
        &CostOptions {
            until: Some(until.parse().unwrap()),
            ..Default::default()
        },
    )
    .unwrap();
    let out = dir.path().join("run");
    // A fresh boundary cache: the estimate includes the boundary build, so the run must pay it.
    let cache = dir.path().join("cache");
    run_ok(
        bin()
            .env("PCSPH_CACHE_DIR", &cache)
            .arg("run")
            .arg(&scene)
            .args(["--preview", "--until", until, "-q", "--out"])
            .arg(&out),
    );
    let run = RunDir::open(&out).unwrap();
    let m = run.manifest();
    let ratio = est.total_seconds / m.wall_s;
    eprintln!(
        "cost estimate {:.2} s ({} particles, {} steps, {:.3e} s/step, set-up {:.2} s) vs measured {:.2} s ({} particles, {} steps, {:.3e} s/step): ratio {ratio:.2}",
        est.total_seconds,
        est.particles,
        est.steps,
        est.seconds_per_step,
        est.setup_seconds,
        m.wall_s,
        m.frames[0].particles,
        m.steps,
        m.wall_s / m.steps as f64
    );
    assert_eq!(
        est.particles, m.frames[0].particles,
        "seeded particle count"
    );
    assert_eq!(est.steps, m.steps, "step count");
    // Two wall times taken a minute apart on a shared machine: measured 1.03 and 0.93
    // (2026-12-17, 2 cores shared with other builds), 1.5 on a quiet CI box, 2.8 once while
    // other runs shared the cores. A factor of 3 holds that noise and catches a unit slip,
    // per-step vs total or a missing set-up term (each ≥ 4×: the set-up is half the estimate).
    assert!(
        (1.0 / 3.0..=3.0).contains(&ratio),
        "estimate {:.2} s vs measured {:.2} s",
        est.total_seconds,
        m.wall_s
    );

    // The user's checks.
    assert!(run.completed());
    let report = run.check().unwrap();
    assert_eq!(report.frames, run.len());
    assert_eq!(run.times().last().copied(), Some(0.4));
    let dx = m.spacing as f32;
    for k in 0..run.len() {
        let inside = run.particles_in_solid(k, 0.5 * dx).unwrap();
        assert!(
            inside.is_empty(),
            "frame {k}: {} particles in the terrain",
            inside.len()
        );
    }
    run.check_with_solids(0.5 * dx).unwrap();
    let x0 = run.front_position(0, 0).unwrap().unwrap();
    assert!((x0 - 7.0).abs() < dx, "front at t = 0: {x0}");
    // Moving at 0.5 m/s and spreading as it lands, the front passes x = 7.2 m by 0.4 s.
    let t = run.first_time_past(0, 7.2).unwrap();
    assert!(t.is_some_and(|t| t <= 0.4), "front at 7.2 m: {t:?}");
    let f = run.frame(run.len() - 1).unwrap();
    assert_eq!(f.positions.len(), m.frames[0].particles);
    assert!(f.field("velocity").is_some());
}

#[test]
fn a_spacing_too_fine_for_the_memory_is_refused_before_anything_is_written() {
    // The 2D dam break (adaptive dt, so that the correction's stability check passes at any
    // spacing) at 10 µm: 2·10¹⁰ particles, ~8 TB at the ~400 B/particle its solver holds.
    let dir = tempfile::tempdir().unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(root.join("scenes/dambreak2d.toml")).unwrap();
    let text: String = text
        .lines()
        .filter(|l| !l.starts_with("dt = "))
        .map(|l| format!("{l}\n"))
        .collect();
    let scene = dir.path().join("fine.toml");
    std::fs::write(&scene, text).unwrap();
    let out = dir.path().join("run");
    let o = bin()
        .args(["run", "-q", "--spacing", "0.00001", "--out"])
        .arg(&out)
        .arg(&scene)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    for want in [
        "fine.toml",
        "solver.spacing",
        "2.000e10 particles",
        "GB",
        "available",
        "Fix:",
        "--spacing",
        "--preview",
        "[domain]",
    ] {
        assert!(err.contains(want), "{want:?} not in {err}");
    }
    assert!(!out.exists(), "nothing written to --out");
    // The figure: particles × bytes per particle as the coarse probe measures them (400 ± 50 B).
    let gb: f64 = err
        .split("needs ~")
        .nth(1)
        .and_then(|s| s.split(" GB").next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no figure in {err}"));
    assert!((7000.0..10000.0).contains(&gb), "{gb} GB");
}

/// `scene cost` warns of a domain larger than the water can reach, but counts the speed that
/// surface tension gives a drop in zero gravity (Bernoulli on its Laplace pressure 2σ/R), and
/// of fields that no format writes: the shipped drop gets neither warning, the same drop
/// without surface tension gets the footprint one.
#[test]
fn scene_cost_warnings_count_surface_tension_and_the_formats_that_write_fields() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/drop.toml");
    let setup = pcsph::scene::load(&path).unwrap();
    assert!(setup.surface_tension > 0.0 && setup.params.gravity == [0.0; 3]);
    let shipped = pcsph::workflow::cost::warnings(&setup, setup.end).unwrap();
    assert!(shipped.is_empty(), "{shipped:?}");

    let mut no_tension = setup.clone();
    no_tension.surface_tension = 0.0;
    no_tension.output.fields = vec![pcsph::export::spec::OutputField::Velocity];
    let w = pcsph::workflow::cost::warnings(&no_tension, setup.end).unwrap();
    // 12 mm against the 5 mm cube on each side: (12/5)² = 5.76.
    assert!(w.iter().any(|m| m.contains("footprint is 5.8×")), "{w:?}");
    assert!(
        w.iter()
            .any(|m| m
                .contains("fields [\"velocity\"] are requested but no output format writes them")),
        "{w:?}"
    );
}
