//! Reader for the `.vtu` files that [`super::vtk`] writes (appended raw binary or inline
//! base64, UInt64 headers, optionally zlib-compressed). It checks every size against the file, so a truncated
//! or corrupted frame is reported as an error, never a panic.

use std::io::Read;
use std::path::Path;

use base64::Engine;
use flate2::read::ZlibDecoder;
use glam::Vec3A;

use super::frame::{FieldValues, ParticleFrame};
use super::pvd::attr;
use crate::{Error, Result};

/// One `<DataArray>` tag of the XML header.
#[derive(Debug, Clone)]
struct ArrayTag {
    section: String,
    name: String,
    ty: String,
    ncomp: usize,
    offset: Option<usize>,
    ascii: Option<String>,
    /// Inline base64 data decoded into the appended layout (size header + bytes, or the
    /// zlib header + blocks).
    inline: Option<Vec<u8>>,
}

struct Parsed<'a> {
    root: String,
    compressed: bool,
    n_points: usize,
    n_cells: usize,
    arrays: Vec<ArrayTag>,
    data: &'a [u8],
}

fn bad(path: &Path, place: impl std::fmt::Display, problem: impl std::fmt::Display) -> Error {
    Error::input(
        path,
        place,
        problem,
        "the frame is damaged or was not written by pcsph: re-run the simulation to rewrite it",
    )
}

fn find(hay: &[u8], needle: &[u8]) -> Option<usize> {
    hay.windows(needle.len()).position(|w| w == needle)
}

fn parse<'a>(path: &Path, bytes: &'a [u8]) -> Result<Parsed<'a>> {
    let (header, data) = match find(bytes, b"<AppendedData") {
        Some(app) => {
            let header = std::str::from_utf8(&bytes[..app])
                .map_err(|_| bad(path, "XML header", "not valid UTF-8"))?;
            let tag_end = find(&bytes[app..], b">")
                .ok_or_else(|| bad(path, "<AppendedData>", "unterminated tag"))?;
            let app_tag = String::from_utf8_lossy(&bytes[app..app + tag_end]).into_owned();
            if attr(&app_tag, "encoding") != Some("raw") {
                return Err(bad(path, "<AppendedData>", "encoding is not \"raw\""));
            }
            let underscore = find(&bytes[app + tag_end..], b"_")
                .ok_or_else(|| bad(path, "<AppendedData>", "no '_' data marker"))?;
            (header, &bytes[app + tag_end + underscore + 1..])
        }
        None => (
            std::str::from_utf8(bytes).map_err(|_| bad(path, "XML", "not valid UTF-8"))?,
            &bytes[..0],
        ),
    };
    let vtk_start = header
        .find("<VTKFile")
        .ok_or_else(|| bad(path, "", "no <VTKFile> element"))?;
    let vtk_tag = header[vtk_start..].split('>').next().unwrap_or("");
    if attr(vtk_tag, "byte_order") != Some("LittleEndian") {
        return Err(bad(path, "<VTKFile>", "byte_order is not LittleEndian"));
    }
    if attr(vtk_tag, "header_type") != Some("UInt64") {
        return Err(bad(path, "<VTKFile>", "header_type is not UInt64"));
    }
    let compressed = match attr(vtk_tag, "compressor") {
        None => false,
        Some("vtkZLibDataCompressor") => true,
        Some(c) => {
            return Err(bad(
                path,
                "<VTKFile>",
                format!("unsupported compressor {c}"),
            ))
        }
    };
    let root = attr(vtk_tag, "type").unwrap_or("").to_string();

    let mut section = String::new();
    let mut arrays = Vec::new();
    let (mut n_points, mut n_cells) = (0usize, 0usize);
    let mut rest = &header[vtk_start..];
    while let Some(lt) = rest.find('<') {
        rest = &rest[lt + 1..];
        let gt = rest
            .find('>')
            .ok_or_else(|| bad(path, "XML header", "unterminated tag"))?;
        let tag = &rest[..gt];
        let name = tag.split_whitespace().next().unwrap_or("");
        match name {
            "Piece" => {
                let num = |a: &str| -> Result<usize> {
                    attr(tag, a)
                        .unwrap_or("0")
                        .parse()
                        .map_err(|_| bad(path, "<Piece>", format!("{a} is not a count")))
                };
                n_points = num("NumberOfPoints")?;
                n_cells = num("NumberOfCells")?;
            }
            "PointData" | "CellData" | "Points" | "Cells" | "FieldData" => {
                section = name.to_string()
            }
            "DataArray" => {
                let aname = attr(tag, "Name").unwrap_or("").to_string();
                let ty = attr(tag, "type").unwrap_or("").to_string();
                let ncomp = attr(tag, "NumberOfComponents")
                    .unwrap_or("1")
                    .parse()
                    .map_err(|_| {
                        bad(path, format!("DataArray {aname}"), "bad NumberOfComponents")
                    })?;
                let format = attr(tag, "format").unwrap_or("");
                let body = || -> Result<&str> {
                    let body = &rest[gt + 1..];
                    let end = body.find("</DataArray>").ok_or_else(|| {
                        bad(
                            path,
                            format!("DataArray {aname}"),
                            "unterminated inline array",
                        )
                    })?;
                    Ok(body[..end].trim())
                };
                let (offset, ascii, inline) = match format {
                    "appended" => {
                        let off = attr(tag, "offset")
                            .and_then(|o| o.parse().ok())
                            .ok_or_else(|| bad(path, format!("DataArray {aname}"), "bad offset"))?;
                        (Some(off), None, None)
                    }
                    "ascii" => (None, Some(body()?.to_string()), None),
                    "binary" => {
                        let raw = decode_base64(body()?, compressed).ok_or_else(|| {
                            bad(path, format!("DataArray {aname}"), "invalid base64 data")
                        })?;
                        (Some(0), None, Some(raw))
                    }
                    f => {
                        return Err(bad(
                            path,
                            format!("DataArray {aname}"),
                            format!("format \"{f}\" is not supported by this reader"),
                        ))
                    }
                };
                arrays.push(ArrayTag {
                    section: section.clone(),
                    name: aname,
                    ty,
                    ncomp,
                    offset,
                    ascii,
                    inline,
                });
            }
            _ => {}
        }
        rest = &rest[gt + 1..];
    }
    // The file must end properly after the data: catches truncation inside the last array.
    let tail = String::from_utf8_lossy(&bytes[bytes.len().saturating_sub(64)..]).into_owned();
    if !tail.trim_end().ends_with("</VTKFile>") {
        return Err(bad(
            path,
            "end of file",
            "missing </VTKFile> (file truncated)",
        ));
    }
    Ok(Parsed {
        root,
        compressed,
        n_points,
        n_cells,
        arrays,
        data,
    })
}

