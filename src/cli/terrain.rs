//! `pcsph terrain`: inspect a DEM, or convert it to a 16-bit PNG + JSON sidecar (what
//! POV-Ray's `height_field` needs).

use std::path::{Path, PathBuf};

use clap::Args;

use pcsph::terrain::{self, Crop, CropUnit, Fit, NodataPolicy, TerrainSpec};
use pcsph::{Error, Result};

/// Arguments of `pcsph terrain`.
#[derive(Debug, Args)]
pub struct TerrainArgs {
    /// DEM file (.asc, .hgt, .tif, .png).
    pub input: PathBuf,
    /// Print size, cell size, elevation range, nodata count and CRS kind.
    #[arg(long)]
    pub info: bool,
    /// Elevation of PNG values 0 and 65535 (input), e.g. `454,4810`.
    #[arg(long, value_name = "LO,HI")]
    pub z_range: Option<String>,
    /// Crop window in metres from the south-west sample: `X0,Y0,X1,Y1`.
    #[arg(long, value_name = "X0,Y0,X1,Y1")]
    pub crop: Option<String>,
    /// Crop window in samples (i east, j north, inclusive): `I0,J0,I1,J1`.
    #[arg(long, value_name = "I0,J0,I1,J1", conflicts_with = "crop")]
    pub crop_cells: Option<String>,
    /// Fit to this horizontal size in metres: `SX,SY`.
    #[arg(long, value_name = "SX,SY")]
    pub fit: Option<String>,
    /// Resample to this sample spacing (metres, after --fit).
    #[arg(long)]
    pub cell: Option<f64>,
    /// Vertical exaggeration.
    #[arg(long)]
    pub exaggeration: Option<f64>,
    /// Nodata policy: nearest, lowest or error.
    #[arg(long, default_value = "nearest")]
    pub nodata: String,
    /// Write a 16-bit grayscale PNG here (plus OUT.json with its z range and cell size).
    #[arg(long, value_name = "OUT")]
    pub png16: Option<PathBuf>,
}

fn numbers<const N: usize>(s: &str, flag: &str) -> Result<[f64; N]> {
    let v = pcsph::workflow::from_dem::numbers(s, flag, N)?;
    Ok(std::array::from_fn(|k| v[k]))
}

/// The spec the command line describes.
pub fn spec(args: &TerrainArgs) -> Result<TerrainSpec> {
    let mut s = TerrainSpec::new(args.input.to_string_lossy());
    s.z_range = args
        .z_range
        .as_deref()
        .map(|z| numbers::<2>(z, "--z-range"))
        .transpose()?;
    s.nodata = match args.nodata.as_str() {
        "nearest" => NodataPolicy::Nearest,
        "lowest" => NodataPolicy::Lowest,
        "error" => NodataPolicy::Error,
        o => {
            return Err(Error::input(
                "--nodata",
                "",
                format!("unknown policy '{o}'"),
                "use nearest, lowest or error",
            ))
        }
    };
    let crop = |v: [f64; 4], unit| Crop {
        x: [v[0], v[2]],
        y: [v[1], v[3]],
        unit,
    };
    if let Some(c) = &args.crop {
        s.crop = Some(crop(numbers::<4>(c, "--crop")?, CropUnit::M));
    }
    if let Some(c) = &args.crop_cells {
        s.crop = Some(crop(numbers::<4>(c, "--crop-cells")?, CropUnit::Cells));
    }
    if let Some(f) = &args.fit {
        s.fit = Some(Fit {
            size: numbers::<2>(f, "--fit")?,
            origin: [0.0, 0.0],
            base: 0.0,
            relief: None,
        });
    }
    s.cell = args.cell;
    s.exaggeration = args.exaggeration;
    Ok(s)
}

/// Run `pcsph terrain`.
pub fn run(args: &TerrainArgs) -> Result<()> {
    if !args.info && args.png16.is_none() {
        return Err(Error::input(
            &args.input,
            "",
            "nothing to do",
            "give --info and/or --png16 OUT",
        ));
    }
    let s = spec(args)?;
    if args.info {
        let raw = terrain::read_dem(&args.input, None, s.z_range, None)?;
        println!("{}", info_text(&args.input, &raw));
    }
    if let Some(out) = &args.png16 {
        let (hm, rep) = s.heightmap(Path::new(""))?;
        write_png16(out, &hm)?;
        eprintln!(
            "wrote {} ({} x {} samples, cell {:.4} x {:.4} m, {} nodata filled) and its .json sidecar",
            out.display(),
            hm.nx,
            hm.ny,
            hm.dx,
            hm.dy,
            rep.filled
        );
    }
    Ok(())
}

/// The `--info` text of a raw DEM.
pub fn info_text(path: &Path, hm: &terrain::Heightmap) -> String {
    let (lo, hi) = hm.z_range().unwrap_or((f32::NAN, f32::NAN));
    let unit = if hm.crs == terrain::Crs::Geographic {
        "deg"
    } else {
        "m"
    };
    let mut t = format!(
        "file: {}\nsize: {} x {} samples\ncell: {} x {} {unit}\nelevation: {lo} .. {hi} m (mean {:.2})\nnodata: {} of {}\ncrs: {}\norigin: {}, {} (south-west sample)",
        path.display(),
        hm.nx,
        hm.ny,
        hm.dx,
        hm.dy,
        hm.z_mean().unwrap_or(f64::NAN),
        hm.nodata_count(),
        hm.z.len(),
        hm.crs,
        hm.x0,
        hm.y0
    );
    if hm.crs == terrain::Crs::Geographic {
        let m = terrain::ops::to_metric(hm);
        t += &format!(
            "\ncell (metric at the map's latitude): {:.2} x {:.2} m",
            m.dx, m.dy
        );
    }
    t
}

/// Write `hm` as a 16-bit PNG mapping its z range to 0..65535, and `OUT.json` with
/// `z_min`, `z_max`, `cell` and the sample count.
pub fn write_png16(out: &Path, hm: &terrain::Heightmap) -> Result<()> {
    let (lo, hi) = hm.z_range().unwrap_or((0.0, 0.0));
    terrain::png16::write(out, hm, (lo, hi))?;
    let (ex, ey) = hm.extent();
    let side = serde_json::json!({
        "png": out.file_name().map(|n| n.to_string_lossy().to_string()),
        "z_min": lo, "z_max": hi,
        "cell": [hm.dx, hm.dy],
        "samples": [hm.nx, hm.ny],
        "extent": [ex, ey],
        "origin": [hm.x0, hm.y0],
        "row0": "north",
    });
    let json = out.with_extension("json");
    std::fs::write(
        &json,
        serde_json::to_string_pretty(&side).unwrap_or_default(),
    )
    .map_err(|e| Error::io(&json, e))
}
