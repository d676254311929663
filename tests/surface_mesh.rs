//! The fluid surface's post-processing and mesh files: `[output]` mesh keys reach splashsurf
//! (a noisy particle sphere comes out smoother by the roughness measure and keeps its volume),
//! small mesh pieces leave the mesh as droplet spheres, fast sparse particles are foam, and the `surface_vtp` / `surface_obj` / `surface_ply`
//! files read back with independent readers (vtkio, tobj, ply-rs-bw).

mod common;

use glam::Vec3A;
use pcsph::export::frame::FrameView;
use pcsph::export::spec::OutputSpec;
use pcsph::export::surface::{
    reconstruct, FluidParticles, FluidSurface, MeshSmoothing, MeshVolume, PostProcess,
    SurfaceParams,
};
use pcsph::export::surface_stats::surface_stats;

const DX: f32 = 0.01;

/// A uniform number in [0, 1) from `i` (splitmix64).
fn unit(i: u64) -> f32 {
    let mut x = i.wrapping_add(1).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    x = (x ^ (x >> 30)).wrapping_mul(0xBF58_4761_CE4E_5B9D);
    x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    ((x ^ (x >> 31)) >> 40) as f32 / (1u64 << 24) as f32
}

/// Lattice particles (spacing DX) inside a sphere of `radius` spacings at `centre`, each moved
/// by up to ±0.3 DX per axis: a drop whose SPH surface is bumpy at the particle scale.
fn noisy_ball(radius: f32, centre: Vec3A) -> Vec<Vec3A> {
    let r = radius.ceil() as i32;
    let mut p = Vec::new();
    let mut k = 0u64;
    for i in -r..=r {
        for j in -r..=r {
            for l in -r..=r {
                let c = Vec3A::new(i as f32, j as f32, l as f32);
                if c.length() <= radius {
                    let jitter = Vec3A::new(unit(k), unit(k + 1), unit(k + 2)) - 0.5;
                    k += 3;
                    p.push(centre + (c + 0.6 * jitter) * DX);
                }
            }
        }
    }
    p
}

fn spec(toml_text: &str) -> OutputSpec {
    let s: OutputSpec = toml::from_str(toml_text).expect("[output] parses");
    s.validate(std::path::Path::new("test.toml"), 3)
        .expect("valid");
    s
}

fn surface(positions: &[Vec3A], s: &OutputSpec) -> FluidSurface {
    reconstruct(
        std::path::Path::new("test"),
        &FluidParticles::at(positions),
        &SurfaceParams::new(s, DX),
    )
    .expect("reconstructs")
}

#[test]
fn the_mesh_keys_smooth_a_noisy_particle_sphere_within_a_volume_bound() {
    let ball = noisy_ball(9.0, Vec3A::splat(0.2));
    let n = ball.len();
    // Σ m/ρ at rest density: one spacing cubed per particle.
    let particle_volume = n as f64 * (DX as f64).powi(3);
    let raw = spec(
        "mesh_smoothing_iters = 0\nmesh_normal_smoothing_iters = 0\nmesh_cleanup = false\n\
         mesh_droplets = 0\nmesh_volume = \"free\"\n",
    );
    assert_eq!(
        SurfaceParams::new(&raw, DX).post,
        PostProcess {
            weights_normalization: 13.0,
            smoothing_weights: true,
            ..PostProcess::NONE
        }
    );
    // Cleanup, weighted Laplacian smoothing ×25, normals ×10, no volume correction.
    let processed = spec("mesh_volume = \"free\"\n");
    let custom = spec(
        "mesh_smoothing_iters = 5\nmesh_cleanup = false\nmesh_decimate = true\n\
         mesh_volume = \"free\"\n",
    );
    let (a, b, c) = (
        surface(&ball, &raw),
        surface(&ball, &processed),
        surface(&ball, &custom),
    );
    let (sa, sb, sc) = (
        surface_stats(&a.vertices, &a.triangles),
        surface_stats(&b.vertices, &b.triangles),
        surface_stats(&c.vertices, &c.triangles),
    );
    for s in [&sa, &sb, &sc] {
        assert_eq!(s.open_edges, 0, "closed: {s:?}");
    }
    // Measured (n = 3071 particles, radius 9 spacings): raw 3.77° mean, 6.82° p90, volume
    // +2.3 % over Σ m/ρ; 25 iterations 0.70°, 1.32°, −18.9 %; 5 iterations with
    // decimation instead of cleanup 1.08°, 1.96°, −0.4 %. Laplacian smoothing shrinks a
    // surface by ~(edge/R)² per iteration: a drop this small loses a fifth of its volume
    // under 25 iterations (the wet bed's large surfaces lose 4 %, docs/renders.md).
    assert!(
        sb.roughness_mean_deg < 0.25 * sa.roughness_mean_deg,
        "{sa:?}\n{sb:?}"
    );
    assert!(sb.roughness_p90_deg < 0.25 * sa.roughness_p90_deg);
    assert!(
        sc.roughness_mean_deg < 0.35 * sa.roughness_mean_deg
            && sc.roughness_mean_deg > sb.roughness_mean_deg,
        "5 iterations lie between: {sc:?}"
    );
    let err = |s: &pcsph::export::surface_stats::SurfaceStats| s.volume / particle_volume - 1.0;
    assert!(
        (0.0..0.05).contains(&err(&sa)),
        "raw volume {:+.4}",
        err(&sa)
    );
    assert!(
        (-0.23..-0.15).contains(&err(&sb)),
        "25 iterations: volume {:+.4}",
        err(&sb)
    );
    assert!(
        err(&sc).abs() < 0.015,
        "5 iterations: volume {:+.4}",
        err(&sc)
    );
    // The smoothed normals are unit vectors, one per vertex.
    assert_eq!(b.normals.len(), b.vertices.len());
    assert!(b.normals.iter().all(|n| (n.length() - 1.0).abs() < 1e-4));
}

