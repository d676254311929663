//! Mesh readers, topology checks and signed-distance accuracy against analytic shapes.

use pcsph::boundary::grid::GridSpec;
use std::path::{Path, PathBuf};

use glam::{Vec3, Vec3A};
use pcsph::boundary::{grid::BoundaryGrid, SignedDistance};
use pcsph::geometry::{MeshSpec, Scale};
use pcsph::kernel::CubicSpline;

fn mesh_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/mesh")
}

/// Unit icosphere (outward winding) subdivided `level` times (the library's, in `Vec3`).
fn icosphere(level: usize) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let (v, f) = pcsph::export::surface_stats::icosphere(level as u32);
    (v.into_iter().map(Vec3::from).collect(), f)
}

fn write_stl(path: &Path, v: &[Vec3], f: &[[u32; 3]]) {
    let tris: Vec<stl_io::Triangle> = f
        .iter()
        .map(|t| {
            let p = t.map(|i| v[i as usize]);
            let n = (p[1] - p[0]).cross(p[2] - p[0]).normalize();
            stl_io::Triangle {
                normal: stl_io::Normal::new(n.to_array()),
                vertices: p.map(|q| stl_io::Vertex::new(q.to_array())),
            }
        })
        .collect();
    let mut file = std::fs::File::create(path).unwrap();
    stl_io::write_stl(&mut file, tris.iter()).unwrap();
}

fn write_ply_ascii(path: &Path, v: &[Vec3], f: &[[u32; 3]]) {
    let mut s = format!(
        "ply\nformat ascii 1.0\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\nelement face {}\nproperty list uchar int vertex_indices\nend_header\n",
        v.len(),
        f.len()
    );
    for p in v {
        s += &format!("{} {} {}\n", p.x, p.y, p.z);
    }
    for t in f {
        s += &format!("3 {} {} {}\n", t[0], t[1], t[2]);
    }
    std::fs::write(path, s).unwrap();
}

