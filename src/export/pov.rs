//! POV-Ray 3.7 output: per-frame fluid includes, terrain height fields, obstacle meshes.
//!
//! **Coordinates.** POV-Ray is left-handed with y up. A 3D run (right-handed, z up) maps to
//! POV as `<x, z, y>`: swapping y and z turns z-up into y-up *and* right- into left-handed,
//! so the picture is not mirrored. A 2D run (y up, z = 0) is written unchanged `<x, y, z>`.
//! [`to_pov`] is the one place that does this; every writer here uses it.
//!
//! `pov/frame_NNNNN.inc` declares `FrameTime`, `FrameIndex`, `FluidCount` and `Fluid`, which
//! is one of: a `union` of spheres, a `blob` of sphere components, or a `mesh2` surface (3D)
//! reconstructed and post-processed with splashsurf_lib ([`surface`]), with droplet spheres
//! and an optional white `Foam`.

use std::fmt::Write as _;
use std::io::Write;
use std::path::{Path, PathBuf};

use glam::Vec3A;
use rayon::prelude::*;

use super::frame::{FrameSink, FrameView, RunInfo};
use super::io::{create_dir, write_atomic, write_bytes_atomic};
use super::spec::{OutputSpec, PovFluid};
use super::surface::{self, FluidSurface, SurfaceCache, SurfaceParams};
use crate::run_dir::layout::{frame_file, OutputFormat};
use crate::{Error, Result};

/// Simulation coordinates → POV-Ray coordinates (see the module docs).
pub fn to_pov(p: Vec3A, dim: usize) -> [f32; 3] {
    if dim == 3 {
        [p.x, p.z, p.y]
    } else {
        [p.x, p.y, p.z]
    }
}

/// Particles per parallel formatting chunk.
const CHUNK: usize = 16_384;

/// Format `items` in parallel chunks (each chunk into its own string, kept in order).
fn par_format<T: Sync>(items: &[T], f: impl Fn(&mut String, &T) + Sync) -> Vec<String> {
    items
        .par_chunks(CHUNK)
        .map(|c| {
            let mut s = String::with_capacity(c.len() * 48);
            for it in c {
                f(&mut s, it);
            }
            s
        })
        .collect()
}

fn vec3(s: &mut String, v: [f32; 3]) {
    // Writing to a String cannot fail.
    let _ = write!(s, "<{},{},{}>", v[0], v[1], v[2]);
}

/// Decimal places of the unit vertex normals of a surface mesh (1e-5 rad at most).
const NORMAL_DECIMALS: u32 = 5;

/// Decimal places for the vertices of a surface reconstructed on cells of `cube` metres: a
/// thousandth of a cell or finer (6 places for a 3.6 mm cell), so rounding moves no vertex
/// visibly, in much shorter text than the shortest round-trip form of an f32.
fn surface_decimals(cube: f32) -> u32 {
    let d = (-(cube as f64 / 1000.0).log10()).ceil();
    if d.is_finite() {
        d.clamp(0.0, 9.0) as u32
    } else {
        9
    }
}

/// Append `n` in decimal.
fn push_u64(s: &mut String, mut n: u64) {
    let mut buf = [0u8; 20];
    let mut i = buf.len();
    loop {
        i -= 1;
        buf[i] = b'0' + (n % 10) as u8;
        n /= 10;
        if n == 0 {
            break;
        }
    }
    // Only ASCII digits were written.
    s.push_str(std::str::from_utf8(&buf[i..]).unwrap_or_default());
}

/// Append `x` as a plain decimal (no exponent) rounded to `decimals` places, without trailing
/// zeros: `0.25`, `-3`, `12.000001`. Values too large for that fall back to `{}`.
fn push_fixed(s: &mut String, x: f32, decimals: u32) {
    let scale = 10u64.pow(decimals);
    let q = (x as f64 * scale as f64).round();
    if !q.is_finite() || q.abs() >= 1e18 {
        let _ = write!(s, "{x}");
        return;
    }
    let q = q as i64;
    if q < 0 {
        s.push('-');
    }
    let q = q.unsigned_abs();
    push_u64(s, q / scale);
    let mut frac = q % scale;
    if frac != 0 {
        let mut places = decimals;
        while frac.is_multiple_of(10) {
            frac /= 10;
            places -= 1;
        }
        s.push('.');
        let digits = frac.checked_ilog10().unwrap_or(0) + 1;
        for _ in digits..places {
            s.push('0');
        }
        push_u64(s, frac);
    }
}

