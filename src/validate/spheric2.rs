//! SPHERIC benchmark Test 2 (Issa & Violeau 2006): the MARIN 3D dam break against a box
//! (Kleefsman et al. 2005), `scenes/spheric2.toml`, against the measured water levels H1–H4 and
//! pressures P1–P8 (`data/reference/spheric_test2_kleefsman_*.csv`).
//!
//! The probes are the scene's `[[probe]]` gauges (see [`crate::probes`]), sampled every 1 ms
//! (the experiment's rate) or every step when the step is longer. A pressure sensor sits on a
//! face of the box; it is sampled half a particle spacing into the water along the face's
//! normal (where the first particle layer lies), so [`sensor_point`] moves it with `--spacing`.
//! Scores are taken over the time range both series cover: the simulation is interpolated
//! linearly onto the experiment's sample times; peaks are the largest sample of each series in
//! that range.

use std::collections::BTreeMap;
use std::path::Path;
use std::time::Instant;

use glam::Vec3A;
use plotters::prelude::*;
use serde::Serialize;

use super::measure::{interpolate, run_frames};
use super::reference::{spheric2_pressure, spheric2_water_level, Series};
use crate::error::{Error, Result};
use crate::pipeline::{build_solver, scaled_setup};
use crate::probes::ProbeKind;
use crate::progress::Progress;
use crate::scene;
use crate::sph::advance::frame_count;

/// The shipped scene (embedded so the command works from any directory).
pub const SCENE: &str = include_str!("../../scenes/spheric2.toml");

/// The pressure sensors on the box as configured for the experiment: name, the point on the
/// face (m), the face's outward normal. P1–P4 on the upstream face x = 0.82 m, P5–P8 on the top
/// z = 0.16 m (the data file's header places them 4.5 mm and 1 mm off the faces).
pub const SENSORS: [(&str, [f32; 3], [f32; 3]); 8] = [
    ("P1", [0.82, 0.471, 0.021], [1.0, 0.0, 0.0]),
    ("P2", [0.82, 0.471, 0.061], [1.0, 0.0, 0.0]),
    ("P3", [0.82, 0.471, 0.101], [1.0, 0.0, 0.0]),
    ("P4", [0.82, 0.471, 0.141], [1.0, 0.0, 0.0]),
    ("P5", [0.8035, 0.471, 0.16], [0.0, 0.0, 1.0]),
    ("P6", [0.7635, 0.471, 0.16], [0.0, 0.0, 1.0]),
    ("P7", [0.7235, 0.471, 0.16], [0.0, 0.0, 1.0]),
    ("P8", [0.6835, 0.471, 0.16], [0.0, 0.0, 1.0]),
];

/// Where sensor `name` is sampled at spacing `dx`: dx/2 from its face into the water.
pub fn sensor_point(name: &str, dx: f32) -> Option<Vec3A> {
    SENSORS
        .iter()
        .find(|s| s.0 == name)
        .map(|&(_, p, n)| Vec3A::from(p) + 0.5 * dx * Vec3A::from(n))
}

/// A water-level gauge's score.
#[derive(Debug, Clone, Serialize)]
pub struct LevelScore {
    /// RMS of simulated − measured level (m).
    pub rms_m: f64,
    /// Mean measured level (m).
    pub exp_mean_m: f64,
    /// Mean simulated level at the same times (m).
    pub sim_mean_m: f64,
}

/// A pressure sensor's score.
#[derive(Debug, Clone, Serialize)]
pub struct PressureScore {
    /// RMS of simulated − measured pressure (Pa).
    pub rms_pa: f64,
    /// Largest measured pressure (Pa).
    pub exp_peak_pa: f64,
    /// Largest simulated pressure (Pa).
    pub sim_peak_pa: f64,
    /// Time of the measured peak (s).
    pub exp_peak_t: f64,
    /// Time of the simulated peak (s).
    pub sim_peak_t: f64,
    /// Separate rises above half the measured peak within [`IMPACT_WINDOW_S`] of the first
    /// (1: the impact is one event).
    pub exp_spikes: usize,
    /// The same count for the simulation: more than the measurement's is a train of spikes
    /// (acoustic ringing) instead of one impact.
    pub sim_spikes: usize,
}

