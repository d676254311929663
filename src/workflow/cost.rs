//! What a scene will cost before it runs: particle count, memory, seconds per step and total
//! run time on this machine, from a short measured probe; and warnings where the scene models
//! more than it needs.
//!
//! The probe builds the solver at the scene's spacing, on the full scene when it has at most
//! [`CostOptions::max_probe_particles`] particles, otherwise on a horizontal sub-block of the
//! water (full depth, centred in each block) with the domain shrunk around it; it takes one
//! untimed steps and takes the median of [`CostOptions::probe_steps`] steps, and writes one frame of the
//! scene's formats to a temporary directory. The estimate extrapolates linearly in particles
//! (step cost, export) and in boundary grid nodes (set-up), and multiplies by the number of
//! steps, `Σ_frames ⌈(1/fps)/dt⌉`.

use crate::export::spec::{OutputField, OutputFormat};
use std::time::Instant;

use glam::Vec3A;
use rayon::prelude::*;

use crate::error::Result;
use crate::export::frame::RunInfo;
use crate::pipeline;
use crate::scene::{BoundarySpec, Setup};
use crate::sph::params::TimeStep;

/// How to estimate.
#[derive(Debug, Clone)]
pub struct CostOptions {
    /// Simulated time (default: the scene's end).
    pub until: Option<f64>,
    /// Timed probe steps (after three untimed steps; the median is used).
    pub probe_steps: usize,
    /// Largest probe; bigger scenes are probed on a sub-block.
    pub max_probe_particles: usize,
}

impl Default for CostOptions {
    fn default() -> Self {
        CostOptions {
            until: None,
            probe_steps: 5,
            max_probe_particles: 40_000,
        }
    }
}

/// The estimate (`pcsph scene cost --json` prints it with these names).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct CostEstimate {
    /// Worker threads the probe ran on (`pcsph --threads N`): the seconds are for this many.
    pub threads: usize,
    /// Particle spacing (m).
    pub spacing: f64,
    /// Particles the scene will seed.
    pub particles: usize,
    /// Boundary grid nodes.
    pub boundary_nodes: usize,
    /// Estimated memory the solver holds (bytes): [`Self::bytes_per_particle`] × particles +
    /// [`Self::grid_bytes`].
    pub memory_bytes: u64,
    /// What the probe's solver holds per particle (state, neighbour rows, Verlet candidates,
    /// wall samples, scratch, cell grid).
    pub bytes_per_particle: f64,
    /// The boundary grid's bytes: the probe's own grid when the probe is the full scene;
    /// otherwise an upper bound, every node of the domain stored ([`Self::grid_is_bound`]).
    pub grid_bytes: u64,
    /// Whether [`Self::grid_bytes`] is the dense upper bound (the band the baking keeps is
    /// only known once the whole scene is baked).
    pub grid_is_bound: bool,
    /// Simulated end time (s).
    pub end: f64,
    /// Frames per simulated second.
    pub fps: f64,
    /// Steps to the end time.
    pub steps: u64,
    /// Frames written (including frame 0).
    pub frames: usize,
    /// Particles in the probe.
    pub probe_particles: usize,
    /// Whether the probe was the full scene.
    pub probe_full: bool,
    /// Measured probe seconds per step.
    pub probe_seconds_per_step: f64,
    /// Estimated seconds per step of the scene.
    pub seconds_per_step: f64,
    /// Estimated set-up seconds (boundary grid, seeding).
    pub setup_seconds: f64,
    /// Estimated export seconds per frame.
    pub export_seconds_per_frame: f64,
    /// Estimated total wall seconds.
    pub total_seconds: f64,
    /// Where the scene models more than it needs.
    pub warnings: Vec<String>,
}

fn human_bytes(b: u64) -> String {
    let b = b as f64;
    if b > 1e9 {
        format!("{:.2} GB", b / 1e9)
    } else if b > 1e6 {
        format!("{:.1} MB", b / 1e6)
    } else {
        format!("{:.0} kB", b / 1e3)
    }
}

