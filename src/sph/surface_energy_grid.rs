//! Surface tension as the gradient of an area energy integrated on a fixed background grid.
//!
//! `sph::surface_energy_normalised` sums the area functional `∫ |∇c| dV` over the particles,
//! and a free surface has particles on its fluid side only: how much of the colour's
//! transition the sum sees depends on how the outer layers are arranged, and the drop lowers
//! its energy by rearranging them (docs/surface_tension.md). Here the integration points do not
//! move with the particles: with the number density `d_j = V0 Σ_k W_jk` (j included, V0 =
//! m/ρ0) and the Shepard colour `c(x) = V0 Σ_j W(x − x_j)/d_j` (≈ 1 inside whatever the
//! compression, 0 outside), sampled at the nodes x_c of a lattice of spacing Δ fixed in space
//! across the whole transition, both sides of the surface,
//!
//! `E = k Δ^D Σ_c φ(|g_c|) + k_core Σ_pairs w(r_ij)`, `g_c = ∇c(x_c) = V0 Σ_j ∇W(x_c − x_j)/d_j`,
//!
//! with φ(s) = √(s² + ε²) − ε, ε and the core as in `sph::surface_energy`. By the co-area
//! formula Δ^D Σ_c |g_c| ≈ ∫ |∇c| dV is the interface's area times c's jump, 1. `k = σ/I` with
//! I the same sum through a flat lattice face per area ([`grid_flat_face_integral`]).
//!
//! The force. With `n_c = ∂E/∂g_c = k Δ^D φ'(|g_c|) ĝ_c`, the kernel's Hessian H (even),
//! ∇W = G (odd), `A_p = Σ_c H(x_c − x_p) n_c` and `β_p = −(V0/d_p²) Σ_c n_c·G(x_c − x_p)`:
//!
//! `F_p = −∂E/∂x_p = (V0/d_p) A_p − V0 Σ_k (β_p + β_k) G(x_p − x_k) − core`.
//!
//! The second sum is pairwise antisymmetric. The first is not: the grid is fixed, so moving
//! the whole drop changes E by the quadrature's error, a small pull towards the grid. Its net
//! force and torque are removed as for eqs 16–17 (`surface_tension::remove_net_force_and_torque`),
//! which keeps the energy exchange exact while the drop's momentum and angular momentum are
//! zero: a uniform added acceleration does no work on a body at rest as a whole.
//!
//! **Shifted grid** (`surface_energy_shifted_grid`). A grid fixed in space makes E depend on
//! where the surface lies between nodes, a ripple of the quadrature's error, period Δ. A drop
//! deformed by a few per cent releases less energy per unit of motion than that ripple holds,
//! so the fixed grid pins it: the 2D drop given an l = 2 flow stops elongated instead of
//! oscillating (docs/surface_tension.md). With the shifted grid each step's evaluation puts
//! the nodes at `(K + o_n) Δ`, o_n the step's point of Roberts' R_d sequence in [0, 1)^D: the
//! ripple is different at every step and averages out instead of pinning. The force of a step
//! is still the exact gradient of that step's E; what the change of grid does to E between
//! steps is the quadrature's error, not a systematic gain.
//!
//! Both gathers take ∇W and its Hessian from the kernel's F tabulated in r²
//! ([`GradFactorTable`]): the force is the exact gradient of the energy built from that table,
//! and the calibration I is computed with it too. The lattice is cubic by default; the
//! face-centred one ([`Lattice::FaceCentred`]) holds half the nodes.
//!
//! The nodes are found through bins of the kernel's support over the particles' bounding box;
//! each node and each particle is a gather in a fixed order, so the result does not depend on
//! the thread count.

use std::sync::Mutex;

use glam::Vec3A;
use rayon::prelude::*;

use super::surface_energy::{
    density_and_core, pair_force_sum, rounded_norm, CORE_REACH, EPSILON_H,
};
use super::terms::PairCtx;
use crate::kernel::{CubicSpline, GradFactorTable};