/// How long after a sensor first exceeds half its peak further rises count as the same impact's
/// ringing (s): the pressure pulse of the first impact on the box lasts about 0.1 s.
pub const IMPACT_WINDOW_S: f64 = 0.2;

/// Rises of `v` above half its peak `peak` (upward crossings, the first included) within
/// [`IMPACT_WINDOW_S`] of the first; 0 for a series that never reaches it.
pub fn spikes(t: &[f64], v: &[f64], peak: f64) -> usize {
    let half = 0.5 * peak;
    let mut first = None;
    let mut above = false;
    let mut count = 0;
    for (&t, &v) in t.iter().zip(v) {
        if first.is_some_and(|t0| t > t0 + IMPACT_WINDOW_S) {
            break;
        }
        let now = v > half;
        if now && !above {
            first.get_or_insert(t);
            count += 1;
        }
        above = now;
    }
    count
}

/// The JSON report of `pcsph validate spheric2` (keys as documented).
#[derive(Debug, Clone, Serialize)]
pub struct Spheric2Report {
    /// Particle spacing (m).
    pub spacing: f64,
    /// Particles at the start.
    pub particles: usize,
    /// Pressure method (`bao2009`).
    pub method: String,
    /// `[solver.correction] density_error` β of the run (0: the paper's form).
    pub density_error: f32,
    /// `[physics] density_diffusion` δ of the run (0: off).
    pub density_diffusion: f32,
    /// H1–H4.
    pub levels: BTreeMap<String, LevelScore>,
    /// P1–P8.
    pub pressures: BTreeMap<String, PressureScore>,
    /// (V_end − V_0)/V_0 with V = Σ m/ρ.
    pub volume_change: f64,
    /// Wall-clock seconds (set-up included).
    pub wall_s: f64,
}

/// A run: the report, the simulated series and run details for the table.
#[derive(Debug, Clone)]
pub struct Spheric2Run {
    /// The report.
    pub report: Spheric2Report,
    /// The probes' samples (names H1–H4, P1–P8 as in the scene).
    pub sim: Series,
    /// Speed of sound (m/s).
    pub c: f64,
    /// Time step (s).
    pub dt: f64,
    /// Steps taken.
    pub steps: u64,
    /// Simulated end time (s).
    pub end: f64,
}

/// Which scene a run starts from, and what it overrides.
#[derive(Debug, Clone, Default)]
pub struct Spheric2Options {
    /// A variant of `scenes/spheric2.toml` (its probes keep the sensors' names); `None`: the
    /// shipped scene.
    pub scene: Option<std::path::PathBuf>,
    /// Spacing (default the scene's; a fixed dt scales with it, keeping c·δt/h).
    pub spacing: Option<f32>,
    /// End time (default the scene's 6 s).
    pub until: Option<f64>,
    /// `[solver.correction] density_error` β (default the scene's).
    pub density_error: Option<f32>,
    /// `[physics] density_diffusion` δ (default the scene's).
    pub density_diffusion: Option<f32>,
}

