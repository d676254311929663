//! Hand-written VTK XML writers: particles as `.vtu` (UnstructuredGrid of vertex cells), the
//! boundary grid as `.vti` (ImageData) and surfaces as `.vtp` (PolyData).
//!
//! Every file follows the VTK XML format (VTK 9 / ParaView 5.11+): `version="1.0"`,
//! `byte_order="LittleEndian"`, `header_type="UInt64"`. With [`VtuEncoding::Raw`] all arrays
//! go into one `<AppendedData encoding="raw">` block after an underscore; with
//! [`VtuEncoding::Base64`] each array is inline (`format="binary"`). Uncompressed, an array is
//! a UInt64 byte count followed by the bytes (base64: encoded together). With zlib
//! (`compressor="vtkZLibDataCompressor"`) the array is split into blocks of [`ZLIB_BLOCK`]
//! bytes compressed separately (in parallel), preceded by the header `[nblocks, block size,
//! last block size, compressed size of each block]` (all UInt64; base64: header and blocks
//! encoded separately, as VTK expects).

use std::io::Write;
use std::path::Path;

use base64::Engine;
use flate2::{write::ZlibEncoder, Compression};
use glam::Vec3A;
use rayon::prelude::*;

use super::frame::{FieldData, FrameView};
use super::io::write_atomic;
use super::spec::{VtuCompression, VtuEncoding, VtuFormat};
use crate::boundary::dense::DenseGrid as BoundaryGrid;
use crate::run_dir::layout::{frame_file, OutputFormat};
use crate::Result;

/// Uncompressed size of one zlib block.
pub const ZLIB_BLOCK: usize = 1 << 18;

/// The scalar types this writer emits.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum VtkType {
    Float32,
    Int64,
    UInt32,
    UInt8,
}

impl VtkType {
    pub(crate) fn name(self) -> &'static str {
        match self {
            VtkType::Float32 => "Float32",
            VtkType::Int64 => "Int64",
            VtkType::UInt32 => "UInt32",
            VtkType::UInt8 => "UInt8",
        }
    }
}

/// Builds one VTK XML file: the XML text plus the appended binary block.
pub(crate) struct VtkXml {
    xml: String,
    appended: Vec<u8>,
    format: VtuFormat,
    depth: usize,
}

impl VtkXml {
    /// Start a file of dataset type `kind` (`UnstructuredGrid`, `ImageData`, `PolyData`).
    pub(crate) fn new(kind: &str, format: VtuFormat) -> Self {
        let comp = match format.compression {
            VtuCompression::None => "",
            VtuCompression::Zlib => " compressor=\"vtkZLibDataCompressor\"",
        };
        let xml = format!(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"{kind}\" version=\"1.0\" \
             byte_order=\"LittleEndian\" header_type=\"UInt64\"{comp}>\n"
        );
        VtkXml {
            xml,
            appended: Vec::new(),
            format,
            depth: 1,
        }
    }

    fn indent(&mut self) {
        for _ in 0..self.depth {
            self.xml.push_str("  ");
        }
    }

    /// Open `<tag attrs>`.
    pub(crate) fn open(&mut self, tag: &str, attrs: &str) {
        self.indent();
        self.xml.push('<');
        self.xml.push_str(tag);
        if !attrs.is_empty() {
            self.xml.push(' ');
            self.xml.push_str(attrs);
        }
        self.xml.push_str(">\n");
        self.depth += 1;
    }

    /// Close `</tag>`.
    pub(crate) fn close(&mut self, tag: &str) {
        self.depth -= 1;
        self.indent();
        self.xml.push_str(&format!("</{tag}>\n"));
    }

    /// One line of literal XML.
    pub(crate) fn line(&mut self, text: &str) {
        self.indent();
        self.xml.push_str(text);
        self.xml.push('\n');
    }