/// Δ/dx: the grid's spacing in particle spacings. The colour's transition is ~2h = 2.6 dx
/// wide, so it is sampled ~5 times across.
pub const GRID_RATIO: f32 = 0.5;

/// Which nodes of the cubic lattice K Δ the grid holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Lattice {
    /// Every node: the grid models' lattice.
    #[default]
    Cubic,
    /// The nodes whose Σ K is even: in 3D the face-centred cubic lattice, in 2D a square
    /// lattice turned by 45°. Half the nodes, each standing for two cells; measured against
    /// the cubic lattice in docs/surface_tension.md (it costs 0.86× and damps the drop more).
    FaceCentred,
}

impl Lattice {
    /// Both lattices.
    pub const ALL: [Lattice; 2] = [Lattice::Cubic, Lattice::FaceCentred];

    /// The name used by `pcsph validate drop --grid-lattice` and its report.
    pub fn name(self) -> &'static str {
        match self {
            Lattice::Cubic => "cubic",
            Lattice::FaceCentred => "face_centred",
        }
    }

    /// The lattice of `name` (as in [`Lattice::name`]).
    pub fn from_name(name: &str) -> Option<Lattice> {
        Lattice::ALL.into_iter().find(|l| l.name() == name)
    }

    /// Whether the node whose indices sum to `index_sum` is held.
    #[inline(always)]
    fn holds(self, index_sum: i64) -> bool {
        self == Lattice::Cubic || index_sum % 2 == 0
    }

    /// The step between held nodes along a row.
    fn stride(self) -> usize {
        match self {
            Lattice::Cubic => 1,
            Lattice::FaceCentred => 2,
        }
    }

    /// Cells of Δ^D per held node.
    fn cells_per_node(self) -> f64 {
        self.stride() as f64
    }
}

/// (dim, h/dx bits, Δ/dx bits, lattice): the key of a cached face integral.
type FaceKey = (usize, u32, u32, Lattice);

/// I for (dim, h/dx, Δ/dx): a brute-force lattice sum, computed once per combination.
static FACE_INTEGRALS: Mutex<Vec<(FaceKey, f64)>> = Mutex::new(Vec::new());

/// I = Δ^D Σ_c φ(|g_c|) per area of a flat free face of the lattice (dimensionless), the grid's
/// nodes aligned with the lattice: the lateral nodes of one lattice cell, every node from
/// 3 supports deep to one support above the outer layer. Brute force over a slab of
/// (4 reach + 3)^(D−1) × (4 reach + 3) particles, spacing 1; cached.
pub fn grid_flat_face_integral(dim: usize, h_dx: f32, grid_ratio: f32, lattice: Lattice) -> f64 {
    let key = (dim, h_dx.to_bits(), grid_ratio.to_bits(), lattice);
    if let Some(v) = FACE_INTEGRALS
        .lock()
        .ok()
        .and_then(|c| c.iter().find(|(k, _)| *k == key).map(|(_, v)| *v))
    {
        return v;
    }
    let kernel = CubicSpline::new(h_dx, dim);
    let table = GradFactorTable::new(&kernel);
    let up = dim - 1;
    let reach = kernel.support().ceil() as i32;
    let lateral = 2 * reach + 1;
    let layers = 4 * reach + 2;
    let mut x = Vec::new();
    let lat = |k: usize| if k < up { -lateral..=lateral } else { 0..=0 };
    for a in lat(0) {
        for b in lat(1) {
            for l in 0..=layers {
                let mut p = Vec3A::new(a as f32, b as f32, 0.0);
                p[up] = -(l as f32);
                x.push(p);
            }
        }
    }
    let d: Vec<f64> = x
        .iter()
        .map(|&xi| {
            x.iter()
                .map(|&xj| kernel.w((xi - xj).length()) as f64)
                .sum()
        })
        .collect();
    let eps = (EPSILON_H / h_dx) as f64;
    let per_cell = (1.0 / grid_ratio).round() as i32;
    let delta = 1.0 / per_cell as f32;
    let lateral_nodes = |k: usize| if k < up { 0..per_cell } else { 0..1 };
    let (top, bottom) = (reach * per_cell, -3 * reach * per_cell);
    let mut sum = 0.0f64;
    for a in lateral_nodes(0) {
        for b in lateral_nodes(1) {
            for k in bottom..=top {
                if !lattice.holds((a + b + k) as i64) {
                    continue;
                }
                let mut node = Vec3A::new(a as f32 * delta, b as f32 * delta, 0.0);
                node[up] = k as f32 * delta;
                let g: glam::DVec3 = x
                    .iter()
                    .zip(&d)
                    .map(|(&xj, &dj)| {
                        let r = node - xj;
                        (r * table.factor(r.length_squared())).as_dvec3() / dj
                    })
                    .sum();
                let s2 = g.length_squared();
                sum += s2 / ((s2 + eps * eps).sqrt() + eps);
            }
        }
    }
    let integral = sum * (delta as f64).powi(dim as i32) * lattice.cells_per_node();
    if let Ok(mut c) = FACE_INTEGRALS.lock() {
        c.push((key, integral));
    }
    integral
}

