//! GeoTIFF reader (the `tiff` crate directly; `image` cannot decode int16/float32 rasters).
//!
//! Supports one-band int16, uint16, int32, float32 and float64 samples, in strips or tiles;
//! `ModelPixelScale` + `ModelTiepoint` for the georeference, `GDAL_NODATA` for voids, and
//! `GTModelTypeGeoKey` / `GTRasterTypeGeoKey` from the GeoKey directory for the CRS kind and
//! pixel-is-area vs pixel-is-point.

use std::{fs::File, io::BufReader, path::Path};

use tiff::{
    decoder::{Decoder, DecodingResult},
    tags::Tag,
    ColorType,
};

use super::heightmap::{Crs, Heightmap};
use crate::{Error, Result};

/// Read a GeoTIFF DEM.
pub fn read(path: &Path) -> Result<Heightmap> {
    let file = File::open(path).map_err(|e| Error::io(path, e))?;
    let tiff_err = |e: tiff::TiffError| {
        Error::input(
            path,
            "",
            format!("not a readable TIFF ({e})"),
            "give a GeoTIFF with one band of int16, uint16 or float32 samples",
        )
    };
    let mut dec = Decoder::new(BufReader::new(file)).map_err(tiff_err)?;
    let (w, h) = dec.dimensions().map_err(tiff_err)?;
    let ct = dec.colortype().map_err(tiff_err)?;
    let unsupported = |what: String| {
        Error::input(
            path,
            "samples",
            format!("unsupported sample format: {what}"),
            "convert the DEM to one band of int16, uint16 or float32 (e.g. gdal_translate -ot Float32)",
        )
    };
    if !matches!(
        ct,
        ColorType::Gray(16) | ColorType::Gray(32) | ColorType::Gray(64)
    ) {
        return Err(unsupported(format!("colour type {ct:?}")));
    }
    let data = dec.read_image().map_err(tiff_err)?;
    let values: Vec<f32> = match data {
        DecodingResult::I16(v) => v.into_iter().map(|x| x as f32).collect(),
        DecodingResult::U16(v) => v.into_iter().map(|x| x as f32).collect(),
        DecodingResult::I32(v) => v.into_iter().map(|x| x as f32).collect(),
        DecodingResult::F32(v) => v,
        DecodingResult::F64(v) => v.into_iter().map(|x| x as f32).collect(),
        _ => return Err(unsupported(format!("{ct:?} with this sample type"))),
    };
    let (nx, ny) = (w as usize, h as usize);
    if values.len() != nx * ny {
        return Err(unsupported(format!(
            "{} samples for a {nx} x {ny} image (more than one band?)",
            values.len()
        )));
    }
    let nodata = dec
        .get_tag_ascii_string(Tag::GdalNodata)
        .ok()
        .and_then(|s| {
            s.trim_matches(|c: char| c == '\0' || c.is_whitespace())
                .parse::<f64>()
                .ok()
        })
        .map(|v| v as f32);
    let scale = dec.get_tag_f64_vec(Tag::ModelPixelScaleTag).ok();
    let tie = dec.get_tag_f64_vec(Tag::ModelTiepointTag).ok();
    let keys = dec
        .get_tag_u32_vec(Tag::GeoKeyDirectoryTag)
        .ok()
        .unwrap_or_default();
    let geokey = |id: u32| {
        keys.chunks_exact(4)
            .skip(1)
            .find(|k| k[0] == id && k[1] == 0)
            .map(|k| k[3])
    };
    let model_type = geokey(1024); // 1 projected, 2 geographic
    let pixel_is_point = geokey(1025) == Some(2);

    let mut hm = Heightmap::from_north_up(nx, ny, &values, |v| Some(v) == nodata);
    let (sx, sy) = match &scale {
        Some(s) if s.len() >= 2 && s[0] > 0.0 && s[1] > 0.0 => (s[0], s[1]),
        _ => (1.0, 1.0),
    };
    hm.dx = sx;
    hm.dy = sy;
    if let Some(t) = tie.filter(|t| t.len() >= 6) {
        // Raster (i, j) = (t0, t1) maps to model (t3, t4); j grows southwards.
        let half = if pixel_is_point { 0.0 } else { 0.5 };
        let x_first = t[3] + (half - t[0]) * sx;
        let y_top = t[4] - (half - t[1]) * sy;
        hm.x0 = x_first;
        hm.y0 = y_top - (ny - 1) as f64 * sy;
    }
    hm.crs = match model_type {
        Some(2) => Crs::Geographic,
        Some(1) => Crs::Projected,
        _ if scale.is_some() && sx < 0.01 => Crs::Geographic,
        _ if scale.is_some() => Crs::Projected,
        _ => Crs::Local,
    };
    Ok(hm)
}
