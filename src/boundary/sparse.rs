//! The baked boundary: signed distance φ, its gradient, and the wall kernel integral
//! Ψ(x) = ∫_solid W(x − y) dy with ∇Ψ, on one regular grid over the domain.
//!
//! Ψ is a discrete convolution of a smoothed solid indicator `H = clamp(½ − φ/Δ, 0, 1)` with
//! the SPH kernel on the grid itself (Δ = grid cell), normalised so that a node deep inside
//! solid gets exactly Ψ = 1. It is computed only in the narrow band |φ| < 2h + Δ; outside it
//! Ψ = 0 (fluid) or 1 (solid) with zero gradient. This handles corners and curved walls alike,
//! where a single nearest-plane value of φ would not.

use glam::Vec3A;
use rayon::prelude::*;

use super::grid::BoundarySample;
use super::SignedDistance;
use crate::sph::kernel::CubicSpline;

/// Block edge length in nodes (per active axis).
pub const BLOCK: usize = 8;
/// Marker for a block that holds no per-node data.
const FAR: u32 = u32::MAX;

/// One baked node of a band block (20 bytes).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[repr(C)]
pub struct Node {
    /// φ.
    pub phi: f32,
    /// Ψ.
    pub psi: f32,
    /// ∇φ (unit), as snorm16.
    pub normal: [i16; 3],
    /// ∇Ψ / `grad_scale`, as snorm16.
    pub grad_psi: [i16; 3],
}

/// φ, ∇φ, Ψ and ∇Ψ on a regular grid (nz = 1 in 2D), sampled (bi/tri)linearly.
///
/// Storage is sparse: the node grid is cut into blocks of `BLOCK`^dim nodes. Blocks that may
/// contain a node closer than `2h + 2·cell` to a wall ("band blocks") store every node
/// ([`Node`], 20 B). All other blocks store nothing: there φ and ∇φ come from a coarse grid
/// at the block corners (trilinear), Ψ is 0 (fluid) or 1 (solid) and ∇Ψ = 0.
#[derive(Debug, Clone, PartialEq)]
pub struct SparseGrid {
    /// 2 or 3.
    pub dim: usize,
    /// Position of node (0, 0, 0).
    pub origin: Vec3A,
    /// Node spacing.
    pub cell: f32,
    /// Nodes per axis.
    pub dims: [usize; 3],
    /// Block edge in nodes per axis (1 for z in 2D).
    pub(crate) bs: [usize; 3],
    /// Blocks per axis.
    pub(crate) nb: [usize; 3],
    /// Per block: index of its first node in `nodes`, or `FAR`.
    pub(crate) block_index: Vec<u32>,
    /// φ at the block corners ((nb + 1) per active axis).
    pub(crate) coarse_phi: Vec<f32>,
    /// Unit ∇φ at the block corners.
    pub(crate) coarse_normal: Vec<Vec3A>,
    /// Nodes of the band blocks, block after block, x fastest inside a block.
    pub(crate) nodes: Vec<Node>,
    /// Scale of the stored ∇Ψ (1/m per unit of snorm16).
    pub(crate) grad_scale: f32,
}

#[inline]
fn snorm(v: f32) -> i16 {
    (v.clamp(-1.0, 1.0) * 32767.0).round() as i16
}

#[inline]
fn unsnorm(v: [i16; 3]) -> Vec3A {
    Vec3A::new(v[0] as f32, v[1] as f32, v[2] as f32) * (1.0 / 32767.0)
}

