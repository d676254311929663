//! `pcsph sweep`: run a scene over a grid of methods, equations of state, speeds of sound, time
//! steps and correction iterations, measure cost and accuracy, and chart them.
//!
//! Per configuration the scene is changed only in `method`, `eos`, `c`, `dt` (fixed) and
//! `solver.correction.iterations`; the artificial viscosity α is rescaled by c_scene/c so
//! that the effective viscosity α h c/(2(d+2)) is the same in every run (only the pressure
//! treatment differs). `c`, `eos` and `iterations` do not apply to `iisph` (its settings come
//! from `[solver.iisph]`; cells left empty), `iterations` does not apply to `wcsph`.
//!
//! Measures (empty cells where they do not apply, and for runs that did not complete):
//! * `max_density_error`: max over steps and particles of |ρ/ρ0 − 1`;
//! * `mean_density_error`: mean over frames of the particle mean of |ρ/ρ0 − 1|;
//! * `volume_drift`: (V_end − V_0)/V_0, V = Σ m/ρ;
//! * `hydrostatic_error` (`[validate] kind = "hydrostatic"`): mean |p̄ − ρ0 g (H − z̄)|/(ρ0 g H)
//!   over particles deeper than H/5, p̄, z̄ averaged over the steps of the last quarter of the run;
//! * `front_error` (`kind = "dambreak"`): RMS of the surge front Z/a minus Martin & Moyce's;
//! * `pressure_noise`: mean over frames from t = 0.1 s of RMS(p − Shepard mean)/(ρ0 g H), H the
//!   height of the first water block;
//! * `cpu_s_per_sim_s`: CPU seconds of the run's thread per simulated second (the charted
//!   cost; the wall time depends on the machine's load);
//! * `mean_iterations`: correction iterations (`bao2009`) or Jacobi sweeps (`iisph`) per step.
//!
//! Status: `completed`; `failed` (the stability guard stopped it, or the kinetic energy grew
//! without a physical source: `failed_check`, `failed_time`); `rejected` (the scene check
//! refused the configuration at load, e.g. the κ bound of the correction loop).
//! `failure_class` (`super::failure`): `blow_up`, `kappa_refused` or `accuracy_limit` (the
//! density guard, or with [`CellChecks::accuracy`] a completed run beyond a limit, named in
//! `failed_check`); empty for a usable run. Runs go on `jobs` worker threads, each run on its
//! own one-thread pool, so results do not depend on `jobs` (only the wall times do).

use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::dambreak::FrontProbe;
use super::failure::{AccuracyLimits, EnergyBudget, FailureClass};
use super::measure::PressureAverage;
use super::measure::{pressure_noise, run_frames_checked};
use crate::error::{Error, Result};
use crate::export::sweep_png::{self, CostPoint, MapCell, MapPanel};
use crate::pipeline::build_solver;
use crate::scene::{Setup, ValidateKind};
use crate::sph::params::{Eos, Method, TimeStep};
use crate::sph::solver::det_sum;

/// The CSV header (the documented columns, in order).
pub const CSV_HEADER: &str = "method,eos,c,dt,iterations,particles,steps,wall_s_per_sim_s,status,failed_check,failed_time,max_density_error,mean_density_error,volume_drift,hydrostatic_error,front_error,pressure_noise,mean_iterations,cpu_s_per_sim_s,failure_class,density_error,density_diffusion";

/// CPU seconds of the calling thread (Linux `/proc/thread-self/stat`, 10 ms ticks); None
/// elsewhere.
pub fn thread_cpu_seconds() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/thread-self/stat").ok()?;
    let rest = &s[s.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

/// The grid to run. Serialised (without `jobs`) into every cell file, so that a merge only
/// joins cells of one grid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepSpec {
    /// Methods.
    pub methods: Vec<Method>,
    /// Equations of state (WCSPH and bao2009).
    pub eos: Vec<Eos>,
    /// Speeds of sound (m/s).
    pub c: Vec<f32>,
    /// Time steps (s).
    pub dt: Vec<f64>,
    /// Correction iterations (bao2009).
    pub iterations: Vec<u32>,
    /// `[solver.correction] density_error` β values (bao2009); empty: the scene's.
    #[serde(default)]
    pub density_error: Vec<f32>,
    /// `[physics] density_diffusion` δ values (every method); empty: the scene's.
    #[serde(default)]
    pub density_diffusion: Vec<f32>,
    /// Spacing override.
    pub spacing: Option<f32>,
    /// End time override.
    pub until: Option<f64>,
    /// Parallel runs.
    #[serde(skip, default = "one_job")]
    pub jobs: usize,
}

