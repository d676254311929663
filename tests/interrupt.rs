//! Ctrl-C during `pcsph run`: the run stops between steps with exit code 130, `run.json` says
//! `interrupted`, and every frame written so far is complete (`pcsph check` passes).

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_pcsph"))
}

fn frames_written(run: &Path) -> usize {
    std::fs::read_to_string(run.join("run.json"))
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .and_then(|m| m["frames"].as_array().map(|f| f.len()))
        .unwrap_or(0)
}

#[test]
fn sigint_stops_the_run_cleanly_with_complete_frames() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/dambreak2d.toml");
    let mut child = bin()
        .args(["run", "-q", "--threads", "2", "--out"])
        .arg(&run)
        .arg(&scene)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while frames_written(&run) < 3 {
        assert!(
            t0.elapsed() < Duration::from_secs(120),
            "no frames after 2 minutes"
        );
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended too early"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{err}");
    assert!(err.contains("interrupted at step"), "{err}");

    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("run.json")).unwrap()).unwrap();
    assert_eq!(manifest["status"], "interrupted");
    let frames = manifest["frames"].as_array().unwrap();
    let scene_end_frames = 46; // 0.9 s at 50 fps, frame 0 included
    assert!(
        frames.len() >= 3 && frames.len() < scene_end_frames,
        "{} frames",
        frames.len()
    );
    // Every listed file exists and reads back; no frame beyond the table was left behind.
    let check = bin().arg("check").arg(&run).output().unwrap();
    assert!(
        check.status.success(),
        "{}",
        String::from_utf8_lossy(&check.stderr)
    );
    assert!(String::from_utf8_lossy(&check.stdout).contains("interrupted"));
    let plys = std::fs::read_dir(run.join("ply")).unwrap().count();
    assert_eq!(plys, frames.len(), "PLY files vs frames in run.json");
}