/// Seconds as `1 h 02 min`, `3 min 20 s` or `12.3 s`.
pub fn human_seconds(s: f64) -> String {
    if s >= 3600.0 {
        format!(
            "{} h {:02} min",
            (s / 3600.0) as u64,
            ((s % 3600.0) / 60.0) as u64
        )
    } else if s >= 120.0 {
        format!("{} min {:02} s", (s / 60.0) as u64, (s % 60.0) as u64)
    } else {
        format!("{s:.1} s")
    }
}

impl std::fmt::Display for CostEstimate {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(f, "cost at spacing {} m:", self.spacing as f32)?;
        writeln!(f, "  particles:      {}", self.particles)?;
        writeln!(
            f,
            "  memory:         ~{} held by the solver ({:.0} B/particle, boundary grid {}{})",
            human_bytes(self.memory_bytes),
            self.bytes_per_particle,
            if self.grid_is_bound { "≤ " } else { "" },
            human_bytes(self.grid_bytes)
        )?;
        writeln!(
            f,
            "  probe:          {} particles ({}), {:.3e} s/step measured",
            self.probe_particles,
            if self.probe_full {
                "the full scene"
            } else {
                "a sub-block"
            },
            self.probe_seconds_per_step
        )?;
        writeln!(f, "  per step:       {:.3e} s", self.seconds_per_step)?;
        writeln!(
            f,
            "  run:            {} steps, {} frames: ~{} (set-up {:.1} s, export {:.2} s/frame)",
            self.steps,
            self.frames,
            human_seconds(self.total_seconds),
            self.setup_seconds,
            self.export_seconds_per_frame
        )?;
        for w in &self.warnings {
            writeln!(f, "  warning: {w}")?;
        }
        Ok(())
    }
}

/// Number of particles [`pipeline::seed_particles`] would place (lattice points of the fluid
/// blocks not inside or against a solid), counted against the exact solid.
pub fn count_particles(setup: &Setup) -> Result<usize> {
    let solid = pipeline::build_solid(setup)?;
    let lattice = setup.seed_lattice();
    (0..setup.fluids.len()).try_fold(0, |total, k| {
        let free = pipeline::block_lattice(setup, k)?
            .filter(|&pos| pipeline::seed_is_free(solid.as_deref(), pos, &lattice))
            .count();
        Ok(total + free)
    })
}

/// Boundary grid nodes over the scene's domain (padded by the kernel support).
pub fn boundary_nodes(setup: &Setup) -> usize {
    let p = &setup.params;
    let cell = setup.grid_cell();
    let pad = 2.0 * p.h + cell;
    (0..p.dim)
        .map(|a| (((setup.domain.1[a] - setup.domain.0[a] + 2.0 * pad) / cell).ceil() as usize) + 1)
        .fold(1, usize::saturating_mul)
}

/// Steps from 0 to `end`, landing exactly on every frame.
pub fn step_count(setup: &Setup, end: f64) -> u64 {
    let dt = setup.max_dt();
    let frames = (end * setup.fps + 1e-9).floor() as u64;
    let per_frame = ((1.0 / setup.fps) / dt - 1e-9).ceil().max(1.0) as u64;
    frames * per_frame
}

/// The scene shrunk horizontally to about `target` particles (each fluid block scaled about
/// its centre, full depth; the domain shrunk around the blocks).
fn sub_block(setup: &Setup, particles: usize, target: usize) -> Setup {
    let dim = setup.params.dim;
    let up = dim - 1;
    let s =
        ((target as f64 / particles.max(1) as f64).powf(1.0 / (dim - 1) as f64)).min(1.0) as f32;
    let mut sub = setup.clone();
    let margin = 4.0 * setup.params.h;
    let (mut lo, mut hi) = (Vec3A::splat(f32::INFINITY), Vec3A::splat(f32::NEG_INFINITY));
    for f in &mut sub.fluids {
        let c = 0.5 * (f.min + f.max);
        for a in 0..dim {
            if a != up {
                let half = (0.5 * (f.max[a] - f.min[a]) * s).max(2.0 * setup.params.spacing);
                f.min[a] = c[a] - half;
                f.max[a] = c[a] + half;
            }
        }
        lo = lo.min(f.min);
        hi = hi.max(f.max);
    }
    for a in 0..dim {
        if a != up {
            sub.domain.0[a] = (lo[a] - margin).max(setup.domain.0[a]);
            sub.domain.1[a] = (hi[a] + margin).min(setup.domain.1[a]);
        }
    }
    sub
}

