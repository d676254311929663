//! `pcsph sweep SCENE`: speed against accuracy over a grid of methods and settings.

use std::path::PathBuf;

use clap::Args;

use crate::sph::params::{Eos, Method};
use crate::validate::sweep::{self, SweepSpec};

/// Arguments of `pcsph sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// Scene file.
    pub scene: PathBuf,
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

/// Run the sweep and write its CSV and charts.
pub fn run(a: &SweepArgs) -> crate::Result<()> {
    let setup = crate::scene::load(&a.scene)?;
    let spec = spec(a)?;
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out/sweep").join(&setup.name));
    let rows = sweep::run(&setup, &spec, |k, n, r| {
        eprintln!(
            "[{k}/{n}] {:<34} {:<9} {}",
            r.config.label(),
            r.status,
            r.failed_check.clone().unwrap_or_default()
        );
    })?;
    sweep::write(&out, &setup, &rows)?;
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
