//! `pcsph scene from-dem`: a complete, commented scene file from a DEM and a water body.
//!
//! The generated scene is 3D (z up). The terrain is fitted to `fit` metres (default: the
//! longer side to 10 m, aspect kept, relief scaled like the horizontal axes) with its
//! south-west sample at (0, 0) and its lowest point at z = 0. The domain is the water body's
//! box grown by how far the water can travel in the run, `|v|·T + √(2 g H)·T` (H: the drop
//! from the water's top to the lowest terrain), clipped to the terrain, and closed by side
//! walls; nothing bigger. Method bao2009 with a sound speed of ten times the largest
//! expected speed and a fixed time step that passes the correction loop's κ check at both
//! the scene and the preview spacing. The text is loaded back with [`crate::scene::parse`]
//! before it is written.

use std::path::{Component, Path, PathBuf};
use std::str::FromStr;

use crate::error::{Error, Result};
use crate::kernel::CubicSpline;
use crate::scene::Setup;
use crate::sph::stability::correction_kappa;
use crate::terrain::{self, Crop, CropUnit, Fit, Heightmap, TerrainSpec};

/// Gravity used for the reach and speed estimates (m/s²).
const G: f64 = 9.81;

/// The water body of a generated scene (scene coordinates, after the fit).
#[derive(Debug, Clone, PartialEq)]
pub enum Water {
    /// `box:X0,Y0,Z0,X1,Y1,Z1`: a block of water (parts inside the terrain are not seeded).
    Box {
        /// Minimum corner.
        min: [f64; 3],
        /// Maximum corner.
        max: [f64; 3],
    },
    /// `fill-below:Z`: a lake: every place where the terrain is below z = Z, filled to Z.
    FillBelow {
        /// Water level (scene metres; the lowest terrain point is at 0).
        z: f64,
    },
    /// `inflow:X0,Y0,X1,Y1,DEPTH`: water lying on the terrain over a footprint, DEPTH above
    /// its highest point there (give it a `--velocity` to make it flow).
    Inflow {
        /// South-west corner of the footprint.
        min: [f64; 2],
        /// North-east corner.
        max: [f64; 2],
        /// Depth above the footprint's highest terrain point.
        depth: f64,
    },
}

/// Parse comma-separated numbers for `flag`.
pub fn numbers(s: &str, flag: &str, n: usize) -> Result<Vec<f64>> {
    let v: Vec<f64> = s
        .split([',', 'x'])
        .map(|t| t.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| {
            Error::input(
                flag,
                "",
                format!("'{s}' is not {n} comma-separated numbers"),
                format!("give {n} numbers separated by commas"),
            )
        })?;
    if v.len() != n || v.iter().any(|x| !x.is_finite()) {
        return Err(Error::input(
            flag,
            "",
            format!("'{s}' does not have {n} finite numbers"),
            format!("give {n} numbers separated by commas"),
        ));
    }
    Ok(v)
}

impl FromStr for Water {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        let (kind, rest) = s.split_once(':').unwrap_or((s, ""));
        match kind {
            "box" => {
                let v = numbers(rest, "--water box:", 6)?;
                Ok(Water::Box {
                    min: [v[0], v[1], v[2]],
                    max: [v[3], v[4], v[5]],
                })
            }
            "fill-below" => Ok(Water::FillBelow {
                z: numbers(rest, "--water fill-below:", 1)?[0],
            }),
            "inflow" => {
                let v = numbers(rest, "--water inflow:", 5)?;
                Ok(Water::Inflow {
                    min: [v[0], v[1]],
                    max: [v[2], v[3]],
                    depth: v[4],
                })
            }
            _ => Err(Error::input(
                "--water",
                "",
                format!("unknown water body '{s}'"),
                "use box:X0,Y0,Z0,X1,Y1,Z1, fill-below:Z or inflow:X0,Y0,X1,Y1,DEPTH (scene metres after the fit; the terrain's lowest point is z = 0)",
            )),
        }
    }
}