/// `<x,y,z>` with [`push_fixed`].
fn vec3_fixed(s: &mut String, v: [f32; 3], decimals: u32) {
    s.push('<');
    push_fixed(s, v[0], decimals);
    s.push(',');
    push_fixed(s, v[1], decimals);
    s.push(',');
    push_fixed(s, v[2], decimals);
    s.push('>');
}

/// Parameters of the fluid representation, resolved to metres.
#[derive(Debug, Clone, Copy)]
pub struct PovFluidParams {
    /// Representation.
    pub kind: PovFluid,
    /// Sphere / blob component radius (m).
    pub radius: f32,
    /// Blob threshold.
    pub blob_threshold: f32,
    /// Surface mesh: reconstruction, post-processing, droplets and foam.
    pub surface: SurfaceParams,
}

impl PovFluidParams {
    /// Resolve the factors of `spec` with the particle `spacing`.
    pub fn new(spec: &OutputSpec, spacing: f32) -> Self {
        PovFluidParams {
            kind: spec.pov_fluid,
            radius: spec.pov_radius * spacing,
            blob_threshold: spec.blob_threshold,
            surface: SurfaceParams::new(spec, spacing),
        }
    }
}

/// Write `pov/frame_NNNNN.inc` for one frame. Returns the file size.
pub fn write_frame_inc(
    path: &Path,
    frame: &FrameView,
    dim: usize,
    params: &PovFluidParams,
) -> Result<u64> {
    write_frame_inc_cached(path, frame, dim, params, &SurfaceCache::default())
}

/// [`write_frame_inc`] taking a surface mesh from `cache` (shared with the surface-file sink,
/// so a frame is reconstructed once).
pub fn write_frame_inc_cached(
    path: &Path,
    frame: &FrameView,
    dim: usize,
    params: &PovFluidParams,
    cache: &SurfaceCache,
) -> Result<u64> {
    let n = frame.positions.len();
    let mut head = frame_head(frame, params);
    if n == 0 {
        // Nothing to show, but `Fluid` must still be an object.
        head.push_str("#declare Fluid = sphere { <0, -1e6, 0>, 1e-6 }\n");
        return write_bytes_atomic(path, head.as_bytes());
    }
    let body: Vec<String> = match params.kind {
        PovFluid::Spheres => {
            let _ = writeln!(
                head,
                "#declare FluidRadius = {};\n#declare Fluid = union {{",
                params.radius
            );
            let mut b = par_format(frame.positions, |s, p| {
                s.push_str("sphere{");
                vec3(s, to_pov(*p, dim));
                s.push_str(",FluidRadius}\n");
            });
            b.push("}\n".into());
            b
        }
        PovFluid::Blob => {
            let _ = writeln!(
                head,
                "#declare FluidRadius = {};\n#declare Fluid = blob {{\nthreshold {}",
                params.radius, params.blob_threshold
            );
            let mut b = par_format(frame.positions, |s, p| {
                s.push_str("sphere{");
                vec3(s, to_pov(*p, dim));
                s.push_str(",FluidRadius,1}\n");
            });
            b.push("}\n".into());
            b
        }
        PovFluid::Mesh => {
            if dim != 3 {
                return Err(Error::input(
                    path,
                    "[output] pov_fluid",
                    "a surface mesh needs a 3D run",
                    "use \"spheres\" or \"blob\" for 2D runs",
                ));
            }
            let surface = cache.get(path, frame, &params.surface)?;
            return write_surface_inc(path, frame, &surface, params);
        }
    };
    write_atomic(path, |w| {
        w.write_all(head.as_bytes())?;
        for b in &body {
            w.write_all(b.as_bytes())?;
        }
        Ok(())
    })
}

/// The declarations every frame include starts with.
fn frame_head(frame: &FrameView, params: &PovFluidParams) -> String {
    let n = frame.positions.len();
    format!(
        "// pcsph frame {} at t = {:?} s: {n} particles as {:?}\n\
         #declare FrameIndex = {};\n#declare FrameTime = {:?};\n#declare FluidCount = {n};\n",
        frame.index, frame.time, params.kind, frame.index, frame.time
    )
}