impl SparseGrid {
    /// Bake `solid` over the box `[lo, hi]` (enlarged by the kernel support) with node spacing
    /// `cell`, using `kernel` for Ψ.
    pub fn build(
        solid: &dyn SignedDistance,
        lo: Vec3A,
        hi: Vec3A,
        cell: f32,
        kernel: &CubicSpline,
    ) -> Self {
        let dim = kernel.dim();
        let pad = kernel.support() + 2.0 * cell;
        let mut origin = lo - Vec3A::splat(pad);
        let mut bs = [1usize; 3];
        let mut nb = [1usize; 3];
        let mut dims = [1usize; 3];
        for a in 0..dim {
            let cells = (((hi[a] - lo[a]) + 2.0 * pad) / cell).ceil().max(1.0) as usize;
            bs[a] = BLOCK;
            nb[a] = cells.div_ceil(BLOCK);
            dims[a] = nb[a] * BLOCK + 1;
        }
        if dim == 2 {
            origin.z = 0.0;
        }
        let band = kernel.support() + cell;
        let block_len = BLOCK as f32 * cell;
        let half_diag = 0.5 * block_len * (dim as f32).sqrt();
        let node_pos =
            |c: [usize; 3]| origin + Vec3A::new(c[0] as f32, c[1] as f32, c[2] as f32) * cell;

        // 1. Coarse φ at block corners (cheap far field; bounded queries).
        let cdims = [nb[0] + 1, nb[1] + 1, if dim == 3 { nb[2] + 1 } else { 1 }];
        let ncoarse = cdims[0] * cdims[1] * cdims[2];
        let far_max = 4.0 * (band + half_diag);
        let coarse_phi: Vec<f32> = (0..ncoarse)
            .into_par_iter()
            .map(|k| {
                let c = unflat(k, cdims);
                solid.distance_bounded(
                    node_pos([c[0] * bs[0], c[1] * bs[1], c[2] * bs[2]]),
                    far_max,
                )
            })
            .collect();
        let coarse_normal: Vec<Vec3A> = (0..ncoarse)
            .into_par_iter()
            .map(|k| central_gradient(&coarse_phi, cdims, unflat(k, cdims), dim))
            .collect();

        // 2. Band blocks: the block centre is within band + half diagonal of a wall.
        let nblocks = nb[0] * nb[1] * nb[2];
        let is_band: Vec<bool> = (0..nblocks)
            .into_par_iter()
            .map(|b| {
                let c = unflat(b, nb);
                let mut centre = origin;
                for a in 0..dim {
                    centre[a] += (c[a] as f32 + 0.5) * block_len;
                }
                let t = band + half_diag;
                solid.distance_bounded(centre, t).abs() < t
            })
            .collect();
        let mut block_index = vec![FAR; nblocks];
        let mut nband = 0u32;
        let per_block = bs[0] * bs[1] * bs[2];
        for (b, band_b) in is_band.iter().enumerate() {
            if *band_b {
                block_index[b] = nband * per_block as u32;
                nband += 1;
            }
        }
        let band_blocks: Vec<usize> = (0..nblocks).filter(|&b| is_band[b]).collect();

        // 3. Exact φ on the nodes of band blocks.
        let exact_max = band + 2.0 * cell;
        let phi: Vec<f32> = band_blocks
            .par_iter()
            .flat_map_iter(|&b| {
                let c = unflat(b, nb);
                (0..per_block).map(move |l| {
                    let lc = unflat(l, bs);
                    let n = [
                        c[0] * bs[0] + lc[0],
                        c[1] * bs[1] + lc[1],
                        c[2] * bs[2] + lc[2],
                    ];
                    solid.distance_bounded(node_pos(n), exact_max)
                })
            })
            .collect();
        let mut g = SparseGrid {
            dim,
            origin,
            cell,
            dims,
            bs,
            nb,
            block_index,
            coarse_phi,
            coarse_normal,
            nodes: phi
                .iter()
                .map(|&p| Node {
                    phi: p,
                    ..Default::default()
                })
                .collect(),
            grad_scale: 1.0,
        };

        // 4. ∇φ by central differences (neighbours looked up across blocks).
        let normals: Vec<Vec3A> = band_blocks
            .par_iter()
            .flat_map_iter(|&b| {
                let g = &g;
                let c = unflat(b, nb);
                (0..per_block).map(move |l| {
                    let lc = unflat(l, bs);
                    let n = [
                        c[0] * bs[0] + lc[0],
                        c[1] * bs[1] + lc[1],
                        c[2] * bs[2] + lc[2],
                    ];
                    g.node_gradient(n)
                })
            })
            .collect();

        // 5. Ψ, ∇Ψ by discrete convolution of the smoothed indicator, per block.
        let psi = g.bake_psi(kernel, &band_blocks, band);
        let gmax = psi
            .iter()
            .map(|(_, gp)| gp.abs().max_element())
            .fold(0.0f32, f32::max)
            .max(1e-12);
        g.grad_scale = gmax;
        for (k, node) in g.nodes.iter_mut().enumerate() {
            node.normal = [0, 1, 2].map(|a| snorm(normals[k][a]));
            node.psi = psi[k].0;
            node.grad_psi = [0, 1, 2].map(|a| snorm(psi[k].1[a] / gmax));
        }
        g
    }

