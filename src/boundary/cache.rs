//! Disk cache of baked boundary grids, keyed by a SHA-256 of everything that shapes them:
//! the solid's `cache_key()`, the box, the node spacing, the kernel (h, dimension), the seed
//! lattice (origin, spacing), gravity, the grid format version and the crate version. Files are written atomically (temp file + rename).

use crate::boundary::grid::GridSpec;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

use glam::Vec3A;
use sha2::{Digest, Sha256};

use super::grid::{BoundaryGrid, Node};
use super::SignedDistance;
use crate::{Error, Result};

const MAGIC: &[u8; 8] = b"PCSPHBG5";

/// The cache directory: `$PCSPH_CACHE_DIR`, else `out/cache` under the current directory.
pub fn default_dir() -> PathBuf {
    std::env::var_os("PCSPH_CACHE_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("out").join("cache"))
}

/// Hex key of a grid build (the arguments of [`BoundaryGrid::build`]).
pub fn key(solid: &dyn SignedDistance, spec: &GridSpec) -> String {
    let GridSpec {
        lo,
        hi,
        cell,
        kernel,
        lattice_origin,
        dx,
        gravity,
    } = *spec;
    let mut h = Sha256::new();
    h.update(solid.cache_key().as_bytes());
    let (o, g) = (lattice_origin, gravity);
    for v in [
        lo.x,
        lo.y,
        lo.z,
        hi.x,
        hi.y,
        hi.z,
        cell,
        kernel.h(),
        o.x,
        o.y,
        o.z,
        dx,
        g.x,
        g.y,
        g.z,
    ] {
        h.update(v.to_le_bytes());
    }
    h.update((kernel.dim() as u32).to_le_bytes());
    h.update(MAGIC);
    h.update(env!("CARGO_PKG_VERSION").as_bytes());
    h.finalize().iter().map(|b| format!("{b:02x}")).collect()
}

/// Load the grid for these inputs (the arguments of [`BoundaryGrid::build`]) from
/// `cache_dir`, or build and store it. Returns the grid and whether it came from the cache.
pub fn load_or_build(
    cache_dir: &Path,
    solid: &dyn SignedDistance,
    spec: &GridSpec,
) -> Result<(BoundaryGrid, bool)> {
    let k = key(solid, spec);
    let path = cache_dir.join(format!("boundary-{k}.bin"));
    if let Ok(bytes) = std::fs::read(&path) {
        if let Some(g) = decode(&bytes) {
            return Ok((g, true));
        }
    }
    let g = BoundaryGrid::build(solid, spec);
    std::fs::create_dir_all(cache_dir).map_err(|e| Error::io(cache_dir, e))?;
    let tmp = cache_dir.join(format!(
        ".tmp-{}-{}",
        std::process::id(),
        path.file_name().and_then(|n| n.to_str()).unwrap_or("grid")
    ));
    let write = || -> std::io::Result<()> {
        let mut f = std::io::BufWriter::new(std::fs::File::create(&tmp)?);
        f.write_all(&encode(&g))?;
        f.into_inner()?.sync_all()?;
        std::fs::rename(&tmp, &path)
    };
    if let Err(e) = write() {
        let _ = std::fs::remove_file(&tmp);
        return Err(Error::io(&path, e));
    }
    Ok((g, false))
}

fn put_f32s(out: &mut Vec<u8>, v: impl IntoIterator<Item = f32>) {
    for x in v {
        out.extend_from_slice(&x.to_le_bytes());
    }
}

/// Serialise a grid (little-endian).
pub fn encode(g: &BoundaryGrid) -> Vec<u8> {
    let mut o = Vec::with_capacity(
        64 + g.nodes.len() * 26 + g.block_index.len() * 4 + g.coarse_phi.len() * 16,
    );
    o.extend_from_slice(MAGIC);
    for v in [
        g.dim, g.dims[0], g.dims[1], g.dims[2], g.bs[0], g.bs[1], g.bs[2], g.nb[0], g.nb[1],
        g.nb[2],
    ] {
        o.extend_from_slice(&(v as u64).to_le_bytes());
    }
    for v in [g.block_index.len(), g.coarse_phi.len(), g.nodes.len()] {
        o.extend_from_slice(&(v as u64).to_le_bytes());
    }
    put_f32s(
        &mut o,
        [
            g.origin.x,
            g.origin.y,
            g.origin.z,
            g.cell,
            g.grad_scale,
            g.hydro_scale,
        ],
    );
    for b in &g.block_index {
        o.extend_from_slice(&b.to_le_bytes());
    }
    put_f32s(&mut o, g.coarse_phi.iter().copied());
    put_f32s(&mut o, g.coarse_normal.iter().flat_map(|n| [n.x, n.y, n.z]));
    for n in &g.nodes {
        o.extend_from_slice(&n.phi.to_le_bytes());
        o.extend_from_slice(&n.psi.to_le_bytes());
        for c in n.normal.iter().chain(&n.grad_psi).chain(&n.hydro) {
            o.extend_from_slice(&c.to_le_bytes());
        }
    }
    o
}

/// Deserialise a grid; None if the bytes are not a complete grid of this version.
pub fn decode(bytes: &[u8]) -> Option<BoundaryGrid> {
    let mut r = bytes;
    let mut magic = [0u8; 8];
    r.read_exact(&mut magic).ok()?;
    if &magic != MAGIC {
        return None;
    }
    let mut u = || -> Option<usize> {
        let mut b = [0u8; 8];
        r.read_exact(&mut b).ok()?;
        Some(u64::from_le_bytes(b) as usize)
    };
    let h: Vec<usize> = (0..13).map(|_| u()).collect::<Option<_>>()?;
    let (nbi, nc, nn) = (h[10], h[11], h[12]);
    let need = 6 * 4 + nbi * 4 + nc * 16 + nn * 26;
    let rest = &bytes[8 + 13 * 8..];
    if rest.len() != need || h[0] < 2 || h[0] > 3 {
        return None;
    }
    let f = |k: usize| f32::from_le_bytes(rest[4 * k..4 * k + 4].try_into().unwrap());
    let mut at = 6usize;
    let block_index: Vec<u32> = (0..nbi).map(|k| f(at + k).to_bits()).collect();
    at += nbi;
    let coarse_phi: Vec<f32> = (0..nc).map(|k| f(at + k)).collect();
    at += nc;
    let coarse_normal: Vec<Vec3A> = (0..nc)
        .map(|k| Vec3A::new(f(at + 3 * k), f(at + 3 * k + 1), f(at + 3 * k + 2)))
        .collect();
    at += 3 * nc;
    let nb = &rest[4 * at..];
    let i16at = |o: usize| i16::from_le_bytes([nb[o], nb[o + 1]]);
    let nodes: Vec<Node> = (0..nn)
        .map(|k| {
            let o = 26 * k;
            Node {
                phi: f32::from_le_bytes(nb[o..o + 4].try_into().unwrap()),
                psi: f32::from_le_bytes(nb[o + 4..o + 8].try_into().unwrap()),
                normal: [i16at(o + 8), i16at(o + 10), i16at(o + 12)],
                grad_psi: [i16at(o + 14), i16at(o + 16), i16at(o + 18)],
                hydro: [i16at(o + 20), i16at(o + 22), i16at(o + 24)],
            }
        })
        .collect();
    Some(BoundaryGrid {
        dim: h[0],
        origin: Vec3A::new(f(0), f(1), f(2)),
        cell: f(3),
        dims: [h[1], h[2], h[3]],
        bs: [h[4], h[5], h[6]],
        nb: [h[7], h[8], h[9]],
        block_index,
        coarse_phi,
        coarse_normal,
        nodes,
        grad_scale: f(4),
        hydro_scale: f(5),
    })
}