/// The box the water can reach in the run: each block grown by its speed, its free-fall
/// speed from its top to the domain's floor and, with surface tension, the speed its Laplace
/// pressure 2σ/R can give it (Bernoulli: ½ρu² = 2σ/R, R the block's smallest half-side), all
/// times the run's length.
fn reach(setup: &Setup, end: f64) -> (Vec3A, Vec3A) {
    let dim = setup.params.dim;
    let up = setup.params.up_axis();
    let g = setup.params.gravity_vec().length() as f64;
    let sigma = setup.surface_tension as f64;
    let rho = setup.params.rest_density as f64;
    let (mut lo, mut hi) = (Vec3A::splat(f32::INFINITY), Vec3A::splat(f32::NEG_INFINITY));
    for f in &setup.fluids {
        let drop = (f.max[up] - setup.domain.0[up]).max(0.0) as f64;
        let half_side = (0..dim)
            .map(|a| 0.5 * (f.max[a] - f.min[a]) as f64)
            .fold(f64::INFINITY, f64::min)
            .max(setup.params.spacing as f64);
        let capillary = (4.0 * sigma / (rho * half_side)).sqrt();
        let speed = f.velocity.length() as f64 + (2.0 * g * drop).sqrt() + capillary;
        let r = (speed * end) as f32;
        lo = lo.min(f.min - Vec3A::splat(r));
        hi = hi.max(f.max + Vec3A::splat(r));
    }
    (lo.max(setup.domain.0), hi.min(setup.domain.1))
}

/// Where the scene models more than it needs.
pub fn warnings(setup: &Setup, end: f64) -> Result<Vec<String>> {
    let mut w = Vec::new();
    let dim = setup.params.dim;
    let up = setup.params.up_axis();
    let (rlo, rhi) = reach(setup, end);
    let area = |lo: Vec3A, hi: Vec3A| -> f64 {
        (0..dim)
            .filter(|&a| a != up)
            .map(|a| (hi[a] - lo[a]).max(0.0) as f64)
            .product()
    };
    let (dlo, dhi) = setup.domain;
    let (ad, ar) = (area(dlo, dhi), area(rlo, rhi));
    if ad > 2.0 * ar {
        w.push(format!(
            "the domain's footprint is {:.1}× what the water can reach in {end} s ((|v| + √(2gH) + √(4σ/ρR))·T): shrink [domain] to about {:?} .. {:?}",
            ad / ar.max(1e-12),
            &rlo.to_array()[..dim],
            &rhi.to_array()[..dim]
        ));
    }
    for b in &setup.boundaries {
        if let BoundarySpec::Terrain(t) = b {
            let (hm, _) = t.heightmap(&setup.dir)?;
            let cell = hm.dx.min(hm.dy);
            let dx = setup.params.spacing as f64;
            if cell < 0.25 * dx {
                w.push(format!(
                    "terrain '{}' has {:.4} m cells, {:.0}× finer than the spacing {dx} m ({} x {} samples): set cell = {dx} in its [[boundary]] entry",
                    t.file, cell, dx / cell, hm.nx, hm.ny
                ));
            }
        }
    }
    let o = &setup.output;
    let used: Vec<OutputField> = if o.has(OutputFormat::Vtu) || o.has(OutputFormat::Ply) {
        OutputField::ALL.to_vec()
    } else if o.has(OutputFormat::Png) {
        vec![OutputField::Pressure]
    } else {
        vec![]
    };
    let unused: Vec<&str> = o
        .fields
        .iter()
        .filter(|f| !used.contains(f))
        .map(|f| f.name())
        .collect();
    if !unused.is_empty() {
        w.push(format!(
            "fields {unused:?} are requested but no output format writes them (formats {:?}): drop them from [output] fields or add \"vtu\"",
            o.formats.iter().map(|f| f.name()).collect::<Vec<_>>()
        ));
    }
    Ok(w)
}

