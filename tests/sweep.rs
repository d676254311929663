//! `pcsph sweep` and the IISPH reference method.

use std::path::Path;

mod common;
use common::TINY_TANK;

use pcsph::export::sweep_png::{status_colour, PALETTE};
use pcsph::scene::{self, ValidateKind};
use pcsph::sph::params::{Eos, Method};
use pcsph::validate::hydrostatic::{run_method, HydrostaticSetup};
use pcsph::validate::sweep::{self, SweepSpec};

/// IISPH holds a 2D tank at rest: time-averaged pressure within 8 % of ρ0 g (H − z) on average
/// (measured 5.9 %), bias within 2 % (0.4 %), no particle drifting more than 4 dx (2.1 dx), over
/// 1 s at dx = 0.025 m and dt = 1 ms.
#[test]
fn iisph_keeps_a_hydrostatic_tank() {
    let mut s = HydrostaticSetup::for_dim(2);
    s.spacing = 0.025;
    s.duration = 1.0;
    s.dt = 1e-3;
    let r = run_method(&s, Method::Iisph).unwrap();
    assert!(r.pressure_rel_error < 0.08, "{r:?}");
    assert!(r.pressure_bias.abs() < 0.02, "{r:?}");
    assert!(r.drift_dx < 4.0, "{r:?}");
}

fn tiny_spec(jobs: usize) -> SweepSpec {
    SweepSpec {
        methods: vec![Method::Wcsph, Method::Bao2009, Method::Iisph],
        eos: vec![Eos::IdealGas],
        // c = 1 m/s: the hydrostatic start is compressed by g H / c² ≈ 5, the density guard
        // fails at the first step; c = 1000 m/s with dt = 2e-4: κ ≫ 2, the scene check rejects
        // the correction loop.
        c: vec![1.0, 30.0, 1000.0],
        dt: vec![2e-4],
        iterations: vec![2],
        density_error: vec![],
        density_diffusion: vec![],
        spacing: None,
        until: None,
        jobs,
    }
}

/// Decode the PNG at `path`, check its size and count its pixels of each colour (exact RGB).
fn png_colour_counts(
    path: &std::path::Path,
    size: (u32, u32),
    colours: &[plotters::style::RGBColor],
) -> Vec<usize> {
    let img = image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgb8();
    assert_eq!(img.dimensions(), size, "{}", path.display());
    colours
        .iter()
        .map(|c| img.pixels().filter(|p| p.0 == [c.0, c.1, c.2]).count())
        .collect()
}

