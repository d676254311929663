//! Ctrl-C during `pcsph run`: the run stops between steps with exit code 130, `run.json` says
//! `interrupted`, and every frame written so far is complete (`pcsph check` passes).
//! `pcsph run --resume` then continues it from `checkpoint.bin` to the same result as a run
//! that was never stopped.

use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

mod common;
use common::pcsph as bin;

fn frames_written(run: &Path) -> usize {
    std::fs::read_to_string(run.join("run.json"))
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .and_then(|m| m["frames"].as_array().map(|f| f.len()))
        .unwrap_or(0)
}

/// The 2D dam break (0.9 s, 46 frames, ~20 s on 2 threads) started into `run`, once it has
/// written `frames` frames.
fn dambreak_running(run: &Path, frames: usize) -> Child {
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/dambreak2d.toml");
    let mut child = bin()
        .args(["run", "-q", "--threads", "2", "--out"])
        .arg(run)
        .arg(&scene)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while frames_written(run) < frames {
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
    child
}

fn signal(child: &Child, sig: &str) {
    let kill = Command::new("kill")
        .args([sig, &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
}

#[test]
fn sigint_stops_the_run_cleanly_with_complete_frames() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/dambreak2d.toml");
    let child = dambreak_running(&run, 3);
    signal(&child, "-INT");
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

fn check(run: &Path) -> (Option<i32>, String) {
    let o = bin().arg("check").arg(run).output().unwrap();
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    (o.status.code(), text)
}

#[test]
fn a_second_run_or_resume_into_a_live_run_directory_is_refused_naming_its_pid() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/dambreak2d.toml");
    let mut child = dambreak_running(&run, 1);
    let pid = child.id();
    let (code, text) = check(&run);
    assert_eq!(code, Some(0), "{text}");
    assert!(text.contains(&format!("ok (running, pid {pid}")), "{text}");
    for extra in [&["--preview", "--until", "0.04"][..], &["--resume"][..]] {
        let o = bin()
            .args(["run", "-q", "--out"])
            .arg(&run)
            .args(extra)
            .arg(&scene)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{extra:?}: {err}");
        for want in [
            &format!("pid {pid}"),
            "another pcsph run",
            "run.lock",
            "Fix:",
        ] {
            assert!(err.contains(want), "{extra:?}: {want:?} not in {err}");
        }
    }
    assert!(child.try_wait().unwrap().is_none(), "the first run goes on");
    signal(&child, "-KILL");
    child.wait().unwrap();
    // The lock died with its process: a new run into the directory starts afresh.
    run_ok(
        bin()
            .args(["run", "-q", "--preview", "--until", "0.04", "--out"])
            .arg(&run)
            .arg(&scene),
    );
    let (code, text) = check(&run);
    assert_eq!(code, Some(0), "{text}");
    assert!(text.contains("ok (completed)"), "{text}");
    assert_eq!(frames_written(&run), 3);
}

#[test]
fn early_stop_leaves_only_whole_frames_and_a_valid_pvd() {
    // A run killed outright (SIGKILL: no handler runs, run.json stays "running").
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    let mut child = dambreak_running(&run, 3);
    signal(&child, "-KILL");
    child.wait().unwrap();
    let m = manifest_of(&run);
    assert_eq!(m["status"], "running");
    let frames = m["frames"].as_array().unwrap();
    let last = frames.len() - 1;
    assert!(
        frames.len() >= 3 && frames.len() < 46,
        "{} frames",
        frames.len()
    );
    let (code, text) = check(&run);
    assert_eq!(code, Some(0), "{text}");
    assert!(!text.contains(": ok ("), "{text}");
    let t_last = frames[last]["time"].as_f64().unwrap();
    for want in [
        "incomplete".to_string(),
        "killed or crashed".into(),
        format!("last whole frame: {last} at t = {t_last} s"),
        "--resume".into(),
    ] {
        assert!(text.contains(&want), "{want:?} not in {text}");
    }
    // Every listed frame reads back whole (the check read each .vtu and .ply); frames.pvd lists
    // them, plus at most the one being written when the process died.
    let pvd = pcsph::export::pvd::read_pvd(&run.join("frames.pvd")).unwrap();
    assert!(
        pvd.len() == frames.len() || pvd.len() == frames.len() + 1,
        "{} datasets, {} frames",
        pvd.len(),
        frames.len()
    );
    for (e, f) in pvd.iter().zip(frames) {
        assert_eq!(e.time, f["time"].as_f64().unwrap());
        let files = f["files"].as_array().unwrap();
        assert!(files.iter().any(|x| x == e.file.as_str()), "{}", e.file);
    }
    // The dead run's directory takes a resume, which completes it.
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/dambreak2d.toml");
    run_ok(
        bin()
            .args(["run", "-q", "--resume", "--until", "0.2", "--out"])
            .arg(&run)
            .arg(&scene),
    );
    let (code, text) = check(&run);
    assert_eq!(code, Some(0), "{text}");
    assert!(text.contains("ok (completed)"), "{text}");
    assert_eq!(frames_written(&run), 11);
}