/// Write `pov/frame_NNNNN.inc` for one frame of a 3D run whose fluid is the already
/// reconstructed `surface` (see [`surface::reconstruct`]): `Fluid` is a `mesh2` with vertex
/// normals, vertices rounded to a thousandth of a marching-cubes cell, in a `union` with the
/// droplet spheres if there are any (each of its mesh piece's volume); `Foam` (declared only
/// when there is foam, with `FoamRadius`) is a union of spheres for the templates to draw white. Returns the file size.
pub fn write_surface_inc(
    path: &Path,
    frame: &FrameView,
    surface: &FluidSurface,
    params: &PovFluidParams,
) -> Result<u64> {
    let mut head = frame_head(frame, params);
    let r = params.surface.radius;
    let _ = writeln!(
        head,
        "#declare DropletCount = {};\n#declare FoamCount = {};",
        surface.droplets.len(),
        surface.foam.len()
    );
    let digits = surface_decimals(params.surface.cube);
    let sphere = |s: &mut String, p: &Vec3A, radius: f32| {
        s.push_str("sphere{");
        vec3_fixed(s, to_pov(*p, 3), digits);
        s.push(',');
        push_fixed(s, radius, digits);
        s.push_str("}\n");
    };
    let droplets: Vec<(Vec3A, f32)> = surface
        .droplets
        .iter()
        .copied()
        .zip(surface.droplet_radii.iter().copied())
        .collect();
    let mut body = Vec::new();
    let has_mesh = !surface.triangles.is_empty();
    let union = !surface.droplets.is_empty() || !has_mesh;
    body.push(if union {
        "#declare Fluid = union {\n".to_string()
    } else {
        "#declare Fluid = ".to_string()
    });
    if has_mesh {
        body.extend(mesh2_body(
            &surface.vertices,
            Some(&surface.normals),
            &surface.triangles,
            true,
            Some(digits),
        ));
    }
    if union {
        body.extend(par_format(&droplets, |s, (c, r)| sphere(s, c, *r)));
        if surface.droplets.len() + usize::from(has_mesh) < 2 {
            // A union needs two members: a far-away speck keeps it valid.
            body.push("sphere { <0, -1e6, 0>, 1e-6 }\n".into());
        }
        body.push("}\n".into());
    }
    if !surface.foam.is_empty() {
        body.push(format!(
            "#declare FoamRadius = {};\n#declare Foam = union {{\n",
            surface::FOAM_SCALE * r
        ));
        let fr = surface::FOAM_SCALE * r;
        body.extend(par_format(&surface.foam, |s, c| sphere(s, c, fr)));
        if surface.foam.len() < 2 {
            body.push("sphere { <0, -1e6, 0>, 1e-6 }\n".into());
        }
        body.push("}\n".into());
    }
    write_atomic(path, |w| {
        w.write_all(head.as_bytes())?;
        for b in &body {
            w.write_all(b.as_bytes())?;
        }
        Ok(())
    })
}

/// The text of `mesh2 { ... }` for vertices in simulation coordinates (of a 3D run if
/// `sim_coords_3d`), ending with an `inside_vector` so that a closed mesh has an inside (needed
/// for the water's interior). Vertices are written with `vertex_decimals` places if given,
/// else exactly (shortest round-trip form); normals with [`NORMAL_DECIMALS`].
fn mesh2_body(
    v: &[Vec3A],
    normals: Option<&[Vec3A]>,
    t: &[[u32; 3]],
    sim_coords_3d: bool,
    vertex_decimals: Option<u32>,
) -> Vec<String> {
    let dim = if sim_coords_3d { 3 } else { 2 };
    let vectors = |out: &mut Vec<String>, name: &str, items: &[Vec3A], decimals: Option<u32>| {
        out.push(format!("{name} {{ {},\n", items.len()));
        out.extend(par_format(items, |s, p| {
            match decimals {
                Some(d) => vec3_fixed(s, to_pov(*p, dim), d),
                None => vec3(s, to_pov(*p, dim)),
            }
            s.push_str(",\n");
        }));
        out.push("}\n".into());
    };
    let mut out = vec!["mesh2 {\n".to_string()];
    vectors(&mut out, "vertex_vectors", v, vertex_decimals);
    if let Some(nrm) = normals {
        vectors(&mut out, "normal_vectors", nrm, Some(NORMAL_DECIMALS));
    }
    out.push(format!("face_indices {{ {},\n", t.len()));
    out.extend(par_format(t, |s, f| {
        s.push('<');
        push_u64(s, f[0].into());
        s.push(',');
        push_u64(s, f[1].into());
        s.push(',');
        push_u64(s, f[2].into());
        s.push_str(">,\n");
    }));
    out.push("}\n".into());
    if !t.is_empty() {
        out.push("inside_vector <0, 1, 0>\n".into());
    }
    out.push("}\n".into());
    out
}