/// What `from-dem` is asked to make.
#[derive(Debug, Clone)]
pub struct FromDem {
    /// The DEM file (any format [`terrain::read_dem`] reads).
    pub dem: PathBuf,
    /// The scene file to write.
    pub out: PathBuf,
    /// Scene name (default: the output file stem).
    pub name: Option<String>,
    /// Crop window `[x0, y0, x1, y1]` in metres from the DEM's south-west sample (after
    /// geographic → metric conversion).
    pub crop: Option<[f64; 4]>,
    /// Horizontal size of the fitted terrain (default: longer side 10 m, aspect kept).
    pub fit: Option<[f64; 2]>,
    /// Particle spacing (default: an eighth of the water depth).
    pub spacing: Option<f64>,
    /// The water body.
    pub water: Water,
    /// Initial water velocity.
    pub velocity: [f64; 3],
    /// Simulated time (s).
    pub until: f64,
    /// PNG elevation range (value 0 and 65535).
    pub z_range: Option<[f64; 2]>,
    /// Vertical exaggeration.
    pub exaggeration: Option<f64>,
    /// Horizontal sample spacing of a 16-bit PNG DEM in metres (default 1).
    pub png_cell: Option<[f64; 2]>,
    /// The command line that asked for the scene, recorded in its header (None: no line).
    pub command: Option<String>,
}

/// A generated scene.
#[derive(Debug, Clone)]
pub struct Generated {
    /// The scene text (already loaded back once).
    pub text: String,
    /// The validated scene.
    pub setup: Setup,
    /// Lines worth printing (what was chosen and why).
    pub notes: Vec<String>,
}

/// `to` relative to the directory `from` (both made absolute first).
pub fn relative_path(to: &Path, from: &Path) -> PathBuf {
    let abs = |p: &Path| {
        std::fs::canonicalize(p).unwrap_or_else(|_| {
            std::env::current_dir()
                .map(|d| d.join(p))
                .unwrap_or_else(|_| p.to_path_buf())
        })
    };
    let (to, from) = (abs(to), abs(from));
    let a: Vec<Component> = to.components().collect();
    let b: Vec<Component> = from.components().collect();
    let common = a.iter().zip(&b).take_while(|(x, y)| x == y).count();
    let mut out = PathBuf::new();
    for _ in common..b.len() {
        out.push("..");
    }
    for c in &a[common..] {
        out.push(c.as_os_str());
    }
    out
}

/// Round to `sig` significant digits, downwards (toward zero).
fn round_down_sig(x: f64, sig: i32) -> f64 {
    if x <= 0.0 {
        return x;
    }
    let p = 10f64.powi(sig - 1 - x.log10().floor() as i32);
    (x * p).floor() / p
}

fn fmt(x: f64) -> String {
    let r = (x * 1e4).round() / 1e4;
    let s = format!("{r:.4}");
    let s = s.trim_end_matches('0');
    let s = s
        .strip_suffix('.')
        .map(|t| format!("{t}.0"))
        .unwrap_or(s.to_string());
    if s == "-0.0" {
        "0.0".into()
    } else {
        s
    }
}

fn vec_text(v: &[f64]) -> String {
    format!(
        "[{}]",
        v.iter().map(|x| fmt(*x)).collect::<Vec<_>>().join(", ")
    )
}

/// Surface statistics of `hm` over a footprint: (min, max, fraction of the footprint sampled).
fn footprint_range(hm: &Heightmap, lo: [f64; 2], hi: [f64; 2]) -> (f64, f64) {
    let n = 24;
    let (mut zmin, mut zmax) = (f64::INFINITY, f64::NEG_INFINITY);
    for j in 0..=n {
        for i in 0..=n {
            let x = lo[0] + (hi[0] - lo[0]) * i as f64 / n as f64;
            let y = lo[1] + (hi[1] - lo[1]) * j as f64 / n as f64;
            let z = hm.height(x, y) as f64;
            zmin = zmin.min(z);
            zmax = zmax.max(z);
        }
    }
    // Also every sample inside the footprint (the grid above can miss narrow peaks/pits).
    for jj in 0..hm.ny {
        let y = hm.y0 + jj as f64 * hm.dy;
        if y < lo[1] || y > hi[1] {
            continue;
        }
        for ii in 0..hm.nx {
            let x = hm.x0 + ii as f64 * hm.dx;
            if x >= lo[0] && x <= hi[0] {
                let z = hm.at(ii, jj) as f64;
                zmin = zmin.min(z);
                zmax = zmax.max(z);
            }
        }
    }
    (zmin, zmax)
}

