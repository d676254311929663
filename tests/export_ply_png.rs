//! PLY read back bit-exact (binary and ASCII) with ply-rs-bw; 2D PNG plots decode and show
//! the pressure colours; terrain and obstacle POV writers.

mod common;

use common::{bits, bits3, synthetic};
use glam::Vec3A;
use pcsph::export::frame::FieldValues;
use pcsph::export::ply::{read_ply, write_ply};
use pcsph::export::png2d::{colour_map, plot_velocity_segments, write_pressure_png};
use pcsph::export::pov::{write_pov_mesh, write_terrain_pov, HeightGrid};
use pcsph::export::spec::PlyEncoding;

#[test]
fn ply_round_trips_bit_exact() {
    let dir = tempfile::tempdir().unwrap();
    let s = synthetic(2000, 3, 11);
    let fields = ["velocity", "pressure", "density", "id"];
    for enc in [PlyEncoding::Binary, PlyEncoding::Ascii] {
        let path = dir.path().join(format!("{enc:?}.ply"));
        write_ply(&path, &s.view(0, 0.0, &fields), enc).unwrap();
        let back = read_ply(&path).unwrap();
        assert_eq!(bits3(&back.positions), bits3(&s.positions), "{enc:?}");
        let names: Vec<&str> = back.fields.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, fields, "{enc:?}");
        assert!(
            matches!(back.field("velocity"), Some(FieldValues::Vector(v)) if bits3(v) == bits3(&s.velocity))
        );
        assert!(
            matches!(back.field("pressure"), Some(FieldValues::Scalar(v)) if bits(v) == bits(&s.pressure))
        );
        assert!(
            matches!(back.field("density"), Some(FieldValues::Scalar(v)) if bits(v) == bits(&s.density))
        );
        assert_eq!(back.field("id"), Some(&FieldValues::UInt(s.id.clone())));
    }
    let text = std::fs::read(dir.path().join("Binary.ply")).unwrap();
    let head = String::from_utf8_lossy(&text[..300]);
    assert!(head.contains("format binary_little_endian 1.0"));
    assert!(head.contains("property float vx\nproperty float vy\nproperty float vz\n"));
    assert!(head.contains("property uint id\n"));
    // Truncation is an error.
    let path = dir.path().join("Binary.ply");
    std::fs::write(&path, &text[..text.len() - 10]).unwrap();
    assert!(read_ply(&path).is_err());
}

#[test]
fn pressure_png_shows_the_colour_map() {
    let dir = tempfile::tempdir().unwrap();
    // Left half low pressure (blue), right half high (red).
    let mut pos = Vec::new();
    let mut p = Vec::new();
    for i in 0..60 {
        for j in 0..30 {
            pos.push(Vec3A::new(
                0.01 + 0.02 * i as f32,
                0.01 + 0.02 * j as f32,
                0.0,
            ));
            p.push(if i < 30 { 0.0 } else { 1000.0 });
        }
    }
    let view = pcsph::export::frame::FrameView {
        index: 0,
        time: 0.0,
        positions: &pos,
        fields: vec![pcsph::export::frame::Field {
            name: "pressure",
            data: pcsph::export::frame::FieldData::Scalar(&p),
        }],
        fluid_volume: None,
    };
    let path = dir.path().join("p.png");
    let domain = (Vec3A::ZERO, Vec3A::new(1.2, 0.6, 0.0));
    write_pressure_png(&path, &view, domain, 0.02, [800, 500], None).unwrap();
    let img = image::open(&path).unwrap().into_rgb8();
    assert_eq!(img.dimensions(), (800, 500));
    let count =
        |c: plotters::style::RGBColor| img.pixels().filter(|px| px.0 == [c.0, c.1, c.2]).count();
    let (blue, red) = (count(colour_map(0.0)), count(colour_map(1.0)));
    assert!(blue > 5000 && red > 5000, "blue {blue} red {red} pixels");
    // The frame without pressure is an input error.
    let none = pcsph::export::frame::FrameView {
        fields: vec![],
        ..view.clone()
    };
    assert!(write_pressure_png(&path, &none, domain, 0.02, [800, 500], None).is_err());
}

#[test]
fn velocity_segments_png() {
    let dir = tempfile::tempdir().unwrap();
    let pos: Vec<Vec3A> = (0..400)
        .map(|i| Vec3A::new((i % 20) as f32 * 0.05, (i / 20) as f32 * 0.05, 0.0))
        .collect();
    let vel: Vec<Vec3A> = pos
        .iter()
        .map(|p| Vec3A::new(-(p.y - 0.5), p.x - 0.5, 0.0))
        .collect();
    let path = dir.path().join("v.png");
    plot_velocity_segments(&path, &pos, &vel, "divergence test").unwrap();
    let img = image::open(&path).unwrap().into_rgb8();
    let blue = img.pixels().filter(|p| p.0[2] > 200 && p.0[0] < 80).count();
    assert!(blue > 500, "{blue} blue segment pixels");
    assert!(plot_velocity_segments(&path, &pos, &vel[1..], "x").is_err());
}

#[test]
fn terrain_png_and_inc() {
    let dir = tempfile::tempdir().unwrap();
    let (nx, ny) = (4, 3);
    let z: Vec<f32> = (0..nx * ny).map(|k| k as f32).collect();
    let h = HeightGrid {
        nx,
        ny,
        cell: [2.0, 5.0],
        origin: [10.0, 20.0],
        z: &z,
    };
    let (png, inc) = write_terrain_pov(dir.path(), &h).unwrap();
    let img = image::open(&png).unwrap().into_luma16();
    assert_eq!(img.dimensions(), (4, 3));
    // Row 0 of the image is the north (largest y) row: z = 8..11; bottom-left is z = 0.
    assert_eq!(img.get_pixel(0, 2).0[0], 0);
    assert_eq!(img.get_pixel(3, 0).0[0], 65535);
    let text = std::fs::read_to_string(inc).unwrap();
    assert!(text.contains("scale <6, 11, 10>"), "{text}");
    assert!(text.contains("TerrainMin = <10,0,20>"), "{text}");
    let bad = HeightGrid { z: &z[1..], ..h };
    assert!(write_terrain_pov(dir.path(), &bad).is_err());
    let obst = dir.path().join("obstacles.inc");
    write_pov_mesh(
        &obst,
        "Obstacles",
        &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 2.0]],
        &[[0, 1, 2]],
        3,
    )
    .unwrap();
    let t = std::fs::read_to_string(&obst).unwrap();
    assert!(
        t.contains("#declare Obstacles = mesh2") && t.contains("<0,2,1>"),
        "{t}"
    );
    assert!(write_pov_mesh(&obst, "Obstacles", &[[0.0; 3]], &[[0, 1, 2]], 3).is_err());
}