/// The grid's nodes K Δ (K integer) in bins of m × m (× m) nodes, m Δ ≥ the kernel's support,
/// over the particles' bounding box widened by the support; the particles binned alike, in
/// particle order within a bin.
struct NodeBins {
    /// The first node's K on each axis.
    lo: [i64; 3],
    /// Nodes per bin on each axis (1 on the axes beyond the dimension).
    m: [i64; 3],
    n: [usize; 3],
    dim: usize,
    delta: f32,
    support: f32,
    lattice: Lattice,
    start: Vec<u32>,
    items: Vec<u32>,
}

impl NodeBins {
    fn new(x: &[Vec3A], dim: usize, (delta, lattice): (f32, Lattice), support: f32) -> Self {
        let (mut lo_x, mut hi_x) = (Vec3A::splat(f32::INFINITY), Vec3A::splat(f32::NEG_INFINITY));
        for &p in x {
            lo_x = lo_x.min(p);
            hi_x = hi_x.max(p);
        }
        let per_bin = (support / delta).ceil() as i64;
        let (mut lo, mut m, mut n) = ([0i64; 3], [1i64; 3], [1usize; 3]);
        for a in 0..dim {
            lo[a] = ((lo_x[a] - support) / delta).floor() as i64;
            let hi = ((hi_x[a] + support) / delta).ceil() as i64;
            m[a] = per_bin;
            n[a] = ((hi - lo[a]) / per_bin + 1) as usize;
        }
        let mut bins = NodeBins {
            lo,
            m,
            n,
            dim,
            delta,
            support,
            lattice,
            start: vec![0; n[0] * n[1] * n[2] + 1],
            items: vec![0; x.len()],
        };
        let keys: Vec<usize> = x.iter().map(|&p| bins.index(bins.bin_of(p))).collect();
        for &k in &keys {
            bins.start[k + 1] += 1;
        }
        for k in 0..bins.start.len() - 1 {
            bins.start[k + 1] += bins.start[k];
        }
        let mut fill = bins.start.clone();
        for (i, &k) in keys.iter().enumerate() {
            bins.items[fill[k] as usize] = i as u32;
            fill[k] += 1;
        }
        bins
    }

    fn bin_of(&self, p: Vec3A) -> [usize; 3] {
        let mut c = [0usize; 3];
        for (a, ca) in c.iter_mut().enumerate().take(self.dim) {
            let k = (p[a] / self.delta).floor() as i64 - self.lo[a];
            *ca = ((k / self.m[a]).max(0) as usize).min(self.n[a] - 1);
        }
        c
    }

    fn index(&self, c: [usize; 3]) -> usize {
        (c[2] * self.n[1] + c[1]) * self.n[0] + c[0]
    }

    fn len(&self) -> usize {
        self.n[0] * self.n[1] * self.n[2]
    }

