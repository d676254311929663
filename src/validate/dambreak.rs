//! Experiment 2 of the paper: the 2D dam break with and without correction, against the
//! surge front of Martin & Moyce (1952), with a pressure-noise measure.

use std::path::Path;
use std::time::Instant;

use serde::Serialize;

use super::measure::{front_position, interpolate, pressure_noise, run_frames};
use super::reference::martin_moyce_n2_2;
use crate::error::{Error, Result};
use crate::pipeline::build_solver;
use crate::scene::{self, Setup};
use crate::sph::solver::Solver;

/// The shipped scenes (embedded so the command works from any directory).
pub const SCENES: [(&str, &str); 2] = [
    (
        "scenes/dambreak2d_nocorr.toml",
        include_str!("../../scenes/dambreak2d_nocorr.toml"),
    ),
    (
        "scenes/dambreak2d.toml",
        include_str!("../../scenes/dambreak2d.toml"),
    ),
];

/// One run.
#[derive(Debug, Clone, Serialize)]
pub struct DamBreakRun {
    /// Scene file.
    pub scene: String,
    /// Correction on.
    pub corrected: bool,
    /// Speed of sound.
    pub c: f64,
    /// Time step.
    pub dt: f64,
    /// Spacing.
    pub spacing: f64,
    /// Particles.
    pub particles: usize,
    /// Steps.
    pub steps: u64,
    /// RMS of model − measured Z/a at the measured T (units of a).
    pub front_rms_error: f64,
    /// Mean over frames (t ≥ 0.1 s) of the RMS of p − Shepard mean, over ρ0 g H.
    pub pressure_noise: f64,
    /// (V_end − V_0)/V_0 with V = Σ m/ρ.
    pub volume_change: f64,
    /// Wall-clock seconds.
    pub wall_s: f64,
    /// T = t √(2g/a) of the front series.
    pub front_t: Vec<f64>,
    /// Z/a of the front series.
    pub front_z: Vec<f64>,
}

/// JSON key names as documented (`front_T`, `front_Z`).
#[derive(Debug, Clone, Serialize)]
pub struct DamBreakRunJson<'a> {
    scene: &'a str,
    corrected: bool,
    c: f64,
    dt: f64,
    spacing: f64,
    particles: usize,
    steps: u64,
    front_rms_error: f64,
    pressure_noise: f64,
    volume_change: f64,
    wall_s: f64,
    #[serde(rename = "front_T")]
    front_t: &'a [f64],
    #[serde(rename = "front_Z")]
    front_z: &'a [f64],
}

impl DamBreakRun {
    /// The JSON form.
    pub fn json(&self) -> DamBreakRunJson<'_> {
        DamBreakRunJson {
            scene: &self.scene,
            corrected: self.corrected,
            c: self.c,
            dt: self.dt,
            spacing: self.spacing,
            particles: self.particles,
            steps: self.steps,
            front_rms_error: self.front_rms_error,
            pressure_noise: self.pressure_noise,
            volume_change: self.volume_change,
            wall_s: self.wall_s,
            front_t: &self.front_t,
            front_z: &self.front_z,
        }
    }
}

/// The dam-break measures, fed frame by frame: surge front Z/a against Martin & Moyce and the
/// pressure noise (frames from t = 0.1 s on).
#[derive(Debug, Clone)]
pub struct FrontProbe {
    x0: f64,
    a: f64,
    height: f64,
    rho0: f64,
    tank_len: f64,
    min_neighbors: usize,
    /// T = t √(2g/a) of the front series.
    pub front_t: Vec<f64>,
    /// Z/a of the front series.
    pub front_z: Vec<f64>,
    noise: Vec<f64>,
}

