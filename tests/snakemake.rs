//! The Snakemake workflow (`workflow/Snakefile`) end to end: a sweep as one job per cell gives
//! the rows of `pcsph sweep`; a shot as a chain of `--resume` jobs gives the frames of an
//! uninterrupted run and passes `pcsph check`; its frames rendered as chunk jobs equal
//! `render/render.sh`'s; the Slurm profile's dry run gives every job the threads, memory and
//! runtime of `pcsph scene cost --json`.
//!
//! Needs `snakemake` (`$PCSPH_SNAKEMAKE`, else on PATH; `.ci/run` installs
//! workflow/requirements.txt into a venv) and povray. Without snakemake the tests are skipped
//! with a message, except under CI=true, where they fail. Both take ~10 s on an idle 2-core
//! machine (snakemake's start-up and scheduling are most of it).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

mod common;

use common::run_ok;

fn repo() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

use common::pcsph;

/// The snakemake executable, or None (skip) outside CI.
fn snakemake() -> Option<PathBuf> {
    let exe = std::env::var_os("PCSPH_SNAKEMAKE")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("snakemake"));
    let found = Command::new(&exe)
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if found {
        return Some(exe);
    }
    let msg = format!(
        "snakemake not found ({}): install it with `python3 -m venv .venv && \
         .venv/bin/pip install -r workflow/requirements.txt` and set PCSPH_SNAKEMAKE=.venv/bin/snakemake",
        exe.display()
    );
    assert!(std::env::var("CI").as_deref() != Ok("true"), "{msg}");
    eprintln!("\n!!!!!!!! SKIPPED: {msg} !!!!!!!!\n");
    None
}

/// Run the workflow in `dir` with `config` (YAML) and extra arguments; returns stdout+stderr.
fn workflow(sm: &Path, dir: &Path, config: &str, args: &[&str]) -> String {
    let cfg = dir.join("config.yaml");
    std::fs::write(&cfg, config).unwrap();
    let out = Command::new(sm)
        .arg("--snakefile")
        .arg(repo().join("workflow/Snakefile"))
        .arg("--directory")
        .arg(dir)
        .arg("--configfile")
        .arg(&cfg)
        .args(["--scheduler", "greedy"])
        .args(args)
        .output()
        .expect("snakemake runs");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.status.success(), "snakemake {args:?} failed:\n{text}");
    text
}

/// `sweep.csv` rows keyed by (method, eos, c, dt, iterations), without the timing columns
/// (wall and CPU seconds per simulated second), which no two runs share.
fn rows(csv: &Path) -> BTreeMap<String, Vec<String>> {
    let text = std::fs::read_to_string(csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let timing = ["wall_s_per_sim_s", "cpu_s_per_sim_s"];
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            let kept = header
                .iter()
                .zip(&f)
                .filter(|(h, _)| !timing.contains(h))
                .map(|(_, v)| v.to_string())
                .collect();
            (f[..5].join(","), kept)
        })
        .collect()
}

const GRID: [&str; 10] = [
    "--methods",
    "wcsph,bao2009",
    "--c",
    "20,30",
    "--dt",
    "4e-4",
    "--spacing",
    "0.05",
    "--until",
    "0.1",
];

/// 2 methods × 2 speeds of sound on the hydrostatic tank (100 particles, 250 steps each):
/// the workflow's cells at -j 2 give exactly the in-process sweep's rows.
#[test]
fn workflow_sweep_gives_the_rows_of_pcsph_sweep() {
    let Some(sm) = snakemake() else { return };
    let dir = tempfile::tempdir().unwrap();
    let scene = repo().join("scenes/hydrostatic2d.toml");
    let direct = dir.path().join("direct");
    run_ok(
        pcsph()
            .arg("sweep")
            .arg(&scene)
            .args(GRID)
            .arg("--out")
            .arg(&direct),
    );
    let config = format!(
        "pcsph: {}\nresults: res\nsweeps:\n  tank:\n    scene: {}\n    methods: [wcsph, bao2009]\n    c: [20, 30]\n    dt: [4e-4]\n    spacing: 0.05\n    until: 0.1\n",
        env!("CARGO_BIN_EXE_pcsph"),
        scene.display()
    );
    workflow(&sm, dir.path(), &config, &["-j", "2"]);
    let swept = dir.path().join("res/sweeps/tank");
    let (a, b) = (
        rows(&direct.join("sweep.csv")),
        rows(&swept.join("sweep.csv")),
    );
    assert_eq!(a.len(), 4, "{a:?}");
    assert_eq!(a, b);
    for (k, r) in &a {
        // status, particles and steps: completed, 100 particles, 0.1 s / 4e-4 s.
        assert!(r.contains(&"completed".to_string()), "{k}: {r:?}");
        assert_eq!((r[5].as_str(), r[6].as_str()), ("100", "250"), "{k}: {r:?}");
    }
    for f in ["pareto.png", "stability_wcsph.png", "stability_bao2009.png"] {
        assert!(swept.join(f).is_file(), "{f}");
    }
}