    /// A `DataArray` of `bytes` (little-endian values of type `ty`).
    pub(crate) fn array(&mut self, ty: VtkType, name: &str, ncomp: usize, bytes: &[u8]) {
        let comps = if ncomp > 1 {
            format!(" NumberOfComponents=\"{ncomp}\"")
        } else {
            String::new()
        };
        let mut block = Vec::new();
        let (header_len, body) = match self.format.compression {
            VtuCompression::None => {
                block.extend_from_slice(&(bytes.len() as u64).to_le_bytes());
                block.extend_from_slice(bytes);
                (0, block.as_slice())
            }
            VtuCompression::Zlib => (zlib_blocks(bytes, &mut block), block.as_slice()),
        };
        match self.format.encoding {
            VtuEncoding::Raw => {
                self.line(&format!(
                    "<DataArray type=\"{}\" Name=\"{name}\"{comps} format=\"appended\" offset=\"{}\"/>",
                    ty.name(),
                    self.appended.len()
                ));
                self.appended.extend_from_slice(body);
            }
            VtuEncoding::Base64 => {
                let b64 = base64::engine::general_purpose::STANDARD;
                let text = if header_len > 0 {
                    let mut t = b64.encode(&body[..header_len]);
                    t.push_str(&b64.encode(&body[header_len..]));
                    t
                } else {
                    b64.encode(body)
                };
                self.line(&format!(
                    "<DataArray type=\"{}\" Name=\"{name}\"{comps} format=\"binary\">{text}</DataArray>",
                    ty.name()
                ));
            }
        }
    }

    /// An appended Float32 array of 3-vectors.
    pub(crate) fn vec3_array(&mut self, name: &str, v: &[Vec3A]) {
        self.array(VtkType::Float32, name, 3, &vec3_bytes(v));
    }

    /// Close the dataset element and write the file atomically; returns its size in bytes.
    pub(crate) fn write(mut self, kind: &str, path: &Path) -> Result<u64> {
        self.close(kind);
        let VtkXml { xml, appended, .. } = self;
        write_atomic(path, |w| {
            w.write_all(xml.as_bytes())?;
            if !appended.is_empty() {
                w.write_all(b"  <AppendedData encoding=\"raw\">\n   _")?;
                w.write_all(&appended)?;
                w.write_all(b"\n  </AppendedData>\n")?;
            }
            w.write_all(b"</VTKFile>\n")
        })
    }
}

/// Compress `bytes` as VTK zlib blocks (header + blocks) onto `out`; returns the header length.
fn zlib_blocks(bytes: &[u8], out: &mut Vec<u8>) -> usize {
    let blocks: Vec<Vec<u8>> = bytes
        .par_chunks(ZLIB_BLOCK)
        .map(|b| {
            let mut e = ZlibEncoder::new(Vec::with_capacity(b.len() / 2), Compression::new(1));
            // Writing to a Vec cannot fail.
            let _ = e.write_all(b);
            e.finish().unwrap_or_default()
        })
        .collect();
    let last = match bytes.len() % ZLIB_BLOCK {
        0 if !bytes.is_empty() => ZLIB_BLOCK,
        r => r,
    };
    for v in [blocks.len(), ZLIB_BLOCK, last] {
        out.extend_from_slice(&(v as u64).to_le_bytes());
    }
    for b in &blocks {
        out.extend_from_slice(&(b.len() as u64).to_le_bytes());
    }
    let header_len = out.len();
    for b in &blocks {
        out.extend_from_slice(b);
    }
    header_len
}

/// Little-endian bytes of 3-vectors (12 bytes each: the Vec3A padding is dropped).
pub(crate) fn vec3_bytes(v: &[Vec3A]) -> Vec<u8> {
    let mut out = Vec::with_capacity(v.len() * 12);
    for p in v {
        for c in [p.x, p.y, p.z] {
            out.extend_from_slice(&c.to_le_bytes());
        }
    }
    out
}

