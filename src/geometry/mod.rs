//! Obstacle meshes (OBJ, STL, PLY) and their signed distance.
//!
//! A mesh becomes a parry3d `TriMesh` with `TriMeshFlags::ORIENTED` (without that flag
//! parry reports every point as outside). **Open meshes are refused**: a mesh with boundary
//! (hole) edges, non-manifold edges or inconsistent winding has no well-defined inside, and
//! parry's pseudo-normal sign can flip whole regions near a hole. The error names the counts and
//! the fix; `allow_open = true` accepts such a mesh anyway (signs may be wrong near holes).
//! Inward-facing meshes (negative volume) are flipped; unreferenced vertices are ignored.

pub mod mesh_io;
pub mod topology;
pub mod tri;

use std::path::Path;

use glam::{Mat3, Vec3, Vec3A};
use parry3d::{
    math::Pose,
    query::PointQuery,
    shape::{TriMesh, TriMeshFlags},
};
use serde::{Deserialize, Serialize};

pub use mesh_io::RawMesh;
pub use topology::MeshReport;

use crate::boundary::SignedDistance;
use crate::{Error, Result};

/// Uniform or per-axis scale.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Scale {
    /// Same factor on every axis.
    Uniform(f64),
    /// Factors for x, y, z.
    Axes([f64; 3]),
}

impl Scale {
    fn axes(self) -> Vec3 {
        match self {
            Scale::Uniform(s) => Vec3::splat(s as f32),
            Scale::Axes(a) => Vec3::new(a[0] as f32, a[1] as f32, a[2] as f32),
        }
    }
}

/// A `[[boundary]] type = "mesh"` entry of a scene: `x' = R·(scale ∘ x) + translate`, with
/// `R` the rotation by `rotate[0]` degrees about x, then `rotate[1]` about y, then `rotate[2]`
/// about z.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MeshSpec {
    /// Mesh file, relative to the scene file.
    pub file: String,
    /// Scale (number or [x, y, z]); default 1.
    #[serde(default)]
    pub scale: Option<Scale>,
    /// Rotation in degrees about x, y, z (applied in that order).
    #[serde(default)]
    pub rotate: Option<[f64; 3]>,
    /// Translation in metres.
    #[serde(default)]
    pub translate: Option<[f64; 3]>,
    /// Accept a mesh that is not watertight (signs near holes may be wrong).
    #[serde(default)]
    pub allow_open: bool,
}

impl MeshSpec {
    /// A spec with only a file.
    pub fn new(file: impl Into<String>) -> Self {
        MeshSpec {
            file: file.into(),
            scale: None,
            rotate: None,
            translate: None,
            allow_open: false,
        }
    }

    /// The transform of the spec as (linear part, translation).
    fn transform(&self) -> (Mat3, Vec3) {
        let s = self.scale.map(Scale::axes).unwrap_or(Vec3::ONE);
        let r = self
            .rotate
            .unwrap_or([0.0; 3])
            .map(|d| (d as f32).to_radians());
        let rot =
            Mat3::from_rotation_z(r[2]) * Mat3::from_rotation_y(r[1]) * Mat3::from_rotation_x(r[0]);
        let t = self.translate.unwrap_or([0.0; 3]);
        (
            rot * Mat3::from_diagonal(s),
            Vec3::new(t[0] as f32, t[1] as f32, t[2] as f32),
        )
    }

    /// Read, transform and check the mesh.
    pub fn mesh(&self, scene_dir: &Path) -> Result<MeshSolid> {
        let path = scene_dir.join(&self.file);
        let mut raw = mesh_io::read(&path)?;
        let (lin, t) = self.transform();
        if lin.determinant().abs() < 1e-12 {
            return Err(Error::input(
                &path,
                "scale",
                "the scale makes the mesh flat",
                "give non-zero scale factors",
            ));
        }
        for v in &mut raw.vertices {
            *v = lin * *v + t;
        }
        if lin.determinant() < 0.0 {
            raw.triangles.iter_mut().for_each(|t| t.swap(1, 2));
        }
        MeshSolid::new(raw, &path, self.allow_open, &self.cache_tag())
    }

    fn cache_tag(&self) -> String {
        format!(
            "{:?}{:?}{:?}{}",
            self.scale, self.rotate, self.translate, self.allow_open
        )
    }

    /// The solid this mesh describes, for a scene in `scene_dir`.
    pub fn solid(&self, scene_dir: &Path) -> Result<Box<dyn SignedDistance>> {
        Ok(Box::new(self.mesh(scene_dir)?))
    }

