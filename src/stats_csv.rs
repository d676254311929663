//! `stats.csv` of a run directory: one row per step (step, time, dt, particles, the largest
//! density error and speed, and the correction loop's iterations and first/last max |Δp|).
//! Every write error is returned with the file's path, so a full disk stops the run.

use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::sph::solver::{Solver, StepReport};

/// The column names, the file's first line.
pub const HEADER: &str =
    "step,time,dt,particles,max_density_error,max_speed,iterations,first_max_dp,last_max_dp";

/// A buffered `stats.csv` writer over any sink.
pub struct StatsCsv<W: Write> {
    path: PathBuf,
    out: BufWriter<W>,
}

impl StatsCsv<std::fs::File> {
    /// Open `path` for appending (a resumed run goes on after its kept rows); a new run
    /// (`fresh`) starts it with the header.
    pub fn open(path: &Path, fresh: bool) -> Result<Self> {
        let file = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(path)
            .map_err(|e| Error::io(path, e))?;
        let mut stats = StatsCsv::new(path, file);
        if fresh {
            stats.line(format_args!("{HEADER}"))?;
        }
        Ok(stats)
    }
}

impl<W: Write> StatsCsv<W> {
    /// Write to `out`, naming `path` in errors.
    pub fn new(path: &Path, out: W) -> Self {
        StatsCsv {
            path: path.to_path_buf(),
            out: BufWriter::new(out),
        }
    }

    fn line(&mut self, args: std::fmt::Arguments) -> Result<()> {
        writeln!(self.out, "{args}").map_err(|e| Error::io(&self.path, e))
    }

    /// The row of the step `solver` has just taken with `dt`.
    pub fn row(&mut self, solver: &Solver, dt: f64, rep: &StepReport) -> Result<()> {
        let (it, a, b) = rep
            .correction
            .map(|c| (c.iterations, c.first_max_dp, c.last_max_dp))
            .unwrap_or((0, 0.0, 0.0));
        let (de, vmax) = solver.extremes();
        self.line(format_args!(
            "{},{:.9},{dt:.6e},{},{de:.6e},{vmax:.6e},{it},{a:.6e},{b:.6e}",
            solver.steps,
            solver.time,
            solver.particles.len()
        ))
    }

    /// Write out what is buffered.
    pub fn flush(&mut self) -> Result<()> {
        self.out.flush().map_err(|e| Error::io(&self.path, e))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_full_disk_is_an_error_naming_the_file() {
        // Linux's /dev/full fails every write with ENOSPC, as a full disk does.
        let Ok(full) = std::fs::OpenOptions::new().write(true).open("/dev/full") else {
            eprintln!("skipped: no /dev/full on this system");
            return;
        };
        let path = Path::new("out/stats.csv");
        let mut stats = StatsCsv::new(path, full);
        // The header fits in the buffer; the flush reaches the disk.
        stats.line(format_args!("{HEADER}")).unwrap();
        let e = stats.flush().unwrap_err();
        assert!(matches!(e, Error::Io { .. }), "{e:?}");
        assert_eq!(e.exit_code(), 1);
        let msg = e.to_string();
        assert!(
            msg.starts_with("out/stats.csv: ") && msg.contains("No space left"),
            "{msg}"
        );
    }

    #[test]
    fn rows_are_written_through() {
        let setup = crate::scene::load(
            &Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/hydrostatic2d.toml"),
        )
        .unwrap();
        let mut solver = crate::pipeline::build_solver(&setup.with_spacing(0.1).unwrap()).unwrap();
        let dt = solver.preferred_dt();
        let rep = solver.step(dt).unwrap();
        let mut bytes = Vec::new();
        {
            let mut stats = StatsCsv::new(Path::new("stats.csv"), &mut bytes);
            stats.row(&solver, dt, &rep).unwrap();
            stats.flush().unwrap();
        }
        let text = String::from_utf8(bytes).unwrap();
        let cols: Vec<&str> = text.trim_end().split(',').collect();
        assert_eq!(cols.len(), HEADER.split(',').count(), "{text}");
        assert_eq!(cols[0], "1");
        assert_eq!(cols[3], solver.particles.len().to_string());
    }
}
