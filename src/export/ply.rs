//! PLY particle frames: one `vertex` element with `x y z` and then the frame's fields.
//!
//! Scalars are `float` properties under their own name, `id` (and any integer field) is
//! `uint`, vector fields are three floats: `velocity` → `vx vy vz`, `normal` → `nx ny nz`,
//! any other vector `name` → `name_x name_y name_z`. Binary little-endian by default, ASCII on
//! request (floats printed in shortest round-trip form, so ASCII also reads back bit-exact).
//! The writer is hand-written for speed; [`read_ply`] uses ply-rs-bw.

use std::io::{BufReader, Write};
use std::path::{Path, PathBuf};

use glam::Vec3A;
use ply_rs_bw::parser::Parser;
use ply_rs_bw::ply::{DefaultElement, Property};

use super::frame::{FieldData, FieldValues, FrameSink, FrameView, ParticleFrame, RunInfo};
use super::io::{create_dir, write_atomic};
use super::spec::PlyEncoding;
use crate::run_dir::layout::{frame_file, OutputFormat};
use crate::{Error, Result};

/// Property names of the three components of vector field `name`.
pub fn vector_property_names(name: &str) -> [String; 3] {
    let prefix = match name {
        "velocity" => Some("v"),
        "normal" => Some("n"),
        _ => None,
    };
    match prefix {
        Some(p) => ["x", "y", "z"].map(|c| format!("{p}{c}")),
        None => ["x", "y", "z"].map(|c| format!("{name}_{c}")),
    }
}

/// The field a PLY property belongs to: `(field name, component)`; `None` for scalars.
fn vector_component(prop: &str) -> Option<(String, usize)> {
    let comp = |c: char| "xyz".find(c);
    match prop {
        "vx" | "vy" | "vz" => Some(("velocity".into(), comp(prop.chars().nth(1)?)?)),
        "nx" | "ny" | "nz" => Some(("normal".into(), comp(prop.chars().nth(1)?)?)),
        _ => {
            let (base, c) = prop.rsplit_once('_')?;
            if c.len() == 1 {
                Some((base.to_string(), comp(c.chars().next()?)?))
            } else {
                None
            }
        }
    }
}

fn header(frame: &FrameView, enc: PlyEncoding) -> String {
    let fmt = match enc {
        PlyEncoding::Binary => "binary_little_endian",
        PlyEncoding::Ascii => "ascii",
    };
    let mut h = format!(
        "ply\nformat {fmt} 1.0\ncomment pcsph frame {} time {:?}\nelement vertex {}\n\
         property float x\nproperty float y\nproperty float z\n",
        frame.index,
        frame.time,
        frame.positions.len()
    );
    for f in &frame.fields {
        match f.data {
            FieldData::Scalar(_) => h.push_str(&format!("property float {}\n", f.name)),
            FieldData::UInt(_) => h.push_str(&format!("property uint {}\n", f.name)),
            FieldData::Vector(_) => {
                for p in vector_property_names(f.name) {
                    h.push_str(&format!("property float {p}\n"));
                }
            }
        }
    }
    h.push_str("end_header\n");
    h
}

/// Write one frame as PLY. Returns the file size.
pub fn write_ply(path: &Path, frame: &FrameView, enc: PlyEncoding) -> Result<u64> {
    frame.validate(path)?;
    let head = header(frame, enc);
    write_atomic(path, |w| {
        w.write_all(head.as_bytes())?;
        match enc {
            PlyEncoding::Binary => write_binary_body(w, frame),
            PlyEncoding::Ascii => write_ascii_body(w, frame),
        }
    })
}

fn write_binary_body(w: &mut impl Write, frame: &FrameView) -> std::io::Result<()> {
    let mut row = Vec::with_capacity(64);
    for (i, p) in frame.positions.iter().enumerate() {
        row.clear();
        for c in [p.x, p.y, p.z] {
            row.extend_from_slice(&c.to_le_bytes());
        }
        for f in &frame.fields {
            match f.data {
                FieldData::Scalar(v) => row.extend_from_slice(&v[i].to_le_bytes()),
                FieldData::UInt(v) => row.extend_from_slice(&v[i].to_le_bytes()),
                FieldData::Vector(v) => {
                    for c in [v[i].x, v[i].y, v[i].z] {
                        row.extend_from_slice(&c.to_le_bytes());
                    }
                }
            }
        }
        w.write_all(&row)?;
    }
    Ok(())
}

