//! Uniform-grid neighbour search.
//!
//! Particles are sorted by cell (counting sort, stable, so the order is deterministic) and the
//! solver reorders its arrays with the permutation, so that each cell's particles are
//! contiguous. The neighbour list is then built once per step in compressed rows, in chunks
//! of [`CHUNK`] particles built in parallel, and reused by every pass of the step (all
//! correction iterations included). Each entry stores the neighbour index j and the kernel
//! gradient factor F_ij, with ∇_i W_ij = F_ij (x_i − x_j).
//!
//! Verlet skin ([`VerletLists`]): the sort and a candidate list of radius `2h + skin` are
//! rebuilt only when some particle has moved more than `skin/2` since the last rebuild,
//! relative to the particles' common displacement (so no pair can have come closer than `2h`
//! unseen). Every step the exact lists (pairs with
//! `r < 2h`, with F_ij at the current positions) are filtered from the candidates
//! ([`NeighborList::refresh`]). Both keep every row in ascending j, the order a full grid
//! rebuild gives, so the lists equal the brute-force lists at the same positions (entries, order
//! and F_ij); the storage is reused between steps (no allocation per step).

use glam::Vec3A;
use rayon::prelude::*;

use crate::kernel::CubicSpline;

/// Particles per chunk of the neighbour list.
pub const CHUNK: usize = 1024;

/// Cells per search radius: a particle's neighbours lie within `REACH` cells of its own.
/// Half-radius cells fit the search sphere more tightly than radius-sized ones (the scan keeps
/// only the cells that meet it, [`CellGrid::scan_rows`]); a third of the radius was slower
/// (more rows per particle, and a cell order that made the pair passes slower).
const REACH: usize = 2;

/// A uniform grid of cells of side `radius / REACH` over a fixed box.
#[derive(Debug, Clone)]
pub struct CellGrid {
    origin: Vec3A,
    inv_cell: f32,
    dims: [usize; 3],
    /// `cell_start[c]..cell_start[c+1]` are the (sorted) particles in cell c.
    cell_start: Vec<u32>,
    /// Buffers of the sort, kept between sorts (no allocation per re-sort): each particle's
    /// cell, and the permutation.
    keys: Vec<u32>,
    perm: Vec<u32>,
    /// The sorted positions as columns (x, y, z), which the scans read: their distance tests
    /// then vectorise, four pairs per instruction, where `Vec3A` rows need a horizontal sum per
    /// pair.
    columns: [Vec<f32>; 3],
}