/// Little-endian bytes of f32 values.
pub(crate) fn f32_bytes(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

/// Little-endian bytes of u32 values.
pub(crate) fn u32_bytes(v: &[u32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

fn i64_seq_bytes(range: std::ops::Range<i64>) -> Vec<u8> {
    range.flat_map(|x| x.to_le_bytes()).collect()
}

/// Write one frame as `.vtu`: `n` points, `n` vertex cells, the frame's fields as point data
/// and the frame time as `TimeValue` field data. Returns the file size.
pub fn write_vtu(path: &Path, frame: &FrameView, format: VtuFormat) -> Result<u64> {
    frame.validate(path)?;
    let n = frame.positions.len();
    let mut x = VtkXml::new("UnstructuredGrid", format);
    x.open("UnstructuredGrid", "");
    x.open("FieldData", "");
    x.line(&format!(
        "<DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">{:e}</DataArray>",
        frame.time
    ));
    x.close("FieldData");
    x.open(
        "Piece",
        &format!("NumberOfPoints=\"{n}\" NumberOfCells=\"{n}\""),
    );
    let scalars = frame.fields.iter().find_map(|f| match f.data {
        FieldData::Scalar(_) => Some(f.name),
        _ => None,
    });
    let vectors = frame.fields.iter().find_map(|f| match f.data {
        FieldData::Vector(_) => Some(f.name),
        _ => None,
    });
    let mut pd_attrs = String::new();
    if let Some(s) = scalars {
        pd_attrs.push_str(&format!("Scalars=\"{s}\""));
    }
    if let Some(v) = vectors {
        if !pd_attrs.is_empty() {
            pd_attrs.push(' ');
        }
        pd_attrs.push_str(&format!("Vectors=\"{v}\""));
    }
    x.open("PointData", &pd_attrs);
    for f in &frame.fields {
        match f.data {
            FieldData::Scalar(v) => x.array(VtkType::Float32, f.name, 1, &f32_bytes(v)),
            FieldData::Vector(v) => x.vec3_array(f.name, v),
            FieldData::UInt(v) => x.array(VtkType::UInt32, f.name, 1, &u32_bytes(v)),
        }
    }
    x.close("PointData");
    x.open("Points", "");
    x.vec3_array("Points", frame.positions);
    x.close("Points");
    x.open("Cells", "");
    let n64 = n as i64;
    x.array(VtkType::Int64, "connectivity", 1, &i64_seq_bytes(0..n64));
    x.array(VtkType::Int64, "offsets", 1, &i64_seq_bytes(1..n64 + 1));
    // VTK_VERTEX = 1
    x.array(VtkType::UInt8, "types", 1, &vec![1u8; n]);
    x.close("Cells");
    x.close("Piece");
    x.write("UnstructuredGrid", path)
}

/// Write the baked boundary grid as `.vti` (ImageData) with point data `phi`, `psi`,
/// `grad_psi` and `normal` (= ∇φ). Uncompressed appended binary. Returns the file size.
pub fn write_vti(path: &Path, grid: &BoundaryGrid) -> Result<u64> {
    let [nx, ny, nz] = grid.dims;
    let n = nx * ny * nz;
    if grid.phi.len() != n
        || grid.psi.len() != n
        || grid.grad_psi.len() != n
        || grid.grad_phi.len() != n
    {
        return Err(crate::Error::input(
            path,
            "boundary grid",
            format!("the arrays do not match the grid size {nx}×{ny}×{nz}"),
            "convert the grid with BoundaryGrid::to_dense",
        ));
    }
    let ext = format!(
        "0 {} 0 {} 0 {}",
        nx.saturating_sub(1),
        ny.saturating_sub(1),
        nz.saturating_sub(1)
    );
    let o = grid.origin;
    let c = grid.cell;
    let mut x = VtkXml::new("ImageData", ONCE_PER_RUN);
    x.open(
        "ImageData",
        &format!(
            "WholeExtent=\"{ext}\" Origin=\"{:e} {:e} {:e}\" Spacing=\"{c:e} {c:e} {c:e}\"",
            o.x, o.y, o.z
        ),
    );
    x.open("Piece", &format!("Extent=\"{ext}\""));
    x.open("PointData", "Scalars=\"phi\" Vectors=\"normal\"");
    x.array(VtkType::Float32, "phi", 1, &f32_bytes(&grid.phi));
    x.array(VtkType::Float32, "psi", 1, &f32_bytes(&grid.psi));
    x.vec3_array("grad_psi", &grid.grad_psi);
    x.vec3_array("normal", &grid.grad_phi);
    x.close("PointData");
    x.close("Piece");
    x.write("ImageData", path)
}

/// Files written once per run (grids, surfaces) use inline base64: a little larger than
/// appended raw, but every VTK XML reader takes it (vtkio 0.6 cannot parse appended raw data).
const ONCE_PER_RUN: VtuFormat = VtuFormat {
    encoding: crate::export::spec::VtuEncoding::Base64,
    compression: crate::export::spec::VtuCompression::None,
};

/// Write a triangle surface (terrain, obstacle) as `.vtp` PolyData. Returns the file size.
pub fn write_vtp_surface(
    path: &Path,
    vertices: &[[f32; 3]],
    triangles: &[[u32; 3]],
) -> Result<u64> {
    let v: Vec<Vec3A> = vertices.iter().map(|&p| Vec3A::from(p)).collect();
    write_vtp_mesh(path, &VtpMesh::new(&v, triangles), ONCE_PER_RUN)
}

/// A triangle mesh with optional point normals and a per-triangle integer tag for `.vtp`.
#[derive(Debug, Clone, Copy)]
pub struct VtpMesh<'a> {
    /// Points.
    pub vertices: &'a [Vec3A],
    /// Triangles indexing `vertices`.
    pub triangles: &'a [[u32; 3]],
    /// Unit normals per point (point data `Normals`, set as the active normals).
    pub normals: Option<&'a [Vec3A]>,
    /// Cell data `(name, one value per triangle)`.
    pub cell_tag: Option<(&'a str, &'a [u8])>,
}

impl<'a> VtpMesh<'a> {
    /// Points and triangles only.
    pub fn new(vertices: &'a [Vec3A], triangles: &'a [[u32; 3]]) -> Self {
        VtpMesh {
            vertices,
            triangles,
            normals: None,
            cell_tag: None,
        }
    }
}

/// Write `mesh` as `.vtp` PolyData in `format`. Returns the file size.
pub fn write_vtp_mesh(path: &Path, mesh: &VtpMesh, format: VtuFormat) -> Result<u64> {
    let (vertices, triangles) = (mesh.vertices, mesh.triangles);
    if let Some((t, tri)) = triangles
        .iter()
        .enumerate()
        .find(|(_, t)| t.iter().any(|&i| i as usize >= vertices.len()))
    {
        return Err(crate::Error::input(
            path,
            format!("triangle {t}"),
            format!(
                "vertex index in {tri:?} is out of range (0..{})",
                vertices.len()
            ),
            "pass triangles that index the given vertices",
        ));
    }
    let mut x = VtkXml::new("PolyData", format);
    x.open("PolyData", "");
    x.open(
        "Piece",
        &format!(
            "NumberOfPoints=\"{}\" NumberOfVerts=\"0\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"{}\"",
            vertices.len(),
            triangles.len()
        ),
    );
    if let Some(n) = mesh.normals {
        x.open("PointData", "Normals=\"Normals\"");
        x.vec3_array("Normals", n);
        x.close("PointData");
    }
    if let Some((name, tag)) = mesh.cell_tag {
        x.open("CellData", &format!("Scalars=\"{name}\""));
        x.array(VtkType::UInt8, name, 1, tag);
        x.close("CellData");
    }
    x.open("Points", "");
    x.vec3_array("Points", vertices);
    x.close("Points");
    x.open("Polys", "");
    let conn: Vec<u8> = triangles
        .iter()
        .flatten()
        .flat_map(|&i| (i as i64).to_le_bytes())
        .collect();
    x.array(VtkType::Int64, "connectivity", 1, &conn);
    let nt = triangles.len() as i64;
    let offs: Vec<u8> = (1..=nt).flat_map(|k| (3 * k).to_le_bytes()).collect();
    x.array(VtkType::Int64, "offsets", 1, &offs);
    x.close("Polys");
    x.close("Piece");
    x.write("PolyData", path)
}

/// The `.vtu` sink: `vtk/frame_NNNNN.vtu` for every frame plus `frames.pvd`.
pub struct VtuSink {
    format: VtuFormat,
    out_dir: std::path::PathBuf,
    pvd: super::pvd::PvdWriter,
}

impl VtuSink {
    /// A sink writing into `out_dir`.
    pub fn new(out_dir: &Path, format: VtuFormat) -> Self {
        VtuSink {
            format,
            out_dir: out_dir.to_path_buf(),
            pvd: super::pvd::PvdWriter::new(&out_dir.join(crate::run_dir::layout::FRAMES_PVD)),
        }
    }
}

impl super::frame::FrameSink for VtuSink {
    fn begin(&mut self, _info: &super::frame::RunInfo) -> Result<()> {
        super::io::create_dir(&self.out_dir.join(OutputFormat::Vtu.dir()))?;
        // An empty but valid collection from the start.
        self.pvd.write()
    }

    fn resume(
        &mut self,
        _info: &super::frame::RunInfo,
        earlier: &[super::manifest::FrameRecord],
    ) -> Result<()> {
        super::io::create_dir(&self.out_dir.join(OutputFormat::Vtu.dir()))?;
        self.pvd.extend(super::manifest::vtu_entries(earlier));
        self.pvd.write()
    }

    fn frame(&mut self, frame: &FrameView) -> Result<Vec<String>> {
        let rel = frame_file(OutputFormat::Vtu, frame.index);
        write_vtu(&self.out_dir.join(&rel), frame, self.format)?;
        self.pvd.push(frame.time, &rel)?;
        Ok(vec![rel])
    }

    fn finish(&mut self) -> Result<()> {
        self.pvd.write()
    }
}
