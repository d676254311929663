//! `pcsph sweep SCENE`: speed against accuracy over a grid of methods and settings, in one
//! process or as independent cells (`--plan`, `--cell K`, `--merge`) for a workflow engine.

use std::path::PathBuf;

use clap::Args;

use crate::sph::params::{Eos, Method};
use crate::validate::sweep::{self, SweepSpec};
use crate::validate::sweep_cells;

/// Arguments of `pcsph sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// Scene file (not with --merge).
    #[arg(required_unless_present = "merge", conflicts_with = "merge")]
    pub scene: Option<PathBuf>,
    /// Methods, comma separated (wcsph, bao2009, iisph).
    #[arg(long, value_delimiter = ',', default_values = ["wcsph", "bao2009", "iisph"])]
    pub methods: Vec<String>,
    /// Speeds of sound (m/s), comma separated (not used by iisph).
    #[arg(long = "c", value_delimiter = ',', default_values_t = vec![10.0f32, 20.0, 30.0, 60.0])]
    pub c: Vec<f32>,
    /// Time steps (s), comma separated.
    #[arg(long, value_delimiter = ',', default_values_t = vec![1e-4f64, 2e-4, 4e-4])]
    pub dt: Vec<f64>,
    /// Correction iterations (bao2009), comma separated.
    #[arg(long, value_delimiter = ',', default_values_t = vec![5u32])]
    pub iterations: Vec<u32>,
    /// Equations of state (ideal_gas, tait), comma separated.
    #[arg(long, value_delimiter = ',', default_values = ["ideal_gas"])]
    pub eos: Vec<String>,
    /// Particle spacing override (m).
    #[arg(long)]
    pub spacing: Option<f32>,
    /// End time override (s).
    #[arg(long)]
    pub until: Option<f64>,
    /// Output directory (default out/sweep/<scene name>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Runs in parallel (default: the number of cores); each run uses one thread.
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Print the list of cells (index, configuration, steps) instead of running; with --out
    /// also write it to DIR/plan.json.
    #[arg(long, conflicts_with_all = ["cell", "merge"])]
    pub plan: bool,
    /// With --plan: print the plan as JSON.
    #[arg(long, requires = "plan")]
    pub json: bool,
    /// Run only cell K of the plan and write DIR/cells/cell_K.json (needs --out).
    #[arg(long, value_name = "K", requires = "out", conflicts_with = "merge")]
    pub cell: Option<usize>,
    /// Merge the cells in these sweep directories (or cell files) into --out's sweep.csv and
    /// charts.
    #[arg(long, value_name = "DIR", num_args = 1.., requires = "out")]
    pub merge: Vec<PathBuf>,
}

fn bad(flag: &str, v: &str, fix: &str) -> crate::Error {
    crate::Error::input(flag, "", format!("unknown value '{v}'"), fix)
}

/// Parse the arguments into a [`SweepSpec`].
pub fn spec(a: &SweepArgs) -> crate::Result<SweepSpec> {
    let methods = a
        .methods
        .iter()
        .map(|m| match m.trim() {
            "wcsph" => Ok(Method::Wcsph),
            "bao2009" => Ok(Method::Bao2009),
            "iisph" => Ok(Method::Iisph),
            v => Err(bad("--methods", v, "use wcsph, bao2009 and/or iisph")),
        })
        .collect::<crate::Result<Vec<_>>>()?;
    let eos = a
        .eos
        .iter()
        .map(|e| match e.trim() {
            "ideal_gas" => Ok(Eos::IdealGas),
            "tait" => Ok(Eos::Tait),
            v => Err(bad("--eos", v, "use ideal_gas and/or tait")),
        })
        .collect::<crate::Result<Vec<_>>>()?;
    for (flag, ok) in [
        ("--c", a.c.iter().all(|c| *c > 0.0 && c.is_finite())),
        ("--dt", a.dt.iter().all(|d| *d > 0.0 && d.is_finite())),
        (
            "--spacing",
            a.spacing.is_none_or(|d| d > 0.0 && d.is_finite()),
        ),
        ("--until", a.until.is_none_or(|d| d > 0.0 && d.is_finite())),
        ("--jobs", a.jobs.is_none_or(|j| j > 0)),
    ] {
        if !ok {
            return Err(crate::Error::input(
                flag,
                "",
                "must be positive",
                "give positive values",
            ));
        }
    }
    Ok(SweepSpec {
        methods,
        eos,
        c: a.c.clone(),
        dt: a.dt.clone(),
        iterations: a.iterations.clone(),
        spacing: a.spacing,
        until: a.until,
        jobs: a.jobs.unwrap_or_else(|| {
            std::thread::available_parallelism()
                .map(|n| n.get())
                .unwrap_or(1)
        }),
    })
}

