//! `pcsph scene from-dem | cost | preview`.

use std::path::PathBuf;

use clap::{Args, Subcommand};

use pcsph::workflow::cost::{self, CostOptions};
use pcsph::workflow::from_dem::{self, numbers, FromDem, Water};
use pcsph::{Error, Result};

/// Arguments of `pcsph scene`.
#[derive(Debug, Args)]
pub struct SceneArgs {
    /// What to do.
    #[command(subcommand)]
    pub cmd: SceneCmd,
}

/// `pcsph scene` subcommands.
#[derive(Debug, Subcommand)]
pub enum SceneCmd {
    /// Write a complete, commented scene from a DEM and a water body, and print its cost.
    FromDem(Box<FromDemArgs>),
    /// Estimate a scene's particle count, memory and run time from a short measured probe.
    Cost(CostArgs),
    /// Draw a top-down picture of a scene: terrain, water and domain.
    Preview(PreviewArgs),
}

/// Arguments of `pcsph scene from-dem`.
#[derive(Debug, Args)]
pub struct FromDemArgs {
    /// DEM file (.asc, .hgt, .tif, .png).
    pub dem: PathBuf,
    /// Scene file to write (e.g. scenes/NAME.toml).
    #[arg(long)]
    pub out: PathBuf,
    /// Scene name (default: the file stem).
    #[arg(long)]
    pub name: Option<String>,
    /// Crop window in metres from the DEM's south-west sample: `X0,Y0,X1,Y1`.
    #[arg(long, value_name = "X0,Y0,X1,Y1")]
    pub crop: Option<String>,
    /// Terrain size in scene metres: `SXxSY` (default: longer side 10 m).
    #[arg(long, value_name = "SXxSY")]
    pub fit: Option<String>,
    /// Particle spacing in metres (default: an eighth of the water depth).
    #[arg(long, value_name = "DX")]
    pub spacing: Option<f64>,
    /// The water body: `box:X0,Y0,Z0,X1,Y1,Z1`, `fill-below:Z` or
    /// `inflow:X0,Y0,X1,Y1,DEPTH` (scene metres; lowest terrain point at z = 0).
    #[arg(long)]
    pub water: String,
    /// Initial water velocity `VX,VY,VZ` (m/s).
    #[arg(long, value_name = "VX,VY,VZ", allow_hyphen_values = true)]
    pub velocity: Option<String>,
    /// Simulated time in seconds.
    #[arg(long, default_value_t = 2.0)]
    pub until: f64,
    /// Elevations of PNG values 0 and 65535: `LO,HI` (16-bit PNG DEMs only).
    #[arg(long, value_name = "LO,HI")]
    pub z_range: Option<String>,
    /// Vertical exaggeration.
    #[arg(long)]
    pub exaggeration: Option<f64>,
    /// Sample spacing of a 16-bit PNG DEM in metres (default 1), e.g. `92.7` or `92.7,92.7`.
    #[arg(long, value_name = "DX[,DY]")]
    pub png_cell: Option<String>,
    /// Skip the cost estimate.
    #[arg(long)]
    pub no_cost: bool,
    /// Also draw the preview picture here.
    #[arg(long, value_name = "OUT.png")]
    pub png: Option<PathBuf>,
}

/// Arguments of `pcsph scene cost`.
#[derive(Debug, Args)]
pub struct CostArgs {
    /// Scene file.
    pub scene: PathBuf,
    /// Estimate at the scene's preview spacing.
    #[arg(long, conflicts_with = "spacing")]
    pub preview: bool,
    /// Estimate at this spacing.
    #[arg(long)]
    pub spacing: Option<f32>,
    /// Simulated time (default: the scene's end).
    #[arg(long)]
    pub until: Option<f64>,
    /// Print the estimate as JSON (the field names of `CostEstimate`; seconds for the
    /// `pcsph --threads N` given, default all cores).
    #[arg(long)]
    pub json: bool,
}

/// Arguments of `pcsph scene preview`.
#[derive(Debug, Args)]
pub struct PreviewArgs {
    /// Scene file.
    pub scene: PathBuf,
    /// Output PNG.
    #[arg(long)]
    pub png: PathBuf,
    /// Image size `WxH` in pixels.
    #[arg(long, default_value = "900x700")]
    pub size: String,
}