fn u64_at(data: &[u8], at: usize) -> Option<u64> {
    let b = data.get(at..at.checked_add(8)?)?;
    Some(u64::from_le_bytes(b.try_into().ok()?))
}

/// Decode the bytes of one appended array.
fn array_bytes(path: &Path, p: &Parsed, a: &ArrayTag) -> Result<Vec<u8>> {
    let place = format!("DataArray {}", a.name);
    let short = || {
        bad(
            path,
            &place,
            "data runs past the end of the file (truncated)",
        )
    };
    let off = a
        .offset
        .ok_or_else(|| bad(path, &place, "not a binary array"))?;
    let data = a.inline.as_deref().unwrap_or(p.data);
    if !p.compressed {
        let n = u64_at(data, off).ok_or_else(short)? as usize;
        let start = off + 8;
        let end = start.checked_add(n).ok_or_else(short)?;
        return Ok(data.get(start..end).ok_or_else(short)?.to_vec());
    }
    let nblocks = u64_at(data, off).ok_or_else(short)? as usize;
    let block = u64_at(data, off + 8).ok_or_else(short)? as usize;
    let last = u64_at(data, off + 16).ok_or_else(short)? as usize;
    if nblocks > data.len() / 8 {
        return Err(short());
    }
    let mut sizes = Vec::with_capacity(nblocks);
    for b in 0..nblocks {
        sizes.push(u64_at(data, off + 24 + 8 * b).ok_or_else(short)? as usize);
    }
    let mut at = off + 24 + 8 * nblocks;
    let total = if nblocks == 0 {
        0
    } else {
        block.saturating_mul(nblocks - 1).saturating_add(last)
    };
    // zlib cannot expand more than ~1032:1.
    if total > data.len().saturating_mul(1100).saturating_add(1 << 16) {
        return Err(bad(path, &place, "implausible uncompressed size"));
    }
    let mut out = Vec::with_capacity(total);
    for (b, &s) in sizes.iter().enumerate() {
        let chunk = data
            .get(at..at.checked_add(s).ok_or_else(short)?)
            .ok_or_else(short)?;
        let want = if b + 1 == nblocks { last } else { block };
        let before = out.len();
        ZlibDecoder::new(chunk)
            .take(want as u64 + 1)
            .read_to_end(&mut out)
            .map_err(|e| bad(path, &place, format!("zlib block {b}: {e}")))?;
        if out.len() - before != want {
            return Err(bad(
                path,
                &place,
                format!("zlib block {b} has the wrong size"),
            ));
        }
        at += s;
    }
    Ok(out)
}

