//! Experiment 3 of the paper: a 5 mm cube of water in zero gravity relaxes to a sphere under
//! surface tension (eqs 16–17) and oscillates. Measured against Lamb's free-drop modes
//! `ω_l² = l(l−1)(l+2) σ/(ρ R³)` and Laplace's jump `Δp = 2σ/R`.
//!
//! Shape measures, every step, about the centroid:
//! * `cubic = Σ(x⁴+y⁴+z⁴)/Σ r⁴ − 3/5`: the l = 4 cubic harmonic (0 for a sphere, 9/19 − 3/5 = −0.126
//!   for a solid cube). A cube keeps its cubic symmetry, so its inertia tensor stays isotropic
//!   and the l = 4 mode is the one the cube excites; its period is `period_s`.
//! * `aniso = (I_max − I_min)/I_mean` from the principal moments of inertia (the l = 2 mode;
//!   only numerical asymmetry excites it here); its period is printed when it has one.
//! * `quadrupole`: the signed l = 2 measure along the axes of the start velocity below,
//!   `(Σz² − ½Σ(x²+y²))/Σr²` (2D: `(Σy² − Σx²)/Σr²`), 0 for the cube and the sphere alike.
//!
//! **Exciting l = 2.** A cube keeps its cubic symmetry, so it never excites the l = 2 mode that
//! Lamb's lowest period belongs to. `l2_velocity = U` starts the block with the
//! divergence-free straining flow `v = (U/R)(−x/2, −y/2, z)` (2D: `(U/R)(−x, y)`) about its
//! centre, the velocity field of an l = 2 oscillation through its round shape (a surface
//! displacement of about `U/(ω₂ R)` of the radius), added to the velocity at `l2_at` about the
//! centroid (at 0 the cube's own collapse, which releases about 25 times that energy, swamps
//! it; once the block has rounded, the kick sets off an l = 2 oscillation about a round drop,
//! Lamb's case). The l = 2 period then comes from the quadrupole's extrema after the kick; the
//! anisotropy rectifies the oscillation (it peaks twice a period).
//!
//! A period is twice the mean time between successive extrema of a measure (extrema are
//! local over ±1 ms, so lattice noise does not count). `sphericity = 1 − rms(r_s − r̄_s)/r̄_s`
//! over surface particles (colour-field |n| h above the surface-tension threshold) at the end;
//! the inside pressure is the EOS pressure of particles within R/2 of the centroid,
//! time-averaged over the last 30 % of the run.

use std::io::Write;
use std::path::Path;
use std::time::Instant;

use glam::Vec3A;
use serde::Serialize;

use crate::error::{Error, Result};
use crate::pipeline::build_solver;
use crate::scene;
use crate::sph::solver::{det_sum, Solver};
use crate::sph::surface_energy_grid::Lattice;
use crate::sph::surface_tension::{
    colour_field, pair_potential, surface_energy, surface_energy_grid, surface_energy_normalised,
    Model, SurfaceScratch, NORMAL_THRESHOLD,
};

/// The shipped scene (embedded so the command works from any directory).
pub const SCENE: &str = include_str!("../../scenes/drop.toml");
/// Its 2D counterpart, a square becoming a circle.
pub const SCENE_2D: &str = include_str!("../../scenes/drop2d.toml");

/// What `pcsph validate drop` runs.
#[derive(Debug, Clone, Default)]
pub struct DropOptions {
    /// A drop scene (default: the shipped scenes/drop.toml, or scenes/drop2d.toml in 2D).
    pub scene: Option<std::path::PathBuf>,
    /// Spacing (default: the scene's).
    pub spacing: Option<f32>,
    /// End time (default 0.1 s).
    pub until: Option<f64>,
    /// Surface-tension model (default: the scene's).
    pub model: Option<Model>,
    /// 2 or 3 (default 3; with a scene, the scene's and it must agree).
    pub dim: Option<usize>,
    /// Amplitude U (m/s) of the l = 2 straining flow added to the velocity (None or 0: none).
    pub l2_velocity: Option<f64>,
    /// When the straining flow is added (s; default 0).
    pub l2_at: Option<f64>,
    /// The grid models' lattice (default: cubic).
    pub grid_lattice: Option<Lattice>,
}

/// Kinetic plus surface energy is sampled this often (s).
const ENERGY_EVERY: f64 = 1e-3;
/// `energy_injected_j` looks at rises over windows up to this long (s)...
const ENERGY_WINDOW: f64 = 0.05;
/// ...that start after this time (s), once the cube's first collapse is over.
const ENERGY_FROM: f64 = 0.1;