    /// Nodes per bin.
    fn nodes_per_bin(&self) -> usize {
        (self.m[0] * self.m[1] * self.m[2]) as usize
    }

    fn coords(&self, k: usize) -> [usize; 3] {
        [
            k % self.n[0],
            (k / self.n[0]) % self.n[1],
            k / (self.n[0] * self.n[1]),
        ]
    }

    /// The bins next to `c` (c included), in a fixed order.
    fn around(&self, c: [usize; 3]) -> impl Iterator<Item = usize> + '_ {
        let range = move |a: usize| c[a].saturating_sub(1)..=(c[a] + 1).min(self.n[a] - 1);
        range(2).flat_map(move |z| {
            range(1).flat_map(move |y| range(0).map(move |x| self.index([x, y, z])))
        })
    }

    fn particles(&self, k: usize) -> &[u32] {
        &self.items[self.start[k] as usize..self.start[k + 1] as usize]
    }

    /// The node range K of bin `c` on axis `a`.
    fn bin_axis(&self, c: [usize; 3], a: usize) -> (i64, i64) {
        let first = self.lo[a] + c[a] as i64 * self.m[a];
        (first, first + self.m[a])
    }

    /// The nodes K on axis `a` within the support of `p`, clipped to bin `c`'s.
    fn box_axis(&self, p: Vec3A, a: usize, c: [usize; 3]) -> std::ops::Range<i64> {
        let (from, to) = self.bin_axis(c, a);
        if a >= self.dim {
            return from..to;
        }
        let first = ((p[a] - self.support) / self.delta).ceil() as i64;
        let last = ((p[a] + self.support) / self.delta).floor() as i64 + 1;
        first.max(from)..last.min(to)
    }

    /// Visit the nodes within the support of `p` that lie in bin `c`:
    /// `f(local index in the bin, r = x_node − p, r²)`, in a fixed order.
    #[inline(always)]
    fn for_nodes_in(&self, c: [usize; 3], p: Vec3A, mut f: impl FnMut(usize, Vec3A, f32)) {
        let first = [0, 1, 2].map(|a| self.bin_axis(c, a).0);
        let support2 = self.support * self.support;
        let stride = self.lattice.stride();
        let row = self.box_axis(p, 0, c);
        for kz in self.box_axis(p, 2, c) {
            let rz = kz as f32 * self.delta - p.z;
            for ky in self.box_axis(p, 1, c) {
                let ry = ky as f32 * self.delta - p.y;
                let left = support2 - ry * ry - rz * rz;
                if left <= 0.0 {
                    continue;
                }
                // The row's nodes within the support, one node of margin on each side for the
                // rounding: the r² test below decides.
                let half = left.sqrt() / self.delta;
                let centre = p.x / self.delta;
                let from = (floor(centre - half) - 1).max(row.start);
                let to = (floor(centre + half) + 3).min(row.end);
                let from = if self.lattice.holds(from + ky + kz) {
                    from
                } else {
                    from + 1
                };
                for kx in (from..to).step_by(stride) {
                    let node = Vec3A::new(kx as f32, ky as f32, kz as f32) * self.delta;
                    let r = node - p;
                    let r2 = r.length_squared();
                    if r2 < support2 {
                        let local = ((kz - first[2]) * self.m[1] + (ky - first[1])) * self.m[0]
                            + (kx - first[0]);
                        f(local as usize, r, r2);
                    }
                }
            }
        }
    }
}

/// ⌊x⌋ for |x| < 2^62, without the call to libm's floorf that `f32::floor` is on targets
/// without SSE4.1 (two per row of nodes, 10 % of the grid model's time).
#[inline(always)]
fn floor(x: f32) -> i64 {
    let t = x as i64;
    t - i64::from(x < t as f32)
}