/// The default of a spec's skipped `jobs`.
pub fn one_job() -> usize {
    1
}

/// One configuration (None: does not apply to the method).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Config {
    /// Method.
    pub method: Method,
    /// Equation of state.
    pub eos: Option<Eos>,
    /// Speed of sound.
    pub c: Option<f32>,
    /// Time step.
    pub dt: f64,
    /// Correction iterations.
    pub iterations: Option<u32>,
    /// `[solver.correction] density_error` β (bao2009; None: the scene's).
    #[serde(default)]
    pub density_error: Option<f32>,
    /// `[physics] density_diffusion` δ (None: the scene's).
    #[serde(default)]
    pub density_diffusion: Option<f32>,
}

/// One row of `sweep.csv`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepRow {
    /// The configuration.
    pub config: Config,
    /// Particles.
    pub particles: usize,
    /// Steps taken.
    pub steps: u64,
    /// Wall seconds per simulated second.
    pub wall_s_per_sim_s: Option<f64>,
    /// CPU seconds (of the run's one thread) per simulated second: the cost charted, as it
    /// does not depend on what else the machine runs.
    pub cpu_s_per_sim_s: Option<f64>,
    /// `completed`, `failed` or `rejected`.
    pub status: String,
    /// The failed check (or `rejected`'s scene key).
    pub failed_check: Option<String>,
    /// Simulated time of the failure.
    pub failed_time: Option<f64>,
    /// The diagnostic or error message.
    pub message: Option<String>,
    /// See the module documentation.
    pub max_density_error: Option<f64>,
    /// See the module documentation.
    pub mean_density_error: Option<f64>,
    /// See the module documentation.
    pub volume_drift: Option<f64>,
    /// See the module documentation.
    pub hydrostatic_error: Option<f64>,
    /// See the module documentation.
    pub front_error: Option<f64>,
    /// See the module documentation.
    pub pressure_noise: Option<f64>,
    /// See the module documentation.
    pub mean_iterations: Option<f64>,
    /// `blow_up`, `kappa_refused` or `accuracy_limit` (see the module documentation).
    #[serde(default)]
    pub failure_class: Option<String>,
}

/// What a cell checks besides the configuration's own guard.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct CellChecks {
    /// Run configurations the κ bound refuses at load (to measure where they really fail).
    pub skip_kappa_check: bool,
    /// Limits a completed run must meet (`accuracy_limit` otherwise).
    pub accuracy: AccuracyLimits,
}

/// The CSV name of an equation of state.
pub fn eos_name(e: Eos) -> &'static str {
    match e {
        Eos::IdealGas => "ideal_gas",
        Eos::Tait => "tait",
    }
}

impl Config {
    /// Short label, e.g. `bao2009 c30 dt2e-4 k5`.
    pub fn label(&self) -> String {
        let mut s = self.method.name().to_string();
        if let Some(e) = self.eos.filter(|e| *e == Eos::Tait) {
            s += &format!(" {}", eos_name(e));
        }
        if let Some(c) = self.c {
            s += &format!(" c{c}");
        }
        s += &format!(" dt{:.0e}", self.dt);
        if let Some(k) = self.iterations {
            s += &format!(" k{k}");
        }
        s + &self.density_suffix()
    }

    /// The chart series: the method, with its density options when the grid sets them
    /// (`bao2009 β1 δ0.1`).
    pub fn series(&self) -> String {
        self.method.name().to_string() + &self.density_suffix()
    }

    fn density_suffix(&self) -> String {
        let mut s = String::new();
        if let Some(b) = self.density_error {
            s += &format!(" β{b}");
        }
        if let Some(d) = self.density_diffusion {
            s += &format!(" δ{d}");
        }
        s
    }
}

/// `values` as options, or one `None` (the scene's value) when empty.
fn axis(values: &[f32]) -> Vec<Option<f32>> {
    if values.is_empty() {
        vec![None]
    } else {
        values.iter().map(|&v| Some(v)).collect()
    }
}