fn print_row(k: usize, n: usize, r: &sweep::SweepRow) {
    eprintln!(
        "[{k}/{n}] {:<34} {:<9} {}",
        r.config.label(),
        r.status,
        r.failed_check.clone().unwrap_or_default()
    );
}

fn print_plan(plan: &sweep_cells::Plan, json: bool, out: Option<&PathBuf>) -> crate::Result<()> {
    let text = serde_json::to_string_pretty(plan).expect("a plan serialises") + "\n";
    if let Some(dir) = out {
        std::fs::create_dir_all(dir).map_err(|e| crate::Error::io(dir, e))?;
        let p = dir.join("plan.json");
        std::fs::write(&p, &text).map_err(|e| crate::Error::io(&p, e))?;
    }
    if json {
        print!("{text}");
        return Ok(());
    }
    println!(
        "{}: {} cells, {} particles at {} m, to {} s",
        plan.scene,
        plan.cells.len(),
        plan.particles,
        plan.spacing,
        plan.until
    );
    for c in &plan.cells {
        println!("  {:>4}  {:<34} {:>8} steps", c.index, c.label, c.steps);
    }
    Ok(())
}

/// Run the sweep (or its plan, one cell, or the merge) and write its CSV and charts.
pub fn run(a: &SweepArgs) -> crate::Result<()> {
    if !a.merge.is_empty() {
        let out = a.out.as_ref().expect("clap requires --out");
        let m = sweep_cells::merge(&a.merge, out)?;
        println!("{} cells merged -> {}", m.rows.len(), out.display());
        return Ok(());
    }
    let scene = a.scene.as_ref().expect("clap requires SCENE");
    let setup = crate::scene::load(scene)?;
    let spec = spec(a)?;
    if a.plan {
        return print_plan(&sweep_cells::plan(&setup, &spec)?, a.json, a.out.as_ref());
    }
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out/sweep").join(&setup.name));
    if let Some(k) = a.cell {
        let cfgs = sweep::configs(&spec);
        let Some(cfg) = cfgs.get(k).copied() else {
            return Err(crate::Error::input(
                "--cell",
                "",
                format!("cell {k} is not in the plan (0..{})", cfgs.len()),
                "give an index listed by `pcsph sweep SCENE ... --plan`",
            ));
        };
        let base = sweep::sweep_setup(&setup, &spec)?;
        let row = sweep::run_cell(&base, cfg, spec.until);
        print_row(k, cfgs.len(), &row);
        sweep_cells::write_cell(&out, &setup, &spec, k, &row)?;
        println!(
            "cell {k} -> {}",
            out.join(sweep_cells::cell_file(k)).display()
        );
        return Ok(());
    }
    sweep_cells::clear_cells(&out)?;
    let written = std::sync::Mutex::new(Ok(()));
    sweep::run(&setup, &spec, |d, n, k, r| {
        print_row(d, n, r);
        let res = sweep_cells::write_cell(&out, &setup, &spec, k, r);
        let mut w = written.lock().expect("no worker panicked");
        if w.is_ok() {
            *w = res;
        }
    })?;
    written.into_inner().expect("no worker panicked")?;
    let rows = sweep_cells::merge(std::slice::from_ref(&out), &out)?.rows;
    println!(
        "{} runs ({} completed, {} failed, {} rejected) -> {}",
        rows.len(),
        rows.iter().filter(|r| r.status == "completed").count(),
        rows.iter().filter(|r| r.status == "failed").count(),
        rows.iter().filter(|r| r.status == "rejected").count(),
        out.display()
    );
    Ok(())
}