/// The workflow's boundary search (one job per bisection, then the merge) writes the same
/// boundary.csv, summary.md and chart as `pcsph sweep --boundary` in one process (the
/// bisections are deterministic; only trials.csv and boundary.json carry timings).
#[test]
fn workflow_boundary_gives_the_bisections_of_pcsph_sweep() {
    let Some(sm) = snakemake() else { return };
    let dir = tempfile::tempdir().unwrap();
    let scene = repo().join("scenes/hydrostatic2d.toml");
    let direct = dir.path().join("direct");
    let flags = [
        "--boundary",
        "--settings",
        "wcsph,bao2009:k5",
        "--c",
        "20,40",
        "--spacing",
        "0.05",
        "--until",
        "0.1",
        "--beyond-kappa",
    ];
    run_ok(
        pcsph()
            .arg("sweep")
            .arg(&scene)
            .args(flags)
            .arg("--out")
            .arg(&direct),
    );
    let config = format!(
        "pcsph: {}\nresults: res\nboundaries:\n  tank:\n    scene: {}\n    settings: [wcsph, \"bao2009:k5\"]\n    c: [20, 40]\n    spacing: 0.05\n    until: 0.1\n    beyond_kappa: true\n",
        env!("CARGO_BIN_EXE_pcsph"),
        scene.display()
    );
    workflow(&sm, dir.path(), &config, &["-j", "2"]);
    let flowed = dir.path().join("res/boundaries/tank");
    let names: Vec<String> = ["boundary.csv", "summary.md", "boundary.png"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    same_files(&direct, &flowed, &names);
    let csv = std::fs::read_to_string(flowed.join("boundary.csv")).unwrap();
    // wcsph and bao2009:k5 at c = 20 and 40, each bracketed by a blow-up.
    assert_eq!(csv.lines().count(), 5, "{csv}");
    assert!(
        csv.lines().skip(1).all(|l| l.contains(",blow_up,")),
        "{csv}"
    );
}

fn files(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

fn same_files(a: &Path, b: &Path, names: &[String]) {
    for n in names {
        let (x, y) = (
            std::fs::read(a.join(n)).unwrap(),
            std::fs::read(b.join(n)).unwrap(),
        );
        assert!(
            x == y,
            "{} differs from {}",
            a.join(n).display(),
            b.join(n).display()
        );
    }
}

/// One field `key=value` of a dry-run job's `resources:` line.
fn resource(block: &str, key: &str) -> Option<String> {
    let line = block
        .lines()
        .find(|l| l.trim_start().starts_with("resources:"))?;
    line.split(", ")
        .map(|kv| kv.trim().trim_start_matches("resources: "))
        .find_map(|kv| kv.strip_prefix(&format!("{key}=")).map(str::to_string))
}

/// A 4-frame shot (125 particles) as a start job and 3 `--resume` links: the frames equal an
/// uninterrupted run byte for byte, `pcsph check` passes, the frames rendered in 2 chunk jobs
/// equal `render/render.sh`'s, and the Slurm dry run lists each job with the threads, memory
/// and runtime the Snakefile derives from `pcsph scene cost --json`.
#[test]
fn workflow_shot_resumes_renders_and_sizes_slurm_jobs() {
    let Some(sm) = snakemake() else { return };
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scene = repo().join("scenes/tank3d_tiny.toml");
    let base = format!(
        "pcsph: {}\nresults: res\ncache_dir: res/cache\nshots:\n  s:\n    scene: {}\n    until: 0.06\n    threads: 2\n    links: 3\n    render: true\nrender: {{width: 64, height: 36, chunk: 2, threads: 1, seconds_per_frame: 5}}\n",
        env!("CARGO_BIN_EXE_pcsph"),
        scene.display()
    );
    workflow(&sm, d, &base, &["-j", "2"]);
    let run = d.join("res/shots/s/run");
    // Every link went on from the one before: 1, 2, 3, 4 frames.
    for k in 0..4 {
        let link: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(d.join(format!("res/shots/s/links/{k}.json"))).unwrap(),
        )
        .unwrap();
        assert_eq!(link["frames"].as_array().unwrap().len(), k + 1, "link {k}");
        assert_eq!(link["status"], "completed");
    }
    let check = std::fs::read_to_string(d.join("res/shots/s/check.txt")).unwrap();
    assert!(
        check.contains("ok (completed)") && check.contains("4 frames"),
        "{check}"
    );
    // The same shot uninterrupted.
    let reference = d.join("reference");
    run_ok(
        pcsph()
            .current_dir(d)
            .args(["--threads", "2", "run"])
            .arg(&scene)
            .args(["--until", "0.06", "-q", "--out"])
            .arg(&reference),
    );
    for sub in ["ply", "pov"] {
        let names = files(&reference.join(sub));
        assert_eq!(names, files(&run.join(sub)), "{sub}");
        same_files(&reference.join(sub), &run.join(sub), &names);
    }
    // render.sh on the reference, frames 0 and 3, against the workflow's chunk jobs.
    run_ok(
        Command::new("bash")
            .arg(repo().join("render/render.sh"))
            .arg(&reference)
            .args(["--width", "64", "--height", "36", "--no-video"]),
    );
    // POV-Ray stamps each PNG with its render date (tIME, tEXt): compare the pixels.
    for frame in ["frame_00000.png", "frame_00003.png"] {
        let read = |d: &Path| image::open(d.join("render").join(frame)).unwrap().to_rgb8();
        let (a, b) = (read(&reference), read(&run));
        assert_eq!(a.dimensions(), (64, 36));
        assert!(
            a == b,
            "{frame}: the workflow's render differs from render.sh's"
        );
        // Not a blank frame: the water and the tank make many colours.
        let mut colours: Vec<[u8; 3]> = a.pixels().map(|p| p.0).collect();
        colours.sort();
        colours.dedup();
        assert!(colours.len() > 50, "{frame}: {} colours", colours.len());
    }

    // The Slurm profile's dry run, with the cost estimate and the chain on disk: every job
    // downstream of the bake again.
    let slurm = format!("{base}slurm: {{partition: short, account: water}}\n");
    let profile = repo().join("workflow/profiles/slurm");
    let text = workflow(
        &sm,
        d,
        &slurm,
        // A dry run caps each job's threads at --cores (default 1 there, unlimited when the
        // Slurm executor really submits): give it the largest node's cores.
        &[
            "--profile",
            profile.to_str().unwrap(),
            "--dry-run",
            "--cores",
            "64",
            "--forcerun",
            "bake",
        ],
    );
    let cost: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("res/shots/s/cost.json")).unwrap())
            .unwrap();
    assert_eq!(cost["threads"], 2);
    assert_eq!(cost["particles"], 125);
    let f = |k: &str| cost[k].as_f64().unwrap();
    // workflow/config.yaml's defaults: memory 2 × estimate + 300 MB, runtime 2 × estimate + 2 min.
    let mem = (2.0 * f("memory_bytes") / 1e6 + 300.0).ceil() as u64;
    let per_frame =
        f("steps") / (f("frames") - 1.0) * f("seconds_per_step") + f("export_seconds_per_frame");
    let runtime = |s: f64| (2.0 * s / 60.0 + 2.0).ceil() as u64;
    let blocks: Vec<&str> = text.split("\nrule ").skip(1).collect();
    let mut seen = BTreeMap::new();
    for b in &blocks {
        let rule = b.split(':').next().unwrap().to_string();
        *seen.entry(rule.clone()).or_insert(0) += 1;
        if rule == "all" || rule == "render_done" {
            continue;
        }
        assert_eq!(
            resource(b, "slurm_partition").as_deref(),
            Some("short"),
            "{b}"
        );
        assert_eq!(
            resource(b, "slurm_account").as_deref(),
            Some("water"),
            "{b}"
        );
        if rule.starts_with("shot_") || rule == "bake" {
            assert_eq!(b.contains("threads: 2"), rule != "shot_check", "{b}");
            let want = match rule.as_str() {
                // Each link: set-up + one frame interval (3 frames over 3 links).
                "shot_link" => runtime(f("setup_seconds") + per_frame),
                "shot_check" => runtime(f("frames") * f("export_seconds_per_frame")),
                _ => runtime(f("setup_seconds")),
            };
            assert_eq!(resource(b, "runtime"), Some(want.to_string()), "{b}");
            assert_eq!(resource(b, "mem_mb"), Some(mem.to_string()), "{b}");
        }
    }
    let want: BTreeMap<String, i32> = [
        ("all", 1),
        ("bake", 1),
        ("render_chunk", 2),
        ("render_done", 1),
        ("shot_check", 1),
        ("shot_link", 3),
        ("shot_start", 1),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v))
    .collect();
    assert_eq!(seen, want, "{text}");
}
