//! The shipped scenes with terrain and mesh boundaries, end to end (coarse spacings):
//! water at rest in the mesh tank and in the heightfield bowl keeps hydrostatic pressure; dam
//! breaks over the sloped DEM and around Spot lose no particle into the solid; the boundary
//! cache is reused between runs; `pcsph sdf SCENE --vti` writes a file vtkio reads.

use std::path::{Path, PathBuf};
use std::process::Command;

use pcsph::pipeline::build_solver_cached;
use pcsph::scene::Setup;
use pcsph::sph::solver::Solver;
use pcsph::validate::measure::PressureAverage;

fn scene_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenes")
        .join(format!("{name}.toml"))
}

fn scene(name: &str, spacing: Option<f32>) -> Setup {
    let s = pcsph::scene::load(&scene_path(name)).unwrap();
    s.with_spacing(spacing.unwrap_or(s.preview_spacing))
        .unwrap()
}

/// What a run of a scene measured.
#[derive(Debug)]
struct Measured {
    particles: usize,
    steps: u64,
    /// Smallest φ/dx over particles at every frame, φ the exact solid's signed distance.
    deepest_dx: f32,
    wall_guard_hits: u64,
    /// Kinetic energy at the end (J).
    kinetic_energy: f64,
    /// Mean |p̄ − ρ0 g (H − z̄)| / (ρ0 g H) and bias over particles deeper than H/5.
    pressure: Option<(f64, f64)>,
}

/// Run `setup` to `until` (frames at the scene's fps, the scene's time step); with `at_rest`
/// time-average pressure over the last `at_rest.1` fraction and compare with hydrostatic
/// pressure below the surface height `at_rest.0` (the fluid block's top).
fn run(setup: &Setup, until: f64, at_rest: Option<(f64, f64)>) -> Measured {
    let cache = tempfile::tempdir().unwrap();
    let (mut solver, _) = build_solver_cached(setup, cache.path()).unwrap();
    let up = setup.params.up_axis();
    let dx = setup.params.spacing;
    let mut avg = PressureAverage::new(solver.particles.len(), up);
    let avg_from = at_rest.map(|(_, f)| until * (1.0 - f)).unwrap_or(f64::MAX);
    let bottom = solver
        .particles
        .x
        .iter()
        .map(|x| x[up])
        .fold(f32::MAX, f32::min) as f64;
    let mut deepest = f32::MAX;
    let frames = pcsph::sph::advance::frame_count(until, setup.fps);
    // The exact solid, not the solver's grid of it (the grid rounds edges and corners).
    let solid = pcsph::pipeline::build_solid(setup).unwrap().unwrap();
    let sample = |s: &Solver| {
        s.particles
            .x
            .iter()
            .map(|&x| solid.distance(x))
            .fold(f32::MAX, f32::min)
            / dx
    };
    for k in 1..=frames {
        let t = pcsph::sph::advance::frame_time(k, setup.fps);
        solver
            .advance_to(
                t,
                |_| Ok(()),
                |s, _| {
                    if s.time >= avg_from {
                        avg.add(s);
                    }
                    Ok::<(), Box<pcsph::Diagnostic>>(())
                },
            )
            .unwrap();
        deepest = deepest.min(sample(&solver));
    }
    let pressure = at_rest.map(|(surface, _)| {
        let (g, rho0) = (9.81, setup.params.rest_density as f64);
        let h = surface - bottom;
        let (e, b, m) = avg.hydrostatic_error(surface, rho0, g, rho0 * g * h, 0.2 * h);
        assert!(m > 20, "only {m} particles deep enough");
        (e, b)
    });
    Measured {
        particles: solver.particles.len(),
        steps: solver.steps,
        deepest_dx: deepest,
        wall_guard_hits: solver.wall_guard_hits,
        kinetic_energy: solver.summary().kinetic_energy,
        pressure,
    }
}