#[test]
fn taubin_and_the_volume_correction_keep_a_noisy_spheres_volume() {
    let ball = noisy_ball(9.0, Vec3A::splat(0.2));
    let particle_volume = ball.len() as f64 * (DX as f64).powi(3);
    let stats = |text: &str| {
        let s = surface(&ball, &spec(text));
        (surface_stats(&s.vertices, &s.triangles), s.volume_offset)
    };
    let (raw, _) = stats(
        "mesh_smoothing_iters = 0\nmesh_normal_smoothing_iters = 0\nmesh_cleanup = false\n\
         mesh_volume = \"free\"\n",
    );
    let (taubin, _) = stats("mesh_smoothing = \"taubin\"\nmesh_volume = \"free\"\n");
    let (corrected, offset) = stats("");
    let (kept_raw, _) = stats("mesh_smoothing = \"taubin\"\nmesh_volume = \"raw\"\n");
    let err = |s: &pcsph::export::surface_stats::SurfaceStats| s.volume / particle_volume - 1.0;
    // Measured (3071 particles, radius 9 spacings; raw 3.77°, +2.33 % over Σ m/ρ):
    // - Taubin ×25 without correction: 1.96° (0.52 of raw), +2.91 % (Laplacian ×25: 0.70°,
    //   −18.9 %, the test above);
    // - Taubin with `mesh_volume = "raw"`: 1.96°, the raw mesh's volume to 1e-7;
    // - the defaults (Laplacian ×25, `mesh_volume = "particles"`): 0.67°, −0.26 %: the offset
    //   reaches its cap of one particle radius (0.6 DX) before the 19 % are back.
    let rel = |s: &pcsph::export::surface_stats::SurfaceStats| {
        s.roughness_mean_deg / raw.roughness_mean_deg
    };
    assert!((0.45..0.6).contains(&rel(&taubin)), "Taubin {taubin:?}");
    assert!(
        (err(&taubin) - err(&raw)).abs() < 0.01,
        "Taubin volume {:+.4} against raw {:+.4}",
        err(&taubin),
        err(&raw)
    );
    assert!((kept_raw.volume / raw.volume - 1.0).abs() < 1e-5);
    assert!(rel(&corrected) < 0.25, "{corrected:?}");
    assert!(
        err(&corrected).abs() < 0.005,
        "corrected {:+.4}",
        err(&corrected)
    );
    assert!(
        (0.5 * DX..=0.6 * DX + 1e-6).contains(&offset),
        "offset {offset} (cap 0.6 DX)"
    );
    assert_eq!(
        SurfaceParams::new(&spec(""), DX).post.volume,
        MeshVolume::Particles
    );
    assert_eq!(
        SurfaceParams::new(&spec("mesh_smoothing = \"taubin\""), DX)
            .post
            .smoothing,
        MeshSmoothing::Taubin
    );
}

