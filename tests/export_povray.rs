//! Render a small frame with the real POV-Ray through `render/render.sh` and check that water
//! appears where the particles are. CI installs povray (`apt-get install -y povray`).

mod common;

use std::path::Path;
use std::process::Command;

use glam::Vec3A;
use pcsph::export::shot::write_scene_pov;
use pcsph::export::spec::{OutputSpec, PovFluid};

fn require_povray() {
    let ok = Command::new("povray").arg("--version").output().is_ok();
    assert!(
        ok,
        "povray is not installed: install it with `apt-get update && apt-get install -y povray` (CI does)"
    );
}

/// Mean (r, g, b) of the pixels with x in [x0, x1) (fractions of the width), rows in the
/// lower two thirds of the image (where the ground and the water are).
fn mean_rgb(img: &image::RgbImage, x0: f32, x1: f32) -> [f32; 3] {
    let (w, h) = img.dimensions();
    let mut s = [0f64; 3];
    let mut n = 0f64;
    for y in h / 3..h {
        for x in (x0 * w as f32) as u32..(x1 * w as f32) as u32 {
            let p = img.get_pixel(x, y);
            for c in 0..3 {
                s[c] += p[c] as f64;
            }
            n += 1.0;
        }
    }
    s.map(|v| (v / n) as f32)
}

fn render(run: &Path, fluid: PovFluid) -> image::RgbImage {
    let info = common::run_info_3d(run, 0.02, "povray_test");
    let spec = OutputSpec {
        formats: vec![pcsph::export::spec::OutputFormat::Pov],
        pov_fluid: fluid,
        pov_radius: 0.8,
        ..OutputSpec::default()
    };
    // A block of water filling the left third of the tank: x in [0, 0.33], z up to 0.25.
    let mut pos = Vec::new();
    for i in 0..17 {
        for j in 0..25 {
            for k in 0..13 {
                pos.push(Vec3A::new(
                    0.01 + 0.02 * i as f32,
                    0.01 + 0.02 * j as f32,
                    0.01 + 0.02 * k as f32,
                ));
            }
        }
    }
    common::write_pov_frame(&info, &spec, &pos);
    write_scene_pov(&info, "wetbed", run).unwrap();
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("render/render.sh");
    let out = Command::new("bash")
        .arg(&script)
        .arg(run)
        .args(["--width", "160", "--height", "120"])
        .output()
        .unwrap();
    let log = std::fs::read_to_string(run.join("render/povray.log")).unwrap_or_default();
    assert!(
        out.status.success(),
        "render.sh failed: {}\n{}\n{log}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    image::open(run.join("render/frame_00000.png"))
        .unwrap()
        .into_rgb8()
}

fn assert_water_on_the_left(img: &image::RgbImage, what: &str) {
    let left = mean_rgb(img, 0.05, 0.35);
    let right = mean_rgb(img, 0.65, 0.95);
    // Ground is sandstone (r > b); water over it is tinted blue by the interior fade.
    let blue = |c: [f32; 3]| c[2] - c[0];
    assert!(
        blue(left) > blue(right) + 15.0,
        "{what}: expected bluer pixels on the left (water) than on the right (ground): left {left:?}, right {right:?}"
    );
    assert!(
        blue(right) < 0.0,
        "{what}: the right should show the sandstone ground: {right:?}"
    );
}

#[test]
fn povray_renders_water_where_the_particles_are() {
    require_povray();
    for fluid in [PovFluid::Spheres, PovFluid::Mesh] {
        let dir = tempfile::tempdir().unwrap();
        let img = render(dir.path(), fluid);
        // For looking at the picture: PCSPH_KEEP_RENDER=/some/dir cargo test --test export_povray
        if let Ok(keep) = std::env::var("PCSPH_KEEP_RENDER") {
            img.save(Path::new(&keep).join(format!("{fluid:?}.png")))
                .unwrap();
        }
        assert_water_on_the_left(&img, &format!("{fluid:?}"));
    }
}
