//! A user's check of a finished shot, as it would sit in their own CI:
//!
//! ```sh
//! pcsph scene from-dem tests/data/dem/landlab_hugo_site.asc --out scenes/hugo_drop.toml \
//!     --water box:5.5,2.5,0.3,7,4,0.6 --spacing 0.03 --velocity 0.5,0,0 --until 0.4
//! pcsph run scenes/hugo_drop.toml --preview --out out/hugo_drop
//! cargo run --release --example check_my_shot -- out/hugo_drop 7.2 0.4
//! ```
//!
//! Arguments: the run directory, the gauge position along x (m) and the time (s) by which the
//! water front must have passed it. Exits 1 with the reason when a check fails.

use pcsph::run_dir::RunDir;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [dir, gauge, by] = args.as_slice() else {
        eprintln!("usage: check_my_shot RUN_DIR GAUGE_X BY_TIME");
        std::process::exit(2);
    };
    let (gauge, by): (f32, f64) = (gauge.parse()?, by.parse()?);
    let run = RunDir::open(dir)?;
    // Everything `pcsph check` checks, plus: no particle inside the terrain.
    let tol = 0.5 * run.manifest().spacing as f32;
    let report = run.check_with_solids(tol)?;
    print!("{report}");
    match run.first_time_past(0, gauge)? {
        Some(t) if t <= by => {
            println!("front passed x = {gauge} m at t = {t} s (limit {by} s): ok")
        }
        Some(t) => {
            return Err(
                format!("front passed x = {gauge} m only at t = {t} s (limit {by} s)").into(),
            )
        }
        None => {
            return Err(format!(
                "front never passed x = {gauge} m (last frame t = {:?} s)",
                run.times().last()
            )
            .into())
        }
    }
    Ok(())
}