/// Fraction of the box's volume below the terrain surface.
fn fraction_under(hm: &Heightmap, min: [f64; 3], max: [f64; 3]) -> f64 {
    let n = 32;
    let mut s = 0.0;
    for j in 0..n {
        for i in 0..n {
            let x = min[0] + (max[0] - min[0]) * (i as f64 + 0.5) / n as f64;
            let y = min[1] + (max[1] - min[1]) * (j as f64 + 0.5) / n as f64;
            let z = hm.height(x, y) as f64;
            s += ((z - min[2]) / (max[2] - min[2])).clamp(0.0, 1.0);
        }
    }
    s / (n * n) as f64
}

/// Build the scene text for `req` (nothing is written; see [`write`]).
/// The scene text and its notes for a DEM, checked by loading it at both spacings.
pub fn generate(req: &FromDem) -> Result<Generated> {
    let out_dir = req
        .out
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("."));
    std::fs::create_dir_all(&out_dir).map_err(|e| Error::io(&out_dir, e))?;
    let mut notes = Vec::new();
    let terrain = plan_terrain(req, &out_dir, &mut notes)?;
    let water = plan_water(req, &terrain, &mut notes)?;
    let numerics = plan_numerics(req, &terrain, &water, &mut notes)?;
    let domain = plan_domain(&terrain, &water, &numerics, &mut notes);
    let text = scene_text(req, &terrain, &water, &numerics, &domain, &mut notes);
    let setup = crate::scene::parse(&req.out, &text)?;
    setup.with_spacing(setup.preview_spacing)?;
    Ok(Generated { text, setup, notes })
}

/// The DEM as read and as fitted into the scene.
struct TerrainPlan {
    format: terrain::DemFormat,
    /// The DEM as read (its CRS, samples, cells, nodata).
    raw: Heightmap,
    /// Its elevation range (m).
    raw_z: (f32, f32),
    /// Its metric extent (m).
    metric_extent: (f64, f64),
    /// The `[[boundary]]` terrain entry (file relative to the scene).
    spec: TerrainSpec,
    /// The fitted size (scene metres).
    size: [f64; 2],
    /// The fitted heightmap and its extent and elevation range.
    hm: Heightmap,
    extent: (f64, f64),
    z: (f64, f64),
    /// nodata samples filled.
    filled: usize,
}

