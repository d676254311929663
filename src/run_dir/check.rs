//! `pcsph check`: re-read a run directory with the project's own readers and check it.
//!
//! Checks: `run.json` parses; frames are numbered 0, 1, 2, ... and frame k is at k / fps;
//! every file a frame lists exists and parses (`.vtu`, `.ply` fully; `.inc` declares `Fluid`
//! with the right particle count and is complete; `.png` decodes); each format in the
//! manifest has a file for every frame; particle counts and times in the files agree with
//! `run.json`; the manifest's fields are present; no NaN/inf; count × particle mass equals the
//! recorded total mass, which is conserved unless particles left through open sides; particles
//! lie inside the domain; `frames.pvd` lists exactly the `.vtu` frames with the right times;
//! `probes.csv`, when run.json lists it, has the listed columns, increasing times, finite
//! values and the rows its interval calls for up to the run's time.
//! Solids need the boundary, which this module does not know: [`check_run_with_solid`] takes a
//! signed-distance closure.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use glam::Vec3A;
use rayon::prelude::*;

use crate::export::frame::ParticleFrame;
use crate::export::manifest::{FrameRecord, RunManifest, RunStatus};
use crate::export::pvd::read_pvd;
use crate::run_dir::layout::{self, OutputFormat, FRAMES_PVD, RUN_JSON};
use crate::run_dir::{read_frame, read_manifest};
use crate::{Error, Result};

/// What a successful check found.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckReport {
    /// The run directory.
    pub dir: PathBuf,
    /// Frames in `run.json`.
    pub frames: usize,
    /// Files read and checked.
    pub files: usize,
    /// Bytes in those files.
    pub bytes: u64,
    /// Formats written.
    pub formats: Vec<OutputFormat>,
    /// Particles in the first and the last frame.
    pub particles: (usize, usize),
    /// Time of the last frame (s).
    pub last_time: f64,
    /// Largest relative deviation of a frame's total mass from frame 0's.
    pub mass_drift: f64,
    /// Volume per particle Σ(m/ρ)/N against frame 0's, from `run.json`: (the largest
    /// deviation, signed, its frame time, the last frame's); None without frames.
    pub volume_per_particle: Option<(f64, f64, f64)>,
    /// `run.json` status.
    pub status: RunStatus,
    /// The process writing the run, when `run.json` says `running` and one holds `run.lock`.
    pub live: Option<crate::run_lock::Holder>,
    /// `run.json` says `running` but no process holds `run.lock`: the run was killed or
    /// crashed. Its frames up to the last one listed are whole.
    pub died: bool,
    /// With a solid: the deepest particle inside it over all frames (m, ≥ 0; 0 when none is
    /// inside), with the frame time.
    pub deepest_in_solid: Option<(f32, f64)>,
    /// Rows of `probes.csv` (None: the run has no probes).
    pub probe_rows: Option<usize>,
    /// Things worth knowing that are not errors (stray files, removed particles).
    pub warnings: Vec<String>,
}

impl std::fmt::Display for CheckReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let dir = self.dir.display();
        match &self.live {
            _ if self.died => {
                writeln!(
                    f,
                    "{dir}: incomplete (run.json says running, but no process holds {}: the run \
                     was killed or crashed)",
                    crate::run_lock::LOCK_FILE
                )?;
                match self.frames.checked_sub(1) {
                    Some(k) => writeln!(
                        f,
                        "  last whole frame: {k} at t = {} s; `pcsph run SCENE --out {dir} \
                         --resume` goes on from it",
                        self.last_time
                    )?,
                    None => writeln!(f, "  no whole frame")?,
                }
            }
            Some(holder) => writeln!(f, "{dir}: ok (running, {holder})")?,
            None => writeln!(f, "{dir}: ok ({})", self.status)?,
        }
        writeln!(
            f,
            "  {} frames up to t = {} s, formats {}",
            self.frames,
            self.last_time,
            self.formats
                .iter()
                .map(|f| f.name())
                .collect::<Vec<_>>()
                .join(", ")
        )?;
        writeln!(
            f,
            "  {} files, {:.1} MB read back; particles {} → {}; mass drift {:.2e}",
            self.files,
            self.bytes as f64 / 1e6,
            self.particles.0,
            self.particles.1,
            self.mass_drift
        )?;
        if let Some((peak, t, end)) = self.volume_per_particle {
            writeln!(
                f,
                "  volume per particle: peak {:+.2} % (t = {t} s), end {:+.2} %",
                100.0 * peak,
                100.0 * end
            )?;
        }
        if let Some((d, t)) = self.deepest_in_solid {
            writeln!(
                f,
                "  deepest particle inside a solid: {d:.3e} m (t = {t} s)"
            )?;
        }
        if let Some(rows) = self.probe_rows {
            writeln!(f, "  probes.csv: {rows} rows")?;
        }
        for w in &self.warnings {
            writeln!(f, "  warning: {w}")?;
        }
        Ok(())
    }
}