fn write_ascii_body(w: &mut impl Write, frame: &FrameView) -> std::io::Result<()> {
    for (i, p) in frame.positions.iter().enumerate() {
        write!(w, "{} {} {}", p.x, p.y, p.z)?;
        for f in &frame.fields {
            match f.data {
                FieldData::Scalar(v) => write!(w, " {}", v[i])?,
                FieldData::UInt(v) => write!(w, " {}", v[i])?,
                FieldData::Vector(v) => write!(w, " {} {} {}", v[i].x, v[i].y, v[i].z)?,
            }
        }
        writeln!(w)?;
    }
    Ok(())
}

/// Read a PLY particle frame (binary or ASCII) with ply-rs-bw: positions and the fields,
/// vector components regrouped by the naming rule of this module.
pub fn read_ply(path: &Path) -> Result<ParticleFrame> {
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let bad = |place: &str, problem: String| {
        Error::input(
            path,
            place,
            problem,
            "the frame is damaged or was not written by pcsph: re-run the simulation to rewrite it",
        )
    };
    let ply = Parser::<DefaultElement>::new()
        .read_ply(&mut BufReader::new(file))
        .map_err(|e| bad("", format!("not a readable PLY file: {e}")))?;
    let def = ply
        .header
        .elements
        .get("vertex")
        .ok_or_else(|| bad("header", "no vertex element".into()))?;
    let count = def.count;
    let names: Vec<String> = def.properties.keys().cloned().collect();
    let verts = ply
        .payload
        .get("vertex")
        .map(|v| v.as_slice())
        .unwrap_or(&[]);
    if verts.len() != count {
        return Err(bad(
            "vertex",
            format!("{} vertices, the header says {count}", verts.len()),
        ));
    }
    let get_f = |e: &DefaultElement, k: &str| -> Option<f32> {
        match e.get(k)? {
            Property::Float(x) => Some(*x),
            _ => None,
        }
    };
    let mut frame = ParticleFrame::default();
    for (i, e) in verts.iter().enumerate() {
        let (x, y, z) = (get_f(e, "x"), get_f(e, "y"), get_f(e, "z"));
        match (x, y, z) {
            (Some(x), Some(y), Some(z)) => frame.positions.push(Vec3A::new(x, y, z)),
            _ => return Err(bad(&format!("vertex {i}"), "x y z are not float".into())),
        }
    }
    let mut done: Vec<String> = vec!["x".into(), "y".into(), "z".into()];
    for name in &names {
        if done.contains(name) {
            continue;
        }
        if let Some((field, _)) = vector_component(name) {
            let props = vector_property_names(&field);
            if props.iter().all(|p| names.contains(p)) {
                let mut v = Vec::with_capacity(count);
                for (i, e) in verts.iter().enumerate() {
                    let c: Option<Vec<f32>> = props.iter().map(|p| get_f(e, p)).collect();
                    let c = c.ok_or_else(|| {
                        bad(&format!("vertex {i}"), format!("{field} is not float"))
                    })?;
                    v.push(Vec3A::new(c[0], c[1], c[2]));
                }
                frame.fields.push((field, FieldValues::Vector(v)));
                done.extend(props);
                continue;
            }
        }
        let mut s = Vec::with_capacity(count);
        let mut u = Vec::with_capacity(count);
        for (i, e) in verts.iter().enumerate() {
            match e.get(name) {
                Some(Property::Float(x)) => s.push(*x),
                Some(Property::UInt(x)) => u.push(*x),
                _ => {
                    return Err(bad(
                        &format!("vertex {i}"),
                        format!("property {name} is neither float nor uint"),
                    ))
                }
            }
        }
        let v = if u.len() == count && count > 0 {
            FieldValues::UInt(u)
        } else if s.len() == count {
            FieldValues::Scalar(s)
        } else {
            return Err(bad("vertex", format!("property {name} has mixed types")));
        };
        frame.fields.push((name.clone(), v));
        done.push(name.clone());
    }
    Ok(frame)
}

/// The PLY sink: `ply/frame_NNNNN.ply`.
pub struct PlySink {
    out_dir: PathBuf,
    encoding: PlyEncoding,
}

impl PlySink {
    /// A sink writing into `out_dir/ply`.
    pub fn new(out_dir: &Path, encoding: PlyEncoding) -> Self {
        PlySink {
            out_dir: out_dir.to_path_buf(),
            encoding,
        }
    }
}

impl FrameSink for PlySink {
    fn begin(&mut self, _info: &RunInfo) -> Result<()> {
        create_dir(&self.out_dir.join(OutputFormat::Ply.dir()))
    }

    fn frame(&mut self, frame: &FrameView) -> Result<Vec<String>> {
        let rel = frame_file(OutputFormat::Ply, frame.index);
        write_ply(&self.out_dir.join(&rel), frame, self.encoding)?;
        Ok(vec![rel])
    }

    fn finish(&mut self) -> Result<()> {
        Ok(())
    }
}