/// The JSON report (keys as documented).
#[derive(Debug, Clone, Serialize)]
pub struct DropReport {
    /// Measured oscillation period of the l = 4 (cubic) shape measure (s); NaN if < 2 extrema.
    pub period_s: f64,
    /// Lamb's l = 2 period (s).
    pub lamb_l2_period_s: f64,
    /// Lamb's l = 4 period (s).
    pub lamb_l4_period_s: f64,
    /// Final sphericity (1 = sphere).
    pub sphericity: f64,
    /// (Δp − 2σ/R)/(2σ/R).
    pub laplace_rel_error: f64,
    /// (V_end − V_0)/V_0 with V = Σ m/ρ.
    pub volume_change: f64,
    /// Sphericity of the cube at t = 0.
    pub sphericity_start: f64,
    /// Cubic measure at t = 0 (−0.126 for a solid cube).
    pub cubic_start: f64,
    /// Cubic measure at the end (0 for a sphere).
    pub cubic_end: f64,
    /// Max |(I_max − I_min)/I_mean| over the run (the l = 2 mode's amplitude).
    pub aniso_max: f64,
    /// Time after which the cubic measure stays within 10 % of its largest distance from its
    /// settled value (the mean of the last fifth of the run); null if it still leaves that band
    /// in the last fifth (the run is too short to tell).
    pub settle_time_s: f64,
    /// Largest kinetic energy Σ ½ m v² over the run (J).
    pub kinetic_energy_max_j: f64,
    /// Kinetic energy at the end (J).
    pub kinetic_energy_end_j: f64,
    /// Particles at the end.
    pub particles: usize,
    /// Particles removed through the open domain sides (fragments that flew off).
    pub particles_removed: u64,
    /// Particles at the start minus particles at the end.
    pub particles_lost: u64,
    /// The surface-tension model.
    pub model: String,
    /// The grid's lattice, for the grid models ("cubic" or "face_centred"; null otherwise).
    pub grid_lattice: Option<String>,
    /// Dimension (2: a square becoming a circle; 3: the cube).
    pub dim: usize,
    /// Period of the l = 2 measure (s): the quadrupole's with `l2_velocity`, else the inertia
    /// anisotropy's; NaN if it has < 2 extrema.
    pub l2_period_s: f64,
    /// The straining flow's amplitude U (m/s; 0 = none).
    pub l2_velocity_m_s: f64,
    /// When it was added (s).
    pub l2_at_s: f64,
    /// Which measure `l2_period_s` comes from: "quadrupole" or "anisotropy".
    pub l2_measure: String,
    /// Largest |quadrupole| over the run (after `l2_at_s`).
    pub quadrupole_max: f64,
    /// What the l = 2 measure keeps of its swing from one extremum to the next (half a period;
    /// geometric mean over the swings; NaN with fewer than three extrema).
    pub l2_half_period_ratio: f64,
    /// The l = 2 measure's settled value (the mean of the run's last fifth): 0 for a drop that
    /// ends round, not 0 for one that stays elongated.
    pub l2_settled: f64,
    /// (l2_period_s − lamb_l2_period_s)/lamb_l2_period_s.
    pub l2_period_rel_error: f64,
    /// (period_s − lamb_l4_period_s)/lamb_l4_period_s (the l = 4 measure).
    pub l4_period_rel_error: f64,
    /// Largest rise of kinetic plus surface energy over any window of up to 0.05 s starting
    /// after 0.1 s (J), 0 when it only falls; samples every 1 ms.
    pub energy_injected_j: f64,
    /// σ ΔA: the surface energy the block's shape can release by becoming round (J).
    pub releasable_surface_energy_j: f64,
    /// How the surface energy is measured: "model" (the model's own energy, for the
    /// energy-based models) or "colour_gradient" (σ × the block's area × Σ V|∇c| over its
    /// value at t = 0).
    pub surface_energy_source: String,
    /// Surface energy at the start and at the end (J), on that scale.
    pub surface_energy_start_j: f64,
    /// Surface energy at the end (J).
    pub surface_energy_end_j: f64,
}

/// Everything measured (the JSON report plus details for the table).
#[derive(Debug, Clone)]
pub struct DropRun {
    /// The report.
    pub report: DropReport,
    /// Spacing (m).
    pub spacing: f64,
    /// Steps.
    pub steps: u64,
    /// Wall-clock seconds per step.
    pub s_per_step: f64,
    /// Period of the inertia anisotropy (l = 2), if it oscillates.
    pub period_l2_s: f64,
    /// Time-averaged inside pressure (Pa) and 2σ/R.
    pub pressure: (f64, f64),
    /// Times of the extrema of the cubic measure (s).
    pub extrema: Vec<f64>,
    /// (t, cubic, aniso, quadrupole) samples, every step.
    pub series: Vec<(f64, f64, f64, f64)>,
    /// Kinetic energy Σ ½ m v² (J) at the same samples.
    pub kinetic_energy: Vec<f64>,
}

impl DropRun {
    /// Write the shape measures and the kinetic energy, one row per step, as CSV
    /// (`time,cubic,anisotropy,quadrupole,kinetic_energy_j`), whole or not at all.
    pub fn write_series(&self, path: &Path) -> Result<()> {
        crate::export::io::write_atomic(path, |w| {
            writeln!(w, "time,cubic,anisotropy,quadrupole,kinetic_energy_j")?;
            for (&(t, c, a, q), e) in self.series.iter().zip(&self.kinetic_energy) {
                writeln!(w, "{t:.7},{c:.6e},{a:.6e},{q:.6e},{e:.6e}")?;
            }
            Ok(())
        })
        .map(|_| ())
    }
}

/// Lamb's period of mode l for radius r (3D drop).
pub fn lamb_period(l: f64, sigma: f64, rho: f64, r: f64) -> f64 {
    lamb_period_in(3, l, sigma, rho, r)
}

/// Lamb's period of mode l for radius r in `dim` dimensions: `ω² = l(l−1)(l+2) σ/(ρR³)` for a
/// drop, `ω² = (l³ − l) σ/(ρR³)` for a 2D (cylindrical) one.
pub fn lamb_period_in(dim: usize, l: f64, sigma: f64, rho: f64, r: f64) -> f64 {
    let modal = if dim == 3 {
        l * (l - 1.0) * (l + 2.0)
    } else {
        l * l * l - l
    };
    2.0 * std::f64::consts::PI / (modal * sigma / (rho * r * r * r)).sqrt()
}