/// Read the DEM, check the crop and fit, and fit it into the scene.
fn plan_terrain(req: &FromDem, out_dir: &Path, notes: &mut Vec<String>) -> Result<TerrainPlan> {
    let dem = &req.dem;
    let format = terrain::DemFormat::from_path(dem)?;
    if format == terrain::DemFormat::Png && req.z_range.is_none() {
        return Err(Error::input(
            dem,
            "--z-range",
            "a 16-bit PNG stores normalised values, not elevations",
            "give the elevations of PNG values 0 and 65535, e.g. --z-range 454,4810",
        ));
    }
    let raw = terrain::read_dem(dem, Some(format), req.z_range, req.png_cell)?;
    let (rlo, rhi) = raw.z_range().unwrap_or((0.0, 0.0));
    let metric = terrain::ops::to_metric(&raw);
    let (mex, mey) = metric.extent();

    let mut spec = TerrainSpec::new(relative_path(dem, out_dir).to_string_lossy());
    spec.format = Some(format);
    spec.z_range = req.z_range;
    spec.png_cell = req.png_cell;
    spec.exaggeration = req.exaggeration;
    if let Some(c) = req.crop {
        let tol = 1e-6 * mex.max(mey);
        if !(c[0] < c[2] && c[1] < c[3])
            || c[0] < -tol
            || c[1] < -tol
            || c[2] > mex + tol
            || c[3] > mey + tol
        {
            return Err(Error::input(
                dem,
                "--crop",
                format!(
                    "window x {}..{} y {}..{} m is not inside the DEM, which covers x 0..{:.1} y 0..{:.1} m (metres from its south-west sample{})",
                    c[0], c[2], c[1], c[3], mex, mey,
                    if raw.crs == terrain::Crs::Geographic { ", after geographic → metric conversion" } else { "" }
                ),
                format!("give X0,Y0,X1,Y1 with 0 ≤ X0 < X1 ≤ {mex:.1} and 0 ≤ Y0 < Y1 ≤ {mey:.1}"),
            ));
        }
        spec.crop = Some(Crop {
            x: [c[0], c[2]],
            y: [c[1], c[3]],
            unit: CropUnit::M,
        });
    }
    // Extent after crop (before the fit) for the default fit.
    let mut pre_spec = spec.clone();
    pre_spec.file = dem.to_string_lossy().into_owned();
    let (pre, _) = pre_spec.heightmap(Path::new(""))?;
    let (cex, cey) = pre.extent();
    let size = match req.fit {
        Some(f) => {
            if !(f[0] > 0.0 && f[1] > 0.0) {
                return Err(Error::input(
                    "--fit",
                    "",
                    format!("{f:?} is not a positive size"),
                    "give the terrain's size in scene metres, e.g. --fit 10x10",
                ));
            }
            f
        }
        None => {
            let s = 10.0 / cex.max(cey);
            [cex * s, cey * s]
        }
    };
    spec.fit = Some(Fit {
        size,
        origin: [0.0, 0.0],
        base: 0.0,
        relief: None,
    });
    let mut abs_spec = spec.clone();
    abs_spec.file = dem.to_string_lossy().into_owned();
    let (hm, rep) = abs_spec.heightmap(Path::new(""))?;
    let (ex, ey) = hm.extent();
    let (zlo, zhi) = hm
        .z_range()
        .map(|(a, b)| (a as f64, b as f64))
        .unwrap_or((0.0, 0.0));
    notes.push(format!(
        "terrain: {} x {} m, relief {} m (z {} .. {}), cell {:.4} m",
        fmt(ex),
        fmt(ey),
        fmt(zhi - zlo),
        fmt(zlo),
        fmt(zhi),
        hm.dx.min(hm.dy)
    ));

    Ok(TerrainPlan {
        format,
        raw_z: (rlo, rhi),
        metric_extent: (mex, mey),
        raw,
        spec,
        size,
        extent: (ex, ey),
        z: (zlo, zhi),
        hm,
        filled: rep.filled,
    })
}

/// The water body: its box, its depth and its description.
struct WaterPlan {
    wmin: [f64; 3],
    wmax: [f64; 3],
    depth: f64,
    wdesc: String,
}