/// Indices of the particles deeper than `tol` inside a solid (`sdf` negative in solid).
pub fn particles_in_solid(
    positions: &[Vec3A],
    sdf: &(dyn Fn(Vec3A) -> f32 + Sync),
    tol: f32,
) -> Vec<usize> {
    deeper_than(&signed_distances(positions, sdf), tol)
}

/// `sdf` at every position (exact SDFs of terrains and meshes are costly: evaluate once).
fn signed_distances(positions: &[Vec3A], sdf: &(dyn Fn(Vec3A) -> f32 + Sync)) -> Vec<f32> {
    positions.par_iter().map(|&p| sdf(p)).collect()
}

/// Indices whose signed distance is below `-tol`.
fn deeper_than(dist: &[f32], tol: f32) -> Vec<usize> {
    (0..dist.len()).filter(|&i| dist[i] < -tol).collect()
}

/// Check a run directory (see the module docs). On any problem: an input error listing every
/// problem found, each naming its file.
pub fn check_run(dir: &Path) -> Result<CheckReport> {
    check_impl(dir, None)
}

/// [`check_run`], and also that no particle is deeper than `tol` inside a solid of the
/// signed distance `sdf` (negative in solid).
pub fn check_run_with_solid(
    dir: &Path,
    sdf: &(dyn Fn(Vec3A) -> f32 + Sync),
    tol: f32,
) -> Result<CheckReport> {
    check_impl(dir, Some((sdf, tol)))
}

struct Ctx<'a> {
    dir: &'a Path,
    m: &'a RunManifest,
    problems: Vec<String>,
    report: CheckReport,
}