    /// (block, offset inside the block's node range or FAR) of node `n`.
    #[inline]
    fn locate(&self, n: [usize; 3]) -> (usize, usize) {
        let mut b = [0usize; 3];
        let mut l = [0usize; 3];
        for a in 0..3 {
            b[a] = (n[a] / self.bs[a]).min(self.nb[a] - 1);
            l[a] = n[a] - b[a] * self.bs[a];
            if l[a] >= self.bs[a] {
                return (b[0] + self.nb[0] * (b[1] + self.nb[1] * b[2]), usize::MAX);
            }
        }
        (
            b[0] + self.nb[0] * (b[1] + self.nb[1] * b[2]),
            l[0] + self.bs[0] * (l[1] + self.bs[1] * l[2]),
        )
    }

    /// φ at node `n` (band blocks: stored; elsewhere: coarse interpolation).
    #[inline]
    fn node_phi(&self, n: [usize; 3]) -> f32 {
        let (b, l) = self.locate(n);
        if self.block_index[b] != FAR && l < self.bs[0] * self.bs[1] * self.bs[2] {
            return self.nodes[self.block_index[b] as usize + l].phi;
        }
        self.coarse(self.origin + Vec3A::new(n[0] as f32, n[1] as f32, n[2] as f32) * self.cell)
            .0
    }

    /// Every field at node `n` (for export and for samples that straddle blocks).
    pub fn node(&self, n: [usize; 3]) -> BoundarySample {
        let (b, l) = self.locate(n);
        if self.block_index[b] != FAR && l < self.bs[0] * self.bs[1] * self.bs[2] {
            let nd = &self.nodes[self.block_index[b] as usize + l];
            return BoundarySample {
                phi: nd.phi,
                normal: unsnorm(nd.normal),
                psi: nd.psi,
                grad_psi: unsnorm(nd.grad_psi) * self.grad_scale,
                hydro: Vec3A::ZERO,
            };
        }
        let (phi, normal) = self
            .coarse(self.origin + Vec3A::new(n[0] as f32, n[1] as f32, n[2] as f32) * self.cell);
        BoundarySample {
            phi,
            normal,
            psi: if phi < 0.0 { 1.0 } else { 0.0 },
            grad_psi: Vec3A::ZERO,
            hydro: Vec3A::ZERO,
        }
    }

    /// Far-field φ and normal from the coarse corner grid.
    #[inline]
    fn coarse(&self, x: Vec3A) -> (f32, Vec3A) {
        let cdims = [
            self.nb[0] + 1,
            self.nb[1] + 1,
            if self.dim == 3 { self.nb[2] + 1 } else { 1 },
        ];
        let f = (x - self.origin) / (self.cell * BLOCK as f32);
        let (i0, w) = trilinear(f, cdims);
        let (mut p, mut nrm) = (0.0f32, Vec3A::ZERO);
        for (off, wk) in w {
            if wk != 0.0 {
                p += wk * self.coarse_phi[i0 + off];
                nrm += wk * self.coarse_normal[i0 + off];
            }
        }
        (p, nrm.normalize_or_zero())
    }

