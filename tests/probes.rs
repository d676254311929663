//! `[[probe]]` gauges: a pressure probe in a tank at rest reads ρ0 g d, a level gauge reads the
//! water depth; probes.csv is listed in run.json, survives `--resume` byte for byte, and
//! `pcsph check` rejects a damaged one; bad probe tables are input errors.

use std::path::{Path, PathBuf};

use pcsph::pipeline::{run, RunOptions};
use pcsph::run_dir::RunDir;
use pcsph::scene;

/// scenes/hydrostatic2d.toml (0.5 m of water in a 0.5 m wide tank, dx 0.02, 625 particles)
/// with a pressure probe at depth 0.25 m, one at 0.45 m, and a level gauge in the middle.
fn tank(every: &str) -> (PathBuf, String) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/hydrostatic2d.toml");
    let mut text = std::fs::read_to_string(&path).unwrap();
    text.push_str(&format!(
        r#"
[[probe]]
name = "p_mid"
kind = "pressure"
point = [0.25, 0.25]
{every}

[[probe]]
name = "p_deep"
kind = "pressure"
point = [0.25, 0.05]

[[probe]]
name = "level"
kind = "level"
point = [0.25]
"#
    ));
    (path, text)
}

fn opts(out: &Path, until: f64, resume: bool) -> RunOptions {
    RunOptions {
        out: Some(out.to_path_buf()),
        until: Some(until),
        resume,
        cache_dir: Some(out.parent().unwrap().join("cache")),
        ..Default::default()
    }
}

#[test]
fn a_tank_at_rest_reads_hydrostatic_pressure_and_its_depth() {
    let (path, text) = tank("");
    let setup = scene::parse(&path, &text).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("tank");
    let m = run(&setup, &opts(&out, 0.5, false)).unwrap();
    let pm = m.probes.as_ref().expect("run.json lists the probes");
    assert_eq!(pm.file, "probes.csv");
    assert_eq!(pm.every, 0.0);
    let names: Vec<&str> = pm.columns.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["p_mid", "p_deep", "level"]);
    assert_eq!(pm.columns[2].point, [0.25, 0.0]);

    let rd = RunDir::open(&out).unwrap();
    rd.check().unwrap();
    let t = rd.probes().unwrap().unwrap();
    // Every step and the start.
    assert_eq!(t.times.len() as u64, m.steps + 1);
    let rho_g = 1000.0 * 9.81;
    let settled = t.times.iter().position(|&s| s >= 0.2).unwrap();
    let mean = |c: &[f64]| c[settled..].iter().sum::<f64>() / (c.len() - settled) as f64;
    let worst = |c: &[f64], want: f64| {
        c[settled..]
            .iter()
            .map(|v| (v - want).abs())
            .fold(0.0, f64::max)
    };
    for (name, depth, tol_mean, tol_any) in [
        // Measured (0.2–0.5 s, every step): mean 2434.5 Pa against ρ0 g d = 2452.5 Pa
        // (−0.73 %), every sample within 76 Pa (3.1 %: the corrected pressure's step-to-step
        // noise, docs/validation.md's hydrostatic rows).
        ("p_mid", 0.25, 0.015, 0.05),
        // Measured: mean 4409.5 Pa against 4414.5 Pa (−0.11 %), every sample within 122 Pa
        // (2.8 %).
        ("p_deep", 0.45, 0.015, 0.05),
    ] {
        let c = t.column(name).unwrap();
        let want = rho_g * depth;
        let (m, w) = (mean(c), worst(c, want));
        println!("{name}: mean {m:.1} Pa, worst |error| {w:.1} Pa, ρ0 g d = {want:.1} Pa");
        assert!(
            (m - want).abs() < tol_mean * want,
            "{name}: mean {m} vs {want}"
        );
        assert!(w < tol_any * want, "{name}: a sample is {w} Pa off {want}");
    }
    // At rest on the lattice the colour crosses ½ at the block's top 0.5 m (0.50000054 m at
    // t = 0); measured 0.2–0.5 s: mean 0.49956 m, every sample within 0.00078 m (0.04 dx).
    let level = t.column("level").unwrap();
    let (lm, lw) = (mean(level), worst(level, 0.5));
    println!("level: mean {lm:.5} m, worst |error| {lw:.5} m");
    assert!((level[0] - 0.5).abs() < 0.05 * 0.02, "{}", level[0]);
    assert!(lw < 0.1 * 0.02, "level off by {lw} m");
}