/// The configurations of a grid, in CSV order.
pub fn configs(spec: &SweepSpec) -> Vec<Config> {
    let mut out = Vec::new();
    for &method in &spec.methods {
        let betas = if method == Method::Bao2009 {
            axis(&spec.density_error)
        } else {
            vec![None]
        };
        let mut push = |base: Config| {
            for &density_diffusion in &axis(&spec.density_diffusion) {
                for &density_error in &betas {
                    out.push(Config {
                        density_error,
                        density_diffusion,
                        ..base
                    });
                }
            }
        };
        if method == Method::Iisph {
            for &dt in &spec.dt {
                push(Config {
                    method,
                    eos: None,
                    c: None,
                    dt,
                    iterations: None,
                    density_error: None,
                    density_diffusion: None,
                });
            }
            continue;
        }
        for &eos in &spec.eos {
            for &c in &spec.c {
                for &dt in &spec.dt {
                    let its: Vec<Option<u32>> = if method == Method::Bao2009 {
                        spec.iterations.iter().map(|&k| Some(k)).collect()
                    } else {
                        vec![None]
                    };
                    for iterations in its {
                        push(Config {
                            method,
                            eos: Some(eos),
                            c: Some(c),
                            dt,
                            iterations,
                            density_error: None,
                            density_diffusion: None,
                        });
                    }
                }
            }
        }
    }
    out
}

/// The scene changed to `cfg` (see the module documentation); fails as the scene check does.
pub fn configure(setup: &Setup, cfg: &Config) -> Result<Setup> {
    configure_checked(setup, cfg, true)
}

/// [`configure`]; with `kappa_check` false the κ bound is not applied (the capillary bound
/// still is).
pub fn configure_checked(setup: &Setup, cfg: &Config, kappa_check: bool) -> Result<Setup> {
    let mut s = setup.with_density_options(cfg.density_error, cfg.density_diffusion);
    let p = &mut s.params;
    if let Some(c) = cfg.c {
        p.artificial_viscosity *= p.sound_speed / c;
        p.sound_speed = c;
    }
    if let Some(e) = cfg.eos {
        p.eos = e;
    }
    p.time_step = TimeStep::Fixed { dt: cfg.dt };
    if let Some(k) = cfg.iterations {
        p.correction.iterations = k;
    }
    if kappa_check {
        return s.with_method(cfg.method);
    }
    let s = s.with_method_unchecked(cfg.method);
    s.check_capillary_stability()?;
    Ok(s)
}

/// Is `cfg` refused by the κ bound of the correction loop (rather than another load check)?
fn kappa_refuses(setup: &Setup, cfg: &Config) -> bool {
    configure_checked(setup, cfg, false).is_ok_and(|s| s.check_correction_stability().is_err())
}

fn empty_row(cfg: Config, status: &str) -> SweepRow {
    SweepRow {
        config: cfg,
        particles: 0,
        steps: 0,
        wall_s_per_sim_s: None,
        cpu_s_per_sim_s: None,
        status: status.into(),
        failed_check: None,
        failed_time: None,
        message: None,
        max_density_error: None,
        mean_density_error: None,
        volume_drift: None,
        hydrostatic_error: None,
        front_error: None,
        pressure_noise: None,
        mean_iterations: None,
        failure_class: None,
    }
}

/// Run one configuration (never fails: failures become the row's status).
pub fn run_config(setup: &Setup, cfg: Config, until: Option<f64>) -> SweepRow {
    run_config_with(setup, cfg, until, &CellChecks::default())
}

/// [`run_config`] with `checks`.
pub fn run_config_with(
    setup: &Setup,
    cfg: Config,
    until: Option<f64>,
    checks: &CellChecks,
) -> SweepRow {
    let rejected = |e: Error, kappa: bool| {
        let mut r = empty_row(cfg, "rejected");
        r.failed_check = Some("load".into());
        r.message = Some(e.to_string());
        r.failure_class = kappa.then(|| FailureClass::KappaRefused.name().to_string());
        r
    };
    let s = match configure_checked(setup, &cfg, !checks.skip_kappa_check) {
        Ok(s) => s,
        Err(e) => {
            let kappa = !checks.skip_kappa_check && kappa_refuses(setup, &cfg);
            return rejected(e, kappa);
        }
    };
    let mut row = match measure(&s, cfg, until) {
        Ok(r) => r,
        Err(e) => return rejected(e, false),
    };
    if row.status == "completed" {
        if let Some(limit) = checks
            .accuracy
            .exceeded(row.max_density_error, row.volume_drift)
        {
            row.failed_check = Some(limit.into());
            row.failure_class = Some(FailureClass::AccuracyLimit.name().into());
        }
    }
    row
}

