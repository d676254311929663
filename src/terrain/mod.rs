//! DEM readers and heightmap operations (ESRI ASCII, SRTM .hgt, GeoTIFF, 16-bit PNG), and
//! the terrain entry of a scene.
//!
//! Pipeline of a [`TerrainSpec`]: read → fill nodata → geographic → metric → crop →
//! exaggerate → fit to the domain → resample → [`solid::HeightmapSolid`].

pub mod asc;
pub mod geotiff;
pub mod heightmap;
pub mod hgt;
pub mod ops;
pub mod png16;
pub mod solid;

use std::path::Path;

use serde::{Deserialize, Serialize};

pub use heightmap::{Crs, Heightmap};
pub use ops::{Crop, CropUnit, Fit, NodataPolicy};

use crate::{Error, Result};

/// DEM file formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DemFormat {
    /// ESRI ASCII grid.
    Asc,
    /// SRTM .hgt tile.
    Hgt,
    /// GeoTIFF.
    Tiff,
    /// 16-bit grayscale PNG (needs a z range).
    Png,
}

impl DemFormat {
    /// Format from the file extension.
    pub fn from_path(path: &Path) -> Result<Self> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .unwrap_or("")
            .to_ascii_lowercase();
        Ok(match ext.as_str() {
            "asc" | "grd" => DemFormat::Asc,
            "hgt" => DemFormat::Hgt,
            "tif" | "tiff" | "gtiff" => DemFormat::Tiff,
            "png" => DemFormat::Png,
            _ => return Err(Error::input(
                path,
                "",
                format!("unknown DEM extension '.{ext}'"),
                "use .asc, .hgt, .tif or .png, or set format = \"asc\"|\"hgt\"|\"tiff\"|\"png\"",
            )),
        })
    }
}

/// Read a DEM file as it is (no fill, no conversion). `z_range` and `cell` are used for PNG.
pub fn read_dem(
    path: &Path,
    format: Option<DemFormat>,
    z_range: Option<[f64; 2]>,
    cell: Option<[f64; 2]>,
) -> Result<Heightmap> {
    if !path.exists() {
        return Err(Error::input(
            path,
            "",
            "the DEM file does not exist",
            "check the path (it is relative to the scene file)",
        ));
    }
    match format
        .map(Ok)
        .unwrap_or_else(|| DemFormat::from_path(path))?
    {
        DemFormat::Asc => asc::read(path),
        DemFormat::Hgt => hgt::read(path),
        DemFormat::Tiff => geotiff::read(path),
        DemFormat::Png => png16::read(path, z_range, cell),
    }
}

/// A `[[boundary]] type = "terrain"` entry of a scene.
///
/// ```toml
/// [[boundary]]
/// type = "terrain"
/// file = "terrains/dem.tif"
/// nodata = "nearest"              # nearest | lowest | error
/// crop = { x = [0, 2000], y = [0, 2000] }   # metres after conversion (or unit = "cells")
/// exaggeration = 1.5
/// fit = { size = [10, 10], origin = [0, 0], base = 0.0, relief = 1.5 }
/// cell = 0.04                     # resample (scene metres) near the particle spacing
/// ```
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TerrainSpec {
    /// DEM file, relative to the scene file.
    pub file: String,
    /// File format; default from the extension.
    #[serde(default)]
    pub format: Option<DemFormat>,
    /// Elevation of PNG value 0 and 65535 (required for PNG, ignored otherwise).
    #[serde(default)]
    pub z_range: Option<[f64; 2]>,
    /// Horizontal sample spacing [x, y] of a PNG in metres (default 1).
    #[serde(default)]
    pub png_cell: Option<[f64; 2]>,
    /// What to do with nodata samples.
    #[serde(default)]
    pub nodata: NodataPolicy,
    /// Crop window (before fitting).
    #[serde(default)]
    pub crop: Option<Crop>,
    /// Vertical exaggeration about the lowest point (default 1).
    #[serde(default)]
    pub exaggeration: Option<f64>,
    /// Scale and place the terrain in the scene (default: DEM metres as they are).
    #[serde(default)]
    pub fit: Option<Fit>,
    /// Resample to this sample spacing (scene metres, after fitting).
    #[serde(default)]
    pub cell: Option<f64>,
}

/// What [`TerrainSpec::heightmap`] did.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TerrainReport {
    /// Nodata samples filled.
    pub filled: usize,
    /// CRS of the source file.
    pub source_crs: Option<Crs>,
}

impl TerrainSpec {
    /// A spec with only a file.
    pub fn new(file: impl Into<String>) -> Self {
        TerrainSpec {
            file: file.into(),
            format: None,
            z_range: None,
            png_cell: None,
            nodata: NodataPolicy::default(),
            crop: None,
            exaggeration: None,
            fit: None,
            cell: None,
        }
    }

    /// The processed heightmap in scene coordinates.
    pub fn heightmap(&self, scene_dir: &Path) -> Result<(Heightmap, TerrainReport)> {
        let path = scene_dir.join(&self.file);
        let raw = read_dem(&path, self.format, self.z_range, self.png_cell)?;
        let mut rep = TerrainReport {
            source_crs: Some(raw.crs),
            ..Default::default()
        };
        let (filled, n) = ops::fill_nodata(&raw, self.nodata, &path)?;
        rep.filled = n;
        let mut hm = ops::to_metric(&filled);
        if let Some(c) = &self.crop {
            hm = ops::crop(&hm, c, &path)?;
        }
        if let Some(k) = self.exaggeration {
            if !(k > 0.0 && k.is_finite()) {
                return Err(Error::input(
                    &path,
                    "exaggeration",
                    format!("{k} is not a positive number"),
                    "give e.g. exaggeration = 2.0",
                ));
            }
            hm = ops::exaggerate(&hm, k);
        }
        if let Some(f) = &self.fit {
            if !(f.size[0] > 0.0 && f.size[1] > 0.0) {
                return Err(Error::input(
                    &path,
                    "fit.size",
                    format!("{:?} is not a positive size", f.size),
                    "give e.g. fit = { size = [10, 10] }",
                ));
            }
            hm = ops::fit(&hm, f);
        }
        if let Some(c) = self.cell {
            let (ex, ey) = hm.extent();
            if c.is_nan() || c <= 0.0 || ex / c > 20_000.0 || ey / c > 20_000.0 {
                return Err(Error::input(&path, "cell", format!("resample cell {c} m is not positive or gives more than 20000 samples per row for a {ex:.1} x {ey:.1} m map"), "give a cell near the particle spacing, after fit"));
            }
            hm = ops::resample(&hm, c);
        }
        Ok((hm, rep))
    }

    /// The solid this terrain describes, for a scene in `scene_dir`.
    pub fn solid(&self, scene_dir: &Path) -> Result<Box<dyn crate::boundary::SignedDistance>> {
        let (hm, _) = self.heightmap(scene_dir)?;
        Ok(Box::new(solid::HeightmapSolid::new(hm)))
    }
}