/// Run the scene of `opts` and score it against the experiment, reporting its frames to
/// `progress`.
pub fn run(opts: &Spheric2Options, progress: &mut dyn Progress) -> Result<Spheric2Run> {
    let base = match &opts.scene {
        Some(path) => scene::load(path)?,
        None => scene::parse(Path::new("scenes/spheric2.toml"), SCENE)?,
    }
    .with_density_options(opts.density_error, opts.density_diffusion);
    let dx = opts.spacing.unwrap_or(base.params.spacing);
    let mut setup = scaled_setup(&base, dx)?;
    for p in &mut setup.probes.probes {
        if let Some(at) = sensor_point(&p.name, dx) {
            p.point = at;
        }
    }
    let end = opts.until.unwrap_or(setup.end);
    let started = Instant::now();
    let mut solver = build_solver(&setup)?;
    let particles = solver.particles.len();
    let v0 = solver.summary().total_volume;
    let probes = &setup.probes;
    let mut sim = Series {
        names: probes.probes.iter().map(|p| p.name.clone()).collect(),
        times: Vec::new(),
        columns: vec![Vec::new(); probes.probes.len()],
    };
    let record = |s: &crate::sph::solver::Solver, sim: &mut Series| {
        sim.times.push(s.time);
        for (c, v) in sim.columns.iter_mut().zip(probes.sample(s)) {
            c.push(v);
        }
    };
    record(&solver, &mut sim);
    progress.start(frame_count(end, setup.fps));
    let mut t_prev = 0.0;
    let stepped = run_frames(
        &mut solver,
        setup.fps,
        end,
        |s| {
            if probes.due(t_prev, s.time) {
                record(s, &mut sim);
            }
            t_prev = s.time;
        },
        |s, t| {
            progress.update(
                (t * setup.fps).round() as usize,
                &format!("t = {t:.3} s, step {}", s.steps),
            )
        },
    );
    progress.finish();
    stepped.map_err(Error::Unstable)?;
    let volume_change = (solver.summary().total_volume - v0) / v0;
    let kind_of = |name: &str| {
        probes
            .probes
            .iter()
            .find(|p| p.name == name)
            .map(|p| p.kind)
    };
    let (exp_h, exp_p) = (spheric2_water_level(), spheric2_pressure());
    let mut levels = BTreeMap::new();
    let mut pressures = BTreeMap::new();
    for (k, name) in sim.names.iter().enumerate() {
        let (exp, kind) = match kind_of(name) {
            Some(ProbeKind::Level) => (&exp_h, ProbeKind::Level),
            _ => (&exp_p, ProbeKind::Pressure),
        };
        let Some(measured) = exp.column(name) else {
            continue;
        };
        let c = compare(&exp.times, measured, &sim.times, &sim.columns[k]);
        match kind {
            ProbeKind::Level => {
                levels.insert(
                    name.clone(),
                    LevelScore {
                        rms_m: c.rms,
                        exp_mean_m: c.exp_mean,
                        sim_mean_m: c.sim_mean,
                    },
                );
            }
            ProbeKind::Pressure => {
                pressures.insert(
                    name.clone(),
                    PressureScore {
                        rms_pa: c.rms,
                        exp_peak_pa: c.exp_peak.0,
                        sim_peak_pa: c.sim_peak.0,
                        exp_peak_t: c.exp_peak.1,
                        sim_peak_t: c.sim_peak.1,
                        exp_spikes: c.exp_spikes,
                        sim_spikes: c.sim_spikes,
                    },
                );
            }
        }
    }
    Ok(Spheric2Run {
        report: Spheric2Report {
            // As written (0.02, not the f32's 0.019999999552965164).
            spacing: format!("{dx}").parse().unwrap_or(dx as f64),
            particles,
            method: setup.params.method.name().into(),
            density_error: setup.params.correction.density_error,
            density_diffusion: setup.params.density_diffusion,
            levels,
            pressures,
            volume_change,
            wall_s: started.elapsed().as_secs_f64(),
        },
        sim,
        c: setup.params.sound_speed as f64,
        dt: setup.max_dt(),
        steps: solver.steps,
        end,
    })
}

/// Measured against simulated over the time range both cover.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Comparison {
    /// RMS of the simulation (interpolated onto the measured times) minus the measurement.
    pub rms: f64,
    /// Mean of the measurement over those times.
    pub exp_mean: f64,
    /// Mean of the interpolated simulation over those times.
    pub sim_mean: f64,
    /// Largest measured sample in the range, and its time.
    pub exp_peak: (f64, f64),
    /// Largest simulated sample in the range, and its time.
    pub sim_peak: (f64, f64),
    /// [`spikes`] of the measurement.
    pub exp_spikes: usize,
    /// [`spikes`] of the simulation.
    pub sim_spikes: usize,
}