/// Decode an inline base64 array into the appended layout. Compressed arrays have the header
/// and the blocks encoded separately.
fn decode_base64(text: &str, compressed: bool) -> Option<Vec<u8>> {
    let b64 = base64::engine::general_purpose::STANDARD;
    let text = text.trim();
    if !compressed {
        return b64.decode(text).ok();
    }
    // The first 24 header bytes (32 characters) hold the block count.
    let first = b64.decode(text.get(..32)?).ok()?;
    let nblocks = u64::from_le_bytes(first.get(..8)?.try_into().ok()?) as usize;
    let header_bytes = 8usize.checked_mul(nblocks.checked_add(3)?)?;
    let header_chars = header_bytes.div_ceil(3) * 4;
    let mut out = b64.decode(text.get(..header_chars)?).ok()?;
    out.truncate(header_bytes);
    out.extend(b64.decode(text.get(header_chars..)?).ok()?);
    Some(out)
}

fn f32s(path: &Path, bytes: &[u8], a: &ArrayTag, n: usize) -> Result<Vec<f32>> {
    if a.ty != "Float32" {
        return Err(bad(
            path,
            format!("DataArray {}", a.name),
            format!("type {} is not Float32", a.ty),
        ));
    }
    if bytes.len() != 4 * n * a.ncomp {
        return Err(bad(
            path,
            format!("DataArray {}", a.name),
            format!(
                "{} bytes, expected {} for {n} points",
                bytes.len(),
                4 * n * a.ncomp
            ),
        ));
    }
    Ok(bytes
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect())
}

fn to_vec3(v: &[f32]) -> Vec<Vec3A> {
    v.chunks_exact(3)
        .map(|c| Vec3A::new(c[0], c[1], c[2]))
        .collect()
}

/// Read a particle frame written by [`super::vtk::write_vtu`]: positions, every point-data
/// array (Float32 with 1 or 3 components, UInt32) and the `TimeValue`. Checks the cells too.
pub fn read_vtu(path: &Path) -> Result<ParticleFrame> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    let p = parse(path, &bytes)?;
    if p.root != "UnstructuredGrid" {
        return Err(bad(
            path,
            "<VTKFile>",
            format!("type {} is not UnstructuredGrid", p.root),
        ));
    }
    let n = p.n_points;
    if p.n_cells != n {
        return Err(bad(
            path,
            "<Piece>",
            format!(
                "{} cells for {n} points (expected one vertex cell per point)",
                p.n_cells
            ),
        ));
    }
    let mut frame = ParticleFrame::default();
    let mut have_points = false;
    for a in &p.arrays {
        let place = format!("DataArray {}", a.name);
        match a.section.as_str() {
            "FieldData" if a.name == "TimeValue" => {
                let t = a.ascii.as_deref().unwrap_or("");
                frame.time = Some(
                    t.parse()
                        .map_err(|_| bad(path, &place, "TimeValue is not a number"))?,
                );
            }
            "Points" => {
                if a.ncomp != 3 {
                    return Err(bad(path, &place, "points need 3 components"));
                }
                frame.positions = to_vec3(&f32s(path, &array_bytes(path, &p, a)?, a, n)?);
                have_points = true;
            }
            "PointData" => {
                let b = array_bytes(path, &p, a)?;
                let v = match (a.ty.as_str(), a.ncomp) {
                    ("Float32", 1) => FieldValues::Scalar(f32s(path, &b, a, n)?),
                    ("Float32", 3) => FieldValues::Vector(to_vec3(&f32s(path, &b, a, n)?)),
                    ("UInt32", 1) if b.len() == 4 * n => FieldValues::UInt(
                        b.chunks_exact(4)
                            .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
                            .collect(),
                    ),
                    (t, c) => {
                        return Err(bad(
                            path,
                            &place,
                            format!("unexpected {t} with {c} components / {} bytes", b.len()),
                        ))
                    }
                };
                frame.fields.push((a.name.clone(), v));
            }
            "Cells" => {
                let b = array_bytes(path, &p, a)?;
                let want = if a.name == "types" { n } else { 8 * n };
                if b.len() != want {
                    return Err(bad(
                        path,
                        &place,
                        format!("{} bytes, expected {want}", b.len()),
                    ));
                }
            }
            _ => {}
        }
    }
    if !have_points {
        return Err(bad(path, "<Points>", "no point coordinates"));
    }
    Ok(frame)
}