impl FrontProbe {
    /// Probe for a scene whose first fluid block is the column (width a along x).
    pub fn new(setup: &Setup) -> Result<Self> {
        let column = setup.fluids.first().ok_or_else(|| {
            Error::input(
                &setup.path,
                "fluid",
                "no water column",
                "add a [[fluid]] block",
            )
        })?;
        let up = setup.params.up_axis();
        Ok(FrontProbe {
            x0: column.min.x as f64,
            a: (column.max.x - column.min.x) as f64,
            height: (column.max[up] - column.min[up]) as f64,
            rho0: setup.params.rest_density as f64,
            tank_len: (setup.domain.1.x - column.min.x) as f64,
            min_neighbors: if setup.params.dim == 2 { 21 } else { 90 } / 3,
            front_t: Vec::new(),
            front_z: Vec::new(),
            noise: Vec::new(),
        })
    }

    /// Record the frame at time `t`.
    pub fn frame(&mut self, solver: &Solver, t: f64) {
        let g = 9.81f64;
        let z = (front_position(solver, 0, self.min_neighbors) as f64 - self.x0) / self.a;
        self.front_t.push(t * (2.0 * g / self.a).sqrt());
        self.front_z.push(z);
        if t >= 0.1 {
            self.noise
                .push(pressure_noise(solver, self.rho0 * g * self.height));
        }
    }

    /// RMS of model − measured Z/a at the measured T inside the run (NaN if none).
    pub fn front_rms_error(&self) -> f64 {
        let (mt, mz) = martin_moyce_n2_2();
        let limit = self.tank_len / self.a - 0.5;
        let errs: Vec<f64> = mt
            .iter()
            .zip(&mz)
            .filter(|(_, &z)| z < limit)
            .filter_map(|(&t, &z)| interpolate(&self.front_t, &self.front_z, t).map(|m| m - z))
            .collect();
        if errs.is_empty() {
            return f64::NAN;
        }
        (errs.iter().map(|e| e * e).sum::<f64>() / errs.len() as f64).sqrt()
    }

    /// Mean pressure noise over the frames from t = 0.1 s (over ρ0 g H).
    pub fn pressure_noise(&self) -> f64 {
        self.noise.iter().sum::<f64>() / self.noise.len().max(1) as f64
    }
}

/// Run one dam-break scene (at an optional other spacing and end time).
pub fn run_scene(setup: &Setup, spacing: Option<f32>, until: Option<f64>) -> Result<DamBreakRun> {
    let setup = match spacing {
        Some(dx) => setup.with_spacing(dx)?,
        None => setup.clone(),
    };
    let mut probe = FrontProbe::new(&setup)?;
    let started = Instant::now();
    let mut solver = build_solver(&setup)?;
    let v0 = solver.summary().total_volume;
    let end = until.unwrap_or(setup.end);
    run_frames(
        &mut solver,
        setup.fps,
        end,
        |_| {},
        |s, t| probe.frame(s, t),
    )
    .map_err(Error::Unstable)?;
    let v1 = solver.summary().total_volume;
    Ok(DamBreakRun {
        scene: setup.path.display().to_string(),
        corrected: setup.params.method == crate::sph::params::Method::Bao2009,
        c: setup.params.sound_speed as f64,
        dt: setup.max_dt(),
        spacing: setup.params.spacing as f64,
        particles: solver.particles.len(),
        steps: solver.steps,
        front_rms_error: probe.front_rms_error(),
        pressure_noise: probe.pressure_noise(),
        volume_change: (v1 - v0) / v0,
        wall_s: started.elapsed().as_secs_f64(),
        front_t: probe.front_t,
        front_z: probe.front_z,
    })
}

/// Run both shipped scenes, with the density options set on each.
pub fn run(
    spacing: Option<f32>,
    until: Option<f64>,
    density_error: Option<f32>,
    density_diffusion: Option<f32>,
) -> Result<Vec<DamBreakRun>> {
    SCENES
        .iter()
        .map(|(path, text)| {
            let setup = scene::parse(Path::new(path), text)?
                .with_density_options(density_error, density_diffusion);
            run_scene(&setup, spacing, until)
        })
        .collect()
}