impl CellGrid {
    /// Grid over `[lo, hi]` for neighbour searches of radius `radius` in a `dim`-dimensional
    /// run.
    pub fn new(lo: Vec3A, hi: Vec3A, radius: f32, dim: usize) -> Self {
        let cell = radius / REACH as f32;
        let mut dims = [1usize; 3];
        for (a, d) in dims.iter_mut().enumerate().take(dim) {
            *d = (((hi[a] - lo[a]) / cell).floor() as usize).max(1);
        }
        CellGrid {
            origin: lo,
            inv_cell: 1.0 / cell,
            dims,
            cell_start: Vec::new(),
            keys: Vec::new(),
            perm: Vec::new(),
            columns: Default::default(),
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
    /// `perm[k]`; stable: ascending old index within a cell) and fills the cell ranges and the
    /// position columns for the sorted order. The scans that follow take the positions from
    /// here: the caller's sorted `x` must be `x[perm]`, unchanged since.
    pub fn sort(&mut self, x: &[Vec3A]) -> &[u32] {
        let ncell = self.dims[0] * self.dims[1] * self.dims[2];
        let mut keys = std::mem::take(&mut self.keys);
        keys.clear();
        keys.par_extend(x.par_iter().map(|&p| self.index(self.coords(p)) as u32));
        // Counts, then their running sum: start[c] is the end of cell c; filling from the
        // back moves it down to the cell's beginning.
        let start = &mut self.cell_start;
        start.clear();
        start.resize(ncell + 1, 0);
        for &k in &keys {
            start[k as usize] += 1;
        }
        for c in 1..ncell {
            start[c] += start[c - 1];
        }
        start[ncell] = x.len() as u32;
        self.perm.resize(x.len(), 0);
        for (i, &k) in keys.iter().enumerate().rev() {
            let slot = &mut start[k as usize];
            *slot -= 1;
            self.perm[*slot as usize] = i as u32;
        }
        self.keys = keys;
        for (a, col) in self.columns.iter_mut().enumerate() {
            col.clear();
            col.par_extend(self.perm.par_iter().map(|&k| x[k as usize][a]));
            // Padding, so that the last group of a span can be loaded whole (and masked).
            col.extend([f32::INFINITY; GROUP - 1]);
        }
        &self.perm
    }

    /// Bytes held (cell ranges and sort buffers).
    pub fn bytes(&self) -> usize {
        let columns: usize = self.columns.iter().map(Vec::capacity).sum();
        (self.cell_start.capacity() + self.keys.capacity() + self.perm.capacity() + columns) * 4
    }

    /// Rows of the sorted particles in `range` (ascending): every other particle j closer
    /// than √r2max, ascending j, appended to `j` with its r² in `r2`; `start` gets each row's
    /// end. The vectors are used as buffers: their length is a high-water mark and the rows end
    /// at the returned count.
    ///
    /// Per particle only the cells that meet its search sphere are scanned (rows of cells along
    /// x, each cut to the sphere's chord at the row's nearest (y, z)): about 60 % of the 5³ cells
    /// around its own. The particle itself is cut out of its span rather than tested. The pairs
    /// are appended without a branch ([`append_pairs`]), so the unpredictable `r < 2h` test
    /// costs no mispredictions.
    #[inline]
    fn scan_rows(
        &self,
        range: std::ops::Range<usize>,
        r2max: f32,
        rows: (&mut Vec<u32>, &mut Vec<f32>, &mut Vec<u32>),
    ) -> usize {
        let (j, r2, start) = rows;
        r2.resize(j.len(), 0.0);
        let columns = self.columns();
        let mut spans = Vec::with_capacity(26);
        let mut n = 0usize;
        for i in range {
            let xi = Vec3A::new(columns.0[i], columns.1[i], columns.2[i]);
            // Room for the last group of four to be written whole.
            let need = n + self.spans_near(xi, r2max, &mut spans) + GROUP;
            grow_buffers(j, r2, need);
            // Local slices: writing through the vectors would make LLVM reload their pointer
            // and length after every store (the store might alias them).
            let out = (&mut j[..need], &mut r2[..need]);
            for &(a, b) in &spans {
                let (a, b) = (a as usize, b as usize);
                if (a..b).contains(&i) {
                    n = append_pairs(xi, columns, a..i, r2max, (&mut *out.0, &mut *out.1), n);
                    n = append_pairs(xi, columns, i + 1..b, r2max, (&mut *out.0, &mut *out.1), n);
                } else {
                    n = append_pairs(xi, columns, a..b, r2max, (&mut *out.0, &mut *out.1), n);
                }
            }
            start.push(n as u32);
        }
        n
    }

    /// The sorted positions' columns (with `GROUP - 1` padding entries at the end).
    fn columns(&self) -> Columns<'_> {
        let [x, y, z] = &self.columns;
        (x, y, z)
    }

    /// Number of particles of the last sort.
    fn sorted_len(&self) -> usize {
        self.columns[0].len().saturating_sub(GROUP - 1)
    }

    /// The ranges of sorted particles in the cells that meet the sphere of radius √r2
    /// around `xi`, ascending (one range per row of cells along x), into `out`; returns the
    /// number of particles in them.
    #[inline]
    fn spans_near(&self, xi: Vec3A, r2: f32, out: &mut Vec<(u32, u32)>) -> usize {
        out.clear();
        // A margin against rounding in the cell bounds (the pair test itself is exact).
        let r2 = r2 * (1.0 + 1e-4);
        let r = r2.sqrt();
        let f = (xi - self.origin) * self.inv_cell;
        let cell = 1.0 / self.inv_cell;
        let clamp = |v: f32, a: usize| (v.max(0.0) as usize).min(self.dims[a] - 1);
        let span = |a: usize| {
            (
                clamp(f[a] - r * self.inv_cell, a),
                clamp(f[a] + r * self.inv_cell, a),
            )
        };
        // Squared distance from xi to the slab of cell c along axis a (0 inside it).
        let gap2 = |a: usize, c: usize| {
            let lo = self.origin[a] + c as f32 * cell;
            let g = (lo - xi[a]).max(xi[a] - (lo + cell)).max(0.0);
            g * g
        };
        let ((z0, z1), (y0, y1)) = (span(2), span(1));
        let mut total = 0usize;
        for z in z0..=z1 {
            let gz = if self.dims[2] > 1 { gap2(2, z) } else { 0.0 };
            for y in y0..=y1 {
                let gyz = gz + if self.dims[1] > 1 { gap2(1, y) } else { 0.0 };
                if gyz >= r2 {
                    continue;
                }
                // The chord of the sphere along x at this row's nearest point.
                let half = (r2 - gyz).sqrt() * self.inv_cell;
                let x0 = clamp(f[0] - half, 0);
                let x1 = clamp(f[0] + half, 0);
                let a = self.cell_start[self.index([x0, y, z])];
                let b = self.cell_start[self.index([x1, y, z]) + 1];
                if b > a {
                    out.push((a, b));
                    total += (b - a) as usize;
                }
            }
        }
        total
    }
}

/// Columns x, y, z of sorted positions.
type Columns<'a> = (&'a [f32], &'a [f32], &'a [f32]);

