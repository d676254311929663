//! The pressure variants side by side (`pcsph validate variants`): the paper's correction, its
//! density-invariant form, δ-SPH density diffusion, both, WCSPH with and without diffusion, and
//! IISPH, each on the hydrostatic tank (2D and 3D), the 2D dam break (at the corrected scene's
//! c and dt for every method) and the wet-bed preview (the paper's c = 7 and dt), so that the
//! docs' comparison table is one command's output.

use std::path::Path;
use std::time::Instant;

use serde::Serialize;

use super::hydrostatic::{self, HydrostaticSetup};
use super::measure::run_frames;
use crate::error::{Error, Result};
use crate::pipeline::{build_solver, build_solver_cached, preview_setup, scaled_setup};
use crate::scene::{self, Setup};
use crate::sph::params::Method;

/// One pressure variant: a method with the density-error fraction β and the diffusion δ.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Variant {
    /// Row name.
    pub name: &'static str,
    /// Pressure method.
    pub method: Method,
    /// `[solver.correction] density_error` β (`bao2009` only).
    pub density_error: f32,
    /// `[physics] density_diffusion` δ.
    pub density_diffusion: f32,
}

/// The compared variants, in table order.
pub const VARIANTS: [Variant; 7] = [
    Variant {
        name: "bao2009 (paper)",
        method: Method::Bao2009,
        density_error: 0.0,
        density_diffusion: 0.0,
    },
    Variant {
        name: "bao2009 + density term",
        method: Method::Bao2009,
        density_error: 1.0,
        density_diffusion: 0.0,
    },
    Variant {
        name: "bao2009 + diffusion",
        method: Method::Bao2009,
        density_error: 0.0,
        density_diffusion: 0.1,
    },
    Variant {
        name: "bao2009 + density term + diffusion",
        method: Method::Bao2009,
        density_error: 1.0,
        density_diffusion: 0.1,
    },
    Variant {
        name: "wcsph",
        method: Method::Wcsph,
        density_error: 0.0,
        density_diffusion: 0.0,
    },
    Variant {
        name: "wcsph + diffusion",
        method: Method::Wcsph,
        density_error: 0.0,
        density_diffusion: 0.1,
    },
    Variant {
        name: "iisph",
        method: Method::Iisph,
        density_error: 0.0,
        density_diffusion: 0.0,
    },
];

/// The embedded scenes the table runs (so the command works from any directory).
const DAMBREAK: (&str, &str) = (
    "scenes/dambreak2d.toml",
    include_str!("../../scenes/dambreak2d.toml"),
);
const WETBED: (&str, &str) = (
    "scenes/wetbed.toml",
    include_str!("../../scenes/wetbed.toml"),
);

/// A measure, or why the run that should give it failed.
#[derive(Debug, Clone, Serialize)]
#[serde(untagged)]
pub enum Measured<T> {
    /// The run completed.
    Ok(T),
    /// The run failed: the solver's diagnostic.
    Failed {
        /// The error message.
        failed: String,
    },
}

impl<T> Measured<T> {
    fn of(r: Result<T>) -> Self {
        match r {
            Ok(v) => Measured::Ok(v),
            Err(e) => Measured::Failed {
                failed: e.to_string(),
            },
        }
    }
}

/// Water at rest: the time-averaged pressure against ρ0 g (H − z).
#[derive(Debug, Clone, Serialize)]
pub struct Hydrostatic {
    /// Mean |p̄ − ρ0 g (H − z̄)| / (ρ0 g H) below H/5.
    pub pressure_rel_error: f64,
    /// Its signed mean.
    pub pressure_bias: f64,
    /// Largest displacement from the start, in dx.
    pub drift_dx: f64,
    /// Particles.
    pub particles: usize,
}

/// The 2D dam break at the corrected scene's c, dt and a given spacing.
#[derive(Debug, Clone, Serialize)]
pub struct DamBreak {
    /// Surge front RMS error against Martin & Moyce (units of a).
    pub front_rms_error: f64,
    /// Pressure noise (RMS of p minus its Shepard mean, over ρ0 g H).
    pub pressure_noise: f64,
    /// Volume change per particle at the end.
    pub volume_change: f64,
    /// Wall seconds per simulated second.
    pub wall_per_simulated_s: f64,
    /// Particles.
    pub particles: usize,
}

/// The wet-bed preview at the paper's c = 7 and dt (scaled to the preview spacing).
#[derive(Debug, Clone, Serialize)]
pub struct Shot {
    /// Largest |V/V0 − 1| of the volume per particle over the frames.
    pub volume_peak: f64,
    /// V/V0 − 1 at the end.
    pub volume_end: f64,
    /// Largest |ρ/ρ0 − 1| over the frames.
    pub max_density_error: f64,
    /// Wall seconds per simulated second.
    pub wall_per_simulated_s: f64,
    /// Particles.
    pub particles: usize,
}

