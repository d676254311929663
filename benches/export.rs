//! `cargo bench --bench export`: the POV-Ray surface-mesh frame (`pov_fluid = "mesh"`) on a
//! dam-break-like frame: reconstruction (splashsurf_lib + vertex normals), each post-processing
//! step added in turn (droplet search, marching-cubes cleanup, feature-weighted smoothing,
//! the volume correction, normal smoothing: the `[output]` defaults; then Taubin smoothing
//! in place of Laplacian), the feature weights alone by splashsurf's route and by
//! the cell grid, and writing the `mesh2` include, timed
//! separately. `PCSPH_BENCH_N` sets the particle count (300 000),
//! `PCSPH_BENCH_REPS` the repetitions (5), `PCSPH_BENCH_MESH_CUBE` the marching-cubes cell as
//! a factor of the particle radius (the default of `[output] mesh_cube`). Prints min and median.

use std::time::Instant;

use glam::Vec3A;
use pcsph::export::frame::FrameView;
use pcsph::export::pov::{self, PovFluidParams};
use pcsph::export::spec::{OutputSpec, PovFluid};
use pcsph::export::surface::{self, MeshSmoothing, MeshVolume, PostProcess, SurfaceParams};
use pcsph::export::surface_weights::{self, NeighbourCounts};

/// A uniform number in [0, 1) from `i` (splitmix64).
fn unit(i: u64) -> f32 {
    let mut x = i.wrapping_add(1).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    x = (x ^ (x >> 30)).wrapping_mul(0xBF58_4761_CE4E_5B9D);
    x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    ((x ^ (x >> 31)) >> 40) as f32 / (1u64 << 24) as f32
}

/// `n` particles at spacing `dx` on a lattice jittered by ±0.15 dx, shaped like a dam break
/// in a tank 60 spacings wide: a collapsing column, a thin tongue along the floor, a wave
/// rising at the far end, a rippled free surface, and about 2 % in small droplet clusters.
fn dam_break_frame(n: usize, dx: f32) -> Vec<Vec3A> {
    let width = 60usize;
    let depth = |x: f32, y: f32| {
        let column = 0.32 * (1.0 - (x / 1.1).min(1.0)).powf(1.3);
        let wave = 0.18 * (-((x - 1.15) / 0.08).powi(2)).exp();
        column + wave + 0.03 + 0.01 * (7.0 * x + 11.0 * y).sin()
    };
    let bulk = n - n / 50;
    let mut p = Vec::with_capacity(n);
    let mut k = 0u64;
    'fill: for i in 0.. {
        for j in 0..width {
            for l in 0.. {
                let c = Vec3A::new(i as f32 + 0.5, j as f32 + 0.5, l as f32 + 0.5) * dx;
                if c.z > depth(c.x, c.y) {
                    break;
                }
                let jitter = Vec3A::new(unit(k) - 0.5, unit(k + 1) - 0.5, unit(k + 2) - 0.5);
                k += 3;
                p.push(c + jitter * (0.3 * dx));
                if p.len() == bulk {
                    break 'fill;
                }
            }
        }
    }
    let mut d = 1u64 << 40;
    while p.len() < n {
        let centre = Vec3A::new(
            0.9 + 0.3 * unit(d),
            width as f32 * dx * unit(d + 1),
            0.25 + 0.2 * unit(d + 2),
        );
        let size = 1 + (unit(d + 3) * 30.0) as usize;
        d += 4;
        for _ in 0..size.min(n - p.len()) {
            p.push(centre + Vec3A::new(unit(d), unit(d + 1), unit(d + 2)) * (3.0 * dx));
            d += 3;
        }
    }
    p
}

fn stats(mut t: Vec<f64>) -> (f64, f64) {
    t.sort_by(|a, b| a.total_cmp(b));
    (t[0], t[t.len() / 2])
}

/// CPU seconds (user + system, all threads) this process has used, where Linux tells.
/// On a shared machine wall times swing with the load; the CPU time of a part swings less.
fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    let fields: Vec<&str> = stat.get(stat.rfind(')')? + 2..)?.split(' ').collect();
    let ticks = |i: usize| fields.get(i)?.parse::<f64>().ok();
    // utime and stime, in clock ticks of 1/100 s on Linux.
    Some((ticks(11)? + ticks(12)?) / 100.0)
}

/// Wall and CPU seconds of each repetition.
type Times = (Vec<f64>, Vec<f64>);

fn report(name: &str, (wall, cpu): Times) {
    let (min, med) = stats(wall);
    print!(
        "{name:<28} min {:9.3} ms  median {:9.3} ms",
        min * 1e3,
        med * 1e3
    );
    if !cpu.is_empty() {
        print!("  (cpu min {:9.3} ms)", stats(cpu).0 * 1e3);
    }
    println!();
}

