//! Uniform-grid neighbour search.
//!
//! Particles are sorted by cell (counting sort, stable, so the order is deterministic) and the
//! solver reorders its arrays with the permutation, so that each cell's particles are
//! contiguous. The neighbour list is then built once per step in compressed rows, in chunks
//! of [`CHUNK`] particles built in parallel, and reused by every pass of the step (all
//! correction iterations included). Each entry stores the neighbour index j and the kernel
//! gradient factor F_ij, with ∇_i W_ij = F_ij (x_i − x_j).

use glam::Vec3A;
use rayon::prelude::*;

use super::kernel::CubicSpline;

/// Particles per chunk of the neighbour list.
pub const CHUNK: usize = 1024;

/// A uniform grid of cells with side ≥ the kernel support, over a fixed box.
#[derive(Debug, Clone)]
pub struct CellGrid {
    origin: Vec3A,
    inv_cell: f32,
    dims: [usize; 3],
    /// `cell_start[c]..cell_start[c+1]` are the (sorted) particles in cell c.
    cell_start: Vec<u32>,
}

impl CellGrid {
    /// Grid over `[lo, hi]` with cells of side `cell`, for a `dim`-dimensional run.
    pub fn new(lo: Vec3A, hi: Vec3A, cell: f32, dim: usize) -> Self {
        let mut dims = [1usize; 3];
        for (a, d) in dims.iter_mut().enumerate().take(dim) {
            *d = (((hi[a] - lo[a]) / cell).floor() as usize).max(1);
        }
        CellGrid {
            origin: lo,
            inv_cell: 1.0 / cell,
            dims,
            cell_start: Vec::new(),
        }
    }

    #[inline]
    fn coords(&self, x: Vec3A) -> [usize; 3] {
        let f = (x - self.origin) * self.inv_cell;
        let mut c = [0usize; 3];
        for a in 0..3 {
            // Particles outside the box go to the border cells; the guard reports them.
            c[a] = (f[a].max(0.0) as usize).min(self.dims[a] - 1);
        }
        c
    }

    #[inline]
    fn index(&self, c: [usize; 3]) -> usize {
        c[0] + self.dims[0] * (c[1] + self.dims[1] * c[2])
    }

    /// Sort `x` by cell; returns the permutation `perm` (new index k holds old particle
    /// `perm[k]`) and fills the cell ranges for the sorted order.
    pub fn sort(&mut self, x: &[Vec3A]) -> Vec<u32> {
        let ncell = self.dims[0] * self.dims[1] * self.dims[2];
        let keys: Vec<u32> = x
            .par_iter()
            .map(|&p| self.index(self.coords(p)) as u32)
            .collect();
        let mut start = vec![0u32; ncell + 1];
        for &k in &keys {
            start[k as usize + 1] += 1;
        }
        for c in 0..ncell {
            start[c + 1] += start[c];
        }
        let mut next = start.clone();
        let mut perm = vec![0u32; x.len()];
        for (i, &k) in keys.iter().enumerate() {
            let slot = &mut next[k as usize];
            perm[*slot as usize] = i as u32;
            *slot += 1;
        }
        self.cell_start = start;
        perm
    }

    /// Call `f(j)` for every sorted particle j in the cells around `x` (3^d cells).
    #[inline]
    fn for_each_near(&self, x: Vec3A, mut f: impl FnMut(usize)) {
        let c = self.coords(x);
        let lo = |a: usize| c[a].saturating_sub(1);
        let hi = |a: usize| (c[a] + 1).min(self.dims[a] - 1);
        for z in lo(2)..=hi(2) {
            for y in lo(1)..=hi(1) {
                // Cells along x are contiguous: one range per (y, z).
                let a = self.cell_start[self.index([lo(0), y, z])] as usize;
                let b = self.cell_start[self.index([hi(0), y, z]) + 1] as usize;
                for j in a..b {
                    f(j);
                }
            }
        }
    }
}