/// Write `#declare <name> = mesh2 { ... }` for an obstacle or terrain surface given in
/// simulation coordinates of a `dim`-dimensional run. Returns the file size.
pub fn write_pov_mesh(
    path: &Path,
    name: &str,
    vertices: &[[f32; 3]],
    triangles: &[[u32; 3]],
    dim: usize,
) -> Result<u64> {
    if !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
        || !name.starts_with(|c: char| c.is_ascii_alphabetic())
    {
        return Err(Error::input(
            path,
            "mesh name",
            format!("'{name}' is not a POV-Ray identifier"),
            "use letters, digits and _ , starting with a letter",
        ));
    }
    if let Some(t) = triangles
        .iter()
        .position(|t| t.iter().any(|&i| i as usize >= vertices.len()))
    {
        return Err(Error::input(
            path,
            format!("triangle {t}"),
            format!("vertex index out of range (0..{})", vertices.len()),
            "pass triangles that index the given vertices",
        ));
    }
    if triangles.is_empty() {
        return Err(Error::input(
            path,
            name,
            "the mesh has no triangles",
            "pass at least one triangle",
        ));
    }
    let v: Vec<Vec3A> = vertices.iter().map(|&p| Vec3A::from(p)).collect();
    let mut body = vec![format!("// pcsph mesh {name}\n#declare {name} = ")];
    body.extend(mesh2_body(&v, None, triangles, dim == 3, None));
    write_atomic(path, |w| {
        for b in &body {
            w.write_all(b.as_bytes())?;
        }
        Ok(())
    })
}

/// A regular height grid in plain numbers (no dependency on the DEM type).
#[derive(Debug, Clone, Copy)]
pub struct HeightGrid<'a> {
    /// Nodes along x.
    pub nx: usize,
    /// Nodes along y.
    pub ny: usize,
    /// Node spacing along x and y (m).
    pub cell: [f32; 2],
    /// Position of node (0, 0) (m).
    pub origin: [f32; 2],
    /// Heights (m), row-major: `z[j * nx + i]` is the node at `origin + (i, j) * cell`.
    pub z: &'a [f32],
}

/// Write `terrain.png` (16-bit grayscale, north up: image row 0 is the largest y) and
/// `terrain.inc` declaring `Terrain` as a smooth `height_field` scaled and moved to the
/// simulation coordinates (3D, z up; in POV coordinates via [`to_pov`]). Also declares
/// `TerrainMin` and `TerrainMax` (POV coordinates). Returns the two paths.
pub fn write_terrain_pov(pov_dir: &Path, h: &HeightGrid) -> Result<(PathBuf, PathBuf)> {
    let png = pov_dir.join("terrain.png");
    let inc = pov_dir.join("terrain.inc");
    let bad = |problem: String| {
        Error::input(
            &png,
            "heightmap",
            problem,
            "fill nodata and pass nx × ny finite heights with positive cells",
        )
    };
    if h.nx < 2 || h.ny < 2 || h.z.len() != h.nx * h.ny {
        return Err(bad(format!(
            "{} heights for a {}×{} grid (need at least 2×2)",
            h.z.len(),
            h.nx,
            h.ny
        )));
    }
    if !(h.cell[0] > 0.0 && h.cell[1] > 0.0) {
        return Err(bad(format!("cell size {:?} is not positive", h.cell)));
    }
    if let Some(k) = h.z.iter().position(|z| !z.is_finite()) {
        return Err(bad(format!("height {k} is not finite")));
    }
    let zmin = h.z.iter().copied().fold(f32::INFINITY, f32::min);
    let zmax = h.z.iter().copied().fold(f32::NEG_INFINITY, f32::max);
    let range = if zmax > zmin { zmax - zmin } else { 1.0 };
    let (w, hgt) = (h.nx as u32, h.ny as u32);
    let img = image::ImageBuffer::<image::Luma<u16>, Vec<u16>>::from_fn(w, hgt, |x, r| {
        let j = h.ny - 1 - r as usize;
        let z = h.z[j * h.nx + x as usize];
        image::Luma([(((z - zmin) / range) * 65535.0).round().clamp(0.0, 65535.0) as u16])
    });
    create_dir(pov_dir)?;
    let mut bytes = Vec::new();
    img.write_to(
        &mut std::io::Cursor::new(&mut bytes),
        image::ImageFormat::Png,
    )
    .map_err(|e| Error::io(&png, std::io::Error::other(e)))?;
    write_bytes_atomic(&png, &bytes)?;
    let sx = (h.nx - 1) as f32 * h.cell[0];
    let sy = (h.ny - 1) as f32 * h.cell[1];
    let lo = to_pov(Vec3A::new(h.origin[0], h.origin[1], zmin), 3);
    let hi = to_pov(
        Vec3A::new(h.origin[0] + sx, h.origin[1] + sy, zmin + range),
        3,
    );
    let text = format!(
        "// pcsph terrain: {nx}×{ny} nodes, cell {cx}×{cy} m, z {zmin}..{zmax} m\n\
         // height_field spans <0,0,0>..<1,1,1> (x, height, z); image row 0 at z = 1 (north).\n\
         #declare TerrainMin = <{l0},{l1},{l2}>;\n#declare TerrainMax = <{h0},{h1},{h2}>;\n\
         #declare Terrain = height_field {{\n  png \"terrain.png\" smooth\n  \
         scale <{sx}, {range}, {sy}>\n  translate TerrainMin\n}}\n",
        nx = h.nx,
        ny = h.ny,
        cx = h.cell[0],
        cy = h.cell[1],
        l0 = lo[0],
        l1 = lo[1],
        l2 = lo[2],
        h0 = hi[0],
        h1 = hi[1],
        h2 = hi[2],
    );
    write_bytes_atomic(&inc, text.as_bytes())?;
    Ok((png, inc))
}

