//! Ctrl-C during `pcsph run`: the run stops between steps with exit code 130, `run.json` says
//! `interrupted`, and every frame written so far is complete (`pcsph check` passes).
//! `pcsph run --resume` then continues it from `checkpoint.bin` to the same result as a run
//! that was never stopped.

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

    // Resume to 0.4 s and compare with a run that was never stopped.
    let stopped_at = frames.len() - 1;
    let until = ["--until", "0.4"];
    let resumed = run_ok(
        bin()
            .args(["run", "-q", "--resume", "--out"])
            .arg(&run)
            .args(until)
            .arg(&scene),
    );
    assert!(
        resumed.is_empty() || !resumed.contains("error"),
        "{resumed}"
    );
    let whole = dir.path().join("whole");
    run_ok(
        bin()
            .args(["run", "-q", "--out"])
            .arg(&whole)
            .args(until)
            .arg(&scene),
    );
    let (a, b) = (manifest_of(&run), manifest_of(&whole));
    assert_eq!(a["status"], "completed");
    assert_eq!(a["steps"], b["steps"]);
    let (fa, fb) = (
        a["frames"].as_array().unwrap(),
        b["frames"].as_array().unwrap(),
    );
    assert_eq!(fa.len(), 21, "frames 0..=20 at 50 fps");
    assert_eq!(fa.len(), fb.len());
    // Bit for bit, before and after the checkpoint: the records and the frame files.
    for (x, y) in fa.iter().zip(fb) {
        let mut x = x.clone();
        x["wall_s"] = y["wall_s"].clone();
        assert_eq!(&x, y, "frame record");
        let ply = format!("ply/frame_{:05}.ply", x["index"].as_u64().unwrap());
        let same =
            std::fs::read(run.join(&ply)).unwrap() == std::fs::read(whole.join(&ply)).unwrap();
        assert!(same, "{ply} differs (stopped after frame {stopped_at})");
    }
    assert!(
        stopped_at < 20,
        "the resume wrote frames {}..=20",
        stopped_at + 1
    );
    let stats_of = |r: &Path| std::fs::read_to_string(r.join("stats.csv")).unwrap();
    assert_eq!(stats_of(&run), stats_of(&whole), "stats.csv");
    // One stats row per step, in order; the collection lists every frame once.
    let stats = std::fs::read_to_string(run.join("stats.csv")).unwrap();
    let steps: Vec<u64> = stats
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    assert_eq!(steps, (1..=steps.len() as u64).collect::<Vec<_>>());
    assert_eq!(steps.len() as u64, a["steps"].as_u64().unwrap());
    let pvd = std::fs::read_to_string(run.join("frames.pvd")).unwrap();
    assert_eq!(pvd.matches("<DataSet").count(), 21);
    let check = bin().arg("check").arg(&run).output().unwrap();
    assert!(
        check.status.success(),
        "{}",
        String::from_utf8_lossy(&check.stderr)
    );
}

fn manifest_of(run: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(run.join("run.json")).unwrap()).unwrap()
}

fn run_ok(cmd: &mut Command) -> String {
    let out = cmd.output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "{err}");
    err
}

#[test]
fn resume_refuses_another_scene_spacing_or_a_missing_run_with_exit_1() {
    let dir = tempfile::tempdir().unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let scene = root.join("scenes/dambreak2d.toml");
    let run = dir.path().join("run");
    let refused = |args: &[&str], scene: &Path, says: &[&str]| {
        let out = bin()
            .args(["run", "-q", "--resume", "--out"])
            .arg(&run)
            .args(args)
            .arg(scene)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{err}");
        for s in says {
            assert!(err.contains(s), "{s:?} not in {err}");
        }
        assert!(err.contains("Fix:"), "{err}");
    };
    refused(&[], &scene, &["run.json", "no run to resume"]);
    run_ok(
        bin()
            .args(["run", "-q", "--until", "0.04", "--out"])
            .arg(&run)
            .arg(&scene),
    );
    refused(
        &[],
        &root.join("scenes/hydrostatic2d.toml"),
        &["run.json", "another scene"],
    );
    refused(
        &["--spacing", "0.025"],
        &scene,
        &["checkpoint.bin", "spacing"],
    );
    // The refused resumes changed nothing: the run still checks and resumes.
    run_ok(
        bin()
            .args(["run", "-q", "--resume", "--until", "0.06", "--out"])
            .arg(&run)
            .arg(&scene),
    );
    assert_eq!(manifest_of(&run)["frames"].as_array().unwrap().len(), 4);
}
