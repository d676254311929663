//! Baked boundary grid: analytic walls, a sloped heightfield, the disk cache and .vti export.

use glam::Vec3A;
use pcsph::boundary::grid::GridSpec;
use pcsph::boundary::{
    cache,
    dense::DenseGrid,
    grid::BoundaryGrid,
    shapes::{HalfSpace, SolidBox, Tank},
    SignedDistance, Union,
};
use pcsph::kernel::CubicSpline;
use pcsph::terrain::{solid::HeightmapSolid, Heightmap};

fn floor() -> HalfSpace {
    HalfSpace {
        point: Vec3A::new(0.0, 0.0, 0.2),
        normal: Vec3A::Z,
    }
}

/// A grid over the unit box with nodes on the lattice k·dx (h = 1.3 dx).
fn unit_box_spec(dx: f32, cell: f32, gravity: Vec3A) -> GridSpec {
    GridSpec {
        lo: Vec3A::ZERO,
        hi: Vec3A::ONE,
        cell,
        kernel: CubicSpline::new(1.3 * dx, 3),
        lattice_origin: Vec3A::ZERO,
        dx,
        gravity,
    }
}

#[test]
fn plane_and_box_in_3d() {
    let dx = 0.04;
    let k = CubicSpline::new(1.3 * dx, 3);
    let solid = Union(vec![
        Box::new(floor()),
        Box::new(SolidBox {
            min: Vec3A::new(0.4, 0.4, 0.0),
            max: Vec3A::new(0.6, 0.6, 0.5),
            dim: 3,
        }),
    ]);
    let g = BoundaryGrid::build(
        &solid,
        &unit_box_spec(dx, dx / 2.0, Vec3A::new(0.0, 0.0, -9.81)),
    );
    let wall = g.sample(Vec3A::new(0.15, 0.8, 0.2));
    assert!((wall.psi - 0.5).abs() < 0.01, "flat wall Ψ {}", wall.psi);
    assert!(wall.grad_psi.z < 0.0 && wall.grad_psi.x.abs() < 1e-2);
    let s = g.sample(Vec3A::new(0.8, 0.2, 0.233));
    assert!(
        (s.phi - 0.033).abs() < 1e-4 && (s.normal - Vec3A::Z).length() < 1e-3,
        "{s:?}"
    );
    // Deep in the solid the ghost-lattice sum is a quadrature of ∫W = 1.
    let deep = g.sample(Vec3A::new(0.8, 0.2, 0.0));
    assert!((deep.psi - 1.0).abs() < 0.02, "{}", deep.psi);
    assert!(deep.phi < -0.15);
    let far = g.sample(Vec3A::new(0.8, 0.8, 0.9));
    assert_eq!((far.psi, far.grad_psi), (0.0, Vec3A::ZERO));
    // Box side: φ and the x normal.
    let side = g.sample(Vec3A::new(0.63, 0.5, 0.35));
    assert!(
        (side.phi - 0.03).abs() < 1e-3 && (side.normal - Vec3A::X).length() < 1e-2,
        "{side:?}"
    );
    // A concave edge (box foot on the floor): three quarters of the kernel are solid.
    let edge = g.sample(Vec3A::new(0.6, 0.5, 0.2)).psi;
    assert!((edge - 0.75).abs() < 0.02, "concave edge Ψ {edge}");
    // Consistency with the exact distance within the band.
    let mut worst = 0.0f32;
    for i in 0..5000 {
        let u = Vec3A::new(
            (i as f32 * 0.618_034).fract(),
            (i as f32 * 0.414_214).fract(),
            (i as f32 * 0.732_051).fract(),
        );
        let d = solid.distance(u);
        if d.abs() < 2.0 * k.h() {
            worst = worst.max((g.sample(u).phi - d).abs());
        }
    }
    assert!(worst < 0.01, "{worst}");
}

fn slope() -> HeightmapSolid {
    // z = 0.5 + 0.2 x + 0.1 sin(y) over 2 m × 2 m, 0.04 m cells.
    let n = 51;
    let z = (0..n * n)
        .map(|k| {
            let (x, y) = ((k % n) as f32 * 0.04, (k / n) as f32 * 0.04);
            0.5 + 0.2 * x + 0.1 * (2.0 * y).sin()
        })
        .collect();
    HeightmapSolid::new(Heightmap::new(n, n, 0.04, 0.04, z))
}

