//! The run directory: the one owner of its layout ([`layout`]: folders, frame names, the
//! run's files), `run.json` read and written, a fresh start and a resume cut back to the
//! checkpoint ([`resume`]), and typed access to a finished run: its manifest, frame times,
//! each frame's particles and fields (read lazily, on request), and the checks of
//! `pcsph check` as functions, for a user's own integration tests.
//!
//! ```no_run
//! use pcsph::run_dir::RunDir;
//!
//! # fn main() -> pcsph::Result<()> {
//! let run = RunDir::open("out/my_shot")?;
//! run.check()?; // files, counts, times, NaN, mass, domain: as `pcsph check`
//! // The water front (largest x of any particle) passes the gauge at x = 6 m by t = 1.5 s ...
//! let t = run.first_time_past(0, 6.0)?.expect("the front never reached the gauge");
//! assert!(t <= 1.5, "front reached x = 6 m only at t = {t} s");
//! // ... and no particle is deeper than a tenth of the spacing inside the terrain.
//! let tol = 0.1 * run.manifest().spacing as f32;
//! for k in 0..run.len() {
//!     assert!(run.particles_in_solid(k, tol)?.is_empty(), "frame {k}: particles in the terrain");
//! }
//! # Ok(())
//! # }
//! ```

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use glam::Vec3A;

use crate::boundary::SignedDistance;
use crate::error::{Error, Result};
use crate::export::frame::ParticleFrame;
use crate::export::manifest::{FrameRecord, RunManifest, RunStatus};
use check::CheckReport;
use layout::{OutputFormat, RUN_JSON};

pub mod check;
pub mod layout;
pub mod resume;

/// Read and parse `run.json` of the run directory `dir`.
pub fn read_manifest(dir: &Path) -> Result<RunManifest> {
    let path = dir.join(RUN_JSON);
    let text = std::fs::read_to_string(&path).map_err(|e| match e.kind() {
        std::io::ErrorKind::NotFound => Error::input(
            &path,
            "",
            "no run.json: not a run directory",
            "give the directory that `pcsph run SCENE --out DIR` wrote",
        ),
        _ => Error::io(&path, e),
    })?;
    serde_json::from_str(&text).map_err(|e| {
        Error::input(
            &path,
            format!("line {} column {}", e.line(), e.column()),
            format!("not a valid run manifest: {e}"),
            "the run was cut off while writing run.json, or the file was edited: re-run",
        )
    })
}

/// Write `run.json` of `dir` atomically (a reader never sees a half-written manifest).
pub fn write_manifest(dir: &Path, manifest: &RunManifest) -> Result<()> {
    let text = serde_json::to_string_pretty(manifest).expect("manifest serialises");
    crate::export::io::write_bytes_atomic(&dir.join(RUN_JSON), text.as_bytes()).map(|_| ())
}

/// Read a particle frame by its extension (`.vtu` or `.ply`).
pub fn read_frame(path: &Path) -> Result<ParticleFrame> {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned());
    match name.as_deref().and_then(OutputFormat::of_particle_file) {
        Some(OutputFormat::Vtu) => crate::export::vtk_read::read_vtu(path),
        Some(_) => crate::export::ply::read_ply(path),
        None => Err(Error::input(
            path,
            "",
            "not a particle frame (.vtu or .ply)",
            "pass a .vtu or .ply file",
        )),
    }
}

/// The particle files (`.vtu`, `.ply`) a frame record lists, `.vtu` first.
pub fn particle_files(rec: &FrameRecord) -> impl Iterator<Item = &String> {
    [OutputFormat::Vtu, OutputFormat::Ply]
        .into_iter()
        .flat_map(move |fmt| {
            rec.files
                .iter()
                .filter(move |f| OutputFormat::of_listed_particle_file(f) == Some(fmt))
        })
}

/// An opened run directory.
pub struct RunDir {
    path: PathBuf,
    manifest: RunManifest,
    solid: OnceLock<Option<Box<dyn SignedDistance>>>,
}

impl std::fmt::Debug for RunDir {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RunDir")
            .field("path", &self.path)
            .field("frames", &self.manifest.frames.len())
            .field("status", &self.manifest.status)
            .finish()
    }
}

impl RunDir {
    /// Open a run directory: reads and parses `run.json` (nothing else yet).
    pub fn open(path: impl AsRef<Path>) -> Result<RunDir> {
        let path = path.as_ref().to_path_buf();
        let manifest = read_manifest(&path)?;
        Ok(RunDir {
            path,
            manifest,
            solid: OnceLock::new(),
        })
    }

    /// The directory.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// `run.json`.
    pub fn manifest(&self) -> &RunManifest {
        &self.manifest
    }