/// Compare the measured series (`et`, `ev`) with the simulated one (`st`, `sv`); NaN where the
/// two do not overlap.
pub fn compare(et: &[f64], ev: &[f64], st: &[f64], sv: &[f64]) -> Comparison {
    let nan = f64::NAN;
    let (lo, hi) = match (et.first(), et.last(), st.first(), st.last()) {
        (Some(&a), Some(&b), Some(&c), Some(&d)) => (a.max(c), b.min(d)),
        _ => (nan, nan),
    };
    let pairs: Vec<(f64, f64)> = et
        .iter()
        .zip(ev)
        .filter(|(&t, _)| t >= lo && t <= hi)
        .filter_map(|(&t, &e)| interpolate(st, sv, t).map(|s| (e, s)))
        .collect();
    let n = pairs.len() as f64;
    let mean = |f: fn(&(f64, f64)) -> f64| pairs.iter().map(f).sum::<f64>() / n;
    let peak = |t: &[f64], v: &[f64]| {
        t.iter()
            .zip(v)
            .filter(|(&t, _)| t >= lo && t <= hi)
            .fold((nan, nan), |best, (&t, &v)| {
                if best.0.is_nan() || v > best.0 {
                    (v, t)
                } else {
                    best
                }
            })
    };
    let spikes_in_range = |t: &[f64], v: &[f64], peak: f64| {
        let (t, v): (Vec<f64>, Vec<f64>) =
            t.iter().zip(v).filter(|(&t, _)| t >= lo && t <= hi).unzip();
        spikes(&t, &v, peak)
    };
    let (exp_peak, sim_peak) = (peak(et, ev), peak(st, sv));
    Comparison {
        rms: mean(|(e, s)| (s - e) * (s - e)).sqrt(),
        exp_mean: mean(|p| p.0),
        sim_mean: mean(|p| p.1),
        exp_peak,
        sim_peak,
        exp_spikes: spikes_in_range(et, ev, exp_peak.0),
        sim_spikes: spikes_in_range(st, sv, sim_peak.0),
    }
}

/// The gauges drawn by [`write_png`]: the four levels and every other pressure sensor.
pub const PLOTTED: [&str; 8] = ["H1", "H2", "H3", "H4", "P1", "P3", "P5", "P7"];