/// One row of the table.
#[derive(Debug, Clone, Serialize)]
pub struct VariantRow {
    /// The variant.
    pub variant: Variant,
    /// `validate hydrostatic --dim 2`'s tank (0.5 m, dx 0.02, 2 s).
    pub hydrostatic_2d: Measured<Hydrostatic>,
    /// `validate hydrostatic --dim 3`'s tank (0.3 m, dx 0.03, 2 s).
    pub hydrostatic_3d: Measured<Hydrostatic>,
    /// The 2D dam break.
    pub dambreak: Measured<DamBreak>,
    /// The wet-bed preview.
    pub wetbed_preview: Measured<Shot>,
}

/// The whole table.
#[derive(Debug, Clone, Serialize)]
pub struct VariantTable {
    /// Dam-break spacing (m).
    pub dambreak_spacing: f64,
    /// Wet-bed preview end time (s).
    pub wetbed_until: f64,
    /// Worker threads.
    pub threads: usize,
    /// Rows in [`VARIANTS`] order.
    pub rows: Vec<VariantRow>,
}

fn hydrostatic_run(v: &Variant, tank: &HydrostaticSetup) -> Result<Hydrostatic> {
    let s = HydrostaticSetup {
        density_error: v.density_error,
        density_diffusion: v.density_diffusion,
        ..tank.clone()
    };
    let r = hydrostatic::run_method(&s, v.method)?;
    Ok(Hydrostatic {
        pressure_rel_error: r.pressure_rel_error,
        pressure_bias: r.pressure_bias,
        drift_dx: r.drift_dx,
        particles: r.particles,
    })
}

/// `(path, text)` as a scene with the variant's method and options.
fn variant_scene(scene_file: (&str, &str), v: &Variant) -> Result<Setup> {
    Ok(scene::parse(Path::new(scene_file.0), scene_file.1)?
        .with_method(v.method)?
        .with_density_options(Some(v.density_error), Some(v.density_diffusion)))
}

fn dambreak_run(v: &Variant, spacing: f32, until: Option<f64>) -> Result<DamBreak> {
    let setup = variant_scene(DAMBREAK, v)?;
    let r = super::dambreak::run_scene(&setup, Some(spacing), until)?;
    Ok(DamBreak {
        front_rms_error: r.front_rms_error,
        pressure_noise: r.pressure_noise,
        volume_change: r.volume_change,
        wall_per_simulated_s: r.wall_s / until.unwrap_or(setup.end),
        particles: r.particles,
    })
}

fn wetbed_run(v: &Variant, sizes: &VariantSizes) -> Result<Shot> {
    let until = sizes.wetbed_until;
    let scene = variant_scene(WETBED, v)?;
    let setup = match sizes.wetbed_spacing {
        Some(dx) => scaled_setup(&scene, dx)?,
        None => preview_setup(&scene)?,
    };
    let started = Instant::now();
    let mut solver = match &sizes.boundary_cache {
        Some(dir) => build_solver_cached(&setup, dir)?.0,
        None => build_solver(&setup)?,
    };
    let per_particle = |s: &crate::sph::solver::Solver| {
        let sum = s.summary();
        (
            sum.total_volume / sum.particles as f64,
            sum.max_density_error,
        )
    };
    let v0 = per_particle(&solver).0;
    let (mut peak, mut end, mut max_de) = (0.0f64, 0.0f64, 0.0f64);
    run_frames(
        &mut solver,
        setup.fps,
        until,
        |_| {},
        |s, _| {
            let (vol, de) = per_particle(s);
            end = vol / v0 - 1.0;
            peak = if end.abs() > peak.abs() { end } else { peak };
            max_de = max_de.max(de);
        },
    )
    .map_err(Error::Unstable)?;
    Ok(Shot {
        volume_peak: peak,
        volume_end: end,
        max_density_error: max_de,
        wall_per_simulated_s: started.elapsed().as_secs_f64() / until,
        particles: solver.particles.len(),
    })
}

/// The sizes of the table's cases.
#[derive(Debug, Clone)]
pub struct VariantSizes {
    /// Dam-break spacing (m).
    pub dambreak_spacing: f32,
    /// Dam-break end time (s; default the scene's 0.9 s).
    pub dambreak_until: Option<f64>,
    /// Wet-bed preview end time (s).
    pub wetbed_until: f64,
    /// Wet-bed spacing (m; default the scene's preview spacing).
    pub wetbed_spacing: Option<f32>,
    /// The 2D tank (its pressure options are the variant's).
    pub hydrostatic_2d: HydrostaticSetup,
    /// The 3D tank.
    pub hydrostatic_3d: HydrostaticSetup,
    /// Take the wet bed's boundary from this cache (its bake then leaves the measured
    /// wall time); None bakes it in every row, inside the time.
    pub boundary_cache: Option<std::path::PathBuf>,
}

impl VariantSizes {
    /// The docs' table: dam break at dx 0.04, wet-bed preview to 0.72 s, the tanks of
    /// `validate hydrostatic`.
    pub fn documented() -> Self {
        VariantSizes {
            dambreak_spacing: 0.04,
            dambreak_until: None,
            wetbed_until: 0.72,
            wetbed_spacing: None,
            hydrostatic_2d: HydrostaticSetup::for_dim(2),
            hydrostatic_3d: HydrostaticSetup::for_dim(3),
            boundary_cache: None,
        }
    }
}