/// The largest rise `e[b] − e[a]` over `a < b` with `t[a] ≥ from` and `t[b] − t[a] ≤ window`;
/// 0 when the series only falls there.
pub fn largest_rise(t: &[f64], e: &[f64], from: f64, window: f64) -> f64 {
    let mut best = 0.0f64;
    for a in (0..t.len()).filter(|&a| t[a] >= from) {
        for b in a + 1..t.len() {
            if t[b] - t[a] > window + 1e-12 {
                break;
            }
            best = best.max(e[b] - e[a]);
        }
    }
    best
}

/// Eigenvalues of a symmetric 3×3 matrix (ascending), analytic.
fn sym_eigen(a: [[f64; 3]; 3]) -> [f64; 3] {
    let p1 = a[0][1].powi(2) + a[0][2].powi(2) + a[1][2].powi(2);
    let q = (a[0][0] + a[1][1] + a[2][2]) / 3.0;
    if p1 <= 1e-30 * q.abs().max(1e-300) {
        let mut e = [a[0][0], a[1][1], a[2][2]];
        e.sort_by(f64::total_cmp);
        return e;
    }
    let p2 = (a[0][0] - q).powi(2) + (a[1][1] - q).powi(2) + (a[2][2] - q).powi(2) + 2.0 * p1;
    let p = (p2 / 6.0).sqrt();
    let mut b = a;
    for (i, row) in b.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = (*v - if i == j { q } else { 0.0 }) / p;
        }
    }
    let det = b[0][0] * (b[1][1] * b[2][2] - b[1][2] * b[2][1])
        - b[0][1] * (b[1][0] * b[2][2] - b[1][2] * b[2][0])
        + b[0][2] * (b[1][0] * b[2][1] - b[1][1] * b[2][0]);
    let phi = (det / 2.0).clamp(-1.0, 1.0).acos() / 3.0;
    let e1 = q + 2.0 * p * phi.cos();
    let e3 = q + 2.0 * p * (phi + 2.0 * std::f64::consts::PI / 3.0).cos();
    let e2 = 3.0 * q - e1 - e3;
    let mut e = [e1, e2, e3];
    e.sort_by(f64::total_cmp);
    e
}