    /// Central-difference gradient of φ at node `c` (one-sided at the border), normalised.
    fn node_gradient(&self, c: [usize; 3]) -> Vec3A {
        let mut g = Vec3A::ZERO;
        for a in 0..self.dim {
            let mut lo = c;
            let mut hi = c;
            lo[a] = lo[a].saturating_sub(1);
            hi[a] = (hi[a] + 1).min(self.dims[a] - 1);
            let span = (hi[a] - lo[a]) as f32 * self.cell;
            g[a] = (self.node_phi(hi) - self.node_phi(lo)) / span;
        }
        g.normalize_or_zero()
    }

    /// Ψ and ∇Ψ of every node of the band blocks (narrow band only; 0/1 elsewhere).
    fn bake_psi(
        &self,
        kernel: &CubicSpline,
        band_blocks: &[usize],
        band: f32,
    ) -> Vec<(f32, Vec3A)> {
        let cell = self.cell;
        let r = (kernel.support() / cell).ceil() as usize;
        let dim = self.dim;
        let apron = [r, r, if dim == 3 { r } else { 0 }];
        let ldims = [0, 1, 2].map(|a| self.bs[a] + 2 * apron[a]);
        let vol = cell.powi(dim as i32);
        // Stencil of (flat offset in the local array, W·V, ∇W·V) inside the support.
        let mut stencil = Vec::new();
        let ri = r as i64;
        let rz = apron[2] as i64;
        for dz in -rz..=rz {
            for dy in -ri..=ri {
                for dx in -ri..=ri {
                    let rij = -Vec3A::new(dx as f32, dy as f32, dz as f32) * cell;
                    let w = kernel.w(rij.length());
                    if w > 0.0 {
                        let off = dx + ldims[0] as i64 * (dy + ldims[1] as i64 * dz);
                        stencil.push((off, w * vol, kernel.grad(rij) * vol));
                    }
                }
            }
        }
        let norm: f32 = stencil.iter().map(|s| s.1).sum();
        let indicator = |phi: f32| (0.5 - phi / cell).clamp(0.0, 1.0);
        let per_block = self.bs[0] * self.bs[1] * self.bs[2];
        band_blocks
            .par_iter()
            .flat_map_iter(|&b| {
                let c = unflat(b, self.nb);
                let base = [0, 1, 2].map(|a| (c[a] * self.bs[a]) as i64 - apron[a] as i64);
                // Smoothed indicator on the block plus apron (clamped at the grid border).
                let nl = ldims[0] * ldims[1] * ldims[2];
                let h: Vec<f32> = (0..nl)
                    .map(|k| {
                        let lc = unflat(k, ldims);
                        let n = [0, 1, 2].map(|a| {
                            (base[a] + lc[a] as i64).clamp(0, self.dims[a] as i64 - 1) as usize
                        });
                        indicator(self.node_phi(n))
                    })
                    .collect();
                let first = self.block_index[b] as usize;
                let stencil = &stencil;
                (0..per_block).map(move |l| {
                    let p = self.nodes[first + l].phi;
                    if p > band {
                        return (0.0, Vec3A::ZERO);
                    }
                    if p < -band {
                        return (1.0, Vec3A::ZERO);
                    }
                    let lc = unflat(l, self.bs);
                    let centre = (lc[0]
                        + apron[0]
                        + ldims[0] * ((lc[1] + apron[1]) + ldims[1] * (lc[2] + apron[2])))
                        as i64;
                    let (mut s, mut gs) = (0.0f32, Vec3A::ZERO);
                    for (off, w, gw) in stencil {
                        let hv = h[(centre + off) as usize];
                        s += w * hv;
                        gs += *gw * hv;
                    }
                    (s / norm, gs / norm)
                })
            })
            .collect()
    }