impl Ctx<'_> {
    fn problem(
        &mut self,
        file: &Path,
        place: impl std::fmt::Display,
        what: impl std::fmt::Display,
        fix: &str,
    ) {
        self.problems
            .push(Error::input(file, place, what, fix).to_string());
    }

    /// Check a particle frame read from `path` against its record.
    fn particles(
        &mut self,
        path: &Path,
        rec: &FrameRecord,
        f: &ParticleFrame,
        solid: Option<(&(dyn Fn(Vec3A) -> f32 + Sync), f32)>,
    ) {
        let fix = "the file is inconsistent with run.json: re-run the simulation";
        if f.positions.len() != rec.particles {
            self.problem(
                path,
                "",
                format!(
                    "{} particles, run.json says {}",
                    f.positions.len(),
                    rec.particles
                ),
                fix,
            );
        }
        if let Some(t) = f.time {
            if t != rec.time {
                self.problem(
                    path,
                    "TimeValue",
                    format!("time {t}, run.json says {}", rec.time),
                    fix,
                );
            }
        }
        for name in &self.m.fields {
            match f.field(name.name()) {
                None => self.problem(
                    path,
                    format!("field {name}"),
                    "missing (run.json lists it)",
                    fix,
                ),
                Some(v) if v.len() != f.positions.len() => self.problem(
                    path,
                    format!("field {name}"),
                    format!("{} values for {} particles", v.len(), f.positions.len()),
                    fix,
                ),
                Some(_) => {}
            }
        }
        if let Some(i) = f.positions.iter().position(|p| !p.is_finite()) {
            self.problem(
                path,
                format!("particle {i}"),
                format!("position {:?} is not finite", f.positions[i]),
                "the simulation produced NaN/inf: see run.json failure",
            );
        }
        for (name, v) in &f.fields {
            if let Some(i) = v.first_non_finite() {
                self.problem(
                    path,
                    format!("field {name}, particle {i}"),
                    "value is NaN or infinite",
                    "the simulation produced NaN/inf: see run.json failure",
                );
            }
        }
        let lo = Vec3A::from(self.m.domain_min.map(|x| x as f32));
        let hi = Vec3A::from(self.m.domain_max.map(|x| x as f32));
        let tol = 1e-4 * (hi - lo).max_element().max(0.0) + 1e-6;
        if let Some(i) = f
            .positions
            .iter()
            .position(|p| p.is_finite() && (p.cmplt(lo - tol).any() || p.cmpgt(hi + tol).any()))
        {
            self.problem(
                path,
                format!("particle {i}"),
                format!(
                    "position {:?} is outside the domain {lo:?}..{hi:?}",
                    f.positions[i]
                ),
                "particles must stay in the domain: check the walls / open sides",
            );
        }
        if let Some((sdf, tol)) = solid {
            let dist = signed_distances(&f.positions, sdf);
            let deepest = dist.iter().fold(0.0f32, |m, &d| m.max(-d));
            let best = self.report.deepest_in_solid.get_or_insert((0.0, rec.time));
            if deepest > best.0 {
                *best = (deepest, rec.time);
            }
            let inside = deeper_than(&dist, tol);
            if let Some(&i) = inside.first() {
                self.problem(
                    path,
                    format!("particle {i}"),
                    format!(
                        "{} particles inside a solid (first at {:?}, distance {})",
                        inside.len(),
                        f.positions[i],
                        dist[i]
                    ),
                    "particles entered a wall: check the boundary and the time step",
                );
            }
        }
    }

    /// Check a surface mesh file: complete (a `.vtp` closes its `VTKFile`, an `.obj` ends with
    /// a face line, a `.ply` has its header).
    fn surface_file(&mut self, path: &Path) {
        let fix = "the surface file is damaged: export it again (pcsph export RUN --formats ...)";
        let Ok(bytes) = std::fs::read(path) else {
            return self.problem(path, "", "not readable", fix);
        };
        let tail = String::from_utf8_lossy(&bytes[bytes.len().saturating_sub(64)..]).into_owned();
        let whole = match path.extension().and_then(|e| e.to_str()) {
            Some("vtp") => tail.ends_with("</VTKFile>\n"),
            Some("obj") => tail.ends_with('\n') && bytes.starts_with(b"# pcsph"),
            Some("ply") => {
                bytes.starts_with(b"ply\n") && bytes.windows(11).any(|w| w == b"end_header\n")
            }
            _ => true,
        };
        if !whole {
            self.problem(path, "", "incomplete or not a pcsph surface file", fix);
        }
    }

    /// Check a `.inc` file: complete, declares `Fluid` and the particle count.
    fn pov_inc(&mut self, path: &Path, rec: &FrameRecord) {
        let fix = "the include is damaged: re-run the simulation";
        let Ok(text) = std::fs::read_to_string(path) else {
            return self.problem(path, "", "not readable as text", fix);
        };
        let count = text
            .split("#declare FluidCount = ")
            .nth(1)
            .and_then(|s| s.split(';').next())
            .and_then(|s| s.trim().parse::<usize>().ok());
        if count != Some(rec.particles) {
            self.problem(
                path,
                "FluidCount",
                format!("{count:?}, run.json says {} particles", rec.particles),
                fix,
            );
        }
        let opens = text.bytes().filter(|&b| b == b'{').count();
        let closes = text.bytes().filter(|&b| b == b'}').count();
        if !text.contains("#declare Fluid = ") || opens != closes || !text.ends_with('\n') {
            self.problem(
                path,
                "",
                "incomplete: no Fluid declaration or unbalanced braces (truncated)",
                fix,
            );
        }
    }
}

/// (peak signed deviation, its time, last deviation) of Σ(m/ρ)/N against the first frame.
fn volume_per_particle(frames: &[FrameRecord]) -> Option<(f64, f64, f64)> {
    let per = |f: &FrameRecord| f.total_volume / f.particles.max(1) as f64;
    let v0 = per(frames.first()?);
    let dev = |f: &FrameRecord| per(f) / v0 - 1.0;
    let peak = frames.iter().fold((0.0, 0.0), |(p, t), f| {
        if dev(f).abs() > f64::abs(p) {
            (dev(f), f.time)
        } else {
            (p, t)
        }
    });
    Some((peak.0, peak.1, dev(frames.last()?)))
}