/// What `solver` holds per particle (state, neighbour rows, Verlet candidates, wall samples,
/// scratch, cell grid) and in its boundary grid, in bytes.
fn held_bytes(solver: &crate::sph::solver::Solver) -> (f64, f64) {
    let parts = solver.memory_parts();
    let grid = parts
        .iter()
        .find(|(name, _)| *name == "boundary_grid")
        .map_or(0, |part| part.1) as f64;
    let total = parts.iter().map(|part| part.1).sum::<usize>() as f64;
    ((total - grid) / solver.particles.len().max(1) as f64, grid)
}

/// Particles in the memory probe of [`memory_need`].
const MEMORY_PROBE_PARTICLES: f64 = 4000.0;

/// What a run of a scene will hold in memory, estimated before anything is allocated.
#[derive(Debug, Clone, PartialEq)]
pub struct MemoryNeed {
    /// Lattice points of the fluid blocks: the particles, or a few more (points inside or
    /// against a solid are left out when seeding, which this count does not test).
    pub particles: f64,
    /// Bytes held per particle, measured on the probe.
    pub bytes_per_particle: f64,
    /// The boundary grid's bytes, scaled from the probe's grid.
    pub grid_bytes: f64,
    /// The probe's spacing (m): the scene's own, or coarser to keep the probe small.
    pub probe_spacing: f32,
}

impl MemoryNeed {
    /// The estimated total (bytes).
    pub fn bytes(&self) -> f64 {
        self.particles * self.bytes_per_particle + self.grid_bytes
    }
}

/// Lattice points of the scene's fluid blocks (f64: a mistyped spacing can ask for more than
/// a `usize` counts).
pub fn lattice_points(setup: &Setup) -> f64 {
    (0..setup.fluids.len())
        .map(|k| {
            pipeline::block_dims(setup, k)
                .iter()
                .map(|&n| n as f64)
                .product::<f64>()
        })
        .sum()
}

/// Estimate the memory a run of `setup` holds, without building it: the solver is built on
/// the scene coarsened to about [`MEMORY_PROBE_PARTICLES`] particles (or on the scene itself
/// when it is that small). Its bytes per particle carry over (the neighbour count follows
/// h/dx, which the coarsening keeps); its boundary grid is scaled by (probe/scene spacing)^(dim−1),
/// as the baked band around the walls is a surface layer a few kernel supports thick.
pub fn memory_need(setup: &Setup) -> Result<MemoryNeed> {
    memory_need_with(setup, MEMORY_PROBE_PARTICLES)
}

fn memory_need_with(setup: &Setup, probe_particles: f64) -> Result<MemoryNeed> {
    let particles = lattice_points(setup);
    let dim = setup.params.dim as i32;
    let ratio = (particles / probe_particles)
        .powf(1.0 / dim as f64)
        .max(1.0);
    let probe_spacing = setup.params.spacing * ratio as f32;
    let probe = setup.with_spacing(probe_spacing)?;
    let (bytes_per_particle, grid) = held_bytes(&pipeline::build_solver(&probe)?);
    Ok(MemoryNeed {
        particles,
        bytes_per_particle,
        grid_bytes: grid * ratio.powi(dim - 1),
        probe_spacing,
    })
}

/// Bytes the system can still give this process (`MemAvailable` of `/proc/meminfo`; `None`
/// where that file does not exist).
pub fn available_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let kb: u64 = text
        .lines()
        .find_map(|l| l.strip_prefix("MemAvailable:"))?
        .trim()
        .trim_end_matches("kB")
        .trim()
        .parse()
        .ok()?;
    Some(kb * 1024)
}

/// Bytes per particle that no scene reaches (measured: 444 B in 2D, 716 B in 3D at preview
/// spacing, `pcsph scene cost`): below this figure times the lattice points, plus every node
/// of the domain, a scene fits without a probe.
const GENEROUS_BYTES_PER_PARTICLE: f64 = 4096.0;