fn write_obj(path: &Path, v: &[Vec3], f: &[[u32; 3]]) {
    let mut s = String::new();
    for p in v {
        s += &format!("v {} {} {}\n", p.x, p.y, p.z);
    }
    for t in f {
        s += &format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    std::fs::write(path, s).unwrap();
}

#[test]
fn spot_is_watertight_and_its_grid_volume_matches() {
    let m = MeshSpec::new("spot_triangulated.obj")
        .mesh(&mesh_dir())
        .unwrap();
    assert!(m.report.is_watertight(), "{:?}", m.report);
    assert_eq!((m.report.vertices, m.report.triangles), (2930, 5856));
    assert!(
        (m.report.volume - 0.71826).abs() < 1e-4,
        "{}",
        m.report.volume
    );
    // Sign check: count inside cells of a 0.02 grid over the bounds.
    let (lo, hi) = m.bounds;
    let d = 0.02f32;
    let n = ((hi - lo) / d).ceil();
    let mut inside = 0usize;
    for k in 0..n.z as usize {
        for j in 0..n.y as usize {
            for i in 0..n.x as usize {
                let p = lo + (Vec3A::new(i as f32, j as f32, k as f32) + 0.5) * d;
                inside += (m.distance(p) < 0.0) as usize;
            }
        }
    }
    let vol = inside as f64 * (d as f64).powi(3);
    assert!((vol - 0.71826).abs() < 0.01, "grid volume {vol}");
    // The baked grid agrees with the exact mesh distance near the surface.
    let k = CubicSpline::new(0.026, 3);
    let g = BoundaryGrid::build(
        &m,
        &GridSpec {
            lo,
            hi,
            cell: 0.01,
            kernel: k,
            lattice_origin: lo,
            dx: 0.02,
            gravity: Vec3A::new(0.0, 0.0, -9.81),
        },
    );
    let mut worst = 0.0f32;
    for s in 0..2000 {
        let u = (
            (s as f32 * 0.618_034).fract(),
            (s as f32 * 0.414_214).fract(),
            (s as f32 * 0.732_051).fract(),
        );
        let p = lo + (hi - lo) * Vec3A::new(u.0, u.1, u.2);
        let exact = m.distance(p);
        if exact.abs() < 0.05 {
            worst = worst.max((g.sample(p).phi - exact).abs());
        }
    }
    assert!(worst < 0.01, "max |φ_grid − φ| in the band: {worst}");
}

#[test]
fn icosphere_stl_ply_obj_distance_is_accurate() {
    let dir = tempfile::tempdir().unwrap();
    let (v, f) = icosphere(4); // 5120 triangles; faceting error < 0.1 % of r
    write_stl(&dir.path().join("s.stl"), &v, &f);
    write_ply_ascii(&dir.path().join("s.ply"), &v, &f);
    write_obj(&dir.path().join("s.obj"), &v, &f);
    let c = Vec3A::new(1.0, 2.0, 3.0);
    let r = 0.5f32;
    for name in ["s.stl", "s.ply", "s.obj"] {
        let mut spec = MeshSpec::new(name);
        spec.scale = Some(Scale::Uniform(0.5));
        spec.rotate = Some([30.0, 10.0, 45.0]);
        spec.translate = Some([1.0, 2.0, 3.0]);
        let m = spec.mesh(dir.path()).unwrap();
        assert!(m.report.is_watertight(), "{name}: {:?}", m.report);
        for p in [
            c,
            c + Vec3A::new(0.3, 0.0, 0.0),
            c + Vec3A::new(0.0, -0.52, 0.1),
            c + Vec3A::splat(0.6),
        ] {
            let exact = (p - c).length() - r;
            let d = m.distance(p);
            assert!((d - exact).abs() < 2e-3, "{name} {p}: {d} vs {exact}");
        }
        // Grid: φ, normal and Ψ against the analytic sphere.
        let k = CubicSpline::new(0.05, 3);
        let g = BoundaryGrid::build(
            &m,
            &GridSpec {
                lo: c - Vec3A::splat(0.8),
                hi: c + Vec3A::splat(0.8),
                cell: 0.02,
                kernel: k,
                lattice_origin: c,
                dx: 0.04,
                gravity: Vec3A::new(0.0, 0.0, -9.81),
            },
        );
        let p = c + Vec3A::new(0.0, 0.0, r + 0.03);
        let s = g.sample(p);
        assert!(
            (s.phi - 0.03).abs() < 3e-3 && (s.normal - Vec3A::Z).length() < 0.02,
            "{s:?}"
        );
        // A convex wall: Ψ a little below ½ on the ghost staircase's mean level
        // φ = SEED_CLEARANCE·dx (averaged over the sphere; the staircase scatters it).
        let lift = r + pcsph::lattice::SEED_CLEARANCE * 0.04;
        let n = 200;
        let mean = (0..n)
            .map(|k| {
                let z = 1.0 - (2 * k + 1) as f32 / n as f32;
                let a = k as f32 * 2.399_963;
                let d = Vec3A::new(
                    (1.0 - z * z).sqrt() * a.cos(),
                    (1.0 - z * z).sqrt() * a.sin(),
                    z,
                );
                g.sample(c + lift * d).psi
            })
            .sum::<f32>()
            / n as f32;
        println!("{name}: mean Ψ at φ = dx/4 {mean}");
        assert!(mean > 0.4 && mean < 0.5, "{mean}");
    }
}

#[test]
fn open_and_broken_meshes_are_refused_clearly() {
    let dir = tempfile::tempdir().unwrap();
    let (v, mut f) = icosphere(2);
    f.truncate(f.len() - 7);
    write_obj(&dir.path().join("holed.obj"), &v, &f);
    let e = MeshSpec::new("holed.obj")
        .mesh(dir.path())
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("holed.obj") && e.contains("boundary (hole) edges") && e.contains("Fix:"),
        "{e}"
    );
    let mut open = MeshSpec::new("holed.obj");
    open.allow_open = true;
    assert!(open.mesh(dir.path()).is_ok());

    std::fs::write(
        dir.path().join("bad.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n",
    )
    .unwrap();
    let e = MeshSpec::new("bad.obj")
        .mesh(dir.path())
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("bad.obj") && e.contains("index out of"), "{e}");

    let (v, f) = icosphere(1);
    write_obj(&dir.path().join("ball.obj"), &v, &f);
    let e = MeshSpec::new("ball.obj")
        .solid_in_domain(dir.path(), Vec3A::splat(5.0), Vec3A::splat(6.0))
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("ball.obj") && e.contains("outside the domain"),
        "{e}"
    );
    let spec: MeshSpec =
        toml::from_str("file = \"a.stl\"\nscale = [1, 2, 3]\nrotate = [0, 0, 90]\n").unwrap();
    assert_eq!(spec.scale, Some(Scale::Axes([1.0, 2.0, 3.0])));
}