/// Mesh tank (lattice-aligned walls, as in the analytic hydrostatic test: 0.3 m of water at
/// dx 0.03, nodes at dx/2): measured mean |error| 7.1 %, bias −1.0 %, kinetic energy 1.0e-3 J
/// over the last 0.4 s of 1.2 s; checked against 10 % and 3 %.
///
/// Heightfield bowl (curved walls off the lattice, dx 0.04, 737 particles, 0.2 m deep, last
/// 0.3 s of 0.9 s): measured mean |error| 2.9 %, bias +0.04 %, kinetic energy 1.8e-3 J of
/// 47 kg, closest approach to the terrain 0.249 dx. Checked against 4 %, 1 % and the tank's
/// (1 cm/s)². With walls from a smoothed inside indicator and a plain Shepard wall pressure
/// instead of the ghost lattice this water does not stay at rest: 28 % / −3.6 %, 1.9 J at 0.9 s.
#[test]
fn water_at_rest_in_mesh_tank_and_terrain_bowl() {
    let tank = run(&scene("tank_mesh", Some(0.03)), 1.2, Some((0.3, 1.0 / 3.0)));
    println!("tank_mesh: {tank:?}");
    let (e, b) = tank.pressure.unwrap();
    assert!(e < 0.10 && b.abs() < 0.03, "mesh tank {tank:?}");
    // At rest: kinetic energy per unit mass below (1 cm/s)² (27 kg of water).
    assert!(tank.kinetic_energy / 27.0 < 1e-4, "mesh tank {tank:?}");
    let setup = scene("bowl_terrain", None);
    let bowl = run(&setup, 0.9, Some((0.25, 1.0 / 3.0)));
    println!("bowl_terrain: {bowl:?}");
    let (e, b) = bowl.pressure.unwrap();
    assert!(e < 0.04 && b.abs() < 0.01, "bowl {bowl:?}");
    let mass = (bowl.particles as f32 * setup.params.mass) as f64;
    assert!(bowl.kinetic_energy / mass < 1e-4, "bowl {bowl:?}");
    // No particle comes closer to the exact solids than measured (2026-12-17, exact signed
    // distance at every frame): 0.206 dx in the tank, 0.2497 dx in the bowl.
    assert!(tank.deepest_dx > 0.20, "{tank:?}");
    assert!(bowl.deepest_dx > 0.24, "{bowl:?}");
}

/// Dam breaks at preview spacing (0.05 m) over the DEM, around Spot, and over the DEM around
/// Spot (one scene naming a DEM and a mesh): no particle ends a frame inside the exact solid.
/// Measured (2026-12-17, closest approach at any frame to 0.6 s): +0.0078 dx over the slope,
/// 0.0000 dx around Spot, +0.0078 dx over both; checked against −0.01 dx (the solver's guard
/// projects dips below φ < 0 back and fails below −1 dx, which a −0.5 dx bound did not catch).
#[test]
fn dam_breaks_over_terrain_and_around_spot_stay_out_of_the_solid() {
    for name in ["dambreak_slope", "dambreak_spot", "dambreak_terrain_spot"] {
        let s = scene(name, None);
        let n0 = pcsph::pipeline::build_solver(&s).unwrap().particles.len();
        let m = run(&s, 0.6, None);
        println!(
            "{name}: {} steps, deepest φ {:.6} dx, {} wall guard hits",
            m.steps, m.deepest_dx, m.wall_guard_hits
        );
        assert_eq!(m.particles, n0, "{name}: particles lost");
        assert!(m.deepest_dx > -0.01, "{name}: {m:?}");
    }
}

fn pcsph(args: &[&str], cache: &Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_pcsph"))
        .args(args)
        .env("PCSPH_CACHE_DIR", cache)
        .output()
        .unwrap()
}

/// Two runs of the same scene: the second loads the boundary from the cache; run.json says
/// so. `pcsph sdf` of the scene then finds the same cache entry and writes a .vti.
#[test]
fn boundary_cache_is_reused_and_sdf_writes_vti() {
    let dir = tempfile::tempdir().unwrap();
    let cache = dir.path().join("cache");
    let scene = scene_path("tank_mesh");
    let scene = scene.to_str().unwrap();
    let mut cached = Vec::new();
    for k in 0..2 {
        let out = dir.path().join(format!("run{k}"));
        let o = pcsph(
            &[
                "run",
                scene,
                "--preview",
                "--until",
                "0.05",
                "--quiet",
                "--out",
                out.to_str().unwrap(),
            ],
            &cache,
        );
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let m: serde_json::Value =
            serde_json::from_slice(&std::fs::read(out.join("run.json")).unwrap()).unwrap();
        let p = &m["parameters"];
        assert!(p["boundary_build_s"].as_f64().unwrap() >= 0.0);
        assert!(p["boundary_bytes"].as_u64().unwrap() > 0);
        assert!(m["wall_guard_hits"].as_u64().is_some());
        cached.push(p["boundary_cached"].as_bool().unwrap());
    }
    assert_eq!(cached, [false, true]);

    let vti = dir.path().join("tank.vti");
    let o = pcsph(
        &["sdf", scene, "--preview", "--vti", vti.to_str().unwrap()],
        &cache,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("cached"));
    let v = vtkio::Vtk::import(&vti).expect("vtkio reads the .vti");
    assert!(matches!(v.data, vtkio::model::DataSet::ImageData { .. }));

    // A mesh outside the domain is an input error (exit 1).
    let text = std::fs::read_to_string(scene_path("tank_mesh"))
        .unwrap()
        .replace("../meshes/tank_box.obj", "tank_box.obj")
        .replace(
            "file = \"tank_box.obj\"",
            "file = \"tank_box.obj\"\ntranslate = [5.0, 0.0, 0.0]",
        );
    std::fs::copy(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("meshes/tank_box.obj"),
        dir.path().join("tank_box.obj"),
    )
    .unwrap();
    let bad = dir.path().join("outside.toml");
    std::fs::write(&bad, text).unwrap();
    let o = pcsph(&["run", bad.to_str().unwrap(), "--quiet"], &cache);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("outside the domain"));
}