/// Per-run results of the gathers.
#[derive(Debug, Clone, Default)]
pub struct GridScratch {
    /// d_i = V0 Σ_j W_ij, i included.
    pub d: Vec<f32>,
    /// The grid's part of E (J) and the core's, of the last gather.
    pub energy: (f64, f64),
    /// The positions in the grid's frame (less its origin).
    local: Vec<Vec3A>,
    /// The kernel's tabulated F, and the kernel it was made for.
    table: Option<(CubicSpline, GradFactorTable)>,
}

/// The grid's origin for step `step` of a shifted grid: Δ times the step's point of Roberts'
/// R_D sequence, `frac(1/2 + n α)` with `α_k = φ_D^−k` (φ_2 = 1.3247, the plastic number;
/// φ_3 = 1.2207), a low-discrepancy walk through the grid's cell.
pub fn shifted_origin(step: u64, dim: usize, delta: f32) -> Vec3A {
    let phi: f64 = if dim == 3 {
        1.220_744_084_605_759_5
    } else {
        1.324_717_957_244_746
    };
    let n = step as f64;
    let at = |k: i32| ((0.5 + n * phi.powi(-k)).fract() * delta as f64) as f32;
    let mut o = Vec3A::ZERO;
    for a in 0..dim {
        o[a] = at(a as i32 + 1);
    }
    o
}

impl GridScratch {
    /// Bytes held.
    pub fn bytes(&self) -> usize {
        use super::vec_bytes;
        let table = self.table.as_ref().map_or(0, |(_, t)| t.bytes());
        vec_bytes(&self.d) + vec_bytes(&self.local) + table
    }
}

/// The table of `kernel` held in `slot`, made on the first call and whenever the kernel
/// changes. A function of the one field, so that the scratch's other buffers stay free to
/// borrow beside it.
fn table_for<'a>(
    slot: &'a mut Option<(CubicSpline, GradFactorTable)>,
    kernel: &CubicSpline,
) -> &'a GradFactorTable {
    if slot.as_ref().is_none_or(|(k, _)| k != kernel) {
        *slot = Some((*kernel, GradFactorTable::new(kernel)));
    }
    &slot.as_ref().expect("made above").1
}

/// The grid energy model for one run.
#[derive(Debug, Clone, Copy)]
pub struct GridSurfaceEnergy {
    /// k = σ / I (N/m): E = k Δ^D Σ φ(|g_c|).
    pub k: f32,
    /// The grid's spacing Δ (m).
    pub delta: f32,
    /// Where its node K = 0 lies (m).
    pub origin: Vec3A,
    /// Which of the nodes K Δ it holds.
    pub lattice: Lattice,
    eps: f32,
    v0: f32,
    /// The core's k_core (J) and reach r_c (m).
    k_core: f32,
    rc: f32,
    kernel: CubicSpline,
}

impl GridSurfaceEnergy {
    /// The model for surface tension `sigma` (N/m), particles of volume `v0` on a lattice of
    /// spacing `dx`, the core `core_stiffness` (k_core = core_stiffness k V0 / h; 0: none), on
    /// the grid's `lattice`.
    pub fn new(
        sigma: f32,
        kernel: CubicSpline,
        (dx, v0): (f32, f32),
        core_stiffness: f32,
        lattice: Lattice,
    ) -> Self {
        let h_dx = kernel.h() / dx;
        let integral = grid_flat_face_integral(kernel.dim(), h_dx, GRID_RATIO, lattice);
        let k = (sigma as f64 / integral) as f32;
        GridSurfaceEnergy {
            k,
            delta: GRID_RATIO * dx,
            origin: Vec3A::ZERO,
            lattice,
            eps: EPSILON_H / kernel.h(),
            v0,
            k_core: core_stiffness * k * v0 / kernel.h(),
            rc: CORE_REACH * dx,
            kernel,
        }
    }

    /// The same model on the grid whose node K = 0 lies at `origin`.
    pub fn with_origin(self, origin: Vec3A) -> Self {
        GridSurfaceEnergy { origin, ..self }
    }