/// Place the water of `--water` on the fitted terrain.
fn plan_water(req: &FromDem, terrain: &TerrainPlan, notes: &mut Vec<String>) -> Result<WaterPlan> {
    let (hm, (ex, ey), (zlo, zhi)) = (&terrain.hm, terrain.extent, terrain.z);
    let water_err = |problem: String, fix: String| Error::input("--water", "", problem, fix);
    let inside_map = |lo: [f64; 2], hi: [f64; 2]| -> Result<()> {
        let tol = 1e-6 * ex.max(ey);
        if !(lo[0] < hi[0] && lo[1] < hi[1])
            || lo[0] < -tol
            || lo[1] < -tol
            || hi[0] > ex + tol
            || hi[1] > ey + tol
        {
            return Err(water_err(
                format!("footprint x {}..{} y {}..{} is not on the terrain, which covers x 0..{} y 0..{} (scene metres)", lo[0], hi[0], lo[1], hi[1], fmt(ex), fmt(ey)),
                "give a footprint inside the fitted terrain (see --fit)".into(),
            ));
        }
        Ok(())
    };
    let (wmin, wmax, depth, wdesc) = match &req.water {
        Water::Box { min, max } => {
            inside_map([min[0], min[1]], [max[0], max[1]])?;
            if max[2] <= min[2] {
                return Err(water_err(
                    format!("box z {}..{} is empty", min[2], max[2]),
                    "give Z0 < Z1".into(),
                ));
            }
            let (flo, fhi) = footprint_range(hm, [min[0], min[1]], [max[0], max[1]]);
            let under = fraction_under(hm, *min, *max);
            if under > 0.98 || max[2] <= flo {
                return Err(water_err(
                    format!("the water box is inside the terrain ({:.0} % of it lies below the surface, which is at z {}..{} over its footprint)", 100.0 * under, fmt(flo), fmt(fhi)),
                    format!("raise the box: e.g. Z0 = {} and Z1 = {}", fmt(fhi), fmt(fhi + (max[2] - min[2]))),
                ));
            }
            if under > 0.0 {
                notes.push(format!(
                    "{:.0} % of the water box lies inside the terrain and is not seeded",
                    100.0 * under
                ));
            }
            (
                *min,
                *max,
                max[2] - min[2].max(flo),
                format!("box {min:?} .. {max:?}"),
            )
        }
        Water::FillBelow { z } => {
            if *z <= zlo {
                return Err(water_err(
                    format!(
                        "level z = {z} is not above the lowest terrain point z = {}",
                        fmt(zlo)
                    ),
                    format!(
                        "give a level between {} and {}, e.g. fill-below:{}",
                        fmt(zlo),
                        fmt(zhi),
                        fmt(zlo + 0.2 * (zhi - zlo))
                    ),
                ));
            }
            let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
            for j in 0..hm.ny {
                for i in 0..hm.nx {
                    if (hm.at(i, j) as f64) < *z {
                        let (x, y) = (hm.x0 + i as f64 * hm.dx, hm.y0 + j as f64 * hm.dy);
                        lo = [lo[0].min(x - hm.dx), lo[1].min(y - hm.dy)];
                        hi = [hi[0].max(x + hm.dx), hi[1].max(y + hm.dy)];
                    }
                }
            }
            let lo = [lo[0].max(0.0), lo[1].max(0.0)];
            let hi = [hi[0].min(ex), hi[1].min(ey)];
            let (flo, _) = footprint_range(hm, lo, hi);
            (
                [lo[0], lo[1], flo],
                [hi[0], hi[1], *z],
                z - flo,
                format!("lake filled to z = {z}"),
            )
        }
        Water::Inflow { min, max, depth } => {
            inside_map(*min, *max)?;
            if *depth <= 0.0 {
                return Err(water_err(
                    format!("depth {depth} is not positive"),
                    "give the water depth in scene metres".into(),
                ));
            }
            let (flo, fhi) = footprint_range(hm, *min, *max);
            (
                [min[0], min[1], flo],
                [max[0], max[1], fhi + depth],
                fhi + depth - flo,
                format!("inflow over {min:?} .. {max:?}, {depth} m above the terrain"),
            )
        }
    };
    Ok(WaterPlan {
        wmin,
        wmax,
        depth,
        wdesc,
    })
}

/// Spacing, speeds, sound speed and time step.
struct Numerics {
    spacing: f64,
    preview: f64,
    vabs: f64,
    drop: f64,
    free_fall: f64,
    umax: f64,
    c: f64,
    dt: f64,
    kappa: f64,
    until: f64,
    velocity: [f64; 3],
}