#[test]
fn sloped_heightfield() {
    let t = slope();
    let dx = 0.04;
    let k = CubicSpline::new(1.3 * dx, 3);
    let g = BoundaryGrid::build(
        &t,
        &GridSpec {
            lo: Vec3A::ZERO,
            hi: Vec3A::new(2.0, 2.0, 1.5),
            cell: dx / 2.0,
            kernel: k,
            lattice_origin: Vec3A::ZERO,
            dx,
            gravity: Vec3A::new(0.0, 0.0, -9.81),
        },
    );
    let n_plane = Vec3A::new(-0.2, -0.2 * (2.0f32).cos(), 1.0).normalize(); // at y = 1 (d/dy 0.1 sin 2y = 0.2 cos 2y)
    let p0 = Vec3A::new(1.0, 1.0, t.surface_height(1.0, 1.0));
    for off in [-0.06f32, -0.02, 0.01, 0.05] {
        let p = p0 + n_plane * off;
        let s = g.sample(p);
        assert!((s.phi - off).abs() < 2.5e-3, "offset {off}: φ {}", s.phi);
        assert!((s.normal - n_plane).length() < 0.03, "{:?}", s.normal);
        assert_eq!(t.distance(p) < 0.0, off < 0.0);
    }
    // The ghosts are the lattice points within SEED_CLEARANCE·dx of the terrain or below: a
    // staircase whose mean level is φ = SEED_CLEARANCE·dx, where Ψ is ½ on average.
    let lift = pcsph::lattice::SEED_CLEARANCE * dx;
    let psi: Vec<f32> = (0..400)
        .map(|k| {
            let (x, y) = (
                0.6 + 0.04 * (k % 20) as f32 * 1.03,
                0.6 + 0.04 * (k / 20) as f32 * 0.97,
            );
            let q = Vec3A::new(x, y, t.surface_height(x, y));
            let s = g.sample(q);
            g.sample(q + s.normal * lift).psi
        })
        .collect();
    let mean = psi.iter().sum::<f32>() / psi.len() as f32;
    let spread = psi.iter().map(|p| (p - mean).abs()).fold(0.0f32, f32::max);
    println!("Ψ at φ = {lift}: mean {mean}, max deviation {spread}");
    assert!(
        (mean - 0.5).abs() < 0.02,
        "mean Ψ on the ghost staircase {mean}"
    );
    assert!(
        spread < 0.2,
        "Ψ on the ghost staircase deviates by {spread}"
    );
    let (band, all) = g.block_counts();
    assert!(band * 3 < all, "{band} of {all} blocks stored");
}

#[test]
fn cache_reuses_identical_grid_and_vti_reads_back() {
    let dir = tempfile::tempdir().unwrap();
    let t = slope();
    let k = CubicSpline::new(0.052, 3);
    let (lo, hi) = (Vec3A::ZERO, Vec3A::new(2.0, 2.0, 1.2));
    let g = Vec3A::new(0.0, 0.0, -9.81);
    let bake = |k: &CubicSpline, origin: Vec3A, gravity: Vec3A| {
        cache::load_or_build(
            dir.path(),
            &t,
            &GridSpec {
                lo,
                hi,
                cell: 0.04,
                kernel: *k,
                lattice_origin: origin,
                dx: 0.04,
                gravity,
            },
        )
        .unwrap()
    };
    let (a, cached_a) = bake(&k, lo, g);
    let (b, cached_b) = bake(&k, lo, g);
    assert!(!cached_a && cached_b);
    assert_eq!(a, b);
    let files: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
    assert_eq!(files.len(), 1, "no temp files left");
    // A different kernel, seed lattice origin or gravity is a different key.
    assert!(!bake(&CubicSpline::new(0.06, 3), lo, g).1);
    assert!(!bake(&k, Vec3A::splat(0.01), g).1);
    assert!(!bake(&k, lo, Vec3A::ZERO).1);

    let out = dir.path().join("b.vti");
    pcsph::export::vtk::write_vti(&out, &a.to_dense(2)).unwrap();
    let v = vtkio::Vtk::import(&out).unwrap();
    match v.data {
        vtkio::model::DataSet::ImageData { extent, pieces, .. } => {
            let n = (0..3).map(|k| (a.dims[k] - 1) / 2 + 1).collect::<Vec<_>>();
            if let vtkio::model::Extent::Ranges(r) = extent {
                assert_eq!(*r[0].end() as usize, n[0] - 1);
            }
            let piece = pieces[0].load_piece_data(None).unwrap();
            let phi = piece.data.point.iter().find_map(|a| match a {
                vtkio::model::Attribute::DataArray(d) if d.name == "phi" => {
                    d.data.clone().cast_into::<f32>()
                }
                _ => None,
            });
            assert_eq!(phi.unwrap().len(), n[0] * n[1] * n[2]);
        }
        other => panic!("not ImageData: {other:?}"),
    }
}

