//! The fluid surface of each frame for mesh tools: `surface/frame_NNNNN.vtp` (ParaView
//! PolyData), `.obj` (Wavefront, Blender, Houdini) and `.ply` (binary little-endian), formats
//! `surface_vtp`, `surface_obj`, `surface_ply`.
//!
//! Each file holds what the POV-Ray include draws ([`super::surface`]): the water mesh with its
//! (smoothed) vertex normals, plus every droplet (of its mesh piece's volume) and foam particle
//! (at [`FOAM_SCALE`] of the particle radius) as a small icosphere. The parts are told apart by the `.vtp`
//! cell data `part` and the `.ply` face property `part` (0 water, 1 droplet, 2 foam), and by
//! the `.obj` groups `water`, `droplets` and `foam` (Blender: Import OBJ, Split by Group).

use std::io::Write;
use std::path::{Path, PathBuf};

use glam::Vec3A;

use super::frame::{FrameSink, FrameView, RunInfo};
use super::io::{create_dir, write_atomic};
use super::spec::{OutputFormat, OutputSpec, VtuFormat};
use super::surface::{FluidSurface, SurfaceCache, SurfaceParams, FOAM_SCALE};
use super::surface_stats::icosphere;
use crate::run_dir::layout::frame_file;
use crate::Result;

/// Part tags of the triangles.
const WATER: u8 = 0;
const DROPLET: u8 = 1;
const FOAM: u8 = 2;

/// One triangle soup of water, droplets and foam with a part tag per triangle.
#[derive(Debug, Clone, Default)]
pub struct SurfaceMesh {
    /// Vertices.
    pub vertices: Vec<Vec3A>,
    /// Unit vertex normals.
    pub normals: Vec<Vec3A>,
    /// Triangles, grouped by part (water first).
    pub triangles: Vec<[u32; 3]>,
    /// Part of each triangle: 0 water, 1 droplet, 2 foam.
    pub part: Vec<u8>,
}

impl SurfaceMesh {
    /// The water mesh of `s` with its droplets (at their radii) and foam (at [`FOAM_SCALE`] ×
    /// `radius`, the particle radius) as icospheres of 80 triangles.
    pub fn new(s: &FluidSurface, radius: f32) -> Self {
        let mut m = SurfaceMesh {
            vertices: s.vertices.clone(),
            normals: s.normals.clone(),
            triangles: s.triangles.clone(),
            part: vec![WATER; s.triangles.len()],
        };
        let (ball, ball_t) = icosphere(1);
        let foam_r = vec![FOAM_SCALE * radius; s.foam.len()];
        for (centres, radii, tag) in [
            (&s.droplets, &s.droplet_radii, DROPLET),
            (&s.foam, &foam_r, FOAM),
        ] {
            for (c, &r) in centres.iter().zip(radii.iter()) {
                let base = m.vertices.len() as u32;
                m.vertices.extend(ball.iter().map(|&u| *c + u * r));
                m.normals.extend_from_slice(&ball);
                m.triangles
                    .extend(ball_t.iter().map(|t| t.map(|i| i + base)));
                m.part.extend(std::iter::repeat_n(tag, ball_t.len()));
            }
        }
        m
    }

    /// `.vtp` PolyData with `Normals` and the `part` cell data.
    pub fn write_vtp(&self, path: &Path, format: VtuFormat) -> Result<u64> {
        super::vtk::write_vtp_mesh(
            path,
            &super::vtk::VtpMesh {
                vertices: &self.vertices,
                triangles: &self.triangles,
                normals: Some(&self.normals),
                cell_tag: Some(("part", &self.part)),
            },
            format,
        )
    }

