//! `checkpoint.bin`: the solver state at the last written frame, so that `pcsph run --resume`
//! can continue a run that was interrupted (Ctrl-C, a killed job, a machine that went down).
//!
//! Layout (little-endian): the magic `PCSPHCK1`, a u32 header length, the header as JSON
//! ([`CheckpointHeader`]), then the particle arrays one after the other: positions and
//! velocities as 3 × f32, density and pressure as f32, ids as u32. The file is written
//! atomically after the frame's files and `run.json`, so it never names a frame that is not on
//! disk.
//!
//! This module encodes and decodes the file only; [`crate::run_dir::resume`] cuts a run
//! directory back to its checkpoint.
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
