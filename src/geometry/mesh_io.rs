//! Obstacle mesh readers: Wavefront OBJ (tobj, `triangulate` only, so UV seams do not split
//! vertices), STL ASCII/binary (stl_io, vertices merged) and PLY ASCII/binary (ply-rs-bw).

use std::{fs::File, io::BufReader, path::Path};

use glam::Vec3;
use ply_rs_bw::{
    parser::Parser,
    ply::{DefaultElement, Property},
};

use crate::{Error, Result};

/// A triangle mesh as read from a file.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RawMesh {
    /// Vertex positions.
    pub vertices: Vec<Vec3>,
    /// Triangles as vertex indices (checked to be in range).
    pub triangles: Vec<[u32; 3]>,
}

fn bad(path: &Path, problem: impl std::fmt::Display) -> Error {
    Error::input(
        path,
        "",
        problem,
        "export the mesh again as OBJ, STL or PLY with triangle or polygon faces",
    )
}

/// Read a mesh by extension (.obj, .stl, .ply).
pub fn read(path: &Path) -> Result<RawMesh> {
    if !path.exists() {
        return Err(Error::input(
            path,
            "",
            "the mesh file does not exist",
            "check the path (it is relative to the scene file)",
        ));
    }
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    let m = match ext.as_str() {
        "obj" => read_obj(path)?,
        "stl" => read_stl(path)?,
        "ply" => read_ply(path)?,
        _ => {
            return Err(Error::input(
                path,
                "",
                format!("unknown mesh extension '.{ext}'"),
                "use .obj, .stl or .ply",
            ))
        }
    };
    validate_indices(&m, path)?;
    if m.triangles.is_empty() {
        return Err(bad(path, "the mesh has no triangles"));
    }
    if m.vertices.iter().any(|v| !v.is_finite()) {
        return Err(bad(path, "a vertex coordinate is NaN or infinite"));
    }
    Ok(m)
}

/// Every index must name an existing vertex.
pub fn validate_indices(m: &RawMesh, path: &Path) -> Result<()> {
    let n = m.vertices.len();
    if let Some((t, tri)) = m
        .triangles
        .iter()
        .enumerate()
        .find(|(_, t)| t.iter().any(|&i| i as usize >= n))
    {
        return Err(Error::input(
            path,
            format!("face {}", t + 1),
            format!(
                "vertex index out of range ({:?}, the mesh has {n} vertices; OBJ counts from 1)",
                tri.map(|i| i as i64 + 1)
            ),
            "fix or re-export the mesh",
        ));
    }
    Ok(())
}

fn read_obj(path: &Path) -> Result<RawMesh> {
    let opts = tobj::LoadOptions {
        triangulate: true,
        ..Default::default()
    };
    let (models, _) =
        tobj::load_obj(path, &opts).map_err(|e| bad(path, format!("cannot read OBJ ({e})")))?;
    let mut m = RawMesh::default();
    for model in models {
        let base = m.vertices.len() as u32;
        let p = &model.mesh.positions;
        let nv = p.len() / 3;
        m.vertices
            .extend(p.chunks_exact(3).map(|c| Vec3::new(c[0], c[1], c[2])));
        for t in model.mesh.indices.chunks_exact(3) {
            if t.iter().any(|&i| i as usize >= nv) {
                return Err(Error::input(
                    path,
                    format!("object '{}'", model.name),
                    format!(
                        "face index out of range ({} {} {}; the object has {nv} vertices)",
                        t[0] + 1,
                        t[1] + 1,
                        t[2] + 1
                    ),
                    "fix or re-export the mesh",
                ));
            }
            m.triangles.push([base + t[0], base + t[1], base + t[2]]);
        }
    }
    Ok(m)
}

fn read_stl(path: &Path) -> Result<RawMesh> {
    let mut f = File::open(path).map_err(|e| Error::io(path, e))?;
    let im = stl_io::read_stl(&mut f).map_err(|e| bad(path, format!("cannot read STL ({e})")))?;
    Ok(RawMesh {
        vertices: im
            .vertices
            .iter()
            .map(|v| Vec3::new(v[0], v[1], v[2]))
            .collect(),
        triangles: im
            .faces
            .iter()
            .map(|f| f.vertices.map(|i| i as u32))
            .collect(),
    })
}

fn scalar(p: &Property) -> Option<f64> {
    Some(match p {
        Property::Float(v) => *v as f64,
        Property::Double(v) => *v,
        other => other.to_f32_lossy()? as f64,
    })
}

fn index_list(p: &Property) -> Option<Vec<i64>> {
    Some(match p {
        Property::ListInt(v) => v.iter().map(|&x| x as i64).collect(),
        Property::ListUInt(v) => v.iter().map(|&x| x as i64).collect(),
        Property::ListShort(v) => v.iter().map(|&x| x as i64).collect(),
        Property::ListUShort(v) => v.iter().map(|&x| x as i64).collect(),
        Property::ListChar(v) => v.iter().map(|&x| x as i64).collect(),
        Property::ListUChar(v) => v.iter().map(|&x| x as i64).collect(),
        _ => return None,
    })
}

fn read_ply(path: &Path) -> Result<RawMesh> {
    let f = File::open(path).map_err(|e| Error::io(path, e))?;
    let ply = Parser::<DefaultElement>::new()
        .read_ply(&mut BufReader::new(f))
        .map_err(|e| bad(path, format!("cannot read PLY ({e})")))?;
    let mut m = RawMesh::default();
    let verts = ply
        .payload
        .get("vertex")
        .ok_or_else(|| bad(path, "no 'vertex' element"))?;
    for (k, v) in verts.iter().enumerate() {
        let c = |n: &str| v.get(n).and_then(scalar);
        match (c("x"), c("y"), c("z")) {
            (Some(x), Some(y), Some(z)) => m.vertices.push(Vec3::new(x as f32, y as f32, z as f32)),
            _ => {
                return Err(Error::input(
                    path,
                    format!("vertex {k}"),
                    "missing numeric x, y or z",
                    "export vertex positions as x y z",
                ))
            }
        }
    }
    let faces = ply
        .payload
        .get("face")
        .ok_or_else(|| bad(path, "no 'face' element (a point cloud is not a solid)"))?;
    for (k, f) in faces.iter().enumerate() {
        let idx = f
            .get("vertex_indices")
            .or_else(|| f.get("vertex_index"))
            .and_then(index_list)
            .ok_or_else(|| {
                Error::input(
                    path,
                    format!("face {k}"),
                    "no integer list 'vertex_indices'",
                    "export faces with vertex_indices",
                )
            })?;
        if idx.len() < 3 || idx.iter().any(|&i| i < 0) {
            return Err(Error::input(
                path,
                format!("face {k}"),
                format!("bad vertex list {idx:?}"),
                "fix or re-export the mesh",
            ));
        }
        for w in 1..idx.len() - 1 {
            m.triangles
                .push([idx[0] as u32, idx[w] as u32, idx[w + 1] as u32]);
        }
    }
    Ok(m)
}