    /// Wavefront `.obj`: `v`, `vn`, then faces `f a//a b//b c//c` in groups by part.
    pub fn write_obj(&self, path: &Path) -> Result<u64> {
        write_atomic(path, |w| {
            writeln!(
                w,
                "# pcsph fluid surface: {} triangles",
                self.triangles.len()
            )?;
            for v in &self.vertices {
                writeln!(w, "v {} {} {}", v.x, v.y, v.z)?;
            }
            for n in &self.normals {
                writeln!(w, "vn {} {} {}", n.x, n.y, n.z)?;
            }
            let mut group = None;
            for (t, &p) in self.triangles.iter().zip(&self.part) {
                if group != Some(p) {
                    let name = ["water", "droplets", "foam"][p as usize];
                    writeln!(w, "g {name}")?;
                    group = Some(p);
                }
                let [a, b, c] = t.map(|i| i + 1);
                writeln!(w, "f {a}//{a} {b}//{b} {c}//{c}")?;
            }
            Ok(())
        })
    }

    /// Binary little-endian `.ply`: vertices with normals, faces with a `part` tag.
    pub fn write_ply(&self, path: &Path) -> Result<u64> {
        write_atomic(path, |w| {
            write!(
                w,
                "ply\nformat binary_little_endian 1.0\ncomment pcsph fluid surface\n\
                 element vertex {}\nproperty float x\nproperty float y\nproperty float z\n\
                 property float nx\nproperty float ny\nproperty float nz\n\
                 element face {}\nproperty list uchar uint vertex_indices\nproperty uchar part\n\
                 end_header\n",
                self.vertices.len(),
                self.triangles.len()
            )?;
            let mut buf = Vec::with_capacity(self.vertices.len() * 24);
            for (v, n) in self.vertices.iter().zip(&self.normals) {
                for c in [v.x, v.y, v.z, n.x, n.y, n.z] {
                    buf.extend_from_slice(&c.to_le_bytes());
                }
            }
            for (t, &p) in self.triangles.iter().zip(&self.part) {
                buf.push(3);
                for i in t {
                    buf.extend_from_slice(&i.to_le_bytes());
                }
                buf.push(p);
            }
            w.write_all(&buf)
        })
    }
}

/// The sink of the surface formats a scene asks for: `surface/frame_NNNNN.{vtp,obj,ply}`.
pub struct SurfaceSink {
    out_dir: PathBuf,
    formats: Vec<OutputFormat>,
    params: SurfaceParams,
    vtp_format: VtuFormat,
    cache: SurfaceCache,
}

impl SurfaceSink {
    /// A sink for the `surface_*` formats of `spec`, sharing meshes through `cache`.
    pub fn new(spec: &OutputSpec, info: &RunInfo, cache: SurfaceCache) -> Self {
        SurfaceSink {
            out_dir: info.out_dir.clone(),
            formats: spec
                .formats
                .iter()
                .filter(|f| f.is_surface())
                .copied()
                .collect(),
            params: SurfaceParams::new(spec, info.spacing),
            vtp_format: spec.vtu_format(),
            cache,
        }
    }
}

impl FrameSink for SurfaceSink {
    fn begin(&mut self, _info: &RunInfo) -> Result<()> {
        create_dir(&self.out_dir.join(OutputFormat::SurfaceVtp.dir()))
    }

    fn frame(&mut self, frame: &FrameView) -> Result<Vec<String>> {
        let mut written = Vec::new();
        let mut mesh = None;
        for &f in &self.formats {
            let rel = frame_file(f, frame.index);
            let path = self.out_dir.join(&rel);
            let m = match &mesh {
                Some(m) => m,
                None => {
                    let s = self.cache.get(&path, frame, &self.params)?;
                    mesh.insert(SurfaceMesh::new(&s, self.params.radius))
                }
            };
            match f {
                OutputFormat::SurfaceVtp => m.write_vtp(&path, self.vtp_format)?,
                OutputFormat::SurfaceObj => m.write_obj(&path)?,
                _ => m.write_ply(&path)?,
            };
            written.push(rel);
        }
        Ok(written)
    }

    fn finish(&mut self) -> Result<()> {
        Ok(())
    }
}
