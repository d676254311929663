//! `checkpoint.bin`: the solver state at the last written frame, so that `pcsph run --resume`
//! can continue a run that was interrupted (Ctrl-C, a killed job, a machine that went down).
//!
//! Layout (little-endian): the magic `PCSPHCK1`, a u32 header length, the header as JSON
//! ([`CheckpointHeader`]), then the particle arrays one after the other: positions and
//! velocities as 3 × f32, density and pressure as f32, ids as u32. The file is written
//! atomically after the frame's files and `run.json`, so it never names a frame that is not on
//! disk.
//!
//! Every run re-sorts its particles and rebuilds its neighbour lists right after writing a
//! checkpoint, and a resumed run does the same after loading it: so a resumed run goes on bit
//! for bit as the uninterrupted one.

use std::io::Write;
use std::path::Path;

use glam::Vec3A;
use serde::{Deserialize, Serialize};

use crate::sph::solver::{Counters, Particles, Solver};
use crate::{Error, Result};

const MAGIC: &[u8; 8] = b"PCSPHCK1";

/// What a checkpoint says about the run besides the particles.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CheckpointHeader {
    /// The last frame written (its files and its `run.json` record are on disk).
    pub frame: usize,
    /// Particles in the arrays.
    pub particles: usize,
    /// Particle spacing of the run (m): a resume at another spacing is refused.
    pub spacing: f32,
    /// Wall-clock seconds the run had taken.
    pub wall_s: f64,
    /// The solver's counters at that frame (time, steps, wall guard hits, removed particles,
    /// the Verlet lists' measured displacement), as top-level keys of the header.
    #[serde(flatten)]
    pub counters: Counters,
}

/// A checkpoint read back.
#[derive(Debug, Clone)]
pub struct Checkpoint {
    /// Run counters.
    pub header: CheckpointHeader,
    /// Particle state (positions, velocities, densities, pressures, ids).
    pub particles: Particles,
}

/// Bytes per particle in the file.
const PARTICLE_BYTES: usize = 12 + 12 + 4 + 4 + 4;

/// Write the solver's state after frame `frame` to `path`, atomically.
pub fn write(path: &Path, solver: &Solver, frame: usize, wall_s: f64) -> Result<()> {
    let ps = &solver.particles;
    let header = CheckpointHeader {
        frame,
        particles: ps.len(),
        spacing: solver.params.spacing,
        wall_s,
        counters: solver.counters(),
    };
    let json = serde_json::to_vec(&header).expect("header serialises");
    crate::export::io::write_atomic(path, |w| {
        w.write_all(MAGIC)?;
        w.write_all(&(json.len() as u32).to_le_bytes())?;
        w.write_all(&json)?;
        for a in [&ps.x, &ps.v] {
            for p in a.iter() {
                for c in p.to_array() {
                    w.write_all(&c.to_le_bytes())?;
                }
            }
        }
        for a in [&ps.rho, &ps.p] {
            for c in a.iter() {
                w.write_all(&c.to_le_bytes())?;
            }
        }
        for c in &ps.id {
            w.write_all(&c.to_le_bytes())?;
        }
        Ok(())
    })?;
    Ok(())
}

/// Read a checkpoint, refusing a file that is not one or is cut short.
pub fn read(path: &Path) -> Result<Checkpoint> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    let bad = |problem: String| {
        Error::input(
            path,
            "checkpoint",
            problem,
            "start the run afresh without --resume",
        )
    };
    if bytes.len() < 12 || &bytes[..8] != MAGIC {
        return Err(bad("not a pcsph checkpoint (no PCSPHCK1 magic)".into()));
    }
    let hlen = u32::from_le_bytes(bytes[8..12].try_into().expect("4 bytes")) as usize;
    let body = 12 + hlen;
    let header: CheckpointHeader = bytes
        .get(12..body)
        .and_then(|h| serde_json::from_slice(h).ok())
        .ok_or_else(|| bad("the header is not valid JSON".into()))?;
    let n = header.particles;
    if bytes.len() != body + n * PARTICLE_BYTES {
        return Err(bad(format!(
            "{} bytes for {n} particles; expected {}",
            bytes.len(),
            body + n * PARTICLE_BYTES
        )));
    }
    let mut at = body;
    let mut f32s = |count: usize| -> Vec<f32> {
        let v = bytes[at..at + 4 * count]
            .chunks_exact(4)
            .map(|c| f32::from_le_bytes(c.try_into().expect("4 bytes")))
            .collect();
        at += 4 * count;
        v
    };
    let vec3 = |f: Vec<f32>| -> Vec<Vec3A> {
        f.chunks_exact(3)
            .map(|c| Vec3A::new(c[0], c[1], c[2]))
            .collect()
    };
    let x = vec3(f32s(3 * n));
    let v = vec3(f32s(3 * n));
    let rho = f32s(n);
    let p = f32s(n);
    let id = f32s(n).into_iter().map(f32::to_bits).collect();
    let particles = Particles { x, v, rho, p, id };
    if particles
        .x
        .iter()
        .chain(&particles.v)
        .any(|a| !a.is_finite())
        || particles.rho.iter().any(|r| !(r.is_finite() && *r > 0.0))
    {
        return Err(bad("non-finite positions, velocities or densities".into()));
    }
    Ok(Checkpoint { header, particles })
}