#[test]
fn small_clusters_become_droplets_and_leave_the_mesh() {
    let mut p = noisy_ball(5.0, Vec3A::splat(0.2));
    let bulk = p.len();
    // A single particle and a pair of touching ones, far from the ball and from each other.
    p.push(Vec3A::new(0.5, 0.2, 0.2));
    p.push(Vec3A::new(0.2, 0.5, 0.2));
    p.push(Vec3A::new(0.2, 0.5, 0.2 + DX));
    let s = surface(&p, &spec("mesh_droplets = 3"));
    assert_eq!(s.droplets.len(), 2, "the lone particle and the pair");
    // Each sphere holds its piece's volume: the pair's is larger, both below 3 spacings³.
    let vol = |r: f32| 4.0 / 3.0 * std::f32::consts::PI * r.powi(3) / DX.powi(3);
    let (v0, v1) = (vol(s.droplet_radii[0]), vol(s.droplet_radii[1]));
    assert!(v0 > 0.1 && v1 > 0.1 && v0.max(v1) <= 3.0, "{v0} {v1}");
    let lo = s
        .vertices
        .iter()
        .fold(Vec3A::splat(f32::MAX), |a, &v| a.min(v));
    let hi = s
        .vertices
        .iter()
        .fold(Vec3A::splat(f32::MIN), |a, &v| a.max(v));
    assert!(
        hi.max_element() < 0.3 && lo.min_element() > 0.1,
        "{lo} {hi}"
    );
    // With droplets off everything is meshed: the far particles add vertices out there.
    let all = surface(&p, &spec("mesh_droplets = 0"));
    assert!(all.droplets.is_empty());
    assert!(all.vertices.iter().any(|v| v.x > 0.45));
    // The ball alone (no piece that small) has no droplets.
    assert!(surface(&p[..bulk], &spec("")).droplets.is_empty());
}

#[test]
fn fast_sparse_particles_are_foam_when_foam_is_on() {
    let mut p = noisy_ball(5.0, Vec3A::splat(0.2));
    let n_ball = p.len();
    p.push(Vec3A::new(0.5, 0.2, 0.2));
    let mut v = vec![Vec3A::ZERO; p.len()];
    v[n_ball] = Vec3A::new(3.0, 0.0, 0.0);
    let s = |text: &str| {
        reconstruct(
            std::path::Path::new("t"),
            &FluidParticles {
                velocities: Some(&v),
                ..FluidParticles::at(&p)
            },
            &SurfaceParams::new(&spec(text), DX),
        )
        .unwrap()
    };
    let on = s("foam_speed = 2.0");
    // The fast lone particle is foam (and still a droplet of the mesh); the ball's are not.
    assert_eq!((on.foam.len(), on.droplets.len()), (1, 1));
    assert_eq!(on.foam[0], p[n_ball]);
    let off = s("");
    assert_eq!((off.foam.len(), off.droplets.len()), (0, 1));
    let slow = s("foam_speed = 4.0");
    assert!(slow.foam.is_empty());
}

/// The files are compared vertex by vertex with a second reconstruction of the same
/// particles, so both run on one thread: splashsurf's parallel reconstruction numbers the
/// vertices in the order its threads finish (the same reason `pcsph export` is byte-exact
/// only on one thread, tests/reexport.rs).
#[test]
fn surface_files_read_back_with_other_readers() {
    pcsph::validate::sweep::on_one_thread(surface_files_read_back);
}

