//! Preparing a run directory for a run: a fresh run clears what an earlier run left; a resumed
//! run loads `checkpoint.bin` and cuts the directory back to it (frame files, their `run.json`
//! records, `stats.csv` and `probes.csv` rows after the checkpoint).

use std::path::Path;

use super::layout::{self, CHECKPOINT_BIN, RUN_FILES, RUN_JSON, STATS_CSV};
use crate::error::{Error, Result};
use crate::export::manifest::{RunManifest, RunStatus};
use crate::scene::Setup;
use crate::sph::solver::Solver;

/// Where a resumed run picks up.
#[derive(Debug)]
pub struct Resumed {
    /// `run.json` with the records of the frames after the checkpoint dropped.
    pub manifest: RunManifest,
    /// The first frame still to write.
    pub next_frame: usize,
    /// Wall-clock seconds the run had taken before.
    pub wall_s: f64,
}

/// Create `out` and remove the frame folders and run files an earlier run left in it.
pub fn start_fresh(out: &Path) -> Result<()> {
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
    for sub in layout::frame_dirs() {
        let d = out.join(sub);
        if d.exists() {
            std::fs::remove_dir_all(&d).map_err(|e| Error::io(&d, e))?;
        }
    }
    for f in RUN_FILES {
        let _ = std::fs::remove_file(out.join(f));
    }
    Ok(())
}

/// Continue the run in `out`: check that it was made from `setup` at its spacing, load
/// `checkpoint.bin` into `solver`, and remove what was written after the checkpoint (frame
/// files, their `run.json` records, `stats.csv` and `probes.csv` rows).
pub fn resume(out: &Path, setup: &Setup, solver: &mut Solver) -> Result<Resumed> {
    let afresh = "start the run afresh without --resume";
    let manifest_path = out.join(RUN_JSON);
    if !manifest_path.exists() {
        return Err(Error::input(
            out,
            RUN_JSON,
            "no run to resume in this directory",
            afresh,
        ));
    }
    let mut manifest = super::read_manifest(out)?;
    if manifest.scene != setup.text {
        return Err(Error::input(
            &manifest_path,
            "scene",
            format!(
                "the run was made from another scene text than {}",
                setup.path.display()
            ),
            format!(
                "resume with the scene file it was started from ({}), or {afresh}",
                manifest.scene_file
            ),
        ));
    }
    let cp_path = out.join(CHECKPOINT_BIN);
    if !cp_path.exists() {
        return Err(Error::input(
            out,
            CHECKPOINT_BIN,
            "the run left no checkpoint (it was written by an older pcsph, or stopped before its first frame)",
            afresh,
        ));
    }
    let cp = crate::checkpoint::read(&cp_path)?;
    let h = &cp.header;
    if h.spacing != setup.params.spacing {
        return Err(Error::input(
            &cp_path,
            "spacing",
            format!(
                "the run has spacing {} m, this one {} m",
                h.spacing, setup.params.spacing
            ),
            "give the same --spacing / --preview as the run was started with",
        ));
    }
    manifest.frames.retain(|f| f.index <= h.frame);
    if manifest.frames.last().map(|f| f.index) != Some(h.frame) {
        return Err(Error::input(
            &manifest_path,
            "frames",
            format!("has no record of the checkpoint's frame {}", h.frame),
            afresh,
        ));
    }
    manifest.status = RunStatus::Running;
    manifest.failure = None;
    remove_frames_after(out, h.frame)?;
    truncate_stats(&out.join(STATS_CSV), h.counters.steps)?;
    if manifest.probes.is_some() {
        crate::probes::table::keep_rows_until(&out.join(layout::PROBES_CSV), h.counters.time)?;
    }
    solver.restore(cp.particles, h.counters);
    Ok(Resumed {
        manifest,
        next_frame: h.frame + 1,
        wall_s: h.wall_s,
    })
}

/// Delete `frame_NNNNN.*` files numbered above `last` in the frame folders.
fn remove_frames_after(out: &Path, last: usize) -> Result<()> {
    for sub in layout::frame_dirs() {
        let Ok(entries) = std::fs::read_dir(out.join(sub)) else {
            continue;
        };
        for e in entries.flatten() {
            let index = layout::frame_index(&e.file_name().to_string_lossy());
            if index.is_some_and(|i| i > last) {
                std::fs::remove_file(e.path()).map_err(|err| Error::io(e.path(), err))?;
            }
        }
    }
    Ok(())
}

/// Keep the header and the rows of steps up to `steps` (a step is the first column).
fn truncate_stats(path: &Path, steps: u64) -> Result<()> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let mut kept = String::with_capacity(text.len());
    for (i, line) in text.lines().enumerate() {
        let step = line.split(',').next().and_then(|s| s.parse::<u64>().ok());
        if i == 0 || step.is_some_and(|s| s <= steps) {
            kept.push_str(line);
            kept.push('\n');
        }
    }
    crate::export::io::write_bytes_atomic(path, kept.as_bytes())?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A directory with frames 0..=3 of every format's folder, a run file and a user's file.
    fn run_dir_with_frames() -> tempfile::TempDir {
        let dir = tempfile::tempdir().unwrap();
        for f in layout::OutputFormat::ALL {
            std::fs::create_dir_all(dir.path().join(f.dir())).unwrap();
            for k in 0..4 {
                std::fs::write(dir.path().join(layout::frame_file(f, k)), "x").unwrap();
            }
        }
        std::fs::write(dir.path().join(STATS_CSV), "step\n").unwrap();
        std::fs::write(dir.path().join("notes.txt"), "mine").unwrap();
        dir
    }

    fn frames_in(dir: &Path, sub: &str) -> usize {
        std::fs::read_dir(dir.join(sub)).map_or(0, |r| r.count())
    }

    #[test]
    fn a_fresh_start_clears_every_frame_folder_surfaces_included_and_keeps_other_files() {
        let dir = run_dir_with_frames();
        start_fresh(dir.path()).unwrap();
        for sub in layout::frame_dirs() {
            assert!(!dir.path().join(sub).exists(), "{sub}/ left behind");
        }
        assert!(layout::frame_dirs().contains(&"surface"));
        assert!(!dir.path().join(STATS_CSV).exists());
        assert!(dir.path().join("notes.txt").exists());
    }

    #[test]
    fn a_resume_prunes_every_folders_frames_after_the_checkpoint() {
        let dir = run_dir_with_frames();
        remove_frames_after(dir.path(), 1).unwrap();
        // surface/ holds three formats' files per frame, the others one.
        for sub in layout::frame_dirs() {
            let per_frame = layout::OutputFormat::ALL
                .iter()
                .filter(|f| f.dir() == sub)
                .count();
            assert_eq!(frames_in(dir.path(), sub), 2 * per_frame, "{sub}/");
        }
    }
}