/// One chunk of the neighbour list in compressed rows.
#[derive(Debug, Clone, Default)]
struct Chunk {
    start: Vec<u32>,
    j: Vec<u32>,
    f: Vec<f32>,
}

/// Neighbour lists of all particles (excluding the particle itself).
#[derive(Debug, Clone, Default)]
pub struct NeighborList {
    chunks: Vec<Chunk>,
}

impl NeighborList {
    /// Build the lists for sorted positions `x` on a sorted `grid`.
    pub fn build(x: &[Vec3A], grid: &CellGrid, kernel: &CubicSpline) -> Self {
        let r2max = kernel.support() * kernel.support();
        let chunks = (0..x.len().div_ceil(CHUNK))
            .into_par_iter()
            .map(|c| {
                let range = c * CHUNK..((c + 1) * CHUNK).min(x.len());
                let mut ch = Chunk {
                    start: Vec::with_capacity(range.len() + 1),
                    ..Default::default()
                };
                ch.start.push(0);
                for i in range {
                    let xi = x[i];
                    grid.for_each_near(xi, |j| {
                        let r2 = (xi - x[j]).length_squared();
                        if r2 < r2max && j != i {
                            ch.j.push(j as u32);
                            ch.f.push(kernel.grad_factor(r2.sqrt()));
                        }
                    });
                    ch.start.push(ch.j.len() as u32);
                }
                ch
            })
            .collect();
        NeighborList { chunks }
    }

    /// Neighbours of particle i: indices and gradient factors F_ij.
    #[inline(always)]
    pub fn of(&self, i: usize) -> (&[u32], &[f32]) {
        let ch = &self.chunks[i / CHUNK];
        let k = i % CHUNK;
        let (a, b) = (ch.start[k] as usize, ch.start[k + 1] as usize);
        (&ch.j[a..b], &ch.f[a..b])
    }

    /// Total number of (directed) pairs.
    pub fn pairs(&self) -> usize {
        self.chunks.iter().map(|c| c.j.len()).sum()
    }

    /// Bytes held by the lists.
    pub fn bytes(&self) -> usize {
        self.chunks
            .iter()
            .map(|c| c.j.capacity() * 8 + c.start.capacity() * 4)
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Deterministic pseudo-random numbers (xorshift), so the test needs no extra crate.
    fn rand_points(n: usize, dim: usize, seed: u64) -> Vec<Vec3A> {
        let mut s = seed;
        let mut r = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f32 / (1u64 << 53) as f32
        };
        (0..n)
            .map(|_| {
                let p = Vec3A::new(r(), r(), r());
                if dim == 2 {
                    Vec3A::new(p.x, p.y, 0.0)
                } else {
                    p
                }
            })
            .collect()
    }

    #[test]
    fn equals_brute_force_on_random_sets() {
        for dim in [2, 3] {
            let k = CubicSpline::new(0.04, dim);
            let x0 = rand_points(3000, dim, 7 + dim as u64);
            let mut grid = CellGrid::new(Vec3A::ZERO, Vec3A::ONE, k.support(), dim);
            let perm = grid.sort(&x0);
            let x: Vec<Vec3A> = perm.iter().map(|&p| x0[p as usize]).collect();
            let nl = NeighborList::build(&x, &grid, &k);
            for i in 0..x.len() {
                let mut brute: Vec<u32> = (0..x.len())
                    .filter(|&j| j != i && (x[i] - x[j]).length() < k.support())
                    .map(|j| j as u32)
                    .collect();
                let (js, fs) = nl.of(i);
                let mut got = js.to_vec();
                got.sort();
                brute.sort();
                assert_eq!(got, brute, "dim {dim} particle {i}");
                for (&j, &f) in js.iter().zip(fs) {
                    assert_eq!(f, k.grad_factor((x[i] - x[j as usize]).length()));
                }
            }
        }
    }
}