/// The sweep writes the documented CSV and the charts; a failing configuration is recorded
/// with its diagnostic and a rejected one as such, and neither stops the sweep; the measures
/// do not depend on the number of parallel runs.
#[test]
fn sweep_writes_csv_and_charts_and_survives_failures() {
    let setup = scene::parse(Path::new("tiny_tank.toml"), TINY_TANK).unwrap();
    assert_eq!(setup.validate, ValidateKind::Hydrostatic, "inferred kind");
    let dir = tempfile::tempdir().unwrap();
    let rows = sweep::run(&setup, &tiny_spec(2), |_, _, _, _| {}).unwrap();
    sweep::write(dir.path(), &setup.name, setup.validate, &rows).unwrap();
    let text = std::fs::read_to_string(dir.path().join("sweep.csv")).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert!(lines[0].starts_with(
        "method,eos,c,dt,iterations,particles,steps,wall_s_per_sim_s,status,failed_check,failed_time,max_density_error,mean_density_error,volume_drift,hydrostatic_error,front_error,pressure_noise"
    ));
    // wcsph × 3 c, bao2009 × 3 c × 1 iteration count, iisph × 1 dt.
    assert_eq!(lines.len(), 1 + 3 + 3 + 1, "{text}");
    let ncol = lines[0].split(',').count();
    for l in &lines {
        assert_eq!(l.split(',').count(), ncol, "{l}");
    }
    let find = |m: Method, c: Option<f32>| {
        rows.iter()
            .find(|r| r.config.method == m && r.config.c == c)
            .unwrap()
    };
    let failed = find(Method::Wcsph, Some(1.0));
    assert_eq!(failed.status, "failed");
    assert_eq!(failed.failed_check.as_deref(), Some("density"));
    assert!(failed.failed_time.unwrap() > 0.0);
    assert!(failed.message.as_deref().unwrap().contains("density"));
    let rejected = find(Method::Bao2009, Some(1000.0));
    assert_eq!(rejected.status, "rejected", "{rejected:?}");
    assert!(rejected
        .message
        .as_deref()
        .unwrap()
        .contains("relax_velocity"));
    for (m, c) in [
        (Method::Wcsph, Some(30.0)),
        (Method::Bao2009, Some(30.0)),
        (Method::Iisph, None),
    ] {
        let r = find(m, c);
        assert_eq!(r.status, "completed", "{r:?}");
        assert!(r.hydrostatic_error.unwrap().is_finite() && r.front_error.is_none());
        assert!(r.max_density_error.unwrap() < 0.1);
    }
    // The charts, decoded: the cost/error chart has each method's legend dot in its colour (a
    // filled dot of radius 5 is 81 pixels). Where each run's own point lands depends on its
    // measured wall time: it can hide under another method's point or under the legend's
    // translucent box (measured 81 to 162 pixels a colour), so the points themselves are
    // checked by the chart's unit test on fixed data (`export::sweep_png`). Each stability
    // map fills one cell per configuration in its status's colour (measured ~22,400 pixels a
    // cell; 5 grey pixels of the axes where no cell is grey).
    let counts = png_colour_counts(&dir.path().join("pareto.png"), (1000, 700), &PALETTE[..3]);
    eprintln!("pareto.png: pixels of bao2009, iisph, wcsph colours {counts:?}");
    for (m, n) in ["bao2009", "iisph", "wcsph"].iter().zip(&counts) {
        assert!(*n >= 78, "pareto.png: {n} pixels of {m}'s colour");
    }
    for m in [Method::Wcsph, Method::Bao2009, Method::Iisph] {
        let path = dir.path().join(format!("stability_{}.png", m.name()));
        let statuses = ["completed", "failed", "rejected"];
        let colours: Vec<_> = statuses.iter().map(|s| status_colour(s)).collect();
        let counts = png_colour_counts(&path, (420, 340), &colours);
        eprintln!("{}: pixels per status {counts:?}", path.display());
        for (status, n) in statuses.iter().zip(counts) {
            let cells = rows
                .iter()
                .filter(|r| r.config.method == m && r.status == *status)
                .count();
            assert!(
                if cells == 0 {
                    n < 50
                } else {
                    n >= 20_000 * cells
                },
                "{}: {n} pixels of {status} for {cells} cells",
                path.display()
            );
        }
    }
    // One worker gives the same measures.
    let serial = sweep::run(&setup, &tiny_spec(1), |_, _, _, _| {}).unwrap();
    for (a, b) in rows.iter().zip(&serial) {
        assert_eq!(
            (
                a.status.as_str(),
                a.steps,
                a.max_density_error,
                a.hydrostatic_error
            ),
            (
                b.status.as_str(),
                b.steps,
                b.max_density_error,
                b.hydrostatic_error
            )
        );
    }
}

use common::pcsph_output as pcsph;

/// The cell path of `pcsph sweep`: the plan lists the cells in CSV order; the in-process
/// sweep's own cell files merge into the same bytes (CSV and every chart); a merge with a
/// missing cell or cells of two grids is refused with exit 1 and the fix.
#[test]
fn sweep_plan_cells_and_merge_reproduce_the_in_process_sweep() {
    let dir = tempfile::tempdir().unwrap();
    let d = |s: &str| dir.path().join(s).to_str().unwrap().to_string();
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/hydrostatic2d.toml");
    let grid = [
        "--methods",
        "wcsph,iisph",
        "--c",
        "30",
        "--dt",
        "4e-4",
        "--spacing",
        "0.05",
        "--until",
        "0.06",
    ];
    let plan = pcsph(&[&["sweep", scene][..], &grid, &["--plan", "--json"]].concat());
    assert!(plan.status.success());
    let plan: serde_json::Value = serde_json::from_slice(&plan.stdout).unwrap();
    let cells = plan["cells"].as_array().unwrap();
    assert_eq!(cells.len(), 2);
    assert_eq!(
        (
            &cells[0]["method"],
            &cells[0]["c"],
            &cells[1]["method"],
            &cells[1]["c"]
        ),
        (
            &"wcsph".into(),
            &30.0.into(),
            &"iisph".into(),
            &serde_json::Value::Null
        )
    );
    // 0.06 s at 50 fps: 3 frame intervals of 0.02 s / 4e-4 s = 50 steps each.
    assert_eq!(cells[1]["steps"], 150);
    assert_eq!(plan["particles"], 100);
    let direct = d("direct");
    let out = pcsph(&[&["sweep", scene][..], &grid, &["--out", &direct]].concat());
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let merged = d("merged");
    assert!(pcsph(&["sweep", "--merge", &direct, "--out", &merged])
        .status
        .success());
    let files = plan["files"].as_array().unwrap();
    assert!(files.len() >= 4, "{files:?}");
    for f in files {
        let f = f.as_str().unwrap();
        let a = std::fs::read(dir.path().join("direct").join(f)).unwrap();
        let b = std::fs::read(dir.path().join("merged").join(f)).unwrap();
        assert!(a == b, "{f} differs after the merge");
    }
    // One cell only: the merge names the missing one.
    let partial = d("partial");
    assert!(pcsph(
        &[
            &["sweep", scene][..],
            &grid,
            &["--cell", "1", "--out", &partial]
        ]
        .concat()
    )
    .status
    .success());
    let e = pcsph(&["sweep", "--merge", &partial, "--out", &d("m2")]);
    let err = String::from_utf8_lossy(&e.stderr);
    assert_eq!(e.status.code(), Some(1), "{err}");
    assert!(
        err.contains("1 of 2 cells are missing: [0]") && err.contains("Fix:"),
        "{err}"
    );
    // A cell of another grid (another c) beside the direct sweep's cells.
    let other = d("other");
    let mut other_grid = grid;
    other_grid[3] = "20";
    let cell = [
        &["sweep", scene][..],
        &other_grid,
        &["--cell", "0", "--out", &other],
    ]
    .concat();
    assert!(pcsph(&cell).status.success());
    let e = pcsph(&["sweep", "--merge", &direct, &other, "--out", &d("m3")]);
    let err = String::from_utf8_lossy(&e.stderr);
    assert_eq!(e.status.code(), Some(1), "{err}");
    assert!(err.contains("belongs to another sweep"), "{err}");
    assert!(!dir.path().join("m3/sweep.csv").exists());
}