fn check_impl(
    dir: &Path,
    solid: Option<(&(dyn Fn(Vec3A) -> f32 + Sync), f32)>,
) -> Result<CheckReport> {
    let m = read_manifest(dir)?;
    if !(m.fps.is_finite() && m.fps > 0.0) {
        return Err(Error::input(
            dir.join(RUN_JSON),
            "fps",
            format!("{} is not a positive rate", m.fps),
            "re-run",
        ));
    }
    let mut c = Ctx {
        dir,
        m: &m,
        problems: Vec::new(),
        report: CheckReport {
            dir: dir.to_path_buf(),
            frames: m.frames.len(),
            files: 0,
            bytes: 0,
            formats: m.formats.clone(),
            particles: (
                m.frames.first().map_or(0, |f| f.particles),
                m.frames.last().map_or(0, |f| f.particles),
            ),
            last_time: m.frames.last().map_or(0.0, |f| f.time),
            mass_drift: 0.0,
            volume_per_particle: volume_per_particle(&m.frames),
            status: m.status,
            live: None,
            died: false,
            deepest_in_solid: None,
            probe_rows: None,
            warnings: Vec::new(),
        },
    };
    if m.status == RunStatus::Running {
        c.report.live = crate::run_lock::live_holder(dir)?;
        c.report.died = c.report.live.is_none();
    }
    for (k, rec) in m.frames.iter().enumerate() {
        c.frame_record(k, rec);
        c.frame_files(k, rec, solid);
    }
    if m.removed_particles > 0 {
        c.report.warnings.push(format!(
            "{} particles left through open sides",
            m.removed_particles
        ));
    }
    check_pvd(&mut c);
    stray_frames(&mut c);
    check_probes(&mut c);
    c.into_result()
}

impl Ctx<'_> {
    /// Frame `k`'s row of the frame table: its index and time, its mass against its
    /// particle count and frame 0's, and a file for every per-frame format that is on.
    fn frame_record(&mut self, k: usize, rec: &FrameRecord) {
        let (m, run_json) = (self.m, self.dir.join(RUN_JSON));
        let place = format!("frames[{k}]");
        let fix = "run.json is inconsistent: re-run the simulation";
        if rec.index != k {
            self.problem(
                &run_json,
                &place,
                format!(
                    "index {}, expected {k} (frames are numbered from 0 without gaps)",
                    rec.index
                ),
                fix,
            );
        }
        let want = rec.index as f64 / m.fps;
        if (rec.time - want).abs() > 1e-9 * want.abs().max(1.0) {
            self.problem(
                &run_json,
                &place,
                format!("time {} s, expected index / fps = {want} s", rec.time),
                fix,
            );
        }
        let mass = rec.particles as f64 * m.particle_mass;
        if (mass - rec.total_mass).abs() > 1e-6 * mass.abs().max(1e-30) {
            self.problem(
                &run_json,
                &place,
                format!(
                    "total mass {} kg, but {} particles × {} kg = {mass} kg",
                    rec.total_mass, rec.particles, m.particle_mass
                ),
                fix,
            );
        }
        if let Some(m0) = m.frames.first().map(|f| f.total_mass) {
            let drift = (rec.total_mass - m0).abs() / m0.abs().max(1e-30);
            self.report.mass_drift = self.report.mass_drift.max(drift);
            if m.removed_particles == 0 && drift > 1e-9 {
                self.problem(&run_json, &place, format!("total mass {} kg differs from frame 0's {m0} kg, and no particles were removed", rec.total_mass), "mass must be conserved: this is a solver bug");
            }
        }
        for &fmt in &m.formats {
            if fmt == OutputFormat::Png && m.dim != 2 {
                continue;
            }
            let rel = layout::frame_file(fmt, rec.index);
            if !rec.files.contains(&rel) {
                self.problem(
                    &run_json,
                    &place,
                    format!("format {fmt} is on but the frame lists no {rel}"),
                    fix,
                );
            }
        }
    }

    /// Every file frame `k` lists: there, and whole by its kind's reader.
    fn frame_files(
        &mut self,
        k: usize,
        rec: &FrameRecord,
        solid: Option<(&(dyn Fn(Vec3A) -> f32 + Sync), f32)>,
    ) {
        for rel in &rec.files {
            let path = self.dir.join(rel);
            let Ok(md) = std::fs::metadata(&path) else {
                self.problem(
                    &path,
                    "",
                    format!("missing (listed in run.json frame {k})"),
                    "the frame was deleted or never written: re-run",
                );
                continue;
            };
            self.report.files += 1;
            self.report.bytes += md.len();
            if rel.starts_with(&format!("{}/", OutputFormat::SurfaceVtp.dir())) {
                self.surface_file(&path);
                continue;
            }
            match path.extension().and_then(|e| e.to_str()) {
                Some("vtu") | Some("ply") => match read_frame(&path) {
                    Ok(f) => self.particles(&path, rec, &f, solid),
                    Err(e) => self.problems.push(e.to_string()),
                },
                Some("inc") => self.pov_inc(&path, rec),
                Some("png") => {
                    if let Err(e) = image::open(&path) {
                        self.problem(
                            &path,
                            "",
                            format!("not a readable PNG: {e}"),
                            "the image is damaged: re-run",
                        );
                    }
                }
                _ => {}
            }
        }
    }

    /// The report, or one error listing the problems found (the first 20 of them).
    fn into_result(self) -> Result<CheckReport> {
        if self.problems.is_empty() {
            return Ok(self.report);
        }
        let n = self.problems.len();
        let shown: Vec<&str> = self.problems.iter().take(20).map(|s| s.as_str()).collect();
        let more = if n > 20 {
            format!("\n  ... and {} more", n - 20)
        } else {
            String::new()
        };
        Err(Error::Input(format!(
            "check of {} failed with {n} problem(s):\n  {}{more}",
            self.dir.display(),
            shown.join("\n  ")
        )))
    }
}

