//! The `pov_fluid = "mesh"` frame include read back: the `mesh2` counts match its lists, the
//! surface is closed, encloses the fluid's volume, lies just outside the particles' outer
//! layer with outward unit normals, and is written in plain decimals at the surface's precision.

mod common;

use std::collections::HashMap;

use glam::Vec3A;
use pcsph::export::spec::{OutputSpec, PovFluid};

const DX: f32 = 0.02;

/// One `name { count, <...>, <...>, ... }` list of the include: (count, entries as text).
fn list<'a>(text: &'a str, name: &str) -> (usize, Vec<&'a str>) {
    let start = text
        .find(&format!("{name} {{"))
        .unwrap_or_else(|| panic!("no {name} in the include"));
    let body = &text[start + name.len() + 2..];
    let body = &body[..body.find('}').expect("list closed")];
    let (count, rest) = body.split_once(',').expect("count");
    let entries = rest
        .split('>')
        .map(|e| e.trim().trim_start_matches(',').trim())
        .filter(|e| !e.is_empty())
        .map(|e| e.strip_prefix('<').expect("entry starts with <"))
        .collect();
    (count.trim().parse().expect("count is a number"), entries)
}

fn numbers(entry: &str) -> [f64; 3] {
    let v: Vec<f64> = entry.split(',').map(|x| x.parse().unwrap()).collect();
    assert_eq!(v.len(), 3, "entry <{entry}>");
    [v[0], v[1], v[2]]
}

#[test]
fn mesh_include_is_a_closed_surface_around_the_particles() {
    // A jittered block of 24 × 14 × 12 particles, centres in [0.01, 0.47] × [0.01, 0.27] × [0.01, 0.23].
    let (nx, ny, nz) = (24, 14, 12);
    let mut pos = Vec::new();
    for i in 0..nx {
        for j in 0..ny {
            for k in 0..nz {
                let h = ((i * 7 + j * 13 + k * 29) % 11) as f32 / 11.0 - 0.5;
                pos.push(
                    Vec3A::new(i as f32 + 0.5, j as f32 + 0.5, k as f32 + 0.5) * DX
                        + Vec3A::new(h, -h, 0.5 * h) * (0.1 * DX),
                );
            }
        }
    }
    let lo = Vec3A::splat(0.5 * DX);
    let hi = Vec3A::new(nx as f32 - 0.5, ny as f32 - 0.5, nz as f32 - 0.5) * DX;

    let dir = tempfile::tempdir().unwrap();
    let info = common::run_info_3d(dir.path(), DX, "pov_mesh_test");
    // splashsurf's reconstruction alone: the post-processing has its own tests
    // (tests/surface_mesh.rs).
    let spec = OutputSpec {
        formats: vec![pcsph::export::spec::OutputFormat::Pov],
        pov_fluid: PovFluid::Mesh,
        mesh_smoothing_iters: 0,
        mesh_normal_smoothing_iters: 0,
        mesh_cleanup: false,
        mesh_droplets: 0,
        mesh_volume: pcsph::export::spec::MeshVolume::Free,
        ..OutputSpec::default()
    };
    let inc = common::write_pov_frame(&info, &spec, &pos);
    let text = std::fs::read_to_string(inc).unwrap();
    assert!(text.contains("#declare Fluid = mesh2 {"));
    assert!(text.contains(&format!("#declare FluidCount = {};", pos.len())));
    assert!(text.contains("inside_vector"));

    let (nv, verts) = list(&text, "vertex_vectors");
    let (nn, norms) = list(&text, "normal_vectors");
    let (nf, faces) = list(&text, "face_indices");
    assert_eq!(nv, verts.len(), "vertex_vectors count");
    assert_eq!(nn, norms.len(), "normal_vectors count");
    assert_eq!(nf, faces.len(), "face_indices count");
    assert_eq!(nv, nn, "one normal per vertex");
    assert!(nf > 1000, "{nf} triangles");

    // Plain decimals, at most 5 places (a thousandth of the 0.012 m cell), no exponents.
    for e in &verts {
        for x in e.split(',') {
            assert!(
                x.chars()
                    .all(|c| c.is_ascii_digit() || c == '.' || c == '-'),
                "vertex number {x}"
            );
            assert!(x.split_once('.').is_none_or(|(_, f)| f.len() <= 5), "{x}");
        }
    }

    // POV coordinates <x, z, y> back to simulation coordinates.
    let sim = |e: &str| {
        let [x, z, y] = numbers(e);
        Vec3A::new(x as f32, y as f32, z as f32)
    };
    let v: Vec<Vec3A> = verts.iter().map(|e| sim(e)).collect();
    let n: Vec<Vec3A> = norms.iter().map(|e| sim(e)).collect();
    let f: Vec<[usize; 3]> = faces
        .iter()
        .map(|e| numbers(e).map(|i| i as usize))
        .collect();

    // Closed: every edge is shared by exactly two triangles.
    let mut edges: HashMap<(usize, usize), u32> = HashMap::new();
    for t in &f {
        assert!(
            t.iter().all(|&i| i < nv),
            "face {t:?} indexes past {nv} vertices"
        );
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            *edges.entry((a.min(b), a.max(b))).or_default() += 1;
        }
    }
    let open = edges.values().filter(|&&c| c != 2).count();
    assert_eq!(
        open,
        0,
        "{open} of {} edges not shared by two triangles",
        edges.len()
    );

    // It encloses the fluid: |volume| within 10 % of the particles' N dx³.
    let vol: f64 = f
        .iter()
        .map(|t| v[t[0]].dot(v[t[1]].cross(v[t[2]])) as f64 / 6.0)
        .sum();
    let fluid = pos.len() as f64 * (DX as f64).powi(3);
    assert!(
        (vol.abs() / fluid - 1.0).abs() < 0.1,
        "mesh volume {vol} vs fluid {fluid}"
    );

    // Every vertex lies near the outer layer: within [-1, 1.5] spacings of the box of the
    // particle centres (corners round off inwards), with an outward unit normal.
    let centre = (lo + hi) / 2.0;
    for (p, nrm) in v.iter().zip(&n) {
        let q = (*p - centre).abs() - (hi - lo) / 2.0;
        let d = if q.max_element() > 0.0 {
            q.max(Vec3A::ZERO).length()
        } else {
            q.max_element()
        };
        assert!(
            (-DX..=1.5 * DX).contains(&d),
            "vertex {p} is {d} m from the particle box"
        );
        assert!((nrm.length() - 1.0).abs() < 1e-4, "normal {nrm} at {p}");
        assert!(nrm.dot(*p - centre) > 0.0, "inward normal {nrm} at {p}");
    }

    // The marching-cubes cell (1 particle radius = 0.6 spacings) sets the triangle size.
    let mean_edge =
        edges.keys().map(|&(a, b)| v[a].distance(v[b])).sum::<f32>() / edges.len() as f32;
    assert!(
        (0.2 * DX..0.8 * DX).contains(&mean_edge),
        "mean edge {mean_edge} m"
    );
}