/// The POV-Ray sink: `pov/frame_NNNNN.inc`.
pub struct PovSink {
    out_dir: PathBuf,
    dim: usize,
    params: PovFluidParams,
    cache: SurfaceCache,
}

impl PovSink {
    /// A sink for a run of dimension `info.dim` writing into `info.out_dir/pov`.
    pub fn new(spec: &OutputSpec, info: &RunInfo) -> Self {
        PovSink {
            out_dir: info.out_dir.clone(),
            dim: info.dim,
            params: PovFluidParams::new(spec, info.spacing),
            cache: SurfaceCache::default(),
        }
    }

    /// The same sink sharing its surface meshes through `cache`.
    pub fn with_cache(mut self, cache: SurfaceCache) -> Self {
        self.cache = cache;
        self
    }
}

impl FrameSink for PovSink {
    fn begin(&mut self, _info: &RunInfo) -> Result<()> {
        create_dir(&self.out_dir.join(OutputFormat::Pov.dir()))
    }

    fn frame(&mut self, frame: &FrameView) -> Result<Vec<String>> {
        let rel = frame_file(OutputFormat::Pov, frame.index);
        write_frame_inc_cached(
            &self.out_dir.join(&rel),
            frame,
            self.dim,
            &self.params,
            &self.cache,
        )?;
        Ok(vec![rel])
    }

    fn finish(&mut self) -> Result<()> {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fixed(x: f32, d: u32) -> String {
        let mut s = String::new();
        push_fixed(&mut s, x, d);
        s
    }

    #[test]
    fn fixed_decimals_are_plain_rounded_and_trimmed() {
        assert_eq!(fixed(0.0, 6), "0");
        assert_eq!(fixed(-0.0, 6), "0");
        assert_eq!(fixed(2.0, 6), "2");
        assert_eq!(fixed(0.25, 6), "0.25");
        assert_eq!(fixed(-0.25, 6), "-0.25");
        assert_eq!(fixed(1.0e-6, 6), "0.000001");
        assert_eq!(fixed(-0.0000004, 6), "0");
        assert_eq!(fixed(0.1234567, 6), "0.123457");
        assert_eq!(fixed(12.05, 1), "12.1");
        assert_eq!(fixed(-1234.5678, 3), "-1234.568");
        assert_eq!(fixed(0.999_999_9, 6), "1");
        assert_eq!(fixed(7.0, 0), "7");
        // Out of the fixed range: the exact form, still parseable.
        assert_eq!(fixed(3.0e30, 9), format!("{}", 3.0e30f32));
        // Every value reads back within half a unit of the last place.
        for i in -2000..2000 {
            let x = i as f32 * 0.001_234_5;
            let back: f64 = fixed(x, 6).parse().unwrap();
            assert!((back - x as f64).abs() <= 0.5e-6 + 1e-12, "{x} -> {back}");
        }
    }

    #[test]
    fn surface_decimals_resolve_a_thousandth_of_a_cell() {
        assert_eq!(surface_decimals(0.0036), 6);
        assert_eq!(surface_decimals(0.02), 5);
        assert_eq!(surface_decimals(1.0), 3);
        assert_eq!(surface_decimals(0.0), 9);
        for c in [0.0007f32, 0.0036, 0.012, 0.5, 3.0] {
            assert!(0.5 * 10f32.powi(-(surface_decimals(c) as i32)) <= c / 2000.0);
        }
    }
}