/// `probes.csv`, when run.json lists one: its header, times and values, and its row count
/// against the sampling interval and the run's time (`ProbeTable::problems`).
fn check_probes(c: &mut Ctx) {
    let Some(pm) = &c.m.probes else {
        return;
    };
    let path = c.dir.join(&pm.file);
    match crate::probes::ProbeTable::read(&path) {
        Ok(table) => {
            let failed = c.m.status == RunStatus::Unstable;
            for p in table.problems(pm, c.m.time, c.m.steps, failed) {
                c.problem(
                    &path,
                    "",
                    p,
                    "the probe file does not match run.json: re-run the simulation (or resume it from its checkpoint)",
                );
            }
            c.report.files += 1;
            c.report.bytes += std::fs::metadata(&path).map_or(0, |m| m.len());
            c.report.probe_rows = Some(table.times.len());
        }
        Err(e) => c.problems.push(e.to_string()),
    }
}

/// `frames.pvd` must list exactly the `.vtu` files of the frames, with their times.
fn check_pvd(c: &mut Ctx) {
    if !c.m.formats.contains(&OutputFormat::Vtu) {
        return;
    }
    let path = c.dir.join(FRAMES_PVD);
    let entries = match read_pvd(&path) {
        Ok(e) => e,
        Err(e) => return c.problems.push(e.to_string()),
    };
    let want: Vec<(f64, String)> =
        c.m.frames
            .iter()
            .flat_map(|r| {
                r.files
                    .iter()
                    .filter(|f| OutputFormat::of_listed_particle_file(f) == Some(OutputFormat::Vtu))
                    .map(|f| (r.time, f.clone()))
            })
            .collect();
    let died_writing_a_frame = c.report.died
        && entries.len() == want.len() + 1
        && entries
            .iter()
            .zip(&want)
            .all(|(e, (t, f))| e.time == *t && e.file == *f);
    if died_writing_a_frame {
        let e = &entries[want.len()];
        c.report.warnings.push(format!(
            "frames.pvd lists {} (t = {} s), which the run wrote as it died and run.json does \
             not list: `--resume` rewrites frames.pvd",
            e.file, e.time
        ));
        return;
    }
    if entries.len() != want.len() {
        c.problem(
            &path,
            "",
            format!(
                "{} datasets, run.json has {} .vtu frames",
                entries.len(),
                want.len()
            ),
            "rewrite: re-run the simulation",
        );
    }
    for (k, (e, (t, f))) in entries.iter().zip(&want).enumerate() {
        if e.time != *t || e.file != *f {
            c.problem(
                &path,
                format!("DataSet {k}"),
                format!("timestep {} file {}, run.json has {t} {f}", e.time, e.file),
                "rewrite: re-run the simulation",
            );
        }
    }
}

/// Frame files on disk that `run.json` does not list (left over from an earlier run).
fn stray_frames(c: &mut Ctx) {
    let listed: BTreeSet<&str> =
        c.m.frames
            .iter()
            .flat_map(|r| r.files.iter().map(|s| s.as_str()))
            .collect();
    for sub in layout::frame_dirs() {
        let Ok(rd) = std::fs::read_dir(c.dir.join(sub)) else {
            continue;
        };
        let mut stray = 0;
        for e in rd.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if name.starts_with(layout::FRAME_PREFIX)
                && !listed.contains(format!("{sub}/{name}").as_str())
            {
                stray += 1;
            }
        }
        if stray > 0 {
            c.report.warnings.push(format!(
                "{stray} frame files in {sub}/ are not listed in run.json (from an earlier run?)"
            ));
        }
    }
}
