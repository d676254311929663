//! Export time per frame and file size at 300k particles for every format.
//! `cargo run --profile test --example export_timing [N] [OUT_DIR]`

use std::time::Instant;

use glam::Vec3A;
use pcsph::export::frame::{Field, FieldData, FrameView};
use pcsph::export::spec::{
    OutputSpec, PlyEncoding, PovFluid, VtuCompression, VtuEncoding, VtuFormat,
};
use pcsph::export::{ply, png2d, pov, vtk};

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(300_000);
    let out = std::path::PathBuf::from(
        std::env::args()
            .nth(2)
            .unwrap_or_else(|| "/tmp/pcsph_timing".into()),
    );
    std::fs::create_dir_all(&out).unwrap();
    let dx = 0.01f32;
    let side = (n as f64).cbrt().ceil() as usize;
    let pos: Vec<Vec3A> = (0..n)
        .map(|i| {
            Vec3A::new(
                (i % side) as f32,
                ((i / side) % side) as f32,
                (i / side / side) as f32,
            ) * dx
        })
        .collect();
    let vel: Vec<Vec3A> = pos
        .iter()
        .map(|p| Vec3A::new(p.y, -p.x, 0.1 * p.z))
        .collect();
    let pres: Vec<f32> = pos
        .iter()
        .map(|p| 9810.0 * (side as f32 * dx - p.z))
        .collect();
    let dens: Vec<f32> = pres.iter().map(|p| 1000.0 + p * 1e-4).collect();
    let frame = FrameView {
        index: 0,
        time: 0.0,
        positions: &pos,
        fields: vec![
            Field {
                name: "velocity",
                data: FieldData::Vector(&vel),
            },
            Field {
                name: "pressure",
                data: FieldData::Scalar(&pres),
            },
            Field {
                name: "density",
                data: FieldData::Scalar(&dens),
            },
        ],
        fluid_volume: None,
    };
    let time = |name: &str, f: &mut dyn FnMut() -> u64| {
        f(); // warm up (page cache, rayon pool)
        let reps = 3;
        let t = Instant::now();
        let mut size = 0;
        for _ in 0..reps {
            size = f();
        }
        let ms = t.elapsed().as_secs_f64() * 1e3 / reps as f64;
        println!(
            "{name:<28} {ms:>9.1} ms/frame {:>9.2} MB",
            size as f64 / 1e6
        );
    };
    println!("{n} particles ({side}^3 lattice, spacing {dx} m), fields velocity pressure density");
    for (enc, comp) in [
        (VtuEncoding::Raw, VtuCompression::None),
        (VtuEncoding::Raw, VtuCompression::Zlib),
        (VtuEncoding::Base64, VtuCompression::None),
        (VtuEncoding::Base64, VtuCompression::Zlib),
    ] {
        let f = VtuFormat {
            encoding: enc,
            compression: comp,
        };
        time(&format!("vtu {enc:?} {comp:?}"), &mut || {
            vtk::write_vtu(&out.join("f.vtu"), &frame, f).unwrap()
        });
    }
    time("vtu read (raw)", &mut || {
        vtk::write_vtu(&out.join("r.vtu"), &frame, VtuFormat::default()).unwrap();
        let t = Instant::now();
        pcsph::export::vtk_read::read_vtu(&out.join("r.vtu")).unwrap();
        (t.elapsed().as_secs_f64() * 1e6) as u64
    });
    for enc in [PlyEncoding::Binary, PlyEncoding::Ascii] {
        time(&format!("ply {enc:?}"), &mut || {
            ply::write_ply(&out.join("f.ply"), &frame, enc).unwrap()
        });
    }
    for kind in [PovFluid::Spheres, PovFluid::Blob, PovFluid::Mesh] {
        let spec = OutputSpec {
            pov_fluid: kind,
            ..OutputSpec::default()
        };
        let params = pov::PovFluidParams::new(&spec, dx);
        time(&format!("pov {kind:?}"), &mut || {
            pov::write_frame_inc(&out.join(format!("{kind:?}.inc")), &frame, 3, &params).unwrap()
        });
    }
    // 2D: the same count on a square lattice in the z = 0 plane.
    let s2 = (n as f64).sqrt().ceil() as usize;
    let pos2: Vec<Vec3A> = (0..n)
        .map(|i| Vec3A::new((i % s2) as f32, (i / s2) as f32, 0.0) * dx)
        .collect();
    let p2: Vec<f32> = pos2
        .iter()
        .map(|p| 9810.0 * (s2 as f32 * dx - p.y))
        .collect();
    let f2 = FrameView {
        index: 0,
        time: 0.0,
        positions: &pos2,
        fields: vec![Field {
            name: "pressure",
            data: FieldData::Scalar(&p2),
        }],
        fluid_volume: None,
    };
    let dom = (Vec3A::ZERO, Vec3A::new(s2 as f32 * dx, s2 as f32 * dx, 0.0));
    time("png 2D pressure 800x500", &mut || {
        png2d::write_pressure_png(&out.join("p.png"), &f2, dom, dx, [800, 500], None).unwrap()
    });
}
