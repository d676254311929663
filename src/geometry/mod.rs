//! Obstacle meshes (OBJ, STL, PLY) and their signed distance.

use serde::{Deserialize, Serialize};

/// A `[[boundary]] type = "mesh"` entry of a scene.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MeshSpec {
    /// Mesh file, relative to the scene file.
    pub file: String,
}

impl MeshSpec {
    /// The solid this mesh describes, for a scene in `scene_dir`.
    pub fn solid(
        &self,
        scene_dir: &std::path::Path,
    ) -> crate::Result<Box<dyn crate::boundary::SignedDistance>> {
        Err(crate::Error::input(
            scene_dir.join(&self.file),
            "",
            "mesh boundaries are not implemented yet",
            "use a tank",
        ))
    }
}
