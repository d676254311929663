//! `probes.csv`: `time,<name1>,<name2>,...`, one row per sample, each row written whole and
//! flushed (a run killed mid-way leaves only complete rows); its truncation on resume, reading
//! and checking.

use std::io::Write;
use std::path::{Path, PathBuf};

use super::{interval_index, ProbeManifest};
use crate::error::{Error, Result};

/// Appends rows to a run's `probes.csv`.
#[derive(Debug)]
pub struct ProbeWriter {
    path: PathBuf,
    file: std::fs::File,
}

impl ProbeWriter {
    /// Start a fresh file with its header.
    pub fn create(path: &Path, names: &[&str]) -> Result<ProbeWriter> {
        let mut file = std::fs::File::create(path).map_err(|e| Error::io(path, e))?;
        let header = format!("time,{}\n", names.join(","));
        file.write_all(header.as_bytes())
            .map_err(|e| Error::io(path, e))?;
        Ok(ProbeWriter {
            path: path.to_path_buf(),
            file,
        })
    }

    /// Append to an existing file (a resumed run, after [`keep_rows_until`]).
    pub fn append(path: &Path) -> Result<ProbeWriter> {
        let file = std::fs::OpenOptions::new()
            .append(true)
            .open(path)
            .map_err(|e| Error::io(path, e))?;
        Ok(ProbeWriter {
            path: path.to_path_buf(),
            file,
        })
    }

    /// Write one row (one `write` of the whole line, unbuffered). Values are printed as the
    /// shortest text that reads back as the same f32.
    pub fn row(&mut self, time: f64, values: &[f64]) -> Result<()> {
        let mut line = format!("{time:.9}");
        for v in values {
            line.push_str(&format!(",{}", *v as f32));
        }
        line.push('\n');
        self.file
            .write_all(line.as_bytes())
            .map_err(|e| Error::io(&self.path, e))
    }
}

/// Keep the header and the complete rows with a time up to `time` (the checkpoint's), as
/// `stats.csv` keeps the rows up to the checkpoint's step.
pub fn keep_rows_until(path: &Path, time: f64) -> Result<()> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let mut kept = String::with_capacity(text.len());
    for (i, line) in text.split_inclusive('\n').enumerate() {
        if !line.ends_with('\n') {
            break; // a row cut short by a crash
        }
        let t = line.split(',').next().and_then(|s| s.parse::<f64>().ok());
        if i > 0 && !t.is_some_and(|t| t <= time + 5e-10) {
            break;
        }
        kept.push_str(line);
    }
    crate::export::io::write_bytes_atomic(path, kept.as_bytes())?;
    Ok(())
}

/// A probe table read back.
#[derive(Debug, Clone, PartialEq)]
pub struct ProbeTable {
    /// Probe names (the columns after `time`).
    pub names: Vec<String>,
    /// Sample times (s).
    pub times: Vec<f64>,
    /// `columns[k][r]`: probe k at `times[r]`.
    pub columns: Vec<Vec<f64>>,
}