/// The spacing (an eighth of the depth unless given), c = 10 × the largest expected speed,
/// and the largest rounded dt ≤ 0.4 h / c whose correction κ stays below 1.6 at both spacings.
fn plan_numerics(
    req: &FromDem,
    terrain: &TerrainPlan,
    water: &WaterPlan,
    notes: &mut Vec<String>,
) -> Result<Numerics> {
    let zlo = terrain.z.0;
    let WaterPlan {
        wmin,
        wmax,
        depth,
        wdesc,
    } = water;
    let (wmin, wmax, depth) = (*wmin, *wmax, *depth);
    let spacing = match req.spacing {
        Some(dx) if !(dx > 0.0 && dx.is_finite()) => {
            return Err(Error::input(
                "--spacing",
                "",
                format!("must be positive (got {dx})"),
                "give the particle spacing in metres",
            ))
        }
        Some(dx) => dx,
        None => round_down_sig(depth / 8.0, 2),
    };
    let thinnest = (wmax[0] - wmin[0]).min(wmax[1] - wmin[1]).min(depth);
    if spacing > thinnest {
        return Err(Error::input(
            "--spacing",
            "",
            format!("spacing {spacing} m is larger than the water body (depth {} m, footprint {} x {} m)", fmt(depth), fmt(wmax[0] - wmin[0]), fmt(wmax[1] - wmin[1])),
            format!("use --spacing {} or less (a water body needs several particles across; an eighth of the depth is a good start)", fmt(round_down_sig(thinnest / 4.0, 2))),
        ));
    }
    let preview = (2.5 * spacing).min(thinnest / 2.0).max(spacing);
    notes.push(format!(
        "water: {wdesc}; depth {} m, spacing {spacing} m (preview {})",
        fmt(depth),
        fmt(preview)
    ));

    // Speeds and time step.
    let v = req.velocity;
    let vabs = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    let drop = (wmax[2] - zlo).max(depth);
    let free_fall = (2.0 * G * drop).sqrt();
    let umax = vabs + free_fall;
    let c = (10.0 * umax).max(10.0).ceil();
    let h = 1.3 * spacing;
    let omega = 0.5f32;
    let mut dt = round_down_sig(0.4 * h / c, 2);
    let kappa = |dt: f64, dx: f64| {
        correction_kappa(
            &CubicSpline::new(1.3 * dx as f32, 3),
            dx as f32,
            c as f32,
            dt,
            omega,
        )
    };
    while kappa(dt, spacing).max(kappa(dt, preview)) >= 1.6 {
        dt = round_down_sig(0.8 * dt, 2);
    }
    let k = kappa(dt, spacing);
    let t = req.until;
    if !(t > 0.0 && t.is_finite()) {
        return Err(Error::input(
            "--until",
            "",
            format!("must be positive (got {t})"),
            "give the simulated time in seconds",
        ));
    }

    Ok(Numerics {
        spacing,
        preview,
        vabs,
        drop,
        free_fall,
        umax,
        c,
        dt,
        kappa: k,
        until: t,
        velocity: v,
    })
}

/// The domain and the water box as written.
struct DomainPlan {
    dlo: [f64; 3],
    dhi: [f64; 3],
    clipped: bool,
    reach: f64,
    wlo: Vec<f64>,
    whi: Vec<f64>,
}

/// The domain: the water's reach in the run's time, clipped to the terrain, from 3 spacings
/// below the lowest terrain in it to headroom above the water.
fn plan_domain(
    terrain: &TerrainPlan,
    water: &WaterPlan,
    n: &Numerics,
    notes: &mut Vec<String>,
) -> DomainPlan {
    let (hm, (ex, ey)) = (&terrain.hm, terrain.extent);
    let (wmin, wmax) = (water.wmin, water.wmax);
    let (vabs, free_fall, t, spacing, drop) = (n.vabs, n.free_fall, n.until, n.spacing, n.drop);
    let (v, c, dt, k, umax) = (n.velocity, n.c, n.dt, n.kappa, n.umax);
    let reach = vabs * t + free_fall * t;
    let mut dlo = [(wmin[0] - reach).max(0.0), (wmin[1] - reach).max(0.0), 0.0];
    let mut dhi = [(wmax[0] + reach).min(ex), (wmax[1] + reach).min(ey), 0.0];
    let clipped = dlo[0] <= 0.0 && dlo[1] <= 0.0 && dhi[0] >= ex && dhi[1] >= ey;
    let (tlo, _) = footprint_range(hm, [dlo[0], dlo[1]], [dhi[0], dhi[1]]);
    let up = v[2].max(0.0);
    dlo[2] = tlo - 3.0 * spacing;
    dhi[2] = wmax[2] + (0.5 * drop).max(6.0 * spacing) + up * up / (2.0 * G);
    // Round outwards to mm; the water inwards to 0.1 mm.
    for a in 0..3 {
        dlo[a] = (dlo[a] * 1e3).floor() / 1e3;
        dhi[a] = (dhi[a] * 1e3).ceil() / 1e3;
    }
    let wlo: Vec<f64> = wmin.iter().map(|x| (x * 1e4).ceil() / 1e4).collect();
    let whi: Vec<f64> = wmax.iter().map(|x| (x * 1e4).floor() / 1e4).collect();
    notes.push(format!(
        "domain: {} .. {} (reach {} m in {t} s{})",
        vec_text(&dlo),
        vec_text(&dhi),
        fmt(reach),
        if clipped {
            ", clipped to the whole terrain"
        } else {
            ""
        }
    ));
    notes.push(format!(
        "c = {c} m/s (10 × the largest expected speed {:.2} m/s), dt = {dt:e} s, κ = {k:.3} < 2",
        umax
    ));

    DomainPlan {
        dlo,
        dhi,
        clipped,
        reach,
        wlo,
        whi,
    }
}