/// Candidates tested at once by [`append_pairs`].
const GROUP: usize = 4;

/// For each mask of four tests, the lanes that passed, in order (padded with lane 0).
const PACKED_LANES: [[u8; GROUP]; 16] = {
    let mut t = [[0u8; GROUP]; 16];
    let mut m = 0;
    while m < 16 {
        let (mut n, mut lane) = (0, 0);
        while lane < GROUP {
            if m >> lane & 1 == 1 {
                t[m][n] = lane as u8;
                n += 1;
            }
            lane += 1;
        }
        m += 1;
    }
    t
};

/// Append the sorted particles in `span` closer than √r2max to `xi` (index and r²) to the
/// row buffers from index `n`, which have room for `span.len() + GROUP - 1` more; returns the
/// new end. Four candidates at a time: their r² (summed as `Vec3A::length_squared` does, so
/// the values are the same bits) in one vector, the passing lanes packed through
/// [`PACKED_LANES`] and all four slots written, so no test is a branch. The last group reads
/// past the span (the columns are padded) and masks those lanes off.
#[inline(always)]
fn append_pairs(
    xi: Vec3A,
    (cx, cy, cz): Columns<'_>,
    span: std::ops::Range<usize>,
    r2max: f32,
    (jb, rb): (&mut [u32], &mut [f32]),
    mut n: usize,
) -> usize {
    let len = span.len();
    let mut k = 0;
    while k < len {
        let g = span.start + k..span.start + k + GROUP;
        let d2 = r2_group(xi, (&cx[g.clone()], &cy[g.clone()], &cz[g]));
        let mut mask = 0usize;
        for (lane, &d) in d2.iter().enumerate() {
            mask |= ((d < r2max) as usize) << lane;
        }
        if len - k < GROUP {
            mask &= (1 << (len - k)) - 1;
        }
        let lanes = &PACKED_LANES[mask];
        let (jo, ro) = (&mut jb[n..n + GROUP], &mut rb[n..n + GROUP]);
        for t in 0..GROUP {
            let lane = lanes[t] as usize;
            jo[t] = (span.start + k + lane) as u32;
            ro[t] = d2[lane];
        }
        n += mask.count_ones() as usize;
        k += GROUP;
    }
    n
}

/// r² from `xi` to four consecutive sorted particles.
#[inline(always)]
fn r2_group(xi: Vec3A, (xs, ys, zs): Columns<'_>) -> [f32; GROUP] {
    let mut d2 = [0.0f32; GROUP];
    for t in 0..GROUP {
        let (dx, dy, dz) = (xs[t] - xi.x, ys[t] - xi.y, zs[t] - xi.z);
        d2[t] = dx * dx + dy * dy + dz * dz;
    }
    d2
}

/// Reorder `v` in place so that new index k holds old element `perm[k]` (`perm` a
/// permutation of `0..v.len()`), following its cycles. Sequential, but it allocates only a
/// bitmap (n/8 bytes): a gather into a new vector would hold the array twice during the
/// re-sort and leave freed blocks behind that raise the peak RSS.
pub fn permute_in_place<T: Copy>(v: &mut [T], perm: &[u32]) {
    debug_assert_eq!(v.len(), perm.len());
    let mut done = vec![0u64; v.len().div_ceil(64)];
    for start in 0..v.len() {
        if done[start / 64] >> (start % 64) & 1 == 1 {
            continue;
        }
        let first = v[start];
        let mut k = start;
        loop {
            done[k / 64] |= 1 << (k % 64);
            let src = perm[k] as usize;
            if src == start {
                v[k] = first;
                break;
            }
            v[k] = v[src];
            k = src;
        }
    }
}

