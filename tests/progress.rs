//! A run reports its frames through the library's `Progress` trait (no terminal code in the
//! library): every frame once, in order, with the frame time and step count run.json records,
//! from the resumed frame on after `--resume`; the command line turns the reports into a line
//! every tenth of the run when stderr is not a terminal, and into nothing with `--quiet`.

use std::path::{Path, PathBuf};
use std::process::Command;

use pcsph::pipeline::{run_with_progress, RunOptions};
use pcsph::progress::Progress;
use pcsph::scene;

/// Every call a run makes, in order.
#[derive(Default)]
struct Recorded(Vec<String>);

impl Progress for Recorded {
    fn start(&mut self, total: usize) {
        self.0.push(format!("start {total}"));
    }
    fn update(&mut self, done: usize, status: &str) {
        self.0.push(format!("{done}: {status}"));
    }
    fn finish(&mut self) {
        self.0.push("finish".into());
    }
}

fn tank_scene() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/hydrostatic2d.toml")
}

/// The calls a run of frames `first..=last` should make: at 50 fps and dt = 2e-4 s a frame is
/// 100 steps.
fn expected(total: usize, first: usize, last: usize) -> Vec<String> {
    let mut v = vec![format!("start {total}")];
    for k in first..=last {
        v.push(format!(
            "{k}: t = {:.3} s, step {}",
            k as f64 / 50.0,
            100 * k
        ));
    }
    v.push("finish".into());
    v
}

#[test]
fn a_run_reports_each_frame_once_in_order_and_a_resume_from_its_checkpoint() {
    let setup = scene::load(&tank_scene()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let opts = |until: f64, resume: bool| RunOptions {
        out: Some(dir.path().join("tank")),
        until: Some(until),
        resume,
        cache_dir: Some(dir.path().join("cache")),
        ..Default::default()
    };
    let mut first = Recorded::default();
    let m = run_with_progress(&setup, &opts(0.06, false), &mut first).unwrap();
    assert_eq!(first.0, expected(3, 0, 3));
    assert_eq!(m.frames.last().map(|f| f.steps), Some(300));
    let mut resumed = Recorded::default();
    let m = run_with_progress(&setup, &opts(0.1, true), &mut resumed).unwrap();
    assert_eq!(resumed.0, expected(5, 4, 5));
    assert_eq!(m.frames.len(), 6);
}

fn frame_lines(stderr: &[u8]) -> Vec<String> {
    String::from_utf8_lossy(stderr)
        .lines()
        .filter(|l| l.starts_with("frame "))
        .map(str::to_string)
        .collect()
}

#[test]
fn the_command_line_prints_a_line_every_tenth_off_a_terminal_and_none_when_quiet() {
    let dir = tempfile::tempdir().unwrap();
    let run = |quiet: bool| {
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_pcsph"));
        cmd.args(["run", "--until", "0.4", "--out"])
            .arg(dir.path().join(if quiet { "q" } else { "loud" }))
            .arg(tank_scene())
            .env("PCSPH_CACHE_DIR", dir.path().join("cache"));
        if quiet {
            cmd.arg("--quiet");
        }
        let out = cmd.output().unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        frame_lines(&out.stderr)
    };
    // 20 frames: frame 0, then the first frame of each new tenth (2, 4, .., 20).
    let lines = run(false);
    let shown: Vec<&str> = lines.iter().map(|l| l.split(' ').nth(1).unwrap()).collect();
    assert_eq!(
        shown,
        [
            "0/20", "2/20", "4/20", "6/20", "8/20", "10/20", "12/20", "14/20", "16/20", "18/20",
            "20/20"
        ]
    );
    assert_eq!(lines[10], "frame 20/20 t = 0.400 s, step 2000");
    assert!(run(true).is_empty());
}