fn surface_files_read_back() {
    let mut p = noisy_ball(5.0, Vec3A::splat(0.2));
    p.push(Vec3A::new(0.5, 0.2, 0.2)); // one droplet
    let dir = tempfile::tempdir().unwrap();
    let info = common::run_info_3d(dir.path(), DX, "surface_files");
    let s = spec(
        "formats = [\"pov\", \"surface_vtp\", \"surface_obj\", \"surface_ply\"]\n\
         pov_fluid = \"mesh\"\nvtu_encoding = \"base64\"\n",
    );
    let mut sinks = pcsph::export::make_sinks(&s, &info).unwrap();
    let frame = FrameView {
        index: 3,
        time: 0.12,
        positions: &p,
        fields: vec![],
        fluid_volume: None,
    };
    let mut files = Vec::new();
    for sink in sinks.iter_mut() {
        sink.begin(&info).unwrap();
        files.extend(sink.frame(&frame).unwrap());
        sink.finish().unwrap();
    }
    assert_eq!(
        files,
        [
            "pov/frame_00003.inc",
            "surface/frame_00003.vtp",
            "surface/frame_00003.obj",
            "surface/frame_00003.ply"
        ]
    );
    let reference = surface(&p, &s);
    let (nv_mesh, nt_mesh) = (reference.vertices.len(), reference.triangles.len());
    // One droplet icosphere: 42 vertices, 80 triangles.
    let (nv, nt) = (nv_mesh + 42, nt_mesh + 80);

    // OBJ through tobj: groups water and droplets, positions as written.
    let (models, _) = tobj::load_obj(
        dir.path().join(&files[2]),
        &tobj::LoadOptions {
            single_index: true,
            triangulate: true,
            ..Default::default()
        },
    )
    .unwrap();
    let names: Vec<&str> = models.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(names, ["water", "droplets"]);
    let tris: usize = models.iter().map(|m| m.mesh.indices.len() / 3).sum();
    assert_eq!(tris, nt);
    let water = &models[0].mesh;
    assert_eq!(water.indices.len(), 3 * nt_mesh);
    assert_eq!(water.normals.len(), water.positions.len());
    let v0 = reference.vertices[reference.triangles[0][0] as usize];
    let w0 = water.indices[0] as usize;
    let got = Vec3A::new(
        water.positions[3 * w0],
        water.positions[3 * w0 + 1],
        water.positions[3 * w0 + 2],
    );
    assert!((got - v0).length() < 1e-6, "{got} vs {v0}");

    // PLY through ply-rs-bw: counts, a part tag per face, droplet faces last.
    use ply_rs_bw::parser::Parser;
    use ply_rs_bw::ply::{DefaultElement, Property};
    let mut f = std::fs::File::open(dir.path().join(&files[3])).unwrap();
    let ply = Parser::<DefaultElement>::new().read_ply(&mut f).unwrap();
    assert_eq!(ply.payload["vertex"].len(), nv);
    let faces = &ply.payload["face"];
    assert_eq!(faces.len(), nt);
    let part = |k: usize| match faces[k]["part"] {
        Property::UChar(u) => u,
        ref other => panic!("part is {other:?}"),
    };
    assert_eq!(
        (part(0), part(nt_mesh - 1), part(nt_mesh), part(nt - 1)),
        (0, 0, 1, 1)
    );
    match &faces[0]["vertex_indices"] {
        Property::ListUInt(ix) => assert_eq!(ix.as_slice(), &reference.triangles[0]),
        other => panic!("vertex_indices is {other:?}"),
    }
    match (
        &ply.payload["vertex"][5]["x"],
        &ply.payload["vertex"][5]["nz"],
    ) {
        (Property::Float(x), Property::Float(nz)) => {
            assert_eq!(*x, reference.vertices[5].x);
            assert!((nz - reference.normals[5].z).abs() < 1e-6);
        }
        other => panic!("{other:?}"),
    }

    // VTP through vtkio: PolyData with the points, triangles, normals and part.
    let vtk = vtkio::Vtk::import(dir.path().join(&files[1])).unwrap();
    let vtkio::model::DataSet::PolyData { pieces, .. } = vtk.data else {
        panic!("not PolyData");
    };
    let vtkio::model::Piece::Inline(piece) = &pieces[0] else {
        panic!("piece not inline");
    };
    assert_eq!(piece.points.len(), 3 * nv);
    let polys = piece.polys.as_ref().expect("polys");
    assert_eq!(polys.num_cells(), nt);
    let names: Vec<String> = piece
        .data
        .point
        .iter()
        .chain(&piece.data.cell)
        .map(|a| match a {
            vtkio::model::Attribute::DataArray(d) => d.name.clone(),
            vtkio::model::Attribute::Field { name, .. } => name.clone(),
        })
        .collect();
    assert_eq!(names, ["Normals", "part"]);

    // The POV-Ray include has the droplet as a sphere next to the mesh.
    let inc = std::fs::read_to_string(dir.path().join(&files[0])).unwrap();
    assert!(inc.contains("#declare DropletCount = 1;"));
    assert!(inc.contains("#declare Fluid = union {\nmesh2 {"));
    assert_eq!(inc.matches("sphere{").count(), 1);
    // pcsph check's reader of a run's files accepts them (surface/ files are not particles).
    assert!(
        pcsph::run_dir::layout::frame_file(pcsph::export::spec::OutputFormat::SurfaceObj, 3)
            == files[2]
    );
}

#[test]
fn surface_formats_are_refused_for_2d_runs() {
    let s: OutputSpec = toml::from_str("formats = [\"surface_obj\"]").unwrap();
    let e = s
        .validate(std::path::Path::new("flat.toml"), 2)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("flat.toml") && e.contains("surface_obj") && e.contains("3D"),
        "{e}"
    );
}