/// Make the row buffers `j` and `f` at least `need` long, growing them by 1/32 at least
/// and allocating exactly that (a buffer's length is its high-water mark: it stays a little
/// above the pairs it holds, not up to twice, as `Vec`'s doubling would leave it).
#[inline]
fn grow_buffers(j: &mut Vec<u32>, f: &mut Vec<f32>, need: usize) {
    if j.len() < need || f.len() < need {
        let len = need.max(j.len() + j.len() / 32);
        j.reserve_exact(len - j.len());
        f.reserve_exact(len.saturating_sub(f.len()));
        j.resize(len, 0);
        f.resize(len, 0.0);
    }
}

/// Run `f(chunk, its particle range)` in parallel over the chunks of `n` particles, resizing
/// `chunks` to ⌈n / CHUNK⌉ (existing chunks keep their storage).
fn for_each_chunk<C: Default + Send>(
    chunks: &mut Vec<C>,
    n: usize,
    f: impl Fn(usize, &mut C, std::ops::Range<usize>) + Sync,
) {
    chunks.resize_with(n.div_ceil(CHUNK), Default::default);
    chunks
        .par_iter_mut()
        .enumerate()
        .for_each(|(c, ch)| f(c, ch, c * CHUNK..((c + 1) * CHUNK).min(n)));
}

/// Candidate rows (indices only) of one chunk of particles.
#[derive(Debug, Clone, Default)]
struct CandChunk {
    start: Vec<u32>,
    j: Vec<u32>,
}

/// Verlet candidate lists: every j within `2h + skin` of i at the last rebuild (ascending j).
///
/// The skin pays only while particles are slow: when the fastest one would cross half the
/// skin in less than [`MIN_REUSE`] steps, candidates would be rebuilt nearly every step at
/// 1.5× the cost of exact rows. At each rebuild [`Self::skin_pays`] decides from the last
/// measured displacement per step; without the skin the exact rows are built directly from
/// the cell grid every step (and the candidate storage is freed).
#[derive(Debug, Clone, Default)]
pub struct VerletLists {
    skin: f32,
    radius: f32,
    x_ref: Vec<Vec3A>,
    chunks: Vec<CandChunk>,
    /// Steps since the last rebuild.
    steps_since: u32,
    /// The last measured largest displacement per step (kept across a change of the particle
    /// count, which forces a rebuild without a measurement).
    per_step: Option<f32>,
    /// Rebuilds so far (sort + candidate lists, or sort + exact rows without the skin).
    pub rebuilds: u64,
}

/// The largest squared displacement since `x_ref` relative to the centre `c` of the
/// displacements' bounding box: max_k |d_k − c|², d_k = x_k − x_ref,k.
///
/// A pair's distance changes by at most |d_i − d_j| = |(d_i − c) − (d_j − c)|, whatever the
/// common vector c, so candidate rows of radius 2h + skin stay complete while every
/// |d_k − c| < skin/2. Measuring against the common displacement instead of 0 keeps the rows
/// of water that moves as a block (a released slab, a sloshing tank) for as long as its
/// particles move little against each other. Min and max are exact in any order, so the
/// result does not depend on the thread count.
pub fn relative_displacement2(x: &[Vec3A], x_ref: &[Vec3A]) -> f32 {
    let displacement = |(a, b): (&Vec3A, &Vec3A)| *a - *b;
    let (lo, hi) = x
        .par_iter()
        .zip(x_ref.par_iter())
        .map(displacement)
        .map(|d| (d, d))
        .reduce(
            || (Vec3A::splat(f32::INFINITY), Vec3A::splat(f32::NEG_INFINITY)),
            |(l0, h0), (l1, h1)| (l0.min(l1), h0.max(h1)),
        );
    if !(lo.is_finite() && hi.is_finite()) {
        // Empty, or an infinite position: the NaN answer forces the rebuild. (Min and max
        // pass over a NaN position, as the plain maximum did before; the step's guard reports
        // it.)
        return if x.is_empty() { 0.0 } else { f32::NAN };
    }
    let centre = 0.5 * (lo + hi);
    x.par_iter()
        .zip(x_ref.par_iter())
        .map(|p| (displacement(p) - centre).length_squared())
        .reduce(|| 0.0, f32::max)
}

/// Steps a set of candidate rows must last to be worth building.
pub const MIN_REUSE: f32 = 2.0;