/// (cubic, aniso, quadrupole) of a set of positions in `dim` dimensions, one pass about the
/// centroid. In 2D (z = 0) the l = 4 measure is `Σ(x⁴+y⁴)/Σr⁴ − 3/4` (0 for a circle), the
/// l = 2 one `(λ_max − λ_min)/λ_mean` of the second moments Σ d dᵀ (the 3D inertia tensor of a
/// flat set is never isotropic) and the signed l = 2 measure `(Σy² − Σx²)/Σr²`.
pub fn shape_measures_in(x: &[Vec3A], dim: usize) -> (f64, f64, f64) {
    if dim == 3 {
        return shape_measures(x);
    }
    let n = x.len().max(1) as f64;
    let c = x
        .iter()
        .fold([0.0f64; 2], |s, p| [s[0] + p.x as f64, s[1] + p.y as f64]);
    let c = [c[0] / n, c[1] / n];
    let (mut s4, mut r4, mut xx, mut yy, mut xy) = (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let mut r2_sum = 0.0f64;
    for p in x {
        let (dx, dy) = (p.x as f64 - c[0], p.y as f64 - c[1]);
        let r2 = dx * dx + dy * dy;
        s4 += dx.powi(4) + dy.powi(4);
        r4 += r2 * r2;
        r2_sum += r2;
        xx += dx * dx;
        yy += dy * dy;
        xy += dx * dy;
    }
    let mean = 0.5 * (xx + yy);
    let spread = (0.25 * (xx - yy).powi(2) + xy * xy).sqrt();
    (
        s4 / r4.max(1e-300) - 0.75,
        2.0 * spread / mean.max(1e-300),
        (yy - xx) / r2_sum.max(1e-300),
    )
}

/// (cubic, aniso, quadrupole) of a set of positions (3D); the signed l = 2 measure is
/// `(Σz² − ½Σ(x²+y²))/Σr²`.
pub fn shape_measures(x: &[Vec3A]) -> (f64, f64, f64) {
    let n = x.len().max(1) as f64;
    let c = x.iter().fold([0.0f64; 3], |s, p| {
        [s[0] + p.x as f64, s[1] + p.y as f64, s[2] + p.z as f64]
    });
    let c = [c[0] / n, c[1] / n, c[2] / n];
    let (mut s4, mut r4) = (0.0f64, 0.0f64);
    let (mut along, mut across, mut r2_sum) = (0.0f64, 0.0f64, 0.0f64);
    let mut m = [[0.0f64; 3]; 3];
    for p in x {
        let d = [p.x as f64 - c[0], p.y as f64 - c[1], p.z as f64 - c[2]];
        let r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        s4 += d[0].powi(4) + d[1].powi(4) + d[2].powi(4);
        r4 += r2 * r2;
        along += d[2] * d[2];
        across += 0.5 * (d[0] * d[0] + d[1] * d[1]);
        r2_sum += r2;
        for i in 0..3 {
            for j in 0..3 {
                m[i][j] += (if i == j { r2 } else { 0.0 }) - d[i] * d[j];
            }
        }
    }
    let e = sym_eigen(m);
    let mean = (e[0] + e[1] + e[2]) / 3.0;
    (
        s4 / r4.max(1e-300) - 0.6,
        (e[2] - e[0]) / mean.max(1e-300),
        (along - across) / r2_sum.max(1e-300),
    )
}

/// The mean position.
fn centroid(x: &[Vec3A]) -> Vec3A {
    x.iter().fold(Vec3A::ZERO, |a, &p| a + p) / x.len() as f32
}

/// The largest magnitude of `ys` (0 when empty).
fn max_abs(ys: &[f64]) -> f64 {
    ys.iter().fold(0.0, |a, &b| a.max(b.abs()))
}

/// The l = 2 straining flow `(U/R)(−x/2, −y/2, z)` (2D: `(U/R)(−x, y)`) about `centre`:
/// divergence-free, and `U` at the round shape's poles.
pub fn l2_straining_velocity(p: Vec3A, centre: Vec3A, u: f64, radius: f64, dim: usize) -> Vec3A {
    let d = p - centre;
    let s = (u / radius) as f32;
    if dim == 3 {
        s * Vec3A::new(-0.5 * d.x, -0.5 * d.y, d.z)
    } else {
        s * Vec3A::new(-d.x, d.y, 0.0)
    }
}

/// Times of the local extrema of `ys` (strict over ±`w` samples, not at the ends).
pub fn extrema(ts: &[f64], ys: &[f64], w: usize) -> Vec<f64> {
    extrema_at(ys, w).into_iter().map(|k| ts[k]).collect()
}

/// Indices of the local extrema of `ys` (strict over ±`w` samples, not at the ends).
fn extrema_at(ys: &[f64], w: usize) -> Vec<usize> {
    if ys.len() < 2 * w + 1 {
        return Vec::new();
    }
    (w..ys.len() - w)
        .filter(|&k| {
            let win = &ys[k - w..=k + w];
            let y = ys[k];
            let is_max = win.iter().enumerate().all(|(q, &v)| q == w || v < y);
            let is_min = win.iter().enumerate().all(|(q, &v)| q == w || v > y);
            is_max || is_min
        })
        .collect()
}

/// How much an oscillation keeps from one extremum to the next (half a period): the geometric
/// mean of the ratios of successive swings `|y_{k+2} − y_{k+1}| / |y_{k+1} − y_k|` between the
/// extrema before `settle_time` (swings, not distances from a settled value, so that an offset
/// or a still-drifting mean does not enter); NaN with fewer than three extrema. Lamb's viscous
/// decay keeps `exp(−γ T/2)`, γ = (l − 1)(2l + 1) ν/R² in 3D.
pub fn half_period_ratio(ts: &[f64], ys: &[f64], w: usize, settle_time: f64) -> f64 {
    let at: Vec<usize> = extrema_at(ys, w)
        .into_iter()
        .filter(|&k| settle_time.is_nan() || ts[k] < settle_time)
        .collect();
    if at.len() < 3 {
        return f64::NAN;
    }
    let swings: Vec<f64> = at.windows(2).map(|p| (ys[p[1]] - ys[p[0]]).abs()).collect();
    let logs: f64 = swings
        .windows(2)
        .map(|s| (s[1] / s[0].max(1e-300)).ln())
        .sum();
    (logs / (swings.len() - 1) as f64).exp()
}

/// Where a measure settles and when: the mean of its last fifth, and the time after which it
/// stays within `band` of its largest distance from that mean (NaN if that is in the last fifth,
/// where the mean was taken: the run is too short to tell).
pub fn settling(ts: &[f64], ys: &[f64], band: f64) -> (f64, f64) {
    let tail = (ys.len() * 4 / 5).min(ys.len().saturating_sub(1));
    let tail_ys = &ys[tail..];
    let settled = tail_ys.iter().sum::<f64>() / tail_ys.len().max(1) as f64;
    let lim = band * ys.iter().fold(0.0f64, |m, y| m.max((y - settled).abs()));
    let last_out = ys.iter().rposition(|y| (y - settled).abs() > lim);
    let t = match last_out {
        Some(k) if k + 1 < tail => ts[k + 1],
        Some(_) => f64::NAN,
        None => 0.0,
    };
    (settled, t)
}

/// The extrema of an oscillation that decays: those before it has settled (`settle_time`).
fn before(ext: Vec<f64>, settle_time: f64) -> Vec<f64> {
    if settle_time.is_nan() {
        return ext;
    }
    ext.into_iter().filter(|&t| t < settle_time).collect()
}

fn period_from(ext: &[f64]) -> f64 {
    if ext.len() < 2 {
        return f64::NAN;
    }
    2.0 * (ext[ext.len() - 1] - ext[0]) / (ext.len() - 1) as f64
}

/// The surface energy of the drop now (J), by `model`'s own energy where it has one, else σ ×
/// the colour-gradient area estimate (`colour_area`: Σ V|∇c| at t = 0 and the block's area).
fn surface_energy_now(s: &Solver, model: Model, colour_area: (f64, f64)) -> f64 {
    let ctx = s.ctx();
    let sigma = s.surface_tension;
    match model {
        Model::SurfaceEnergy => {
            let e = surface_energy(sigma, &ctx, &s.kernel);
            let mut sc = Default::default();
            e.gather(&ctx, &mut sc);
            e.energy(&sc)
        }
        Model::SurfaceEnergyNormalised => {
            let e = surface_energy_normalised(sigma, &ctx, &s.kernel);
            let mut sc = Default::default();
            e.gather(&ctx, &mut sc);
            e.energy(&sc)
        }
        // The shifted grid's energy is measured on its lattice unshifted: one functional
        // throughout, so that the grid's walk does not show as energy gained or lost.
        Model::SurfaceEnergyGrid | Model::SurfaceEnergyShiftedGrid => {
            surface_energy_grid(s.surface_grid_lattice, sigma, &ctx, &s.kernel)
                .energy(&ctx, &mut Default::default())
        }
        Model::PairPotential => pair_potential(sigma, &ctx, &s.kernel).energy(&ctx),
        Model::ColourField => {
            let (s0, area0) = colour_area;
            sigma as f64 * area0 * colour_gradient_integral(s) / s0
        }
    }
}

/// Σ V_i |∇c_i| with V = m/ρ: proportional to the surface's area.
fn colour_gradient_integral(s: &Solver) -> f64 {
    let mut sc = SurfaceScratch::default();
    colour_field(&s.ctx(), &s.particles.rho, &s.kernel, &mut sc, false);
    let (m, rho) = (s.params.mass as f64, &s.particles.rho);
    det_sum(rho.len(), |i| {
        m / rho[i] as f64 * sc.normal[i].length() as f64
    })
}

/// Run the drop (see [`DropOptions`]; the end time defaults to 0.1 s).
pub fn run(opts: &DropOptions) -> Result<DropRun> {
    let dim = opts.dim.unwrap_or(3);
    if dim != 2 && dim != 3 {
        return Err(Error::input(
            "--dim",
            "",
            format!("must be 2 or 3 (got {dim})"),
            "give --dim 2 (a square becoming a circle) or --dim 3 (the paper's cube)",
        ));
    }
    let mut setup = match &opts.scene {
        Some(path) => scene::load(path)?,
        None if dim == 2 => scene::parse(Path::new("scenes/drop2d.toml"), SCENE_2D)?,
        None => scene::parse(Path::new("scenes/drop.toml"), SCENE)?,
    };
    if opts.dim.is_some_and(|d| d != setup.params.dim) {
        return Err(Error::input(
            &setup.path,
            "dim",
            format!("the scene is {}D, --dim asks for {dim}D", setup.params.dim),
            "drop --dim, or give a scene of that dimension",
        ));
    }
    let dim = setup.params.dim;
    if let Some(dx) = opts.spacing {
        setup = setup.with_spacing(dx)?;
    }
    if let Some(m) = opts.model {
        setup.surface_tension_model = m;
    }
    let model = setup.surface_tension_model;
    let until = opts.until.unwrap_or(0.1);
    if !(until > 0.0 && until.is_finite()) {
        return Err(Error::input(
            "--until",
            "",
            format!("must be positive (got {until})"),
            "give the end time in seconds, e.g. --until 0.1",
        ));
    }
    let sigma = setup.surface_tension as f64;
    let rho0 = setup.params.rest_density as f64;
    let f = &setup.fluids[0];
    let size = f.max - f.min;
    let (side_x, side_y) = (size.x as f64, size.y as f64);
    let pi = std::f64::consts::PI;
    // The equivalent radius and the block's and the round shape's areas.
    let (radius, block_area, round_area) = if dim == 3 {
        let side_z = size.z as f64;
        let r = (3.0 * side_x * side_y * side_z / (4.0 * pi)).cbrt();
        let a = 2.0 * (side_x * side_y + side_y * side_z + side_z * side_x);
        (r, a, 4.0 * pi * r * r)
    } else {
        let r = (side_x * side_y / pi).sqrt();
        (r, 2.0 * (side_x + side_y), 2.0 * pi * r)
    };
    let dt = setup.max_dt();
    let mut solver = build_solver(&setup)?;
    solver.surface_grid_lattice = opts.grid_lattice.unwrap_or_default();
    let l2_velocity = opts.l2_velocity.unwrap_or(0.0);
    if !l2_velocity.is_finite() {
        return Err(Error::input(
            "--l2-velocity",
            "",
            format!("must be a finite speed (got {l2_velocity})"),
            "give the start velocity's amplitude in m/s, e.g. --l2-velocity 0.03",
        ));
    }
    let l2_at = opts.l2_at.unwrap_or(0.0);
    if !(l2_at >= 0.0 && l2_at.is_finite()) {
        return Err(Error::input(
            "--l2-at",
            "",
            format!("must be a time at or after 0 (got {l2_at})"),
            "give the time of the kick in seconds, e.g. --l2-at 0.05",
        ));
    }
    let kick_step = (l2_at / dt).round() as u64;
    let kick = |s: &mut Solver| {
        let p = &mut s.particles;
        let centre = centroid(&p.x);
        for (v, &x) in p.v.iter_mut().zip(&p.x) {
            *v += l2_straining_velocity(x, centre, l2_velocity, radius, dim);
        }
    };
    if l2_velocity != 0.0 && kick_step == 0 {
        kick(&mut solver);
    }
    let n0 = solver.particles.len() as u64;
    let v0 = solver.summary().total_volume;
    let surface = |s: &Solver| -> f64 {
        let mut sc = SurfaceScratch::default();
        colour_field(&s.ctx(), &s.particles.rho, &s.kernel, &mut sc, false);
        let lim = NORMAL_THRESHOLD / s.params.h;
        let x = &s.particles.x;
        let c = centroid(x);
        let rs: Vec<f64> = (0..x.len())
            .filter(|&i| sc.normal[i].length() > 2.0 * lim)
            .map(|i| (x[i] - c).length() as f64)
            .collect();
        let m = rs.iter().sum::<f64>() / rs.len().max(1) as f64;
        let var = rs.iter().map(|r| (r - m).powi(2)).sum::<f64>() / rs.len().max(1) as f64;
        1.0 - var.sqrt() / m.max(1e-300)
    };
    let sphericity_0 = surface(&solver);
    let colour_area = (colour_gradient_integral(&solver), block_area);
    let energy_source = match model {
        Model::ColourField => "colour_gradient",
        _ => "model",
    };
    let measures = |s: &Solver, t: f64| {
        let (cubic, aniso, quad) = shape_measures_in(&s.particles.x, dim);
        (t, cubic, aniso, quad)
    };
    let mut series = vec![measures(&solver, 0.0)];
    let mut ke = vec![solver.kinetic_energy()];
    let es0 = surface_energy_now(&solver, model, colour_area);
    let (mut e_t, mut e_tot) = (vec![0.0], vec![ke[0] + es0]);
    let mut es_end = es0;
    let nsteps = (until / dt).round().max(1.0) as u64;
    let energy_every = ((ENERGY_EVERY / dt).round() as u64).max(1);
    let avg_from = (0.7 * nsteps as f64) as u64;
    let (mut p_sum, mut p_n) = (0.0f64, 0u64);
    let mut surface_s = 0.0f64;
    let started = Instant::now();
    for k in 1..=nsteps {
        if l2_velocity != 0.0 && k == kick_step {
            kick(&mut solver);
        }
        solver.step(dt).map_err(Error::Unstable)?;
        series.push(measures(&solver, k as f64 * dt));
        ke.push(solver.kinetic_energy());
        if k % energy_every == 0 || k == nsteps {
            let t0 = Instant::now();
            es_end = surface_energy_now(&solver, model, colour_area);
            surface_s += t0.elapsed().as_secs_f64();
            e_t.push(k as f64 * dt);
            e_tot.push(ke[ke.len() - 1] + es_end);
        }
        if k >= avg_from {
            let x = &solver.particles.x;
            let c = centroid(x);
            let (mut s, mut m) = (0.0f64, 0u64);
            for (i, p) in x.iter().enumerate() {
                if ((*p - c).length() as f64) < 0.5 * radius {
                    s += solver.params.pressure(solver.particles.rho[i]) as f64;
                    m += 1;
                }
            }
            if m > 0 {
                p_sum += s / m as f64;
                p_n += 1;
            }
        }
    }
    // Time per step without the energy samples (a measurement, not the solver's work).
    let s_per_step = (started.elapsed().as_secs_f64() - surface_s) / nsteps as f64;
    let ts: Vec<f64> = series.iter().map(|s| s.0).collect();
    let cubic: Vec<f64> = series.iter().map(|s| s.1).collect();
    let aniso: Vec<f64> = series.iter().map(|s| s.2).collect();
    let quad: Vec<f64> = series.iter().map(|s| s.3).collect();
    let w = ((1e-3 / dt).round() as usize).max(2);
    let (_, settle_time) = settling(&ts, &cubic, 0.1);
    let ext = before(extrema(&ts, &cubic, w), settle_time);
    let (l2_series, l2_measure, from) = if l2_velocity != 0.0 {
        (&quad, "quadrupole", kick_step as usize)
    } else {
        (&aniso, "anisotropy", 0)
    };
    let (l2_ts, l2_ys) = (&ts[from.min(ts.len())..], &l2_series[from.min(ts.len())..]);
    let (settled_l2, settle_time_l2) = settling(l2_ts, l2_ys, 0.1);
    let ext2 = before(extrema(l2_ts, l2_ys, w), settle_time_l2);
    let l2_ratio = half_period_ratio(l2_ts, l2_ys, w, settle_time_l2);
    let laplace = (dim as f64 - 1.0) * sigma / radius;
    let p_in = p_sum / p_n.max(1) as f64;
    let v1 = solver.summary().total_volume;
    let (lamb2, lamb4) = (
        lamb_period_in(dim, 2.0, sigma, rho0, radius),
        lamb_period_in(dim, 4.0, sigma, rho0, radius),
    );
    let (period4, period2) = (period_from(&ext), period_from(&ext2));
    Ok(DropRun {
        report: DropReport {
            period_s: period4,
            lamb_l2_period_s: lamb2,
            lamb_l4_period_s: lamb4,
            sphericity: surface(&solver),
            laplace_rel_error: (p_in - laplace) / laplace,
            volume_change: (v1 - v0) / v0,
            sphericity_start: sphericity_0,
            cubic_start: cubic[0],
            cubic_end: *cubic.last().unwrap_or(&f64::NAN),
            aniso_max: max_abs(&aniso),
            settle_time_s: settle_time,
            kinetic_energy_max_j: ke.iter().fold(0.0, |a, &b| a.max(b)),
            kinetic_energy_end_j: *ke.last().unwrap_or(&f64::NAN),
            particles: solver.particles.len(),
            particles_removed: solver.removed_particles,
            particles_lost: n0 - solver.particles.len() as u64,
            model: model.name().into(),
            grid_lattice: matches!(
                model,
                Model::SurfaceEnergyGrid | Model::SurfaceEnergyShiftedGrid
            )
            .then(|| solver.surface_grid_lattice.name().into()),
            dim,
            l2_period_s: period2,
            l2_velocity_m_s: l2_velocity,
            l2_measure: l2_measure.into(),
            l2_at_s: kick_step as f64 * dt,
            quadrupole_max: max_abs(&quad[from.min(quad.len())..]),
            l2_half_period_ratio: l2_ratio,
            l2_settled: settled_l2,
            l2_period_rel_error: (period2 - lamb2) / lamb2,
            l4_period_rel_error: (period4 - lamb4) / lamb4,
            energy_injected_j: largest_rise(&e_t, &e_tot, ENERGY_FROM, ENERGY_WINDOW),
            releasable_surface_energy_j: sigma * (block_area - round_area),
            surface_energy_source: energy_source.into(),
            surface_energy_start_j: es0,
            surface_energy_end_j: es_end,
        },
        spacing: solver.params.spacing as f64,
        steps: solver.steps,
        s_per_step,
        period_l2_s: period2,
        pressure: (p_in, laplace),
        extrema: ext,
        series,
        kinetic_energy: ke,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eigenvalues_and_lamb_periods() {
        let e = sym_eigen([[2.0, 1.0, 0.0], [1.0, 2.0, 0.0], [0.0, 0.0, 5.0]]);
        assert!(
            (e[0] - 1.0).abs() < 1e-12 && (e[1] - 3.0).abs() < 1e-12 && (e[2] - 5.0).abs() < 1e-12
        );
        // Lamb's periods for water (σ = 0.0728 N/m) and R = 3.10 mm, the 5 mm cube's equivalent
        // radius: l = 2 ≈ 0.045 s, l = 4 ≈ 0.015 s.
        let r = 3.10e-3;
        assert!((lamb_period(2.0, 0.0728, 1000.0, r) - 0.045).abs() < 1e-3);
        assert!((lamb_period(4.0, 0.0728, 1000.0, r) - 0.015).abs() < 5e-4);
    }

    #[test]
    fn cube_has_negative_cubic_measure_and_no_anisotropy() {
        let mut x = Vec::new();
        for i in 0..10 {
            for j in 0..10 {
                for k in 0..10 {
                    x.push(Vec3A::new(i as f32, j as f32, k as f32));
                }
            }
        }
        let (c, a, _) = shape_measures(&x);
        assert!(c < -0.1 && a.abs() < 1e-9, "{c} {a}");
    }

    #[test]
    fn the_quadrupole_of_an_ellipse_and_the_straining_flow() {
        // A uniformly filled ellipse, semi-axes a along x and b along y: Σx² ∝ a², Σy² ∝ b²,
        // so q = (b² − a²)/(a² + b²). A spheroid, a along x and y, b along z:
        // q = (b² − a²)/(2a² + b²).
        let (a, b, n) = (1.0f32, 1.2f32, 120);
        let cell = |k: i32| (k as f32 + 0.5) / n as f32 * 2.0 - 1.0;
        let mut disc = Vec::new();
        let mut ball = Vec::new();
        for i in -n..n {
            for j in -n..n {
                let (u, v) = (cell(i), cell(j));
                if u * u + v * v <= 1.0 {
                    disc.push(Vec3A::new(a * u, b * v, 0.0));
                }
            }
        }
        let m = 40;
        let cell3 = |k: i32| (k as f32 + 0.5) / m as f32 * 2.0 - 1.0;
        for i in -m..m {
            for j in -m..m {
                for k in -m..m {
                    let (u, v, w) = (cell3(i), cell3(j), cell3(k));
                    if u * u + v * v + w * w <= 1.0 {
                        ball.push(Vec3A::new(a * u, a * v, b * w));
                    }
                }
            }
        }
        let (a2, b2) = ((a * a) as f64, (b * b) as f64);
        let q2 = shape_measures_in(&disc, 2).2;
        assert!((q2 - (b2 - a2) / (a2 + b2)).abs() < 1e-3, "{q2}");
        let q3 = shape_measures_in(&ball, 3).2;
        assert!((q3 - (b2 - a2) / (2.0 * a2 + b2)).abs() < 1e-3, "{q3}");
        // The straining flow is divergence-free and U at the poles.
        for dim in [2, 3] {
            let v = |p: Vec3A| l2_straining_velocity(p, Vec3A::ZERO, 0.03, 0.003, dim);
            let e = 1e-4f32;
            let div: f32 = (0..dim)
                .map(|k| {
                    let d = Vec3A::AXES[k] * e;
                    (v(d) - v(-d))[k] / (2.0 * e)
                })
                .sum();
            assert!(div.abs() < 1e-3, "{dim}D: ∇·v = {div}");
            let pole = Vec3A::AXES[dim - 1] * 0.003;
            assert!((v(pole)[dim - 1] - 0.03).abs() < 1e-6);
        }
    }

    #[test]
    fn a_damped_oscillation_settles_where_its_envelope_drops_below_the_band() {
        // y = e^(−t/τ) cos(2πt/T) about 0.3: |y − 0.3| ≤ e^(−t/τ) < 0.1 from t = τ ln 10.
        let (tau, period) = (0.1, 0.05);
        let ts: Vec<f64> = (0..=4000).map(|k| k as f64 * 5e-4).collect();
        let ys: Vec<f64> = ts
            .iter()
            .map(|t| 0.3 + (-t / tau).exp() * (2.0 * std::f64::consts::PI * t / period).cos())
            .collect();
        let (settled, t) = settling(&ts, &ys, 0.1);
        assert!((settled - 0.3).abs() < 1e-6, "{settled}");
        assert!(
            t <= tau * 10f64.ln() && t > tau * 10f64.ln() - period,
            "{t}"
        );
        let ext = before(extrema(&ts, &ys, 2), t);
        assert!((period_from(&ext) - period).abs() < 1e-3, "{ext:?}");
        // Half a period keeps e^(−T/2τ) of the distance from the settled value.
        let kept = half_period_ratio(&ts, &ys, 2, t);
        let exact = (-0.5 * period / tau).exp();
        assert!((kept - exact).abs() < 0.01, "{kept} against {exact}");
        // Undamped: never settles before the last fifth.
        let ys: Vec<f64> = ts.iter().map(|t| (40.0 * t).sin()).collect();
        assert!(settling(&ts, &ys, 0.1).1.is_nan());
    }

    /// The 2D square under `model` to 0.15 s, checked for the targets an energy model meets: no
    /// particle lost, energy injected below 1 % of σΔA.
    fn square_keeping_its_particles_and_energy(model: Model) -> DropReport {
        let opts = DropOptions {
            dim: Some(2),
            model: Some(model),
            until: Some(0.15),
            ..Default::default()
        };
        let rep = run(&opts).unwrap().report;
        assert_eq!(rep.particles_lost, 0, "{}", model.name());
        let injected = rep.energy_injected_j / rep.releasable_surface_energy_j;
        assert!(injected < 0.01, "energy injected: {injected:.4} of σΔA");
        rep
    }

    /// The model's surface energy at the end over the circle's σ 2πR (R = 5 mm/√π).
    fn share_of_the_circle(rep: &DropReport) -> f64 {
        let circle = 0.0728 * 2.0 * std::f64::consts::PI * (25e-6f64 / std::f64::consts::PI).sqrt();
        rep.surface_energy_end_j / circle
    }

    /// The 2D square (625 particles, the paper's spacing and step) under the surface-energy
    /// model to 0.15 s, about 2 s of one core. Measured (commit of this test): no particle
    /// lost; energy injected 5.9e-8 J/m (0.04 % of σΔA = 1.66e-4 J/m; the target 1 % is met);
    /// l = 4 period +10.2 % against Lamb's; the model's energy from 1.418e-3 to 9.17e-4 J/m,
    /// 0.71 of the circle's σ 2πR = 1.29e-3 J/m; inside pressure −27.5 Pa against σ/R =
    /// +25.8 Pa (rel. error −2.07): the interior ends in tension (docs/surface_tension.md).
    /// The last two are the model's known gap, asserted at their measured values.
    #[test]
    fn the_surface_energy_square_keeps_its_particles_and_injects_no_energy() {
        let rep = square_keeping_its_particles_and_energy(Model::SurfaceEnergy);
        assert!(
            rep.l4_period_rel_error.abs() < 0.15,
            "l = 4 period error {}",
            rep.l4_period_rel_error
        );
        let end = share_of_the_circle(&rep);
        assert!(
            rep.surface_energy_end_j < rep.surface_energy_start_j && end > 0.65 && end < 0.77,
            "surface energy {:.3e} -> {:.3e} J/m ({end:.3} of the circle's)",
            rep.surface_energy_start_j,
            rep.surface_energy_end_j
        );
        assert!(
            rep.laplace_rel_error > -2.3 && rep.laplace_rel_error < -1.8,
            "Laplace rel. error {}",
            rep.laplace_rel_error
        );
    }

    /// The 2D square under the normalised surface energy to 0.15 s, about 8–12 s of one core.
    /// Measured (commit of this test): no particle lost; energy injected 3.2e-8 J/m (0.02 % of
    /// σΔA: the target ≤ 1 % is met); the inside pressure positive but −23.7 % off σ/R (−23.1 %
    /// to 0.25 s in docs/results/drop_surface_energy_normalised_0.0002_2d; −24.5 % from a build
    /// whose float rounding differed: the run-to-run noise); volume change −4.9e-5; the model's
    /// energy from 1.443e-3 to 8.41e-4 J/m, 0.652 of the circle's σ 2πR: the surface layer
    /// rearranges to below σ per length (docs/surface_tension.md). The last two are the
    /// model's gap, asserted at their measured values.
    #[test]
    fn the_normalised_square_holds_a_positive_inside_pressure() {
        let rep = square_keeping_its_particles_and_energy(Model::SurfaceEnergyNormalised);
        assert!(
            rep.laplace_rel_error > -0.30 && rep.laplace_rel_error < -0.17,
            "Laplace rel. error {}",
            rep.laplace_rel_error
        );
        assert!(
            rep.volume_change.abs() < 5e-4,
            "volume change {}",
            rep.volume_change
        );
        let end = share_of_the_circle(&rep);
        assert!(
            end > 0.62 && end < 0.69,
            "surface energy {:.3e} -> {:.3e} J/m ({end:.3} of the circle's)",
            rep.surface_energy_start_j,
            rep.surface_energy_end_j
        );
    }

    /// The 2D square under the grid surface energy to 0.15 s. Measured (commit of this test):
    /// no particle lost; energy injected 7.7e-6 of σΔA; the inside pressure +3.5 % off σ/R
    /// (+3.3 % to 0.25 s in docs/results/drop_surface_energy_grid_0.0002_2d). That error is
    /// one draw of the run's rounding: re-sorting the particles at other steps (seven Verlet
    /// skins, the same pairs summed in another order, two commits;
    /// docs/results/drop2d_rounding_spread.txt) gives −0.15 to +4.84 %, so the band below is
    /// that spread; sphericity 0.9885
    /// (the square's 0.889); the model's energy ends at 0.963 of the circle's σ 2πR: the fixed
    /// grid keeps the surface layers from lowering it by rearranging, as they do under the
    /// particle sums (0.65–0.71 above).
    #[test]
    fn the_grid_square_holds_laplaces_jump_and_the_circles_energy() {
        let rep = square_keeping_its_particles_and_energy(Model::SurfaceEnergyGrid);
        assert!(
            rep.laplace_rel_error > -0.01 && rep.laplace_rel_error < 0.055,
            "Laplace rel. error {}",
            rep.laplace_rel_error
        );
        let end = share_of_the_circle(&rep);
        assert!(
            end > 0.955 && end < 0.97,
            "surface energy {:.3e} -> {:.3e} J/m ({end:.3} of the circle's)",
            rep.surface_energy_start_j,
            rep.surface_energy_end_j
        );
        assert!(rep.sphericity > 0.985, "sphericity {}", rep.sphericity);
    }
}