/// Refuse (input error, before anything is allocated or written) a scene whose run would not
/// fit in the memory available, naming the estimate and the fixes.
pub fn check_memory(setup: &Setup) -> Result<()> {
    let Some(available) = available_memory() else {
        return Ok(());
    };
    let available = available as f64;
    let dense_grid =
        boundary_nodes(setup) as f64 * std::mem::size_of::<crate::boundary::grid::Node>() as f64;
    if lattice_points(setup) * GENEROUS_BYTES_PER_PARTICLE + dense_grid <= 0.5 * available {
        return Ok(());
    }
    let need = memory_need(setup)?;
    if need.bytes() <= available {
        return Ok(());
    }
    let p = &setup.params;
    // Particles scale as dx^-dim: the spacing at which the run would take half of what is free.
    let fits = p.spacing as f64 * (need.bytes() / (0.5 * available)).powf(1.0 / p.dim as f64);
    Err(crate::Error::input(
        &setup.path,
        format!("solver.spacing = {} m", p.spacing),
        format!(
            "the run needs ~{} ({:.3e} particles × {:.0} B + boundary grid {}) but only {} of \
             memory is available (MemAvailable, /proc/meminfo)",
            human_bytes(need.bytes() as u64),
            need.particles,
            need.bytes_per_particle,
            human_bytes(need.grid_bytes as u64),
            human_bytes(available as u64)
        ),
        format!(
            "use a coarser spacing (--spacing {:.2e} would take about half of it), --preview \
             ({} m), or a smaller [domain] and [[fluid]] blocks",
            fits, setup.preview_spacing
        ),
    ))
}