#[test]
fn probes_csv_after_a_resume_equals_the_uninterrupted_run_byte_for_byte() {
    let (path, text) = tank("every = \"5 ms\"");
    let setup = scene::parse(&path, &text).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let (whole, split) = (dir.path().join("whole"), dir.path().join("split"));
    run(&setup, &opts(&whole, 0.2, false)).unwrap();
    run(&setup, &opts(&split, 0.1, false)).unwrap();
    // A run killed after its checkpoint at 0.1 s would have written rows past it (and maybe
    // half a row): the resume drops them.
    let csv = split.join("probes.csv");
    let mut bytes = std::fs::read(&csv).unwrap();
    bytes.extend_from_slice(b"0.105000000,1,2,3\n0.11000");
    std::fs::write(&csv, &bytes).unwrap();
    run(&setup, &opts(&split, 0.2, true)).unwrap();
    let (a, b) = (
        std::fs::read(whole.join("probes.csv")).unwrap(),
        std::fs::read(&csv).unwrap(),
    );
    assert!(a == b, "probes.csv differs after the resume");
    // 0.2 s at 5 ms: 40 intervals and the start (dt = 2e-4 s divides 5 ms).
    let t = RunDir::open(&split).unwrap().probes().unwrap().unwrap();
    assert_eq!(t.times.len(), 41);
    assert!((t.times[40] - 0.2).abs() < 1e-9);
    RunDir::open(&split).unwrap().check().unwrap();
}

#[test]
fn check_rejects_a_damaged_probe_file() {
    let (path, text) = tank("every = \"10 ms\"");
    let setup = scene::parse(&path, &text).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    run(&setup, &opts(&out, 0.06, false)).unwrap();
    let csv = out.join("probes.csv");
    let good = std::fs::read_to_string(&csv).unwrap();
    assert!(
        good.starts_with("time,p_mid,p_deep,level\n0.000000000,"),
        "{good}"
    );
    RunDir::open(&out).unwrap().check().unwrap();
    let lines: Vec<&str> = good.lines().collect();
    assert_eq!(lines.len(), 8, "{good}"); // header, t = 0, 0.01 ... 0.06
    let damaged = [
        (good.replacen("p_deep", "p_deeper", 1), "header names"),
        (
            good.replacen(lines[3], &format!("{},7", lines[3]), 1),
            "values, the header has",
        ),
        (
            good.replacen(&format!("{}\n", lines[7]), "", 1),
            "should have one at or after",
        ),
        (
            good.replacen(
                &format!("{}\n", lines[3]),
                &format!("{}\n{}\n", lines[4], lines[3]),
                1,
            ),
            "do not increase",
        ),
        (
            good.replacen(lines[2], &format!("{},inf,0,0", &lines[2][..11]), 1),
            "non-finite",
        ),
        (good.replacen(lines[2], "0.01,abc,0,0", 1), "abc"),
    ];
    for (text, says) in damaged {
        std::fs::write(&csv, &text).unwrap();
        let e = RunDir::open(&out).unwrap().check().unwrap_err();
        assert_eq!(e.exit_code(), 1);
        let e = e.to_string();
        assert!(e.contains("probes.csv") && e.contains(says), "{says}: {e}");
    }
    std::fs::remove_file(&csv).unwrap();
    let e = RunDir::open(&out).unwrap().check().unwrap_err().to_string();
    assert!(e.contains("probes.csv"), "{e}");
}

#[test]
fn bad_probe_tables_are_input_errors_naming_the_probe_and_the_fix() {
    let (path, base) = tank("");
    for (probe, says) in [
        (
            "name = \"a\"\nkind = \"pressure\"\npoint = [0.25, 1.5]",
            "outside the domain",
        ),
        (
            "name = \"a\"\nkind = \"velocity\"\npoint = [0.25, 0.25]",
            "unknown kind 'velocity'",
        ),
        (
            "name = \"p_mid\"\nkind = \"pressure\"\npoint = [0.1, 0.1]",
            "used by an earlier probe",
        ),
        ("name = \"a\"\nkind = \"pressure\"", "point: is missing"),
        (
            "name = \"a\"\nkind = \"level\"\npoint = [0.1, 0.2, 0.3]",
            "has 3 components",
        ),
        (
            "name = \"a,b\"\nkind = \"level\"\npoint = [0.1]",
            "not usable as a probes.csv column",
        ),
        (
            "name = \"a\"\nkind = \"level\"\npoint = [0.1]\nevery = \"1 ms\"",
            "same interval",
        ),
    ] {
        let mut text = base.clone();
        text = text.replacen(
            "point = [0.25, 0.25]\n",
            "point = [0.25, 0.25]\nevery = \"2 ms\"\n",
            1,
        );
        text.push_str(&format!("\n[[probe]]\n{probe}\n"));
        let e = scene::parse(&path, &text).unwrap_err();
        assert_eq!(e.exit_code(), 1);
        let e = e.to_string();
        assert!(
            e.contains("hydrostatic2d.toml")
                && e.contains("probe[3]")
                && e.contains(says)
                && e.contains("Fix"),
            "{says}: {e}"
        );
    }
}

#[test]
fn samples_do_not_depend_on_the_thread_count() {
    let (path, text) = tank("");
    let setup = scene::parse(&path, &text).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let files: Vec<Vec<u8>> = [1, 2]
        .iter()
        .map(|&threads| {
            let out = dir.path().join(format!("t{threads}"));
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| run(&setup, &opts(&out, 0.1, false)))
                .unwrap();
            std::fs::read(out.join("probes.csv")).unwrap()
        })
        .collect();
    assert!(
        files[0] == files[1],
        "probes.csv differs between 1 and 2 threads"
    );
}