/// The sparse grid stores what the dense reference grid computes: same node positions and,
/// near walls, the same φ, Ψ, ∇Ψ and G up to the snorm16 quantisation of the vectors.
#[test]
fn sparse_agrees_with_dense_near_walls() {
    let g3 = Vec3A::new(0.0, 0.0, -9.81);
    for (dim, dx) in [(2usize, 0.02f32), (3, 0.04)] {
        let k = CubicSpline::new(1.3 * dx, dim);
        let mut hi = Vec3A::new(0.6, 0.5, 0.4);
        let gravity = if dim == 2 {
            Vec3A::new(0.0, -9.81, 0.0)
        } else {
            g3
        };
        if dim == 2 {
            hi.z = 0.0;
        }
        let tank = Tank {
            min: Vec3A::ZERO,
            max: hi,
            dim,
            open_top: true,
        };
        let slope = HalfSpace {
            point: Vec3A::new(0.3, 0.0, 0.0),
            normal: Vec3A::new(-0.4, 1.0, 0.3).normalize(),
        };
        let mut n = slope.normal;
        if dim == 2 {
            n.z = 0.0;
        }
        let slope = HalfSpace {
            point: slope.point,
            normal: n.normalize(),
        };
        let solid = Union(vec![Box::new(tank), Box::new(slope)]);
        let origin = Vec3A::new(0.003, 0.001, 0.0);
        let cell = if dim == 2 { dx / 2.0 } else { dx };
        let spec = GridSpec {
            lo: Vec3A::ZERO,
            hi,
            cell,
            kernel: k,
            lattice_origin: origin,
            dx,
            gravity,
        };
        let s = BoundaryGrid::build(&solid, &spec);
        let d = DenseGrid::build(&solid, &spec);
        assert!(
            (s.origin - d.origin).length() < 1e-6,
            "{:?} {:?}",
            s.origin,
            d.origin
        );
        let (mut checked, mut worst) = (0usize, [0.0f32; 4]);
        let (gmax, hmax) = d
            .grad_psi
            .iter()
            .zip(&d.hydro)
            .fold((0.0f32, 0.0f32), |a, (g, h)| {
                (
                    a.0.max(g.abs().max_element()),
                    a.1.max(h.abs().max_element()),
                )
            });
        for i in 0..d.phi.len() {
            if d.phi[i].abs() > 2.0 * k.h() {
                continue;
            }
            let c = [
                i % d.dims[0],
                (i / d.dims[0]) % d.dims[1],
                i / (d.dims[0] * d.dims[1]),
            ];
            let a = s.node(c);
            checked += 1;
            worst[0] = worst[0].max((a.phi - d.phi[i]).abs());
            worst[1] = worst[1].max((a.psi - d.psi[i]).abs());
            worst[2] = worst[2].max((a.grad_psi - d.grad_psi[i]).abs().max_element() / gmax);
            worst[3] = worst[3].max((a.hydro - d.hydro[i]).abs().max_element() / hmax);
            // Between nodes (all corners inside the band) both interpolate the same values.
            if d.phi[i].abs() > 2.0 * k.h() - 1.5 * cell || (0..dim).any(|a| c[a] + 1 >= d.dims[a])
            {
                continue;
            }
            let x = d.origin
                + Vec3A::new(c[0] as f32 + 0.37, c[1] as f32 + 0.61, c[2] as f32 + 0.23) * cell;
            let (sa, sb) = (s.sample(x), d.sample(x));
            worst[1] = worst[1].max((sa.psi - sb.psi).abs());
            worst[2] = worst[2].max((sa.grad_psi - sb.grad_psi).abs().max_element() / gmax);
        }
        assert!(checked > 1000, "{checked}");
        assert!(worst[0] < 1e-5 && worst[1] < 1e-5, "{dim}D φ/Ψ {worst:?}");
        assert!(
            worst[2] < 1e-4 && worst[3] < 1e-4,
            "{dim}D ∇Ψ/G (rel. to max) {worst:?}"
        );
        assert!(s.bytes() < d.bytes(), "{} vs {}", s.bytes(), d.bytes());
    }
}

/// Next to a box's convex corners and edges the interpolated φ must not exceed the exact
/// φ (otherwise the wall guard leaves particles inside the box); on its flat faces the
/// grid stays exact. Nodes sit at ±dx/2 around the corner, the worst case: there the plain
/// trilinear φ is half a cell too large at the corner.
#[test]
fn convex_corners_are_not_cut_into() {
    let dx = 0.02;
    let solid = SolidBox {
        min: Vec3A::splat(0.4),
        max: Vec3A::splat(0.6),
        dim: 3,
    };
    let g = BoundaryGrid::build(&solid, &unit_box_spec(dx, dx, Vec3A::ZERO));
    let at_corner = g.sample(Vec3A::splat(0.6)).phi;
    assert!(at_corner <= 1e-6, "grid φ {at_corner} at the corner");
    // Points within two cells of the top corner and its three edges.
    let mut worst = f32::NEG_INFINITY;
    for k in 0..4000u32 {
        let u = |s: u32| ((k.wrapping_mul(2654435761).wrapping_add(s) >> 8) % 1000) as f32 / 1000.0;
        let x = Vec3A::new(0.56 + 0.08 * u(1), 0.56 + 0.08 * u(7), 0.56 + 0.08 * u(13));
        worst = worst.max(g.sample(x).phi - solid.distance(x));
    }
    assert!(worst < 0.05 * dx, "grid φ exceeds the exact φ by {worst}");
    for x in [Vec3A::new(0.5, 0.5, 0.61), Vec3A::new(0.5, 0.39, 0.47)] {
        let (gp, e) = (g.sample(x).phi, solid.distance(x));
        assert!((gp - e).abs() < 1e-4, "face at {x}: grid {gp}, exact {e}");
    }
}