fn size(s: &str) -> Result<(u32, u32)> {
    let v = numbers(s, "--size", 2)?;
    if v.iter().any(|x| *x < 100.0 || *x > 8000.0) {
        return Err(Error::input(
            "--size",
            "",
            format!("{s} is outside 100..8000 pixels"),
            "give e.g. --size 900x700",
        ));
    }
    Ok((v[0] as u32, v[1] as u32))
}

/// Run `pcsph scene ...`.
pub fn run(a: &SceneArgs) -> Result<()> {
    match &a.cmd {
        SceneCmd::FromDem(a) => from_dem_cmd(a),
        SceneCmd::Cost(a) => {
            let setup = pcsph::scene::load(&a.scene)?;
            let setup = match (a.preview, a.spacing) {
                (true, _) => pcsph::pipeline::preview_setup(&setup)?,
                (_, Some(dx)) => setup.with_spacing(dx)?,
                _ => setup,
            };
            let e = cost::estimate(
                &setup,
                &CostOptions {
                    until: a.until,
                    ..Default::default()
                },
            )?;
            if a.json {
                println!(
                    "{}",
                    serde_json::to_string_pretty(&e).expect("an estimate serialises")
                );
            } else {
                print!("{e}");
            }
            Ok(())
        }
        SceneCmd::Preview(a) => {
            let setup = pcsph::scene::load(&a.scene)?;
            pcsph::workflow::preview::write_preview(&setup, &a.png, size(&a.size)?)?;
            eprintln!("wrote {}", a.png.display());
            Ok(())
        }
    }
}

fn from_dem_cmd(a: &FromDemArgs) -> Result<()> {
    let arr = |v: Vec<f64>| -> [f64; 4] { [v[0], v[1], v[2], v[3]] };
    let req = FromDem {
        dem: a.dem.clone(),
        out: a.out.clone(),
        name: a.name.clone(),
        crop: a
            .crop
            .as_deref()
            .map(|c| numbers(c, "--crop", 4).map(arr))
            .transpose()?,
        fit: a
            .fit
            .as_deref()
            .map(|f| numbers(f, "--fit", 2).map(|v| [v[0], v[1]]))
            .transpose()?,
        spacing: a.spacing,
        water: a.water.parse::<Water>()?,
        velocity: match &a.velocity {
            Some(v) => {
                let v = numbers(v, "--velocity", 3)?;
                [v[0], v[1], v[2]]
            }
            None => [0.0; 3],
        },
        until: a.until,
        z_range: a
            .z_range
            .as_deref()
            .map(|z| numbers(z, "--z-range", 2).map(|v| [v[0], v[1]]))
            .transpose()?,
        exaggeration: a.exaggeration,
        png_cell: match a.png_cell.as_deref() {
            Some(c) if !c.contains(',') => {
                let v = numbers(c, "--png-cell", 1)?;
                Some([v[0], v[0]])
            }
            Some(c) => numbers(c, "--png-cell", 2).map(|v| Some([v[0], v[1]]))?,
            None => None,
        },
        command: Some(std::env::args().collect::<Vec<_>>().join(" ")),
    };
    let g = from_dem::write(&req)?;
    println!("wrote {}", a.out.display());
    for n in &g.notes {
        println!("  {n}");
    }
    if let Some(png) = &a.png {
        pcsph::workflow::preview::write_preview(&g.setup, png, (900, 700))?;
        println!("wrote {}", png.display());
    }
    if !a.no_cost {
        let e = cost::estimate(&g.setup, &CostOptions::default())?;
        print!("{e}");
        if let Ok(p) = g.setup.with_spacing(g.setup.preview_spacing) {
            let e = cost::estimate(&p, &CostOptions::default())?;
            println!(
                "  preview ({} m, pcsph run --preview): {} particles, ~{}",
                p.params.spacing,
                e.particles,
                cost::human_seconds(e.total_seconds)
            );
        }
    }
    Ok(())
}