    /// d per particle and the core's energy.
    fn densities(&self, ctx: &PairCtx, s: &mut GridScratch) {
        let dc = density_and_core(ctx, &self.kernel, self.v0, self.rc);
        s.d = dc.iter().map(|t| t.0).collect();
        let core_energy: f64 = dc.iter().map(|t| t.1 as f64).sum();
        s.energy.1 = 0.5 * self.k_core as f64 * core_energy;
    }

    /// n_c of every node of each bin (zero where no particle reaches; an empty bin holds
    /// none), and the grid's energy.
    fn nodes(
        &self,
        (x, d): (&[Vec3A], &[f32]),
        bins: &NodeBins,
        table: &GradFactorTable,
    ) -> (Vec<Vec<Vec3A>>, f64) {
        let weight =
            self.k * self.delta.powi(bins.dim as i32) * self.lattice.cells_per_node() as f32;
        let per_bin: Vec<(Vec<Vec3A>, f64)> = (0..bins.len())
            .into_par_iter()
            .map(|b| {
                let c = bins.coords(b);
                let mut g = Vec::new();
                for k in bins.around(c) {
                    for &j in bins.particles(k) {
                        if g.is_empty() {
                            g = vec![Vec3A::ZERO; bins.nodes_per_bin()];
                        }
                        let j = j as usize;
                        let scale = self.v0 / d[j];
                        bins.for_nodes_in(c, x[j], |local, r, r2| {
                            g[local] += (scale * table.factor(r2)) * r;
                        });
                    }
                }
                let mut energy = 0.0f64;
                for gc in g.iter_mut() {
                    if *gc != Vec3A::ZERO {
                        let (phi, scale) = rounded_norm(gc.length_squared(), self.eps);
                        energy += phi as f64;
                        *gc *= weight * scale;
                    }
                }
                (g, energy)
            })
            .collect();
        let energy = weight as f64 * per_bin.iter().map(|t| t.1).sum::<f64>();
        (per_bin.into_iter().map(|t| t.0).collect(), energy)
    }

    /// d, the bins and every node's n_c at the particles' positions; the energy into `s`.
    fn fill(&self, ctx: &PairCtx, s: &mut GridScratch) -> (NodeBins, Vec<Vec<Vec3A>>) {
        self.densities(ctx, s);
        s.local.clear();
        s.local
            .par_extend(ctx.x.par_iter().map(|&p| p - self.origin));
        let grid = (self.delta, self.lattice);
        let bins = NodeBins::new(&s.local, ctx.params.dim, grid, self.kernel.support());
        let table = table_for(&mut s.table, &self.kernel);
        let (nodes, e) = self.nodes((&s.local, &s.d), &bins, table);
        s.energy.0 = e;
        (bins, nodes)
    }

    /// The energy E (J) at the particles' positions.
    pub fn energy(&self, ctx: &PairCtx, s: &mut GridScratch) -> f64 {
        self.fill(ctx, s);
        s.energy.0 + s.energy.1
    }

    /// Add `F_p / m` to `acc`, its net force and torque removed.
    pub fn add_acceleration(&self, ctx: &PairCtx, s: &mut GridScratch, acc: &mut [Vec3A]) {
        let mut surface = self.accelerations(ctx, s);
        super::surface_tension::remove_net_force_and_torque(&mut surface, ctx.x);
        acc.par_iter_mut()
            .zip(surface.par_iter())
            .for_each(|(a, s)| *a += *s);
    }