/// Estimate the cost of running `setup` (at its own spacing) on this machine.
pub fn estimate(setup: &Setup, opts: &CostOptions) -> Result<CostEstimate> {
    let end = opts.until.unwrap_or(setup.end);
    let particles = count_particles(setup)?;
    let nodes = boundary_nodes(setup);
    let probe_full = particles <= opts.max_probe_particles;
    let probe_setup = if probe_full {
        setup.clone()
    } else {
        sub_block(setup, particles, opts.max_probe_particles)
    };
    let t0 = Instant::now();
    let mut solver = pipeline::build_solver(&probe_setup)?;
    let build_s = t0.elapsed().as_secs_f64();
    let np = solver.particles.len().max(1);
    let dt = setup.max_dt();
    let step = |solver: &mut crate::sph::solver::Solver| -> Result<()> {
        let d = match setup.params.time_step {
            TimeStep::Fixed { .. } => dt,
            TimeStep::Adaptive { .. } => solver.preferred_dt(),
        };
        solver.step(d).map_err(crate::Error::Unstable)?;
        // The run also reduces the extremes for stats.csv after every step.
        std::hint::black_box(solver.extremes());
        Ok(())
    };
    for _ in 0..3 {
        step(&mut solver)?;
    }
    // The median step: robust against a neighbour process stealing a core for a moment.
    let mut times: Vec<f64> = (0..opts.probe_steps.max(1))
        .map(|_| {
            let t = Instant::now();
            step(&mut solver).map(|_| t.elapsed().as_secs_f64())
        })
        .collect::<Result<_>>()?;
    times.sort_by(f64::total_cmp);
    let probe_sps = times[times.len() / 2];
    // One frame of the scene's formats, into a temporary directory.
    let tmp = std::env::temp_dir().join(format!(
        "pcsph-cost-{}-{}",
        std::process::id(),
        t0.elapsed().as_nanos()
    ));
    let info = RunInfo {
        out_dir: tmp.clone(),
        dim: setup.params.dim,
        spacing: setup.params.spacing,
        fps: setup.fps,
        domain: probe_setup.domain,
        rest_density: setup.params.rest_density,
        scene_name: setup.name.clone(),
    };
    let t2 = Instant::now();
    let export_probe = (|| -> Result<f64> {
        let mut sinks = crate::export::make_sinks(&setup.output, &info)?;
        for s in sinks.iter_mut() {
            s.begin(&info)?;
        }
        let t = Instant::now();
        let view = crate::export::frame::FrameView {
            index: 0,
            time: 0.0,
            positions: &solver.particles.x,
            fields: pipeline::frame_fields(&solver, &setup.output.fields),
            fluid_volume: None,
        };
        for s in sinks.iter_mut() {
            s.frame(&view)?;
        }
        let e = t.elapsed().as_secs_f64();
        for s in sinks.iter_mut() {
            s.finish()?;
        }
        Ok(e)
    })();
    let _ = std::fs::remove_dir_all(&tmp);
    let export_probe = export_probe.unwrap_or_else(|_| t2.elapsed().as_secs_f64());

    let scale = particles as f64 / np as f64;
    let seconds_per_step = probe_sps * scale;
    let node_ratio = nodes as f64 / boundary_nodes(&probe_setup).max(1) as f64;
    let setup_seconds = if probe_full {
        build_s
    } else {
        build_s * node_ratio.max(scale)
    };
    // Memory as the probe's solver holds it, after its steps (the lists at their working size).
    let (bytes_per_particle, probe_grid) = held_bytes(&solver);
    // A sub-block probe bakes its own smaller domain: bound the scene's grid by every node.
    let grid_is_bound = !probe_full && probe_grid > 0.0;
    let grid_bytes = if grid_is_bound {
        (nodes * std::mem::size_of::<crate::boundary::grid::Node>()) as f64
    } else {
        probe_grid
    };
    let memory_bytes = (particles as f64 * bytes_per_particle + grid_bytes) as u64;
    let export_seconds_per_frame = export_probe * scale;
    let steps = step_count(setup, end);
    let frames = (end * setup.fps + 1e-9).floor() as usize + 1;
    let total_seconds =
        setup_seconds + steps as f64 * seconds_per_step + frames as f64 * export_seconds_per_frame;
    let p = &setup.params;
    Ok(CostEstimate {
        threads: rayon::current_num_threads(),
        spacing: p.spacing as f64,
        particles,
        boundary_nodes: nodes,
        memory_bytes,
        bytes_per_particle,
        grid_bytes: grid_bytes as u64,
        grid_is_bound,
        end,
        fps: setup.fps,
        steps,
        frames,
        probe_particles: np,
        probe_full,
        probe_seconds_per_step: probe_sps,
        seconds_per_step,
        setup_seconds,
        export_seconds_per_frame,
        total_seconds,
        warnings: warnings(setup, end)?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene(name: &str) -> Setup {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("scenes")
            .join(format!("{name}.toml"));
        crate::scene::load(&path).unwrap()
    }

    #[test]
    fn the_memory_estimate_predicts_the_solver_from_a_coarse_probe() {
        // Measured (2026-12-17, on 1 and 2 threads alike): estimate/held = 0.907 in 2D (5,000
        // particles, probe at 3.2 dx), 1.007 in 3D (3,456 particles, probe at 2 dx).
        for (name, dx, probe, measured) in [
            ("dambreak2d", 0.02, 500.0, 0.907),
            ("dambreak3d_small", 0.01667, 432.0, 1.007),
        ] {
            let setup = scene(name).with_spacing(dx).unwrap();
            let need = memory_need_with(&setup, probe).unwrap();
            let solver = pipeline::build_solver(&setup).unwrap();
            let (per_particle, grid) = held_bytes(&solver);
            let held = per_particle * solver.particles.len() as f64 + grid;
            eprintln!(
                "{name}: estimate {:.0} B ({} lattice points × {:.0} B + grid {:.0} B, probe at {} m), held {held:.0} B ({} particles × {per_particle:.0} B + grid {grid:.0} B): ratio {:.3}",
                need.bytes(), need.particles, need.bytes_per_particle, need.grid_bytes, need.probe_spacing, solver.particles.len(), need.bytes() / held
            );
            assert!(
                (need.bytes() / held - measured).abs() < 0.01,
                "{name}: estimate/held {} (measured {measured})",
                need.bytes() / held
            );
            assert_eq!(need.particles, solver.particles.len() as f64, "{name}");
        }
    }
}
