//! `cargo bench --bench boundary`: build time, memory and sample cost of the boundary grid for
//! a 10 m × 10 m terrain at dx 0.04, with nodes at dx and dx/2, and its largest |φ| error in
//! the band against the exact distance. Prints the figures; asserts nothing.

use pcsph::boundary::grid::GridSpec;
use std::path::Path;
use std::time::Instant;

use glam::Vec3A;
use pcsph::boundary::grid::BoundaryGrid;
use pcsph::kernel::CubicSpline;
use pcsph::terrain::{solid::HeightmapSolid, Fit, TerrainSpec};

fn main() {
    let dx = 0.04f32;
    let mut s = TerrainSpec::new("gz_dem_squared_float32.tif");
    s.fit = Some(Fit {
        size: [10.0, 10.0],
        origin: [0.0, 0.0],
        base: 0.0,
        relief: Some(1.5),
    });
    s.cell = Some(dx as f64);
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/dem");
    let (hm, _) = s.heightmap(&dir).unwrap();
    let solid = HeightmapSolid::new(hm);
    let k = CubicSpline::new(1.3 * dx, 3);
    for cell in [dx, dx / 2.0] {
        let t = Instant::now();
        let g = BoundaryGrid::build(
            &solid,
            &GridSpec {
                lo: Vec3A::ZERO,
                hi: Vec3A::new(10.0, 10.0, 2.5),
                cell,
                kernel: k,
                lattice_origin: Vec3A::ZERO,
                dx,
                gravity: Vec3A::new(0.0, 0.0, -9.81),
            },
        );
        let build = t.elapsed().as_secs_f64();
        let n: usize = g.dims.iter().product();
        let (band, all) = g.block_counts();
        // Sample cost: points spread over the domain and points near the surface.
        let m = 2_000_000;
        let pts: Vec<Vec3A> = (0..m)
            .map(|i| {
                let u = (
                    (i as f32 * 0.618_034).fract(),
                    (i as f32 * 0.414_214).fract(),
                    (i as f32 * 0.732_051).fract(),
                );
                let (x, y) = (u.0 * 10.0, u.1 * 10.0);
                Vec3A::new(x, y, solid.surface_height(x, y) + (u.2 - 0.3) * 0.3)
            })
            .collect();
        let t = Instant::now();
        let mut acc = 0.0f32;
        for p in &pts {
            acc += g.sample(*p).phi;
        }
        let ns = t.elapsed().as_secs_f64() * 1e9 / m as f64;
        let far: Vec<Vec3A> = pts.iter().map(|p| Vec3A::new(p.x, p.y, 2.3)).collect();
        let t = Instant::now();
        for p in &far {
            acc += g.sample(*p).psi;
        }
        let ns_far = t.elapsed().as_secs_f64() * 1e9 / m as f64;
        // Accuracy near the surface against the exact distance.
        let mut worst = 0.0f32;
        for p in pts.iter().step_by(97) {
            let e = pcsph::boundary::SignedDistance::distance(&solid, *p);
            if e.abs() < 2.0 * k.h() {
                worst = worst.max((g.sample(*p).phi - e).abs());
            }
        }
        println!(
            "cell {cell}: dims {:?} ({n} nodes, dense would be {:.0} MB at 56 B/node), band blocks {band}/{all}, stored {:.1} MB, build {build:.2} s, sample near surface {ns:.1} ns, far {ns_far:.1} ns, max |dphi| in band {worst:.2e} ({acc:.1})",
            g.dims,
            n as f64 * 56.0 / 1e6,
            g.bytes() as f64 / 1e6
        );
    }
}