/// Run every variant on every case (`on_row` after each row, for progress), the tanks at
/// their `validate hydrostatic` sizes.
pub fn run(
    dambreak_spacing: f32,
    wetbed_until: f64,
    on_row: impl FnMut(&VariantRow),
) -> VariantTable {
    let sizes = VariantSizes {
        dambreak_spacing,
        wetbed_until,
        ..VariantSizes::documented()
    };
    run_sized(&sizes, on_row)
}

/// Run every variant on every case at the given sizes.
pub fn run_sized(sizes: &VariantSizes, mut on_row: impl FnMut(&VariantRow)) -> VariantTable {
    let rows = VARIANTS
        .iter()
        .map(|v| {
            let row = VariantRow {
                variant: *v,
                hydrostatic_2d: Measured::of(hydrostatic_run(v, &sizes.hydrostatic_2d)),
                hydrostatic_3d: Measured::of(hydrostatic_run(v, &sizes.hydrostatic_3d)),
                dambreak: Measured::of(dambreak_run(
                    v,
                    sizes.dambreak_spacing,
                    sizes.dambreak_until,
                )),
                wetbed_preview: Measured::of(wetbed_run(v, sizes)),
            };
            on_row(&row);
            row
        })
        .collect();
    VariantTable {
        dambreak_spacing: sizes.dambreak_spacing as f64,
        wetbed_until: sizes.wetbed_until,
        threads: rayon::current_num_threads(),
        rows,
    }
}

impl<T> Measured<T> {
    fn is_failed(&self) -> bool {
        matches!(self, Measured::Failed { .. })
    }
}

impl VariantTable {
    /// Runs (variant × case) that the stability guard stopped.
    pub fn failed_cells(&self) -> usize {
        self.rows
            .iter()
            .map(|r| {
                [
                    r.hydrostatic_2d.is_failed(),
                    r.hydrostatic_3d.is_failed(),
                    r.dambreak.is_failed(),
                    r.wetbed_preview.is_failed(),
                ]
                .iter()
                .filter(|f| **f)
                .count()
            })
            .sum()
    }
}

fn cell<T>(m: &Measured<T>, f: impl Fn(&T) -> String) -> String {
    match m {
        Measured::Ok(v) => f(v),
        Measured::Failed { .. } => "failed".into(),
    }
}

/// The table as Markdown (the docs' comparison table), with each failure's diagnostic below.
pub fn markdown(t: &VariantTable) -> String {
    let mut s = String::from(
        "| variant | hydrostatic 2D error | 2D drift (dx) | hydrostatic 3D error | dam-break front (a) | dam-break noise | dam-break ΔV/V | wet-bed preview ΔV/V peak | wet-bed max ∣ρ/ρ0−1∣ | dam break s / sim. s | wet bed s / sim. s |\n|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    let pct = |x: f64| format!("{:+.2} %", 100.0 * x);
    let mut failures = Vec::new();
    for r in &t.rows {
        s += &format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
            r.variant.name,
            cell(&r.hydrostatic_2d, |h| format!(
                "{:.2} %",
                100.0 * h.pressure_rel_error
            )),
            cell(&r.hydrostatic_2d, |h| format!("{:.2}", h.drift_dx)),
            cell(&r.hydrostatic_3d, |h| format!(
                "{:.2} %",
                100.0 * h.pressure_rel_error
            )),
            cell(&r.dambreak, |d| format!("{:.3}", d.front_rms_error)),
            cell(&r.dambreak, |d| format!("{:.4}", d.pressure_noise)),
            cell(&r.dambreak, |d| pct(d.volume_change)),
            cell(&r.wetbed_preview, |w| pct(w.volume_peak)),
            cell(&r.wetbed_preview, |w| format!("{:.3}", w.max_density_error)),
            cell(&r.dambreak, |d| format!("{:.1}", d.wall_per_simulated_s)),
            cell(&r.wetbed_preview, |w| format!(
                "{:.0}",
                w.wall_per_simulated_s
            )),
        );
        for (case, m) in [
            ("hydrostatic 2D", failure(&r.hydrostatic_2d)),
            ("hydrostatic 3D", failure(&r.hydrostatic_3d)),
            ("dam break", failure(&r.dambreak)),
            ("wet-bed preview", failure(&r.wetbed_preview)),
        ] {
            if let Some(m) = m {
                failures.push(format!("- {}, {case}: {m}", r.variant.name));
            }
        }
    }
    if !failures.is_empty() {
        s += "\nFailed runs:\n\n";
        s += &failures.join("\n");
        s += "\n";
    }
    s
}

fn failure<T>(m: &Measured<T>) -> Option<&str> {
    match m {
        Measured::Ok(_) => None,
        Measured::Failed { failed } => Some(failed),
    }
}