fn measure(s: &Setup, cfg: Config, until: Option<f64>) -> Result<SweepRow> {
    let end = until.unwrap_or(s.end);
    let mut solver = build_solver(s)?;
    let rho0 = s.params.rest_density as f64;
    let n = solver.particles.len();
    let v0 = solver.summary().total_volume;
    let kind = s.validate;
    let mut probe = match kind {
        ValidateKind::Dambreak => Some(FrontProbe::new(s)?),
        _ => None,
    };
    let first = s
        .fluids
        .first()
        .expect("a validated scene has a fluid block");
    let up = s.params.up_axis();
    let (top, depth) = (first.max[up] as f64, (first.max[up] - first.min[up]) as f64);
    let g = 9.81f64;
    let mut profile = PressureAverage::new(solver.particles.len(), up);
    let (mut max_de, mut mean_de, mut frames) = (0.0f64, 0.0f64, 0usize);
    let mut noise = Vec::new();
    let energy = EnergyBudget::new(&solver);
    let started = Instant::now();
    let cpu0 = thread_cpu_seconds();
    let res = run_frames_checked(
        &mut solver,
        s.fps,
        end,
        |sv| {
            max_de = max_de.max(sv.extremes().0);
            if kind == ValidateKind::Hydrostatic && sv.time >= 0.75 * end {
                profile.add(sv);
            }
            energy.check(sv)
        },
        |sv, t| {
            let ps = &sv.particles;
            mean_de += det_sum(ps.len(), |i| (ps.rho[i] as f64 / rho0 - 1.0).abs())
                / ps.len().max(1) as f64;
            frames += 1;
            match probe.as_mut() {
                Some(p) => p.frame(sv, t),
                None if t >= 0.1 => noise.push(pressure_noise(sv, rho0 * g * depth)),
                None => {}
            }
        },
    );
    let wall = started.elapsed().as_secs_f64();
    let mut row = empty_row(cfg, "completed");
    row.particles = n;
    row.steps = solver.steps;
    row.wall_s_per_sim_s = (solver.time > 0.0).then(|| wall / solver.time);
    row.cpu_s_per_sim_s = cpu0
        .zip(thread_cpu_seconds())
        .filter(|_| solver.time > 0.0)
        .map(|(a, b)| (b - a) / solver.time);
    row.mean_iterations = match cfg.method {
        Method::Wcsph => None,
        _ => Some(solver.stages.mean_iterations()),
    };
    if let Err(d) = res {
        row.status = "failed".into();
        row.failed_check = Some(d.check.to_string());
        row.failed_time = Some(d.time);
        row.message = Some(d.message.clone());
        row.failure_class = Some(FailureClass::of_check(&d.check).name().into());
        return Ok(row);
    }
    row.max_density_error = Some(max_de);
    row.mean_density_error = Some(mean_de / frames.max(1) as f64);
    row.volume_drift = Some((solver.summary().total_volume - v0) / v0);
    match kind {
        ValidateKind::Hydrostatic => {
            row.hydrostatic_error = (profile.samples() > 0).then(|| {
                profile
                    .hydrostatic_error(top, rho0, g, rho0 * g * depth, 0.2 * depth)
                    .0
            });
        }
        ValidateKind::Dambreak => {
            let p = probe.as_ref().expect("probe exists for dam breaks");
            row.front_error = Some(p.front_rms_error()).filter(|e| e.is_finite());
        }
        ValidateKind::None => {}
    }
    row.pressure_noise = Some(match &probe {
        Some(p) => p.pressure_noise(),
        None => noise.iter().sum::<f64>() / noise.len().max(1) as f64,
    });
    Ok(row)
}

/// The scene as every configuration of the grid starts from: the spacing override applied.
pub fn sweep_setup(setup: &Setup, spec: &SweepSpec) -> Result<Setup> {
    match spec.spacing {
        Some(dx) => {
            let mut s = setup.clone();
            // The κ check is per configuration; only the spacing changes here.
            s.params.method = Method::Wcsph;
            let mut s = s.with_spacing(dx)?;
            s.params.method = setup.params.method;
            Ok(s)
        }
        None => Ok(setup.clone()),
    }
}

/// Run one configuration of `setup` (from [`sweep_setup`]) on its own one-thread pool, as
/// every cell of a sweep runs: its CPU time is then the calling thread's, and its results do
/// not depend on how many cells run beside it or where.
pub fn run_cell(setup: &Setup, cfg: Config, until: Option<f64>) -> SweepRow {
    on_one_thread(|| run_config(setup, cfg, until))
}

