//! `frames.pvd`: the ParaView collection listing the `.vtu` frames with their times.
//!
//! The file is rewritten (atomically) after every frame, so a run that stops at any point
//! leaves a valid collection that lists exactly the frames written so far.

use std::path::{Path, PathBuf};

use super::io::write_bytes_atomic;
use crate::{Error, Result};

/// One `<DataSet>` of a collection.
#[derive(Debug, Clone, PartialEq)]
pub struct PvdEntry {
    /// `timestep` attribute (s).
    pub time: f64,
    /// `file` attribute, relative to the `.pvd`.
    pub file: String,
}

/// Writes a `.pvd` collection.
#[derive(Debug, Clone)]
pub struct PvdWriter {
    path: PathBuf,
    entries: Vec<PvdEntry>,
}

impl PvdWriter {
    /// A collection to be written at `path`.
    pub fn new(path: &Path) -> Self {
        PvdWriter {
            path: path.to_path_buf(),
            entries: Vec::new(),
        }
    }

    /// Add a dataset and rewrite the file. A file already listed (a frame written again by
    /// `pcsph export`) is replaced; the entries stay in time order.
    pub fn push(&mut self, time: f64, file: &str) -> Result<()> {
        self.entries.retain(|e| e.file != file);
        let at = self.entries.partition_point(|e| e.time <= time);
        self.entries.insert(
            at,
            PvdEntry {
                time,
                file: file.to_string(),
            },
        );
        self.write()
    }

    /// Add datasets without writing the file.
    pub fn extend<'a>(&mut self, entries: impl IntoIterator<Item = (f64, &'a str)>) {
        self.entries
            .extend(entries.into_iter().map(|(time, file)| PvdEntry {
                time,
                file: file.to_string(),
            }));
    }

    /// The entries so far.
    pub fn entries(&self) -> &[PvdEntry] {
        &self.entries
    }

    /// Write the file with the current entries.
    pub fn write(&self) -> Result<()> {
        let mut s = String::from(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\" \
             byte_order=\"LittleEndian\" header_type=\"UInt64\">\n  <Collection>\n",
        );
        for e in &self.entries {
            // `{:?}` prints the shortest string that reads back to the same f64.
            s.push_str(&format!(
                "    <DataSet timestep=\"{:?}\" group=\"\" part=\"0\" file=\"{}\"/>\n",
                e.time, e.file
            ));
        }
        s.push_str("  </Collection>\n</VTKFile>\n");
        write_bytes_atomic(&self.path, s.as_bytes()).map(|_| ())
    }
}

/// Value of attribute `name` in the text of one XML tag (`<DataSet a="1" b="2"/>`).
pub(crate) fn attr<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let mut rest = tag;
    while let Some(i) = rest.find(name) {
        let before_ok = i == 0 || rest.as_bytes()[i - 1].is_ascii_whitespace();
        let after = &rest[i + name.len()..];
        let after_trim = after.trim_start();
        if before_ok && after_trim.starts_with('=') {
            let v = after_trim[1..].trim_start();
            let q = v.chars().next()?;
            if q == '"' || q == '\'' {
                let end = v[1..].find(q)?;
                return Some(&v[1..1 + end]);
            }
            return None;
        }
        rest = after;
    }
    None
}

/// Read a `.pvd` collection.
pub fn read_pvd(path: &Path) -> Result<Vec<PvdEntry>> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let bad = |place: String, problem: &str| {
        Error::input(
            path,
            place,
            problem,
            "rewrite the collection (re-run, or delete it and let ParaView open the .vtu files)",
        )
    };
    if !text.contains("type=\"Collection\"") || !text.trim_end().ends_with("</VTKFile>") {
        return Err(bad(
            String::new(),
            "not a complete VTKFile of type Collection",
        ));
    }
    let mut out = Vec::new();
    for (k, chunk) in text.split("<DataSet").skip(1).enumerate() {
        let tag = chunk
            .split('>')
            .next()
            .ok_or_else(|| bad(format!("DataSet {k}"), "unterminated tag"))?;
        let time = attr(tag, "timestep")
            .ok_or_else(|| bad(format!("DataSet {k}"), "no timestep attribute"))?;
        let time: f64 = time
            .parse()
            .map_err(|_| bad(format!("DataSet {k}"), "timestep is not a number"))?;
        let file =
            attr(tag, "file").ok_or_else(|| bad(format!("DataSet {k}"), "no file attribute"))?;
        out.push(PvdEntry {
            time,
            file: file.to_string(),
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A frame pushed again (re-exported) replaces its own entry, in time order.
    #[test]
    fn a_frame_pushed_again_replaces_its_entry_in_time_order() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("frames.pvd");
        let mut pvd = PvdWriter::new(&path);
        pvd.extend([(0.0, "vtk/a.vtu"), (0.1, "vtk/b.vtu"), (0.2, "vtk/c.vtu")]);
        pvd.push(0.1, "vtk/b.vtu").unwrap();
        pvd.push(0.3, "vtk/d.vtu").unwrap();
        let files: Vec<&str> = pvd.entries().iter().map(|e| e.file.as_str()).collect();
        assert_eq!(files, ["vtk/a.vtu", "vtk/b.vtu", "vtk/c.vtu", "vtk/d.vtu"]);
        assert_eq!(read_pvd(&path).unwrap(), pvd.entries());
    }
}