impl VerletLists {
    /// Candidate lists for kernel support `support` with a skin of `skin` (0: rebuild every
    /// step).
    pub fn new(support: f32, skin: f32) -> Self {
        VerletLists {
            skin,
            radius: support + skin,
            ..Default::default()
        }
    }

    /// Force a rebuild at the next update.
    pub fn invalidate(&mut self) {
        self.x_ref.clear();
    }

    /// The last measured largest displacement per step (decides whether the skin pays).
    pub fn measured_per_step(&self) -> Option<f32> {
        self.per_step
    }

    /// Take up a measurement saved with a checkpoint, so a resumed run decides as the
    /// uninterrupted one would.
    pub fn set_measured_per_step(&mut self, per_step: Option<f32>) {
        self.per_step = per_step;
    }

    /// Candidate radius `2h + skin` (the cell grid must be built for at least this radius).
    pub fn radius(&self) -> f32 {
        self.radius
    }

    /// Skin width.
    pub fn skin(&self) -> f32 {
        self.skin
    }

    /// True when the lists must be rebuilt for positions `x`: none yet, another particle
    /// count, no candidate rows in use, or some particle moved 0.49·skin or more since the last
    /// rebuild relative to the common displacement ([`relative_displacement2`]; 0.49, not ½,
    /// leaves a margin for rounding in the distance tests). Records that displacement for
    /// [`Self::skin_pays`].
    pub fn needs_rebuild(&mut self, x: &[Vec3A]) -> bool {
        if self.skin <= 0.0 || x.len() != self.x_ref.len() {
            self.steps_since = 0;
            return true;
        }
        let max2 = relative_displacement2(x, &self.x_ref);
        self.steps_since += 1;
        self.per_step = Some(max2.sqrt() / self.steps_since as f32);
        let lim = 0.49 * self.skin;
        !self.active() || max2.is_nan() || max2 >= lim * lim
    }

    /// Whether the rebuild now should build candidate rows: the last measured speed lets them
    /// last at least [`MIN_REUSE`] steps (or nothing has been measured yet). A rebuild forced
    /// by particles leaving the domain keeps the speed measured before it: otherwise each such
    /// step of a fast flow would build candidates that last one step.
    pub fn skin_pays(&self) -> bool {
        if self.skin <= 0.0 {
            return false;
        }
        match self.per_step {
            None => true,
            Some(d) => d.is_finite() && MIN_REUSE * d < 0.49 * self.skin,
        }
    }

    /// Record a rebuild of exact rows without candidates at sorted positions `x`.
    pub fn rebuilt_without_skin(&mut self, x: &[Vec3A]) {
        self.chunks = Vec::new();
        self.mark(x);
    }

    /// True while candidate rows are in use (false: exact rows rebuilt every step).
    pub fn active(&self) -> bool {
        !self.chunks.is_empty()
    }

    fn mark(&mut self, x: &[Vec3A]) {
        self.x_ref.clear();
        if self.skin > 0.0 {
            self.x_ref.extend_from_slice(x);
        } else {
            // Without a skin every step rebuilds: no displacement to measure.
            self.x_ref.shrink_to_fit();
        }
        self.steps_since = 0;
        self.rebuilds += 1;
    }

    /// Rebuild the candidate lists for sorted positions `x` on a sorted `grid` (built for a
    /// search radius of at least [`Self::radius`]).
    pub fn rebuild(&mut self, x: &[Vec3A], grid: &CellGrid) {
        let r2max = self.radius * self.radius;
        debug_assert_eq!(
            grid.sorted_len(),
            x.len(),
            "the grid sorted other positions"
        );
        for_each_chunk(&mut self.chunks, x.len(), |_, ch, range| {
            ch.start.clear();
            ch.start.push(0);
            let mut r2 = Vec::new();
            let n = grid.scan_rows(range, r2max, (&mut ch.j, &mut r2, &mut ch.start));
            ch.j.truncate(n);
            // Rebuilds are rare: give back what the buffer over-allocated.
            ch.j.shrink_to_fit();
        });
        self.mark(x);
    }

    /// Candidates of particle i.
    #[inline(always)]
    pub fn of(&self, i: usize) -> &[u32] {
        let ch = &self.chunks[i / CHUNK];
        let k = i % CHUNK;
        &ch.j[ch.start[k] as usize..ch.start[k + 1] as usize]
    }

    /// Total number of candidate (directed) pairs.
    pub fn pairs(&self) -> usize {
        self.chunks.iter().map(|c| c.j.len()).sum()
    }