/// The scene file's text.
fn scene_text(
    req: &FromDem,
    terrain: &TerrainPlan,
    water: &WaterPlan,
    n: &Numerics,
    d: &DomainPlan,
    notes: &mut Vec<String>,
) -> String {
    let dem = &req.dem;
    let TerrainPlan {
        format,
        raw,
        raw_z: (rlo, rhi),
        metric_extent: (mex, mey),
        spec,
        size,
        hm,
        z: (zlo, zhi),
        filled,
        ..
    } = terrain;
    let (format, rlo, rhi, mex, mey, zlo, zhi) = (*format, *rlo, *rhi, *mex, *mey, *zlo, *zhi);
    let WaterPlan {
        wmax, depth, wdesc, ..
    } = water;
    let depth = *depth;
    let Numerics {
        spacing,
        preview,
        vabs,
        drop,
        umax,
        c,
        dt,
        kappa: k,
        until: t,
        ..
    } = *n;
    let DomainPlan {
        dlo,
        dhi,
        clipped,
        reach,
        wlo,
        whi,
    } = d;
    let (clipped, reach) = (*clipped, *reach);
    let v = req.velocity;
    let cell_line = if hm.dx.min(hm.dy) < 0.5 * spacing {
        notes.push(format!("terrain resampled from {:.4} m to {spacing} m cells (finer cells add cost but no detail the particles can feel)", hm.dx.min(hm.dy)));
        format!("cell = {spacing}                      # resampled to the particle spacing (fitted cell was {:.4} m)\n", hm.dx.min(hm.dy))
    } else {
        format!(
            "# cell: not resampled (fitted cell {:.4} m is not much finer than the spacing)\n",
            hm.dx.min(hm.dy)
        )
    };

    let name = req.name.clone().unwrap_or_else(|| {
        req.out
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "scene".into())
    });
    let fmt_name = match format {
        terrain::DemFormat::Asc => "asc",
        terrain::DemFormat::Hgt => "hgt",
        terrain::DemFormat::Tiff => "tiff",
        terrain::DemFormat::Png => "png",
    };
    let crop_line = match &spec.crop {
        Some(c) => format!(
            "crop = {{ x = {}, y = {} }}   # metres from the DEM's south-west sample\n",
            vec_text(&c.x),
            vec_text(&c.y)
        ),
        None => "# crop: none (the whole DEM)\n".into(),
    };
    let z_line = match req.z_range {
        Some(z) => format!(
            "z_range = {}          # elevations of PNG values 0 and 65535\n",
            vec_text(&z)
        ),
        None => String::new(),
    };
    let ex_line = match req.exaggeration {
        Some(k) => format!("exaggeration = {k}\n"),
        None => String::new(),
    };
    let cmd_line = match &req.command {
        Some(c) => format!("# Command: {c}\n"),
        None => String::new(),
    };
    let text = format!(
        r#"# Generated by pcsph {ver} `scene from-dem`.
{cmd_line}name = "{name}"
description = "{wdesc} over {demname}"
dim = 3

# The DEM: {dem_display}
#   format {fmt_name}, CRS {crs}, {nx} x {ny} samples, cell {rdx} x {rdy} {unit},
#   elevation {rlo} .. {rhi} m, {nod} nodata samples ({filled} filled with the nearest value),
#   metric extent {mex} x {mey} m. Fitted to {sx} x {sy} m (south-west sample at x = y = 0,
#   lowest point at z = 0, relief scaled like the horizontal axes: {zhi} m).
[[boundary]]
type = "terrain"
file = "{file}"
format = "{fmt_name}"
{z_line}nodata = "nearest"
{crop_line}{ex_line}fit = {{ size = {size}, origin = [0.0, 0.0], base = 0.0 }}
{cell_line}
# Side walls at the domain's edges (open top) keep the water in the domain.
[[boundary]]
type = "tank"
min = {dlo}
max = {dhi}
open_top = true

# The water's reach: the water box grown by |v|·T + √(2 g H)·T = {reach} m
# (|v| = {vabs}, H = {drop} m drop to the lowest terrain, T = {t} s), clipped to the terrain{clip},
# from 3 spacings below the lowest terrain in it to {head} m of headroom above the water.
[domain]
min = {dlo}
max = {dhi}

# {wdesc}; depth {depth} m. Parts of the box inside the terrain are not seeded.
[[fluid]]
min = {wlo}
max = {whi}
velocity = {vel}
hydrostatic = true

[physics]
eos = "ideal_gas"
# c = 10 × the largest expected speed (|v| + √(2 g H) = {umax:.2} m/s): density errors ~1 %.
sound_speed = "{c} m/s"
viscosity = 1e-6
artificial_viscosity = 0.02
# δ-SPH density diffusion with the hydrostatic correction: smooth pressure.
density_diffusion = 0.1

[solver]
method = "bao2009"
spacing = "{spacing} m"
preview_spacing = "{preview} m"
# Fixed step 0.4 h / c (h = 1.3 dx), rounded down; correction loop κ = {k:.3} (< 2 converges).
dt = "{dt:e} s"

[solver.correction]
iterations = 5
relax_pressure = 0.5
relax_velocity = 0.5
# Also remove the accumulated density error each step: the water keeps its volume.
density_error = 1.0

[guard]
# Impacts on the terrain compress the water by ~v/c; allow that, still catch blow-ups.
max_density_error = 0.2

[frames]
fps = 25
end = "{t} s"

[output]
formats = ["vtu", "pov"]
fields = ["velocity", "pressure", "density"]
shot = "terrain"
"#,
        ver = env!("CARGO_PKG_VERSION"),
        demname = dem
            .file_name()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default(),
        dem_display = dem.display(),
        crs = raw.crs,
        nx = raw.nx,
        ny = raw.ny,
        rdx = raw.dx,
        rdy = raw.dy,
        unit = if raw.crs == terrain::Crs::Geographic {
            "degrees"
        } else {
            "m"
        },
        rlo = rlo,
        rhi = rhi,
        nod = raw.nodata_count(),
        filled = filled,
        mex = fmt(mex),
        mey = fmt(mey),
        sx = fmt(size[0]),
        sy = fmt(size[1]),
        zhi = fmt(zhi - zlo),
        file = spec.file.replace('\\', "/"),
        size = vec_text(size),
        dlo = vec_text(dlo),
        dhi = vec_text(dhi),
        reach = fmt(reach),
        vabs = fmt(vabs),
        drop = fmt(drop),
        clip = if clipped {
            " (it covers the whole terrain)"
        } else {
            ""
        },
        head = fmt(dhi[2] - wmax[2]),
        depth = fmt(depth),
        wlo = vec_text(wlo),
        whi = vec_text(whi),
        vel = vec_text(&v),
        preview = fmt(preview),
    );
    text
}

/// [`generate`], then write the scene file.
pub fn write(req: &FromDem) -> Result<Generated> {
    let g = generate(req)?;
    std::fs::write(&req.out, &g.text).map_err(|e| Error::io(&req.out, e))?;
    Ok(g)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn water_forms_parse() {
        assert_eq!(
            "fill-below:0.3".parse::<Water>().unwrap(),
            Water::FillBelow { z: 0.3 }
        );
        assert!(matches!(
            "box:0,0,0,1,1,1".parse::<Water>().unwrap(),
            Water::Box { .. }
        ));
        assert!(matches!(
            "inflow:0,0,1,1,0.2".parse::<Water>().unwrap(),
            Water::Inflow { .. }
        ));
        assert!("lake:1".parse::<Water>().is_err());
        assert!("box:1,2".parse::<Water>().is_err());
    }

    #[test]
    fn relative_paths_and_rounding() {
        assert_eq!(
            relative_path(Path::new("/a/b/c.asc"), Path::new("/a/d/e")),
            PathBuf::from("../../b/c.asc")
        );
        assert_eq!(round_down_sig(0.0123, 2), 0.012);
        assert_eq!(fmt(2.0), "2.0");
        assert_eq!(fmt(0.12345), "0.1235");
    }
}