    /// Whether the run completed (`status == "completed"`).
    pub fn completed(&self) -> bool {
        self.manifest.status == RunStatus::Completed
    }

    /// Number of frames.
    pub fn len(&self) -> usize {
        self.manifest.frames.len()
    }

    /// Whether the run has no frames.
    pub fn is_empty(&self) -> bool {
        self.manifest.frames.is_empty()
    }

    /// Frame times (s), frame k at k / fps.
    pub fn times(&self) -> Vec<f64> {
        self.manifest.frames.iter().map(|f| f.time).collect()
    }

    /// The frame table row of frame `k`.
    pub fn record(&self, k: usize) -> Result<&FrameRecord> {
        self.manifest.frames.get(k).ok_or_else(|| {
            Error::input(
                self.path.join(RUN_JSON),
                format!("frame {k}"),
                format!("the run has {} frames", self.len()),
                format!("ask for a frame below {}", self.len()),
            )
        })
    }

    /// Read frame `k`'s particles and fields from its `.vtu` (or else its `.ply`).
    pub fn frame(&self, k: usize) -> Result<ParticleFrame> {
        let rec = self.record(k)?;
        let file = particle_files(rec).next().ok_or_else(|| {
            Error::input(
                self.path.join(RUN_JSON),
                format!("frames[{k}]"),
                "the frame has no .vtu or .ply file (only those carry particles)",
                "add \"vtu\" or \"ply\" to [output] formats and re-run",
            )
        })?;
        read_frame(&self.path.join(file))
    }

    /// The probe table (`probes.csv`: names, times, one column per probe), when the scene
    /// had `[[probe]]` gauges; None otherwise.
    pub fn probes(&self) -> Result<Option<crate::probes::ProbeTable>> {
        self.manifest
            .probes
            .as_ref()
            .map(|pm| crate::probes::ProbeTable::read(&self.path.join(&pm.file)))
            .transpose()
    }

    /// The checks of `pcsph check` (files, counts, times, NaN/inf, mass, domain, `.pvd`).
    pub fn check(&self) -> Result<CheckReport> {
        check::check_run(&self.path)
    }

    /// [`RunDir::check`], and also that no particle of any frame is deeper than `tol` inside
    /// the scene's solids.
    pub fn check_with_solids(&self, tol: f32) -> Result<CheckReport> {
        match self.solid()? {
            Some(s) => check::check_run_with_solid(&self.path, &|x| s.distance(x), tol),
            None => self.check(),
        }
    }

    /// The scene's solids (terrain, meshes, walls), rebuilt from the scene text stored in
    /// `run.json`. Relative DEM/mesh paths are resolved against the directory of the scene
    /// file as recorded (`scene_file`), so open the run from where it was started or use an
    /// absolute scene path. `None` when the scene has no solid.
    pub fn solid(&self) -> Result<Option<&dyn SignedDistance>> {
        if let Some(s) = self.solid.get() {
            return Ok(s.as_deref());
        }
        let setup =
            crate::scene::parse(Path::new(&self.manifest.scene_file), &self.manifest.scene)?;
        let s = crate::pipeline::build_solid(&setup)?;
        Ok(self.solid.get_or_init(|| s).as_deref())
    }

    /// Indices of frame `k`'s particles deeper than `tol` inside the scene's solids.
    pub fn particles_in_solid(&self, k: usize, tol: f32) -> Result<Vec<usize>> {
        let f = self.frame(k)?;
        Ok(match self.solid()? {
            Some(s) => check::particles_in_solid(&f.positions, &|x| s.distance(x), tol),
            None => Vec::new(),
        })
    }

    /// The water front of frame `k` along `axis` (0 = x, 1 = y, 2 = z): the largest
    /// coordinate of any particle (None for an empty frame).
    pub fn front_position(&self, k: usize, axis: usize) -> Result<Option<f32>> {
        Ok(front_position(&self.frame(k)?, axis))
    }

    /// Time of the first frame whose front along `axis` is past `gauge` (None if no frame's is).
    pub fn first_time_past(&self, axis: usize, gauge: f32) -> Result<Option<f64>> {
        for k in 0..self.len() {
            if front_position(&self.frame(k)?, axis).is_some_and(|x| x > gauge) {
                return Ok(Some(self.manifest.frames[k].time));
            }
        }
        Ok(None)
    }
}

/// The largest coordinate along `axis` of any particle of `frame` (None if it is empty).
pub fn front_position(frame: &ParticleFrame, axis: usize) -> Option<f32> {
    frame
        .positions
        .iter()
        .map(|p: &Vec3A| p[axis.min(2)])
        .fold(None, |m, x| Some(m.map_or(x, |m: f32| m.max(x))))
}