    /// Bytes held (candidate rows and reference positions).
    pub fn bytes(&self) -> usize {
        self.chunks
            .iter()
            .map(|c| (c.j.capacity() + c.start.capacity()) * 4)
            .sum::<usize>()
            + self.x_ref.capacity() * std::mem::size_of::<Vec3A>()
    }
}

/// One chunk of the neighbour list in compressed rows.
#[derive(Debug, Clone, Default)]
struct Chunk {
    start: Vec<u32>,
    j: Vec<u32>,
    f: Vec<f32>,
}

/// One particle's row of the neighbour list.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Row<'a> {
    /// Neighbour indices, ascending.
    pub j: &'a [u32],
    /// Gradient factors F_ij.
    pub f: &'a [f32],
}

impl<'a> Row<'a> {
    /// (j, F_ij) pairs.
    #[inline(always)]
    pub fn iter(&self) -> impl Iterator<Item = (usize, f32)> + 'a {
        self.j.iter().zip(self.f).map(|(&j, &f)| (j as usize, f))
    }

    /// Number of neighbours.
    pub fn len(&self) -> usize {
        self.j.len()
    }

    /// True without neighbours.
    pub fn is_empty(&self) -> bool {
        self.j.is_empty()
    }
}

/// Neighbour lists of all particles (excluding the particle itself).
#[derive(Debug, Clone, Default)]
pub struct NeighborList {
    chunks: Vec<Chunk>,
}

impl NeighborList {
    /// Build the lists for sorted positions `x` on a sorted `grid`.
    pub fn build(x: &[Vec3A], grid: &CellGrid, kernel: &CubicSpline) -> Self {
        let mut nl = NeighborList::default();
        nl.rebuild(x, grid, kernel);
        nl
    }

    /// Rebuild the lists in place (reusing their storage) for sorted positions `x` on a sorted
    /// `grid`: every pair with r < 2h, rows in ascending j.
    pub fn rebuild(&mut self, x: &[Vec3A], grid: &CellGrid, kernel: &CubicSpline) {
        let r2max = kernel.support() * kernel.support();
        debug_assert_eq!(
            grid.sorted_len(),
            x.len(),
            "the grid sorted other positions"
        );
        for_each_chunk(&mut self.chunks, x.len(), |_, ch, range| {
            ch.start.clear();
            ch.start.push(0);
            let n = grid.scan_rows(range, r2max, (&mut ch.j, &mut ch.f, &mut ch.start));
            for f in ch.f[..n].iter_mut() {
                *f = kernel.grad_factor(f.sqrt());
            }
        });
    }

    /// Refill the lists in place from Verlet candidates `cand` for positions `x`: the pairs
    /// with `r < 2h`, in the candidates' (ascending) order, with F_ij at `x`.
    pub fn refresh(&mut self, x: &[Vec3A], cand: &VerletLists, kernel: &CubicSpline) {
        let r2max = kernel.support() * kernel.support();
        for_each_chunk(&mut self.chunks, x.len(), |c, ch, range| {
            // Rows are written into buffers with room for the row's candidates (one check per
            // row, none per pair: branch-free append); the buffers keep their length between
            // steps (no refill), about the exact pairs plus one row, and `start` marks where
            // the rows end.
            let cc = &cand.chunks[c];
            ch.start.clear();
            ch.start.push(0);
            let mut n = 0usize;
            for (k, i) in range.enumerate() {
                let xi = x[i];
                let row = &cc.j[cc.start[k] as usize..cc.start[k + 1] as usize];
                let need = n + row.len();
                grow_buffers(&mut ch.j, &mut ch.f, need);
                // Local slices, as in `CellGrid::scan_rows`.
                let (jb, fb) = (&mut ch.j[..need], &mut ch.f[..need]);
                for &j in row {
                    let r2 = (xi - x[j as usize]).length_squared();
                    jb[n] = j;
                    fb[n] = r2;
                    n += (r2 < r2max) as usize;
                }
                ch.start.push(n as u32);
            }
            // F from r² in a second, branch-predictable pass over the kept pairs only.
            for f in ch.f[..n].iter_mut() {
                *f = kernel.grad_factor(f.sqrt());
            }
        });
    }

