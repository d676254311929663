//! Measurements shared by the validation cases.

use glam::Vec3A;
use rayon::prelude::*;

use crate::error::Diagnostic;
use crate::sph::solver::Solver;

/// Step `solver` frame by frame up to `end` at `fps`: `on_step` after every step, `on_frame`
/// at every frame time (the start included). Stops at the first failed step.
pub fn run_frames(
    solver: &mut Solver,
    fps: f64,
    end: f64,
    mut on_step: impl FnMut(&Solver),
    on_frame: impl FnMut(&Solver, f64),
) -> Result<(), Box<Diagnostic>> {
    run_frames_checked(
        solver,
        fps,
        end,
        |s| {
            on_step(s);
            Ok(())
        },
        on_frame,
    )
}

/// [`run_frames`] with a check after every step: its diagnostic stops the run as the solver's
/// guard does.
pub fn run_frames_checked(
    solver: &mut Solver,
    fps: f64,
    end: f64,
    mut on_step: impl FnMut(&Solver) -> Result<(), Box<Diagnostic>>,
    mut on_frame: impl FnMut(&Solver, f64),
) -> Result<(), Box<Diagnostic>> {
    for k in 0..=crate::sph::advance::frame_count(end, fps) {
        let t_frame = crate::sph::advance::frame_time(k, fps);
        solver.advance_to(t_frame, |_| Ok(()), |s, _| on_step(s))?;
        solver.time = t_frame;
        on_frame(solver, t_frame);
    }
    Ok(())
}

/// RMS over particles of `p_i − ⟨p⟩_i`, where ⟨p⟩_i is the Shepard-smoothed pressure of i's
/// neighbourhood (i included), divided by `scale` (e.g. ρ0 g H).
pub fn pressure_noise(solver: &Solver, scale: f64) -> f64 {
    let ps = &solver.particles;
    let k = &solver.kernel;
    let nl = solver.neighbors();
    let w0 = k.w(0.0);
    let sq: Vec<f64> = (0..ps.len())
        .into_par_iter()
        .map(|i| {
            let row = nl.of(i);
            let (mut num, mut den) = (w0 * ps.p[i], w0);
            for &j in row.j {
                let w = k.w((ps.x[i] - ps.x[j as usize]).length());
                num += w * ps.p[j as usize];
                den += w;
            }
            let d = (ps.p[i] - num / den) as f64 / scale;
            d * d
        })
        .collect();
    (sq.iter().sum::<f64>() / sq.len().max(1) as f64).sqrt()
}

/// Number of neighbours of each particle.
pub fn neighbor_counts(solver: &Solver) -> Vec<usize> {
    (0..solver.particles.len())
        .map(|i| solver.neighbors().of(i).len())
        .collect()
}

/// Surge front: the largest coordinate along `axis` among particles with at least
/// `min_neighbors` neighbours (so that lone splash particles do not count).
pub fn front_position(solver: &Solver, axis: usize, min_neighbors: usize) -> f32 {
    let counts = neighbor_counts(solver);
    solver
        .particles
        .x
        .iter()
        .zip(&counts)
        .filter(|(_, &c)| c >= min_neighbors)
        .map(|(x, _)| x[axis])
        .fold(f32::MIN, f32::max)
}

/// Positions sorted by particle id.
pub fn positions_by_id(solver: &Solver) -> Vec<Vec3A> {
    let ps = &solver.particles;
    let mut out = vec![Vec3A::ZERO; ps.len()];
    for (x, &id) in ps.x.iter().zip(&ps.id) {
        out[id as usize] = *x;
    }
    out
}

/// Linear interpolation of the series (xs ascending) at x; None outside.
pub fn interpolate(xs: &[f64], ys: &[f64], x: f64) -> Option<f64> {
    if xs.is_empty() || x < xs[0] || x > *xs.last()? {
        return None;
    }
    let k = xs.partition_point(|&v| v <= x).clamp(1, xs.len() - 1);
    let t = (x - xs[k - 1]) / (xs[k] - xs[k - 1]).max(1e-300);
    Some(ys[k - 1] + t * (ys[k] - ys[k - 1]))
}

/// Time average of every particle's pressure and height along `up`, indexed by particle id
/// (so it survives the solver's cell sorting).
#[derive(Debug, Clone)]
pub struct PressureAverage {
    p: Vec<f64>,
    z: Vec<f64>,
    count: u64,
    up: usize,
}

impl PressureAverage {
    /// An empty average over `particles` ids, heights along axis `up`.
    pub fn new(particles: usize, up: usize) -> Self {
        PressureAverage {
            p: vec![0.0; particles],
            z: vec![0.0; particles],
            count: 0,
            up,
        }
    }

    /// Add the solver's current state.
    pub fn add(&mut self, solver: &Solver) {
        let ps = &solver.particles;
        for i in 0..ps.len() {
            let id = ps.id[i] as usize;
            self.p[id] += ps.p[i] as f64;
            self.z[id] += ps.x[i][self.up] as f64;
        }
        self.count += 1;
    }

    /// Samples added so far.
    pub fn samples(&self) -> u64 {
        self.count
    }

    /// Against hydrostatic pressure `ρ0 g (surface − z̄)`: the mean of |p̄ − ρ0 g (surface − z̄)|
    /// / `scale` and its signed mean (bias), over particles whose mean depth exceeds
    /// `min_depth`; also the number of such particles.
    pub fn hydrostatic_error(
        &self,
        surface: f64,
        rho0: f64,
        g: f64,
        scale: f64,
        min_depth: f64,
    ) -> (f64, f64, usize) {
        let n = self.count.max(1) as f64;
        let (mut err, mut bias, mut m) = (0.0, 0.0, 0usize);
        for (p, z) in self.p.iter().zip(&self.z) {
            let (pm, zm) = (p / n, z / n);
            let depth = surface - zm;
            if depth > min_depth {
                let e = (pm - rho0 * g * depth) / scale;
                err += e.abs();
                bias += e;
                m += 1;
            }
        }
        (err / m.max(1) as f64, bias / m.max(1) as f64, m)
    }
}