    /// `F_p / m` = −∂E/∂x_p / m of every particle.
    pub fn accelerations(&self, ctx: &PairCtx, s: &mut GridScratch) -> Vec<Vec3A> {
        let (bins, nodes) = self.fill(ctx, s);
        let table = table_for(&mut s.table, &self.kernel);
        let (d, local) = (&s.d, &s.local);
        // A_p and β_p: gathers over the nodes within the support of each particle.
        let ab: Vec<(Vec3A, f32)> = (0..ctx.x.len())
            .into_par_iter()
            .map(|p| {
                let xp = local[p];
                let (mut a, mut b) = (Vec3A::ZERO, 0.0f32);
                for k in bins.around(bins.bin_of(xp)) {
                    let Some(n) = nodes.get(k).filter(|n| !n.is_empty()) else {
                        continue;
                    };
                    bins.for_nodes_in(bins.coords(k), xp, |local, r, r2| {
                        let nc = n[local];
                        let (h, f) = table.hessian_dot_and_factor(r, r2, nc);
                        a += h;
                        b += f * nc.dot(r);
                    });
                }
                (a, -self.v0 * b / (d[p] * d[p]))
            })
            .collect();
        let beta: Vec<f32> = ab.iter().map(|t| t.1).collect();
        let core_scale = self.k_core / self.v0;
        let to_acc = self.v0 / ctx.params.mass;
        (0..ctx.x.len())
            .into_par_iter()
            .map(|p| {
                let bp = beta[p];
                let f = pair_force_sum(ctx, p, self.rc, core_scale, |j, xpj, r| {
                    ((bp + beta[j]) * self.kernel.grad_factor(r)) * xpj
                });
                to_acc * (ab[p].0 / d[p] - f)
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sph::surface_energy::CORE_STIFFNESS;
    use crate::sph::surface_tension::tests::LatticeBall;
    use crate::sph::surface_tension::Model;

    fn model(ball: &LatticeBall, lattice: Lattice) -> GridSurfaceEnergy {
        let p = ball.params;
        let v0 = p.mass / p.rest_density;
        GridSurfaceEnergy::new(
            0.0728,
            ball.kernel,
            (p.spacing, v0),
            CORE_STIFFNESS,
            lattice,
        )
    }

    /// The force is minus the gradient of the energy: central differences of E at four
    /// particles of a jittered ball agree within 1 % of |F| (2D and 3D), and what the removal
    /// of the net force and torque takes off is small against the forces: the grid's pull, the
    /// net force, is measured at 1.23e-2 of Σ|F| in 2D and 1.59e-3 in 3D.
    #[test]
    fn the_grid_force_is_minus_the_energy_gradient() {
        for (dim, net_measured) in [(2, 1.227e-2), (3, 1.587e-3)] {
            let mut ball = LatticeBall::new(dim, 4.0);
            ball.jitter();
            let m = model(&ball, Lattice::Cubic);
            let raw = m.accelerations(&ball.ctx(), &mut GridScratch::default());
            let energy = |b: &LatticeBall| m.energy(&b.ctx(), &mut GridScratch::default());
            let net = raw.iter().fold(Vec3A::ZERO, |s, a| s + *a).length();
            let total = raw.iter().map(|a| a.length()).sum::<f32>();
            let ratio = (net / total) as f64;
            assert!(
                (ratio / net_measured - 1.0).abs() < 0.01,
                "{dim}D: net {ratio:.3e} of Σ|F|"
            );
            ball.assert_gradient(&raw, &energy, &format!("{dim}D grid"));
        }
    }

    /// The shifted grid's origins stay within one grid cell and spread through it: over 64
    /// steps every octant (2D: quadrant) of the cell gets between 1/2 and 3/2 of its share, and
    /// no two steps share an origin. Its force is the exact gradient of its own energy.
    #[test]
    fn the_shifted_grid_walks_through_its_cell_and_keeps_the_gradient() {
        for dim in [2usize, 3] {
            let delta = 1e-4f32;
            let origins: Vec<Vec3A> = (0..64).map(|n| shifted_origin(n, dim, delta)).collect();
            let cells = 1usize << dim;
            let mut count = vec![0usize; cells];
            for o in &origins {
                let mut k = 0;
                for a in 0..dim {
                    assert!(o[a] >= 0.0 && o[a] < delta, "{dim}D: {o}");
                    k |= usize::from(o[a] >= 0.5 * delta) << a;
                }
                for a in dim..3 {
                    assert_eq!(o[a], 0.0);
                }
                count[k] += 1;
            }
            let share = 64 / cells;
            assert!(
                count.iter().all(|&c| 2 * c >= share && 2 * c <= 3 * share),
                "{dim}D: {count:?}"
            );
            for (n, a) in origins.iter().enumerate() {
                assert!(origins[..n]
                    .iter()
                    .all(|b| (*a - *b).length() > 1e-3 * delta));
            }
            let mut ball = LatticeBall::new(dim, 4.0);
            ball.jitter();
            let fixed = model(&ball, Lattice::Cubic);
            let m = fixed.with_origin(shifted_origin(7, dim, fixed.delta));
            let raw = m.accelerations(&ball.ctx(), &mut GridScratch::default());
            let energy = |b: &LatticeBall| m.energy(&b.ctx(), &mut GridScratch::default());
            ball.assert_gradient(&raw, &energy, &format!("{dim}D shifted grid"));
            // The shift moves the quadrature, not the physics: the energy changes by the
            // ripple only.
            let e_fixed = fixed.energy(&ball.ctx(), &mut GridScratch::default());
            let ripple = (energy(&ball) / e_fixed - 1.0).abs();
            assert!(
                ripple > 1e-7 && ripple < 1e-2,
                "{dim}D: ripple {ripple:.2e}"
            );
            // Half the nodes, the same gradient property and nearly the same energy.
            let fcc = model(&ball, Lattice::FaceCentred).with_origin(m.origin);
            let raw = fcc.accelerations(&ball.ctx(), &mut GridScratch::default());
            let energy = |b: &LatticeBall| fcc.energy(&b.ctx(), &mut GridScratch::default());
            ball.assert_gradient(&raw, &energy, &format!("{dim}D face-centred shifted grid"));
            let apart = (energy(&ball) / e_fixed - 1.0).abs();
            assert!(
                apart > 1e-7 && apart < 2e-2,
                "{dim}D face-centred: {apart:.2e}"
            );
        }
    }

    /// A flat face holds σ per area by construction (k = σ/I); the face integral itself is the
    /// normalised colour's jump, 1, plus what the lattice's ripple adds deep inside and less
    /// what ε rounds off. Measured at h = 1.3 dx, Δ = dx/2: 2D 1.0179, 3D 1.0256; on the
    /// face-centred lattice 1.0121 and 1.0248.
    #[test]
    fn the_flat_face_integral_is_the_colour_jump() {
        for (dim, lattice, measured) in [
            (2, Lattice::Cubic, 1.0179),
            (3, Lattice::Cubic, 1.0256),
            (2, Lattice::FaceCentred, 1.0121),
            (3, Lattice::FaceCentred, 1.0248),
        ] {
            let i = grid_flat_face_integral(dim, 1.3, GRID_RATIO, lattice);
            assert!(
                (i - measured).abs() < 0.002,
                "{dim}D {lattice:?}: I = {i:.4}"
            );
        }
    }

    /// The jump the grid energy holds on the static lattice balls over Laplace's (2σ/R in 3D,
    /// σ/R in 2D). Measured: 3D R = 6, 8, 10 dx 0.679, 0.948, 0.919×; 2D R = 8, 12, 20 dx
    /// 0.824, 0.704, 0.575×. The 2D shortfall is 0.021–0.025 σ/dx whatever R: the
    /// lattice's staircase surface, not a relaxed one, is what the grid integrates here (the
    /// relaxed 2D drop holds +3 %, docs/surface_tension.md).
    #[test]
    fn the_grid_energy_on_a_ball_measured() {
        for (dim, radius, measured) in [
            (3, 6.0, 0.6787),
            (3, 8.0, 0.9476),
            (3, 10.0, 0.9185),
            (2, 8.0, 0.8236),
            (2, 12.0, 0.7036),
            (2, 20.0, 0.5747),
        ] {
            let ball = LatticeBall::new(dim, radius);
            let held = ball.model_jump(Model::SurfaceEnergyGrid, 0.0728) / ball.laplace(0.0728);
            assert!(
                (held - measured).abs() < 0.005,
                "{dim}D R = {radius} dx: {held:.4}× Laplace"
            );
        }
    }
}