/// `--density-error` and `--density-diffusion` are grid axes: every method gets each δ, bao2009
/// each β as well, each combination its own CSV values and chart series; the values 0 give the
/// rows of a grid without the axes bit for bit (the tiny tank's options are off), and δ = 0.1
/// changes the density the run measures.
#[test]
fn density_options_are_sweep_axes() {
    let setup = scene::parse(Path::new("tiny_tank.toml"), TINY_TANK).unwrap();
    let plain = SweepSpec {
        methods: vec![Method::Wcsph, Method::Bao2009],
        c: vec![30.0],
        ..tiny_spec(2)
    };
    let axes = SweepSpec {
        density_error: vec![0.0, 1.0],
        density_diffusion: vec![0.0, 0.1],
        ..plain.clone()
    };
    let configs = sweep::configs(&axes);
    // wcsph × 2 δ, bao2009 × 2 δ × 2 β.
    assert_eq!(configs.len(), 2 + 4);
    let series: std::collections::BTreeSet<String> = configs.iter().map(|c| c.series()).collect();
    assert_eq!(
        series.into_iter().collect::<Vec<_>>(),
        [
            "bao2009 β0 δ0",
            "bao2009 β0 δ0.1",
            "bao2009 β1 δ0",
            "bao2009 β1 δ0.1",
            "wcsph δ0",
            "wcsph δ0.1"
        ]
    );
    let rows = sweep::run(&setup, &axes, |_, _, _, _| {}).unwrap();
    let base = sweep::run(&setup, &plain, |_, _, _, _| {}).unwrap();
    let find = |m: Method, b: Option<f32>, d: f32| {
        rows.iter()
            .find(|r| {
                r.config.method == m
                    && r.config.density_error == b
                    && r.config.density_diffusion == Some(d)
            })
            .unwrap()
    };
    for (m, b) in [(Method::Wcsph, None), (Method::Bao2009, Some(0.0))] {
        let off = find(m, b, 0.0);
        let same = base.iter().find(|r| r.config.method == m).unwrap();
        assert_eq!(off.status, "completed", "{off:?}");
        assert_eq!(
            (off.steps, off.max_density_error, off.hydrostatic_error),
            (same.steps, same.max_density_error, same.hydrostatic_error)
        );
        let diffused = find(m, b, 0.1);
        assert_eq!(diffused.status, "completed", "{diffused:?}");
        assert_ne!(diffused.mean_density_error, off.mean_density_error);
    }
    let csv = sweep::csv(&rows);
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (be, dd) = (col("density_error"), col("density_diffusion"));
    let cells: Vec<(String, String)> = csv
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[be].to_string(), f[dd].to_string())
        })
        .collect();
    assert_eq!(
        cells,
        [
            ("", "0"),
            ("", "0.1"),
            ("0", "0"),
            ("1", "0"),
            ("0", "0.1"),
            ("1", "0.1")
        ]
        .map(|(a, b)| (a.to_string(), b.to_string()))
    );
}
