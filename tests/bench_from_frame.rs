//! `pcsph bench --from-frame`: the benchmark starts from a frame of a real run (moving water,
//! so the neighbour lists are rebuilt as in a run's fast phase), and refuses a frame without
//! velocities with a clear error. No timed assertions: only what was benchmarked is checked.

use std::path::Path;

mod common;

use common::run_ok;
use pcsph::export::frame::{FieldValues, FrameView};
use pcsph::export::spec::PlyEncoding;

use common::pcsph as bin;

/// The bench's built-in block (a 0.5 m column in a 1.2 m tank), writing PLY frames with
/// velocities and densities (the state to restart from); run coarse (`--spacing 0.04`, about 1.5k particles).
fn scene_text() -> String {
    // At 4 cm spacing the impact on the far wall compresses the water by up to ~0.1 at
    // c = 8 m/s (the default guard): give it room, the test is about the restart.
    pcsph::bench::DEFAULT_SCENE.replace("formats = []", "formats = [\"ply\"]")
        + "\n[guard]\nmax_density_error = 0.3\n"
}

/// `pcsph bench SCENE` (2 steps at 4 cm, optionally from a frame) and its JSON report.
fn bench_json(scene: &Path, from: Option<&Path>, json: &Path) -> serde_json::Value {
    let mut cmd = bin();
    cmd.args(["bench", "--steps", "2", "--no-export", "--threads", "2"])
        .args(["--spacing", "0.04"])
        .arg(scene)
        .arg("--json")
        .arg(json);
    if let Some(f) = from {
        cmd.arg("--from-frame").arg(f);
    }
    run_ok(&mut cmd);
    serde_json::from_str(&std::fs::read_to_string(json).unwrap()).unwrap()
}

/// Run `scene` at 4 cm to 0.2 s into `dir/run` and return its PLY frame at 0.2 s (25 fps).
fn run_to_frame(scene: &Path, dir: &Path) -> std::path::PathBuf {
    let run = dir.join("run");
    run_ok(
        bin()
            .args([
                "run",
                "-q",
                "--threads",
                "2",
                "--spacing",
                "0.04",
                "--until",
                "0.2",
            ])
            .arg("--out")
            .arg(&run)
            .arg(scene),
    );
    run.join("ply/frame_00005.ply")
}

#[test]
fn bench_starts_from_a_run_frame_and_refuses_one_without_velocities() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("bench_frame.toml");
    std::fs::write(&scene, scene_text()).unwrap();
    // The frame at 0.2 s: the column has collapsed and is moving.
    let frame_file = run_to_frame(&scene, dir.path());
    let frame = pcsph::export::ply::read_ply(&frame_file).unwrap();
    let Some(FieldValues::Vector(v)) = frame.field("velocity") else {
        panic!("frame has no velocity");
    };
    let vmax = v.iter().map(|v| v.length()).fold(0.0f32, f32::max);
    assert!(
        vmax > 0.5,
        "the water should move at 0.2 s (max |v| = {vmax})"
    );

    let report = bench_json(&scene, Some(&frame_file), &dir.path().join("bench.json"));
    assert_eq!(
        report["particles"].as_u64(),
        Some(frame.positions.len() as u64),
        "the bench must run the frame's particles"
    );
    assert_eq!(report["steps"].as_u64(), Some(2));
    assert!(report["stages"]["neighbors"].as_f64().unwrap() > 0.0);
    // The collapsed column has other neighbourhoods than the initial lattice.
    let initial = bench_json(&scene, None, &dir.path().join("initial.json"));
    let (n0, n1) = (
        initial["mean_neighbors"].as_f64().unwrap(),
        report["mean_neighbors"].as_f64().unwrap(),
    );
    assert!(
        (n1 - n0).abs() > 0.01 * n0,
        "mean neighbours {n1} from the frame vs {n0} at rest: the frame was not loaded"
    );

    // A frame with positions only: exit 1, naming the file and the missing field.
    let bare = dir.path().join("bare.ply");
    let view = FrameView {
        index: 0,
        time: 0.0,
        positions: &frame.positions,
        fields: Vec::new(),
        fluid_volume: None,
    };
    pcsph::export::ply::write_ply(&bare, &view, PlyEncoding::Binary).unwrap();
    let out = bin()
        .args(["bench", "--steps", "1", "--no-export", "--spacing", "0.04"])
        .arg(&scene)
        .arg("--from-frame")
        .arg(&bare)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("bare.ply") && err.contains("velocity") && err.contains("Fix:"),
        "{err}"
    );
}

/// With the density term (`density_error`) most of a frame's pressure is the correction loop's,
/// not compression: a frame written without densities restarts at ρ0, as such a run starts,
/// instead of at the EOS's inverse of that pressure (which put the wet bed's floor 43 % above
/// ρ0 and failed the density guard at the first step).
#[test]
fn bench_from_a_density_invariant_frame_without_densities_runs() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("invariant.toml");
    let text = scene_text()
        .replace("iterations = 5", "iterations = 5\ndensity_error = 1.0")
        .replace(
            "fields = [\"velocity\", \"pressure\", \"density\"]",
            "fields = [\"velocity\", \"pressure\"]",
        )
        // The density term keeps the water within a few percent of ρ0; the EOS's inverse of
        // the 0.5 m column's pressure alone is 7.7 % at its floor (c = 8 m/s).
        .replace("max_density_error = 0.3", "max_density_error = 0.06");
    assert!(text.contains("density_error = 1.0") && !text.contains("\"density\"]"));
    assert!(text.contains("max_density_error = 0.06"));
    std::fs::write(&scene, text).unwrap();
    let frame_file = run_to_frame(&scene, dir.path());
    let frame = pcsph::export::ply::read_ply(&frame_file).unwrap();
    assert!(frame.field("density").is_none() && frame.field("pressure").is_some());
    let report = bench_json(&scene, Some(&frame_file), &dir.path().join("bench.json"));
    assert_eq!(
        report["particles"].as_u64(),
        Some(frame.positions.len() as u64)
    );
    assert_eq!(report["steps"].as_u64(), Some(2));
}
