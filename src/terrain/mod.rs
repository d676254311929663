//! DEM readers and heightmap operations (ESRI ASCII, SRTM .hgt, GeoTIFF, 16-bit PNG).

use serde::{Deserialize, Serialize};

/// A `[[boundary]] type = "terrain"` entry of a scene.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TerrainSpec {
    /// DEM file, relative to the scene file.
    pub file: String,
}

impl TerrainSpec {
    /// The solid this terrain describes, for a scene in `scene_dir`.
    pub fn solid(
        &self,
        scene_dir: &std::path::Path,
    ) -> crate::Result<Box<dyn crate::boundary::SignedDistance>> {
        Err(crate::Error::input(
            scene_dir.join(&self.file),
            "",
            "terrain boundaries are not implemented yet",
            "use a tank",
        ))
    }
}