    /// Interpolated φ, normal, Ψ and ∇Ψ at `x`. Points beyond the grid are clamped to it.
    #[inline]
    #[allow(clippy::needless_range_loop)]
    pub fn sample(&self, x: Vec3A) -> BoundarySample {
        let f = (x - self.origin) / self.cell;
        let mut base = [0usize; 3];
        let mut t = [0.0f32; 3];
        for a in 0..self.dim {
            let fa = f[a].clamp(0.0, (self.dims[a] - 1) as f32 - 1e-4);
            let b = fa.floor();
            base[a] = b as usize;
            t[a] = fa - b;
        }
        let (blk, l) = self.locate(base);
        let mut same = true;
        for a in 0..self.dim {
            same &= base[a] - (base[a] / BLOCK).min(self.nb[a] - 1) * BLOCK + 1 < BLOCK;
        }
        let bi = self.block_index[blk];
        if same && bi == FAR {
            let (phi, normal) = self.coarse(x);
            return BoundarySample {
                phi,
                normal,
                psi: if phi < 0.0 { 1.0 } else { 0.0 },
                grad_psi: Vec3A::ZERO,
                hydro: Vec3A::ZERO,
            };
        }
        let w = corner_weights(t, self.dim);
        let mut s = BoundarySample {
            phi: 0.0,
            normal: Vec3A::ZERO,
            psi: 0.0,
            grad_psi: Vec3A::ZERO,
            hydro: Vec3A::ZERO,
        };
        let mut gp = Vec3A::ZERO;
        if same {
            let (sx, sxy) = (BLOCK, BLOCK * self.bs[1]);
            let offs = [0, 1, sx, sx + 1, sxy, sxy + 1, sxy + sx, sxy + sx + 1];
            let first = bi as usize + l;
            for k in 0..(1 << self.dim) {
                let nd = &self.nodes[first + offs[k]];
                s.phi += w[k] * nd.phi;
                s.psi += w[k] * nd.psi;
                s.normal += w[k] * unsnorm(nd.normal);
                gp += w[k] * unsnorm(nd.grad_psi);
            }
            s.grad_psi = gp * self.grad_scale;
        } else {
            for k in 0..(1 << self.dim) {
                let n = [
                    base[0] + (k & 1),
                    base[1] + ((k >> 1) & 1),
                    base[2] + ((k >> 2) & 1),
                ];
                let nd = self.node(n);
                s.phi += w[k] * nd.phi;
                s.psi += w[k] * nd.psi;
                s.normal += w[k] * nd.normal;
                s.grad_psi += w[k] * nd.grad_psi;
            }
        }
        s.normal = s.normal.normalize_or_zero();
        s
    }

    /// Memory held by the grid, in bytes.
    pub fn bytes(&self) -> usize {
        self.nodes.len() * std::mem::size_of::<Node>()
            + self.block_index.len() * 4
            + self.coarse_phi.len() * (4 + std::mem::size_of::<Vec3A>())
    }

    /// Number of band blocks (blocks with per-node storage) and of all blocks.
    pub fn block_counts(&self) -> (usize, usize) {
        (
            self.block_index.iter().filter(|b| **b != FAR).count(),
            self.block_index.len(),
        )
    }
}

/// Grid coordinates of flat index `k` (x fastest).
#[inline]
fn unflat(k: usize, d: [usize; 3]) -> [usize; 3] {
    [k % d[0], (k / d[0]) % d[1], k / (d[0] * d[1])]
}

/// Bilinear (2D) or trilinear (3D) corner weights, corner k = (k&1, k>>1&1, k>>2&1).
#[inline]
fn corner_weights(t: [f32; 3], dim: usize) -> [f32; 8] {
    let (a, b, c) = (t[0], t[1], if dim == 3 { t[2] } else { 0.0 });
    [
        (1.0 - a) * (1.0 - b) * (1.0 - c),
        a * (1.0 - b) * (1.0 - c),
        (1.0 - a) * b * (1.0 - c),
        a * b * (1.0 - c),
        (1.0 - a) * (1.0 - b) * c,
        a * (1.0 - b) * c,
        (1.0 - a) * b * c,
        a * b * c,
    ]
}