/// Where a resumed run picks up.
#[derive(Debug)]
pub struct Resumed {
    /// `run.json` with the records of the frames after the checkpoint dropped.
    pub manifest: crate::export::manifest::RunManifest,
    /// The first frame still to write.
    pub next_frame: usize,
    /// Wall-clock seconds the run had taken before.
    pub wall_s: f64,
}

/// Continue the run in `out`: check that it was made from `setup` at its spacing, load
/// `checkpoint.bin` into `solver`, and remove what was written after the checkpoint (frame
/// files, their `run.json` records, `stats.csv` and `probes.csv` rows).
pub fn resume(out: &Path, setup: &crate::scene::Setup, solver: &mut Solver) -> Result<Resumed> {
    let afresh = "start the run afresh without --resume";
    let manifest_path = out.join("run.json");
    if !manifest_path.exists() {
        return Err(Error::input(
            out,
            "run.json",
            "no run to resume in this directory",
            afresh,
        ));
    }
    let mut manifest = crate::export::check::read_manifest(out)?;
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
    let cp_path = out.join("checkpoint.bin");
    if !cp_path.exists() {
        return Err(Error::input(
            out,
            "checkpoint.bin",
            "the run left no checkpoint (it was written by an older pcsph, or stopped before its first frame)",
            afresh,
        ));
    }
    let cp = read(&cp_path)?;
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
    manifest.status = "running".into();
    manifest.failure = None;
    remove_frames_after(out, h.frame)?;
    truncate_stats(&out.join("stats.csv"), h.counters.steps)?;
    if manifest.probes.is_some() {
        crate::probes::table::keep_rows_until(&out.join(crate::probes::FILE), h.counters.time)?;
    }
    solver.restore(cp.particles, h.counters);
    Ok(Resumed {
        manifest,
        next_frame: h.frame + 1,
        wall_s: h.wall_s,
    })
}

/// Delete `frame_NNNNN.*` files numbered above `last` in the frame directories.
fn remove_frames_after(out: &Path, last: usize) -> Result<()> {
    for sub in ["vtk", "ply", "pov", "png"] {
        let dir = out.join(sub);
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            let index = name
                .strip_prefix("frame_")
                .and_then(|r| r.split('.').next())
                .and_then(|n| n.parse::<usize>().ok());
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

    #[test]
    fn truncated_or_foreign_files_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("checkpoint.bin");
        std::fs::write(&path, b"PLY\n").unwrap();
        let e = read(&path).unwrap_err().to_string();
        assert!(e.contains("checkpoint.bin") && e.contains("magic"), "{e}");
        let header = br#"{"frame":1,"time":0.1,"steps":10,"particles":2,"spacing":0.1,"wall_guard_hits":0,"removed_particles":0,"wall_s":1.0,"verlet_per_step":null}"#;
        let mut b = MAGIC.to_vec();
        b.extend((header.len() as u32).to_le_bytes());
        b.extend(header);
        b.extend([0u8; PARTICLE_BYTES]);
        std::fs::write(&path, &b).unwrap();
        let e = read(&path).unwrap_err().to_string();
        assert!(e.contains("for 2 particles"), "{e}");
    }
}