/// The feature weights alone, on the raw mesh's vertices: splashsurf's route (counts over the
/// reconstruction's global neighbour lists, its R-tree SPH interpolator; the lists' merge in
/// the reconstruction not counted) against the cell grid of `surface_weights`.
fn feature_weight_rows(
    positions: &[Vec3A],
    p: &SurfaceParams,
    time: &dyn Fn(&mut dyn FnMut()) -> Times,
) {
    use splashsurf_lib::nalgebra::Vector3;
    let pts: Vec<Vector3<f32>> = positions
        .iter()
        .map(|v| Vector3::new(v.x, v.y, v.z))
        .collect();
    let sp = splashsurf_lib::Parameters {
        iso_surface_threshold: p.iso,
        global_neighborhood_list: true,
        ..splashsurf_lib::Parameters::new(p.radius, p.support, p.cube)
    };
    let rec = splashsurf_lib::reconstruct_surface::<i64, f32>(&pts, &sp).expect("surface");
    let (Some(densities), Some(lists)) = (&rec.particle_densities, &rec.particle_neighbors) else {
        return;
    };
    let vertices = &rec.mesh.vertices;
    let norm = p.post.weights_normalization;
    let mut splashsurf_route = Vec::new();
    report(
        "weights: neighbour lists + R-tree",
        time(&mut || {
            splashsurf_route = surface_weights::feature_weights_by_splashsurf(
                vertices,
                &pts,
                densities,
                lists,
                (p.radius, p.support),
                norm,
            )
            .1;
        }),
    );
    let mut grid_route = Vec::new();
    report(
        "weights: cell grid",
        time(&mut || {
            grid_route =
                NeighbourCounts::new(&pts, densities, p.support).feature_weights(vertices, norm);
        }),
    );
    let diff = splashsurf_route
        .iter()
        .zip(&grid_route)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0f32, f32::max);
    println!(
        "  ({} vertices, largest difference of the weights {diff:.1e})",
        vertices.len()
    );
}

fn main() {
    let env = |k: &str| std::env::var(k).ok();
    let n: usize = env("PCSPH_BENCH_N")
        .and_then(|s| s.parse().ok())
        .unwrap_or(300_000);
    let reps: usize = env("PCSPH_BENCH_REPS")
        .and_then(|s| s.parse().ok())
        .unwrap_or(5);
    let mut spec = OutputSpec {
        pov_fluid: PovFluid::Mesh,
        ..OutputSpec::default()
    };
    if let Some(c) = env("PCSPH_BENCH_MESH_CUBE").and_then(|s| s.parse().ok()) {
        spec.mesh_cube = c;
    }
    let dx = 0.006;
    let positions = dam_break_frame(n, dx);
    let params = PovFluidParams::new(&spec, dx);
    let dir = tempfile::tempdir().expect("temporary directory");
    let path = dir.path().join("frame_00000.inc");
    let frame = FrameView {
        index: 0,
        time: 0.0,
        positions: &positions,
        fields: vec![],
        fluid_volume: None,
    };
    let surface = surface::reconstruct(
        &path,
        &surface::FluidParticles::at(&positions),
        &params.surface,
    )
    .expect("surface");
    let size = pov::write_surface_inc(&path, &frame, &surface, &params).expect("write");
    println!(
        "{} particles (dam-break frame, spacing {dx} m), {} threads, mesh_cube {} radii: \
         {} vertices, {} triangles, {:.1} MB",
        positions.len(),
        rayon::current_num_threads(),
        spec.mesh_cube,
        surface.vertices.len(),
        surface.triangles.len(),
        size as f64 / 1e6
    );
    let time = |f: &mut dyn FnMut()| -> Times {
        let (mut wall, mut cpu) = (Vec::new(), Vec::new());
        for _ in 0..reps {
            let c = cpu_seconds();
            let s = Instant::now();
            f();
            wall.push(s.elapsed().as_secs_f64());
            if let (Some(a), Some(b)) = (c, cpu_seconds()) {
                cpu.push(b - a);
            }
        }
        (wall, cpu)
    };
    // Each step added to the previous ones; the last row is the [output] default.
    let full = params.surface;
    let raw = SurfaceParams {
        post: PostProcess::NONE,
        droplet_max_volume: 0.0,
        ..full
    };
    let steps = [
        ("splashsurf alone", raw),
        (
            "+ droplets",
            SurfaceParams {
                droplet_max_volume: full.droplet_max_volume,
                ..raw
            },
        ),
        (
            "+ cleanup",
            SurfaceParams {
                droplet_max_volume: full.droplet_max_volume,
                post: PostProcess {
                    cleanup: full.post.cleanup,
                    ..PostProcess::NONE
                },
                ..raw
            },
        ),
        (
            "+ weighted smoothing",
            SurfaceParams {
                post: PostProcess {
                    normal_smoothing_iters: 0,
                    volume: MeshVolume::Free,
                    ..full.post
                },
                ..full
            },
        ),
        (
            "+ volume correction",
            SurfaceParams {
                post: PostProcess {
                    normal_smoothing_iters: 0,
                    ..full.post
                },
                ..full
            },
        ),
        ("+ normal smoothing", full),
        (
            "(Taubin instead)",
            SurfaceParams {
                post: PostProcess {
                    smoothing: MeshSmoothing::Taubin,
                    ..full.post
                },
                ..full
            },
        ),
    ];
    for (name, p) in steps {
        report(
            name,
            time(&mut || {
                surface::reconstruct(&path, &surface::FluidParticles::at(&positions), &p)
                    .expect("surface");
            }),
        );
    }
    feature_weight_rows(&positions, &params.surface, &time);
    report(
        "mesh2 text + write",
        time(&mut || {
            pov::write_surface_inc(&path, &frame, &surface, &params).expect("write");
        }),
    );
    report(
        "pov mesh frame (total)",
        time(&mut || {
            pov::write_frame_inc(&path, &frame, 3, &params).expect("frame");
        }),
    );
}