impl ProbeTable {
    /// Read `probes.csv`, refusing a file whose rows do not match its header or hold text that
    /// is not a number.
    pub fn read(path: &Path) -> Result<ProbeTable> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        let fix = "the file is damaged: re-run the simulation (or resume it from its checkpoint)";
        let mut lines = text.lines();
        let header = lines.next().unwrap_or("");
        let mut cols = header.split(',');
        if cols.next() != Some("time") {
            return Err(Error::input(
                path,
                "line 1",
                format!("header '{header}' does not start with 'time'"),
                fix,
            ));
        }
        let names: Vec<String> = cols.map(str::to_string).collect();
        let mut table = ProbeTable {
            columns: vec![Vec::new(); names.len()],
            names,
            times: Vec::new(),
        };
        for (r, line) in lines.enumerate() {
            let place = format!("line {}", r + 2);
            let values: Vec<f64> = line
                .split(',')
                .map(|v| v.trim().parse::<f64>())
                .collect::<std::result::Result<_, _>>()
                .map_err(|e| Error::input(path, &place, format!("'{line}': {e}"), fix))?;
            if values.len() != table.names.len() + 1 {
                return Err(Error::input(
                    path,
                    &place,
                    format!(
                        "{} values, the header has {}",
                        values.len(),
                        table.names.len() + 1
                    ),
                    fix,
                ));
            }
            table.times.push(values[0]);
            for (c, v) in table.columns.iter_mut().zip(&values[1..]) {
                c.push(*v);
            }
        }
        Ok(table)
    }

    /// Write the table as a `probes.csv` (the format [`ProbeTable::read`] reads back).
    pub fn write(&self, path: &Path) -> Result<()> {
        let names: Vec<&str> = self.names.iter().map(String::as_str).collect();
        let mut w = ProbeWriter::create(path, &names)?;
        for (r, &t) in self.times.iter().enumerate() {
            let row: Vec<f64> = self.columns.iter().map(|c| c[r]).collect();
            w.row(t, &row)?;
        }
        Ok(())
    }

    /// The column of probe `name`.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        let k = self.names.iter().position(|n| n == name)?;
        Some(&self.columns[k])
    }

    /// What is wrong with this table as the probe file of a run that `m` describes (empty:
    /// nothing): the header, increasing times, finite values, and the rows the interval and the
    /// run's time call for (with `every = 0`, one row per step and the start; otherwise one row
    /// per interval reached, the start and the last interval before the run's time included).
    /// A run stopped by the stability guard took its failing step without a sample: `failed`
    /// allows that one row less.
    pub fn problems(
        &self,
        m: &ProbeManifest,
        run_time: f64,
        run_steps: u64,
        failed: bool,
    ) -> Vec<String> {
        let mut out = Vec::new();
        let names: Vec<&str> = m.columns.iter().map(|c| c.name.as_str()).collect();
        if self.names != names {
            out.push(format!(
                "header names {:?}, run.json lists {names:?}",
                self.names
            ));
        }
        if self.times.first() != Some(&0.0) {
            out.push(format!(
                "the first row is at t = {:?}, not the start t = 0",
                self.times.first()
            ));
        }
        if let Some(r) = self
            .times
            .windows(2)
            .position(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater))
        {
            out.push(format!(
                "times do not increase at line {} ({} after {})",
                r + 3,
                self.times[r + 1],
                self.times[r]
            ));
        }
        for (name, col) in self.names.iter().zip(&self.columns) {
            if let Some(r) = col.iter().position(|v| !v.is_finite()) {
                out.push(format!(
                    "probe {name} has the non-finite value {} at line {}",
                    col[r],
                    r + 2
                ));
            }
        }
        if let Some(&last) = self.times.last() {
            if last > run_time + 1e-9 {
                out.push(format!(
                    "the last row is at t = {last} s, after the run's time {run_time} s"
                ));
            }
        }
        let rows = self.times.len() as u64;
        if m.every <= 0.0 {
            if rows != run_steps + 1 && !(failed && rows == run_steps) {
                out.push(format!(
                    "{rows} rows, but a probe sampled every step has {} ({run_steps} steps and the start)",
                    run_steps + 1
                ));
            }
        } else {
            let idx: Vec<i64> = self
                .times
                .iter()
                .map(|&t| interval_index(t, m.every))
                .collect();
            let expected_last = interval_index(run_time, m.every);
            if idx.windows(2).any(|w| w[1] <= w[0]) {
                out.push(format!(
                    "two rows fall in one sampling interval of {} s",
                    m.every
                ));
            }
            let last_ok = idx.last() == Some(&expected_last)
                || (failed && idx.last() == Some(&(expected_last - 1)));
            if !last_ok {
                out.push(format!(
                    "the last row is at t = {:?} s, but the run reached {run_time} s: a sample every {} s should have one at or after {} s",
                    self.times.last(),
                    m.every,
                    expected_last as f64 * m.every
                ));
            }
            if rows > expected_last as u64 + 1 {
                out.push(format!(
                    "{rows} rows, more than the {} intervals of {} s up to {run_time} s",
                    expected_last + 1,
                    m.every
                ));
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_after_the_checkpoint_and_a_cut_row_are_dropped() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("probes.csv");
        let mut w = ProbeWriter::create(&path, &["a", "b"]).unwrap();
        for k in 0..5 {
            w.row(k as f64 * 0.1, &[k as f64, -1.5]).unwrap();
        }
        drop(w);
        let mut f = std::fs::OpenOptions::new()
            .append(true)
            .open(&path)
            .unwrap();
        f.write_all(b"0.5000").unwrap();
        keep_rows_until(&path, 0.2).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert_eq!(
            text,
            "time,a,b\n0.000000000,0,-1.5\n0.100000000,1,-1.5\n0.200000000,2,-1.5\n"
        );
        let t = ProbeTable::read(&path).unwrap();
        assert_eq!(t.names, ["a", "b"]);
        assert_eq!(t.times, [0.0, 0.1, 0.2]);
        assert_eq!(t.column("a").unwrap(), [0.0, 1.0, 2.0]);
    }
}