/// Index of the base corner and (flat offset, weight) of the 8 corners around the fractional
/// grid position `f` in a grid of `d` nodes (axes with one node are ignored).
#[inline]
fn trilinear(f: Vec3A, d: [usize; 3]) -> (usize, [(usize, f32); 8]) {
    let mut base = [0usize; 3];
    let mut t = [0.0f32; 3];
    let mut stride = [0usize; 3];
    let st = [1, d[0], d[0] * d[1]];
    for a in 0..3 {
        if d[a] > 1 {
            let fa = f[a].clamp(0.0, (d[a] - 1) as f32 - 1e-4);
            base[a] = fa.floor() as usize;
            t[a] = fa - base[a] as f32;
            stride[a] = st[a];
        }
    }
    let w = corner_weights(t, 3);
    let i0 = base[0] + st[1] * base[1] + st[2] * base[2];
    let mut out = [(0usize, 0.0f32); 8];
    for (k, o) in out.iter_mut().enumerate() {
        *o = (
            (k & 1) * stride[0] + ((k >> 1) & 1) * stride[1] + ((k >> 2) & 1) * stride[2],
            w[k],
        );
    }
    (i0, out)
}

/// Normalised central-difference gradient on a dense scalar grid.
fn central_gradient(v: &[f32], d: [usize; 3], c: [usize; 3], dim: usize) -> Vec3A {
    let st = [1, d[0], d[0] * d[1]];
    let i = c[0] + st[1] * c[1] + st[2] * c[2];
    let mut g = Vec3A::ZERO;
    for a in 0..dim {
        let lo = c[a].saturating_sub(1);
        let hi = (c[a] + 1).min(d[a] - 1);
        if hi > lo {
            g[a] = (v[i + (hi - c[a]) * st[a]] - v[i - (c[a] - lo) * st[a]]) / (hi - lo) as f32;
        }
    }
    g.normalize_or_zero()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::boundary::shapes::Tank;

    #[test]
    fn flat_wall_psi_is_half_and_corner_quarter_in_2d() {
        let dx = 0.02;
        let k = CubicSpline::new(1.3 * dx, 2);
        let tank = Tank {
            min: Vec3A::ZERO,
            max: Vec3A::new(1.0, 1.0, 0.0),
            dim: 2,
            open_top: false,
        };
        let g = SparseGrid::build(&tank, Vec3A::ZERO, Vec3A::new(1.0, 1.0, 0.0), dx / 2.0, &k);
        let wall = g.sample(Vec3A::new(0.5, 0.0, 0.0));
        assert!((wall.psi - 0.5).abs() < 0.01, "{}", wall.psi);
        assert!(wall.grad_psi.y < 0.0 && wall.grad_psi.x.abs() < 1e-3);
        let corner = g.sample(Vec3A::new(0.0, 0.0, 0.0));
        assert!((corner.psi - 0.75).abs() < 0.02, "{}", corner.psi);
        let far = g.sample(Vec3A::new(0.5, 0.5, 0.0));
        assert_eq!(far.psi, 0.0);
        // Far from walls φ comes from the coarse block-corner grid: on the ridge of a min() it is
        // within half a block (BLOCK/2 cells) of the truth, and never changes sign.
        assert!(
            (far.phi - 0.5).abs() < 0.5 * BLOCK as f32 * dx / 2.0,
            "{}",
            far.phi
        );
        let near = g.sample(Vec3A::new(0.5, 0.013, 0.0));
        assert!((near.phi - 0.013).abs() < 1e-4 && (near.normal - Vec3A::Y).length() < 1e-3);
    }
}