/// Run `f` on its own one-thread pool (see [`run_cell`]).
pub fn on_one_thread<T: Send>(f: impl FnOnce() -> T + Send) -> T {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a one-thread pool");
    pool.install(f)
}

/// Run the whole grid on `spec.jobs` workers (rows in [`configs`] order). `progress` is called
/// after each run with (done, total, cell index, row).
pub fn run(
    setup: &Setup,
    spec: &SweepSpec,
    progress: impl Fn(usize, usize, usize, &SweepRow) + Sync,
) -> Result<Vec<SweepRow>> {
    let setup = sweep_setup(setup, spec)?;
    let cfgs = configs(spec);
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let rows: Mutex<Vec<Option<SweepRow>>> = Mutex::new(vec![None; cfgs.len()]);
    let jobs = spec.jobs.clamp(1, cfgs.len().max(1));
    std::thread::scope(|scope| {
        for _ in 0..jobs {
            scope.spawn(|| loop {
                let k = next.fetch_add(1, Ordering::SeqCst);
                if k >= cfgs.len() {
                    break;
                }
                let row = run_cell(&setup, cfgs[k], spec.until);
                let d = done.fetch_add(1, Ordering::SeqCst) + 1;
                progress(d, cfgs.len(), k, &row);
                rows.lock().expect("no worker panicked")[k] = Some(row);
            });
        }
    });
    Ok(rows
        .into_inner()
        .expect("no worker panicked")
        .into_iter()
        .map(|r| r.expect("every configuration ran"))
        .collect())
}

fn cell<T: std::fmt::Display>(v: Option<T>) -> String {
    v.map(|x| x.to_string()).unwrap_or_default()
}

fn cell_e(v: Option<f64>) -> String {
    v.map(|x| format!("{x:.5e}")).unwrap_or_default()
}

/// The CSV text of `rows` (header [`CSV_HEADER`]).
pub fn csv(rows: &[SweepRow]) -> String {
    let mut out = String::from(CSV_HEADER);
    out.push('\n');
    for r in rows {
        let c = &r.config;
        let fields = [
            c.method.name().to_string(),
            cell(c.eos.map(eos_name)),
            cell(c.c),
            format!("{:e}", c.dt),
            cell(c.iterations),
            r.particles.to_string(),
            r.steps.to_string(),
            r.wall_s_per_sim_s
                .map(|x| format!("{x:.4}"))
                .unwrap_or_default(),
            r.status.clone(),
            cell(r.failed_check.clone()),
            r.failed_time.map(|x| format!("{x:.4}")).unwrap_or_default(),
            cell_e(r.max_density_error),
            cell_e(r.mean_density_error),
            cell_e(r.volume_drift),
            cell_e(r.hydrostatic_error),
            cell_e(r.front_error),
            cell_e(r.pressure_noise),
            r.mean_iterations
                .map(|x| format!("{x:.2}"))
                .unwrap_or_default(),
            r.cpu_s_per_sim_s
                .map(|x| format!("{x:.4}"))
                .unwrap_or_default(),
            cell(r.failure_class.clone()),
            cell(c.density_error),
            cell(c.density_diffusion),
        ];
        out += &fields.join(",");
        out.push('\n');
    }
    out
}

/// The error measures a scene kind can chart, primary first: (CSV column, axis label, value).
#[allow(clippy::type_complexity)]
pub fn error_measures(
    kind: ValidateKind,
) -> Vec<(&'static str, &'static str, fn(&SweepRow) -> Option<f64>)> {
    let mut v: Vec<(&'static str, &'static str, fn(&SweepRow) -> Option<f64>)> = Vec::new();
    match kind {
        ValidateKind::Dambreak => v.push((
            "front_error",
            "surge-front RMS error vs Martin & Moyce (Z/a)",
            |r| r.front_error,
        )),
        ValidateKind::Hydrostatic => v.push((
            "hydrostatic_error",
            "hydrostatic pressure error / (ρ0 g H)",
            |r| r.hydrostatic_error,
        )),
        ValidateKind::None => {}
    }
    v.push(("max_density_error", "max |ρ/ρ0 − 1|", |r| {
        r.max_density_error
    }));
    v.push(("pressure_noise", "pressure noise / (ρ0 g H)", |r| {
        r.pressure_noise
    }));
    v
}

/// The chart of the `k`-th error measure: `pareto.png` for the primary one.
fn pareto_file(k: usize, col: &str) -> String {
    match k {
        0 => "pareto.png".to_string(),
        _ => format!("pareto_{col}.png"),
    }
}