/// Simulated against measured curves for [`PLOTTED`] up to the run's end, in a 4 × 2 grid.
pub fn write_png(path: &Path, run: &Spheric2Run) -> Result<u64> {
    let (exp_h, exp_p) = (spheric2_water_level(), spheric2_pressure());
    let end = run.end;
    crate::export::png2d::render_png(path, (1600, 800), |root| {
        let title = format!(
            "SPHERIC Test 2: {} particles, dx = {} m, {} (black: measured, red: pcsph)",
            run.report.particles, run.report.spacing, run.report.method
        );
        let root = root
            .titled(&title, ("sans-serif", 22))
            .map_err(|e| e.to_string())?;
        for (area, name) in root.split_evenly((2, 4)).iter().zip(PLOTTED) {
            let level = name.starts_with('H');
            let (exp, scale, unit) = if level {
                (&exp_h, 1.0, "m")
            } else {
                (&exp_p, 1e-3, "kPa")
            };
            let measured: Vec<(f64, f64)> = exp
                .times
                .iter()
                .zip(exp.column(name).unwrap_or(&[]))
                .filter(|(&t, _)| t <= end)
                .map(|(&t, &v)| (t, v * scale))
                .collect();
            let simulated: Vec<(f64, f64)> = run
                .sim
                .times
                .iter()
                .zip(run.sim.column(name).unwrap_or(&[]))
                .map(|(&t, &v)| (t, v * scale))
                .collect();
            let (lo, hi) = measured
                .iter()
                .chain(&simulated)
                .fold((0.0f64, 0.0f64), |(a, b), p| (a.min(p.1), b.max(p.1)));
            let pad = 0.05 * (hi - lo).max(1e-6);
            let mut chart = ChartBuilder::on(area)
                .caption(name, ("sans-serif", 18))
                .margin(8)
                .x_label_area_size(30)
                .y_label_area_size(50)
                .build_cartesian_2d(0.0..end, lo - pad..hi + pad)
                .map_err(|e| e.to_string())?;
            chart
                .configure_mesh()
                .x_desc("t (s)")
                .y_desc(unit)
                .label_style(("sans-serif", 12))
                .draw()
                .map_err(|e| e.to_string())?;
            chart
                .draw_series(LineSeries::new(measured, BLACK.stroke_width(1)))
                .map_err(|e| e.to_string())?;
            chart
                .draw_series(LineSeries::new(simulated, RED.stroke_width(2)))
                .map_err(|e| e.to_string())?;
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_scene_samples_the_sensors_half_its_spacing_off_the_box() {
        let setup = scene::parse(Path::new("scenes/spheric2.toml"), SCENE).unwrap();
        let dx = setup.params.spacing;
        for (name, _, _) in SENSORS {
            let p = setup.probes.probes.iter().find(|p| p.name == name).unwrap();
            let want = sensor_point(name, dx).unwrap();
            assert!(
                (p.point - want).length() < 1e-6,
                "{name}: {} vs {want}",
                p.point
            );
        }
        assert_eq!(setup.probes.every, 1e-3);
    }

    #[test]
    fn comparison_interpolates_the_simulation_onto_the_measured_times() {
        let et = [0.0, 1.0, 2.0, 3.0];
        let ev = [0.0, 1.0, 4.0, 1.0];
        // The simulation covers [0.5, 2.5] only; it is ev + 1 on the measured times inside.
        let st = [0.5, 1.0, 2.0, 2.5];
        let sv = [1.5, 2.0, 5.0, 3.0];
        let c = compare(&et, &ev, &st, &sv);
        assert_eq!(c.rms, 1.0);
        assert_eq!((c.exp_mean, c.sim_mean), (2.5, 3.5));
        assert_eq!(c.exp_peak, (4.0, 2.0));
        assert_eq!(c.sim_peak, (5.0, 2.0));
    }

    #[test]
    fn one_impact_is_one_spike_and_ringing_is_counted() {
        let t: Vec<f64> = (0..400).map(|k| k as f64 * 1e-3).collect();
        // One pulse at 0.1 s, decaying: one rise above half its peak.
        let pulse: Vec<f64> = t
            .iter()
            .map(|&t| {
                if t < 0.1 {
                    0.0
                } else {
                    10.0 * (-(t - 0.1) / 0.02).exp()
                }
            })
            .collect();
        assert_eq!(spikes(&t, &pulse, 10.0), 1);
        // The same pulse ringing at 50 Hz with a slow decay: at 0.1, 0.12, ... a rise above 5
        // every 0.02 s while the envelope 10 e^{-(t-0.1)/0.1} stays above 5 (to 0.169 s).
        let ringing: Vec<f64> = t
            .iter()
            .map(|&t| {
                let s = t - 0.1;
                if s < 0.0 {
                    0.0
                } else {
                    10.0 * (-s / 0.1).exp() * (2.0 * std::f64::consts::PI * 50.0 * s).cos()
                }
            })
            .collect();
        assert_eq!(spikes(&t, &ringing, 10.0), 4);
        // A later rise beyond the window is another event, not ringing.
        let mut two = pulse.clone();
        two[390] = 9.0;
        assert_eq!(spikes(&t, &two, 10.0), 1);
        assert_eq!(spikes(&t, &[0.0; 400], 10.0), 0);
    }
}