    /// Like [`MeshSpec::solid`], and also refuse a mesh that lies entirely outside the domain
    /// box `[lo, hi]`.
    pub fn solid_in_domain(
        &self,
        scene_dir: &Path,
        lo: Vec3A,
        hi: Vec3A,
    ) -> Result<Box<dyn SignedDistance>> {
        let m = self.mesh(scene_dir)?;
        let (a, b) = m.bounds;
        if (0..3).any(|k| b[k] < lo[k] || a[k] > hi[k]) {
            return Err(Error::input(
                scene_dir.join(&self.file),
                "",
                format!("the mesh (bounds {a:?} → {b:?} after scale/rotate/translate) lies entirely outside the domain {lo:?} → {hi:?}"),
                "check translate and scale (units: the mesh file's units times scale = metres)",
            ));
        }
        Ok(Box::new(m))
    }
}

/// A closed triangle mesh as a signed-distance solid (parry3d, ORIENTED).
pub struct MeshSolid {
    mesh: TriMesh,
    /// Bounds of the transformed mesh.
    pub bounds: (Vec3A, Vec3A),
    /// What the topology check found.
    pub report: MeshReport,
    key: String,
}

impl MeshSolid {
    /// The transformed surface as vertex positions and triangles (for exporters).
    pub fn surface(&self) -> (Vec<[f32; 3]>, Vec<[u32; 3]>) {
        let v = self
            .mesh
            .vertices()
            .iter()
            .map(|p| [p.x, p.y, p.z])
            .collect();
        (v, self.mesh.indices().to_vec())
    }

    /// Check `raw` and build the solid; `path` names the mesh in errors.
    pub fn new(mut raw: RawMesh, path: &Path, allow_open: bool, tag: &str) -> Result<Self> {
        let report = topology::check(&raw);
        if !report.is_watertight() && !allow_open {
            return Err(Error::input(
                path,
                "",
                format!(
                    "the mesh is not watertight: {} boundary (hole) edges, {} non-manifold edges, {} edges with inconsistent winding, so its inside is not defined",
                    report.boundary_edges, report.non_manifold_edges, report.inconsistent_edges
                ),
                "close the holes and make the normals consistent (e.g. MeshLab: Close Holes + Re-Orient all faces coherently; Blender: 3D-Print toolbox), or set allow_open = true to accept approximate signs",
            ));
        }
        if report.volume < 0.0 {
            raw.triangles.iter_mut().for_each(|t| t.swap(1, 2));
        }
        let mut lo = Vec3A::splat(f32::INFINITY);
        let mut hi = Vec3A::splat(f32::NEG_INFINITY);
        for v in &raw.vertices {
            lo = lo.min((*v).into());
            hi = hi.max((*v).into());
        }
        let mut sha = sha2::Sha256::new();
        use sha2::Digest;
        for v in &raw.vertices {
            sha.update(v.x.to_le_bytes());
            sha.update(v.y.to_le_bytes());
            sha.update(v.z.to_le_bytes());
        }
        for t in &raw.triangles {
            for i in t {
                sha.update(i.to_le_bytes());
            }
        }
        let hex: String = sha.finalize()[..12]
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect();
        let key = format!("mesh[{hex}{tag}]");
        let mesh = TriMesh::with_flags(
            raw.vertices,
            raw.triangles,
            TriMeshFlags::ORIENTED | TriMeshFlags::MERGE_DUPLICATE_VERTICES,
        )
        .map_err(|e| {
            Error::input(
                path,
                "",
                format!("parry3d rejected the mesh ({e:?})"),
                "fix or re-export the mesh",
            )
        })?;
        Ok(MeshSolid {
            mesh,
            bounds: (lo, hi),
            report,
            key,
        })
    }

    /// Distance to the bounding box (0 inside it): a lower bound of |φ| outside the box.
    fn box_distance(&self, x: Vec3A) -> f32 {
        let (lo, hi) = self.bounds;
        (lo - x).max(x - hi).max(Vec3A::ZERO).length()
    }
}

impl SignedDistance for MeshSolid {
    fn distance(&self, x: Vec3A) -> f32 {
        self.mesh
            .distance_to_point(&Pose::IDENTITY, x.into(), false)
    }

    fn distance_bounded(&self, x: Vec3A, max: f32) -> f32 {
        let b = self.box_distance(x);
        if b >= max {
            b
        } else {
            self.distance(x)
        }
    }

    fn bounds(&self) -> Option<(Vec3A, Vec3A)> {
        Some(self.bounds)
    }

    fn cache_key(&self) -> String {
        self.key.clone()
    }
}