/// The hydrostatic tank with its water given as one block, or as two blocks meeting at
/// x = `split` (`None`: one block).
fn tank_scene(split: Option<f32>) -> Setup {
    let blocks = match split {
        None => "[[fluid]]\nmin = [0.0, 0.0]\nmax = [0.5, 0.3]\n".to_string(),
        Some(x) => format!(
            "[[fluid]]\nmin = [0.0, 0.0]\nmax = [{x}, 0.3]\n\n[[fluid]]\nmin = [{x}, 0.0]\nmax = [0.5, 0.3]\n"
        ),
    };
    let text = format!(
        r#"name = "two_blocks"
dim = 2
[domain]
min = [0.0, 0.0]
max = [0.5, 1.0]
{blocks}
[[boundary]]
type = "tank"
min = [0.0, 0.0]
max = [0.5, 1.0]
open_top = true
[physics]
eos = "ideal_gas"
sound_speed = "30 m/s"
viscosity = 1e-6
artificial_viscosity = 0.02
[solver]
method = "bao2009"
spacing = "0.02 m"
dt = "2e-4 s"
[frames]
fps = 50
end = "1 s"
"#
    );
    pcsph::scene::parse(Path::new("two_blocks.toml"), &text).unwrap()
}

/// Seed positions, sorted.
fn seeds(setup: &Setup) -> Vec<[u32; 3]> {
    let solver = pcsph::pipeline::build_solver(setup).unwrap();
    let mut x: Vec<[u32; 3]> = solver
        .particles
        .x
        .iter()
        .map(|p| p.to_array().map(f32::to_bits))
        .collect();
    x.sort();
    x
}

/// A second fluid block whose corner is off the first block's lattice (x = 0.23 m is 11.5 dx
/// from the first block's corner; the wet bed's bed starts 53.3 dx in) is seeded on the
/// scene's one lattice, which the walls' ghosts continue: the two blocks give exactly the
/// seeds of one block (a block on a lattice of its own put its first column half a spacing
/// from the other block's last), and the water stays at rest. Measured (2026-12-17, 375
/// particles, 3000 steps to 0.6 s, pressure over the last third): mean |error| 2.67 %, bias
/// −0.51 %, kinetic energy 5.4e-3 J of 150 kg; checked against 3.5 %, 1 % and 6e-5 J/kg.
#[test]
fn two_blocks_off_each_others_lattice_are_one_lattice_at_rest() {
    let one = tank_scene(None);
    let two = tank_scene(Some(0.23));
    let seeds_two = seeds(&two);
    assert_eq!(
        seeds(&one),
        seeds_two,
        "the two blocks seed the one block's lattice"
    );
    assert_eq!(seeds_two.len(), 25 * 15);
    // Overlapping blocks do not seed a lattice point twice.
    let overlap = {
        let mut s = tank_scene(Some(0.23));
        s.fluids[1].min[0] = 0.1;
        s
    };
    assert_eq!(seeds(&overlap), seeds_two);
    let m = run(&two, 0.6, Some((0.3, 1.0 / 3.0)));
    println!("two blocks: {m:?}");
    let (e, b) = m.pressure.unwrap();
    assert!(e < 0.035 && b.abs() < 0.01, "{m:?}");
    // 375 particles of 0.4 kg.
    assert!(m.kinetic_energy / 150.0 < 6e-5, "{m:?}");
}