/// The files [`write`] writes for a scene kind and the methods of a grid.
pub fn output_files(kind: ValidateKind, methods: &[Method]) -> Vec<String> {
    let mut files = vec!["sweep.csv".to_string()];
    for (k, (col, _, _)) in error_measures(kind).into_iter().enumerate() {
        files.push(pareto_file(k, col));
    }
    let mut seen: Vec<Method> = Vec::new();
    for m in methods {
        if !seen.contains(m) {
            seen.push(*m);
            files.push(format!("stability_{}.png", m.name()));
        }
    }
    files
}

/// Write `sweep.csv`, `pareto.png` (primary error measure), `pareto_<measure>.png` (the
/// others) and `stability_<method>.png` into `dir`; `name` and `kind` are the scene's.
pub fn write(dir: &Path, name: &str, kind: ValidateKind, rows: &[SweepRow]) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let p = dir.join("sweep.csv");
    std::fs::write(&p, csv(rows)).map_err(|e| Error::io(&p, e))?;
    for (k, (col, label, get)) in error_measures(kind).into_iter().enumerate() {
        let pts: Vec<CostPoint> = rows
            .iter()
            .filter(|r| r.status == "completed")
            .filter_map(|r| {
                Some(CostPoint {
                    cost: r.cpu_s_per_sim_s.or(r.wall_s_per_sim_s)?,
                    error: get(r)?,
                    series: r.config.series(),
                    label: r.config.label(),
                })
            })
            .collect();
        sweep_png::write_pareto_png(
            &dir.join(pareto_file(k, col)),
            &format!("{name}: cost against {col}"),
            "cost: CPU seconds (one thread) per simulated second",
            label,
            &pts,
        )?;
    }
    let mut methods: Vec<Method> = rows.iter().map(|r| r.config.method).collect();
    methods.dedup();
    for m in methods {
        let mine: Vec<&SweepRow> = rows.iter().filter(|r| r.config.method == m).collect();
        let mut cs: Vec<Option<f32>> = mine.iter().map(|r| r.config.c).collect();
        cs.sort_by(|a, b| a.partial_cmp(b).expect("finite c"));
        cs.dedup();
        let mut dts: Vec<f64> = mine.iter().map(|r| r.config.dt).collect();
        dts.sort_by(f64::total_cmp);
        dts.dedup();
        let mut panels_key: Vec<(Option<Eos>, Option<u32>)> = mine
            .iter()
            .map(|r| (r.config.eos, r.config.iterations))
            .collect();
        panels_key.dedup();
        let mut keys: Vec<(Option<Eos>, Option<u32>)> = Vec::new();
        for k in panels_key {
            if !keys.contains(&k) {
                keys.push(k);
            }
        }
        let panels: Vec<MapPanel> = keys
            .iter()
            .map(|&(e, it)| MapPanel {
                title: format!(
                    "{}{}{}",
                    m.name(),
                    e.map(|e| format!(", {}", eos_name(e))).unwrap_or_default(),
                    it.map(|k| format!(", {k} iterations")).unwrap_or_default()
                ),
                cols: cs
                    .iter()
                    .map(|c| c.map(|c| format!("{c}")).unwrap_or_else(|| "n/a".into()))
                    .collect(),
                rows: dts.iter().map(|d| format!("{d:.0e}")).collect(),
                cells: mine
                    .iter()
                    .filter(|r| r.config.eos == e && r.config.iterations == it)
                    .map(|r| MapCell {
                        col: cs.iter().position(|c| *c == r.config.c).unwrap_or(0),
                        row: dts.iter().position(|d| *d == r.config.dt).unwrap_or(0),
                        status: r.status.clone(),
                        text: match r.status.as_str() {
                            "completed" => format!(
                                "stable\nmax dρ {:.3}",
                                r.max_density_error.unwrap_or(f64::NAN)
                            ),
                            "failed" => format!(
                                "{}\n{}\nt = {:.3} s",
                                r.failure_class.clone().unwrap_or_default(),
                                r.failed_check.clone().unwrap_or_default(),
                                r.failed_time.unwrap_or(f64::NAN)
                            ),
                            _ => {
                                format!("rejected\n{}", r.failure_class.clone().unwrap_or_default())
                            }
                        },
                    })
                    .collect(),
            })
            .collect();
        sweep_png::write_stability_png(
            &dir.join(format!("stability_{}.png", m.name())),
            &format!("{name}: {} stability over (c, dt)", m.name()),
            &panels,
        )?;
    }
    Ok(())
}
