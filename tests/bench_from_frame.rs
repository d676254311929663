//! `pcsph bench --from-frame`: the benchmark starts from a frame of a real run (moving water,
//! so the neighbour lists are rebuilt as in a run's fast phase), and refuses a frame without
//! velocities with a clear error. No timed assertions: only what was benchmarked is checked.

use std::process::Command;

use pcsph::export::frame::{FieldValues, FrameView};
use pcsph::export::spec::PlyEncoding;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_pcsph"))
}

/// A small 3D dam break that writes PLY frames with velocities.
const SCENE: &str = r#"
name = "bench_frame"
dim = 3

[domain]
min = [0.0, 0.0, 0.0]
max = [0.8, 0.2, 0.4]

[[fluid]]
min = [0.0, 0.0, 0.0]
max = [0.2, 0.2, 0.3]

[[boundary]]
type = "tank"
min = [0.0, 0.0, 0.0]
max = [0.8, 0.2, 0.4]
open_top = true

[physics]
eos = "ideal_gas"
sound_speed = "15 m/s"
viscosity = 1e-6
artificial_viscosity = 0.02

[solver]
method = "bao2009"
spacing = "0.02 m"
dt = "5e-4 s"

[solver.correction]
iterations = 5

[frames]
fps = 10
end = "0.2 s"

[output]
formats = ["ply"]
fields = ["velocity", "pressure"]
"#;

fn output_ok(cmd: &mut Command) -> String {
    let out = cmd.output().expect("pcsph runs");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.status.success(), "{cmd:?} failed:\n{text}");
    text
}

#[test]
fn bench_starts_from_a_run_frame_and_refuses_one_without_velocities() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("bench_frame.toml");
    std::fs::write(&scene, SCENE).unwrap();
    let run = dir.path().join("run");
    output_ok(
        bin()
            .args(["run", "-q", "--threads", "2", "--out"])
            .arg(&run)
            .arg(&scene),
    );

    // The frame at 0.2 s: the column has collapsed and is moving.
    let frame_file = run.join("ply/frame_00002.ply");
    let frame = pcsph::export::ply::read_ply(&frame_file).unwrap();
    let Some(FieldValues::Vector(v)) = frame.field("velocity") else {
        panic!("frame has no velocity");
    };
    let vmax = v.iter().map(|v| v.length()).fold(0.0f32, f32::max);
    assert!(
        vmax > 0.5,
        "the water should move at 0.2 s (max |v| = {vmax})"
    );

    let json = dir.path().join("bench.json");
    output_ok(
        bin()
            .args(["bench", "--steps", "2", "--no-export", "--threads", "2"])
            .arg(&scene)
            .arg("--from-frame")
            .arg(&frame_file)
            .arg("--json")
            .arg(&json),
    );
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(
        report["particles"].as_u64(),
        Some(frame.positions.len() as u64),
        "the bench must run the frame's particles"
    );
    assert_eq!(report["steps"].as_u64(), Some(2));
    assert!(report["stages"]["neighbors"].as_f64().unwrap() > 0.0);
    // The collapsed column has other neighbourhoods than the initial lattice.
    let initial = dir.path().join("initial.json");
    output_ok(
        bin()
            .args(["bench", "--steps", "2", "--no-export", "--threads", "2"])
            .arg(&scene)
            .arg("--json")
            .arg(&initial),
    );
    let initial: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&initial).unwrap()).unwrap();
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
    };
    pcsph::export::ply::write_ply(&bare, &view, PlyEncoding::Binary).unwrap();
    let out = bin()
        .args(["bench", "--steps", "1", "--no-export"])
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