    /// Neighbours of particle i: indices and gradient factors F_ij.
    #[inline(always)]
    pub fn of(&self, i: usize) -> Row<'_> {
        let ch = &self.chunks[i / CHUNK];
        let k = i % CHUNK;
        let (a, b) = (ch.start[k] as usize, ch.start[k + 1] as usize);
        Row {
            j: &ch.j[a..b],
            f: &ch.f[a..b],
        }
    }

    /// Total number of (directed) pairs.
    pub fn pairs(&self) -> usize {
        self.chunks
            .iter()
            .map(|c| c.start.last().copied().unwrap_or(0) as usize)
            .sum()
    }

    /// Bytes held by the lists.
    pub fn bytes(&self) -> usize {
        self.chunks
            .iter()
            .map(|c| (c.j.capacity() + c.f.capacity() + c.start.capacity()) * 4)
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
            let perm = grid.sort(&x0).to_vec();
            let x: Vec<Vec3A> = perm.iter().map(|&p| x0[p as usize]).collect();
            let nl = NeighborList::build(&x, &grid, &k);
            for i in 0..x.len() {
                let mut brute: Vec<u32> = (0..x.len())
                    .filter(|&j| j != i && (x[i] - x[j]).length() < k.support())
                    .map(|j| j as u32)
                    .collect();
                let row = nl.of(i);
                let mut got = row.j.to_vec();
                got.sort();
                brute.sort();
                assert_eq!(got, brute, "dim {dim} particle {i}");
                for (j, f) in row.iter() {
                    assert_eq!(f, k.grad_factor((x[i] - x[j]).length()));
                }
            }
        }
    }

    /// Brute-force rows: every j ≠ i with r < 2h, ascending, with F_ij.
    fn brute(x: &[Vec3A], k: &CubicSpline, i: usize) -> (Vec<u32>, Vec<f32>) {
        (0..x.len())
            .filter(|&j| j != i && (x[i] - x[j]).length_squared() < k.support() * k.support())
            .map(|j| {
                let r2 = (x[i] - x[j]).length_squared();
                (j as u32, k.grad_factor(r2.sqrt()))
            })
            .unzip()
    }

    #[test]
    fn verlet_skin_lists_equal_brute_force_at_the_same_positions() {
        for dim in [2, 3] {
            let k = CubicSpline::new(0.04, dim);
            let skin = 0.3 * k.h();
            let mut cand = VerletLists::new(k.support(), skin);
            let x0 = rand_points(2500, dim, 11 + dim as u64);
            let mut grid = CellGrid::new(Vec3A::ZERO, Vec3A::ONE, cand.radius(), dim);
            let perm = grid.sort(&x0).to_vec();
            let mut x: Vec<Vec3A> = perm.iter().map(|&p| x0[p as usize]).collect();
            assert!(cand.needs_rebuild(&x));
            cand.rebuild(&x, &grid);
            let mut nl = NeighborList::default();
            let mut rebuilt_once = false;
            // Small random moves: the candidates stay valid for a while, then need a rebuild.
            for step in 0..8 {
                if cand.needs_rebuild(&x) {
                    rebuilt_once = step > 0;
                    let perm = grid.sort(&x).to_vec();
                    x = perm.iter().map(|&p| x[p as usize]).collect();
                    cand.rebuild(&x, &grid);
                }
                nl.refresh(&x, &cand, &k);
                for i in 0..x.len() {
                    let (bj, bf) = brute(&x, &k, i);
                    let row = nl.of(i);
                    assert_eq!(row.j, &bj[..], "dim {dim} step {step} particle {i}");
                    assert_eq!(row.f, &bf[..], "dim {dim} step {step} particle {i}");
                }
                let d = rand_points(x.len(), dim, 100 + step);
                for (p, q) in x.iter_mut().zip(d) {
                    *p += (q - Vec3A::splat(0.5)) * (0.2 * skin);
                    if dim == 2 {
                        p.z = 0.0;
                    }
                }
            }
            assert!(
                rebuilt_once,
                "dim {dim}: the moves never triggered a rebuild"
            );
        }
    }

    #[test]
    fn rows_of_a_moving_block_last_while_its_particles_keep_their_distances() {
        let k = CubicSpline::new(0.04, 3);
        let skin = 0.3 * k.h();
        let mut cand = VerletLists::new(k.support(), skin);
        let mut grid = CellGrid::new(Vec3A::ZERO, Vec3A::splat(2.0), cand.radius(), 3);
        let x0 = rand_points(2500, 3, 21);
        let perm = grid.sort(&x0).to_vec();
        let mut x: Vec<Vec3A> = perm.iter().map(|&p| x0[p as usize]).collect();
        assert!(cand.needs_rebuild(&x));
        cand.rebuild(&x, &grid);
        let mut nl = NeighborList::default();
        // Six steps of 0.5 skin each along (1, 1, 1)/√3 (3 skins in all) plus ±0.04 skin
        // of noise per axis and step: far beyond skin/2 from where the rows were built, but
        // within 0.24·√3 = 0.42 skin of the common displacement.
        let step = Vec3A::splat(0.5 * skin / 3f32.sqrt());
        for n in 0..6 {
            let noise = rand_points(x.len(), 3, 200 + n);
            for (p, q) in x.iter_mut().zip(noise) {
                *p += step + (q - Vec3A::splat(0.5)) * (0.08 * skin);
            }
            assert!(!cand.needs_rebuild(&x), "step {n}: the block rebuilt");
            nl.refresh(&x, &cand, &k);
            for i in (0..x.len()).step_by(7) {
                let (bj, bf) = brute(&x, &k, i);
                assert_eq!(nl.of(i).j, &bj[..], "step {n} particle {i}");
                assert_eq!(nl.of(i).f, &bf[..], "step {n} particle {i}");
            }
        }
        // One particle moving against the block by 0.5 skin: no longer safe.
        x[11] -= 6.0 * step + Vec3A::new(0.5 * skin, 0.0, 0.0);
        assert!(cand.needs_rebuild(&x));
    }

    #[test]
    fn in_place_permutation_equals_a_gather() {
        let x0 = rand_points(5000, 3, 11);
        let mut grid = CellGrid::new(Vec3A::ZERO, Vec3A::ONE, 0.05, 3);
        // The cell sort's permutation, and one with a single long cycle (k -> k + 1).
        let sorted = grid.sort(&x0).to_vec();
        let shifted: Vec<u32> = (0..x0.len() as u32).map(|k| (k + 1) % 5000).collect();
        for perm in [sorted, shifted] {
            let gathered: Vec<Vec3A> = perm.iter().map(|&p| x0[p as usize]).collect();
            let mut x = x0.clone();
            permute_in_place(&mut x, &perm);
            assert_eq!(x, gathered);
        }
    }

    #[test]
    fn full_grid_build_equals_verlet_refresh_without_skin() {
        let k = CubicSpline::new(0.04, 3);
        let x0 = rand_points(3000, 3, 5);
        let mut grid = CellGrid::new(Vec3A::ZERO, Vec3A::ONE, k.support(), 3);
        let perm = grid.sort(&x0).to_vec();
        let x: Vec<Vec3A> = perm.iter().map(|&p| x0[p as usize]).collect();
        let full = NeighborList::build(&x, &grid, &k);
        let mut cand = VerletLists::new(k.support(), 0.0);
        cand.rebuild(&x, &grid);
        let mut nl = NeighborList::default();
        nl.refresh(&x, &cand, &k);
        for i in 0..x.len() {
            assert_eq!(full.of(i), nl.of(i));
        }
    }

    #[test]
    fn skin_is_dropped_for_fast_particles_and_taken_up_again_for_slow_ones() {
        let k = CubicSpline::new(0.04, 3);
        let skin = 0.3 * k.h();
        let mut cand = VerletLists::new(k.support(), skin);
        let mut x = rand_points(500, 3, 3);
        let grid = {
            let mut g = CellGrid::new(Vec3A::ZERO, Vec3A::ONE, cand.radius(), 3);
            g.sort(&x);
            g
        };
        assert!(cand.needs_rebuild(&x) && cand.skin_pays());
        cand.rebuild(&x, &grid);
        // One particle moving 0.6 skin per step is 0.3 skin per step from the displacements'
        // centre: the rows would last < 2 steps.
        x[7] += Vec3A::new(0.6 * skin, 0.0, 0.0);
        assert!(!cand.needs_rebuild(&x));
        x[7] += Vec3A::new(0.6 * skin, 0.0, 0.0);
        assert!(cand.needs_rebuild(&x), "0.6 skin from the centre");
        assert!(!cand.skin_pays(), "0.3 skin per step does not pay");
        cand.rebuilt_without_skin(&x);
        assert!(!cand.active() && cand.pairs() == 0);
        // Without the skin every step rebuilds; slow again (0.1 skin per step): skin back.
        x[7] += Vec3A::new(0.2 * skin, 0.0, 0.0);
        assert!(cand.needs_rebuild(&x));
        assert!(cand.skin_pays());
    }
}
