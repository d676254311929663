//! `pcsph terrain` and `pcsph sdf` through the binary.

use std::path::Path;

mod common;
use common::pcsph;

fn dem(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/dem")
        .join(name)
        .to_string_lossy()
        .into_owned()
}

#[test]
fn info_prints_the_numbers() {
    let o = pcsph()
        .args(["terrain", &dem("landlab_hugo_site.asc"), "--info"])
        .output()
        .unwrap();
    assert!(o.status.success());
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(
        s.contains("76 x 55")
            && s.contains("1660 .. 1711")
            && s.contains("nodata: 2028 of 4180")
            && s.contains("local"),
        "{s}"
    );
}

#[test]
fn png16_with_sidecar() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("t.png");
    let o = pcsph()
        .args([
            "terrain",
            &dem("gz_dem_squared_float32.tif"),
            "--fit",
            "10,10",
            "--cell",
            "0.1",
            "--png16",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let img = image::open(&out).unwrap();
    assert_eq!(
        (img.width(), img.height(), img.color()),
        (101, 101, image::ColorType::L16)
    );
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("t.json")).unwrap()).unwrap();
    assert!((j["cell"][0].as_f64().unwrap() - 0.1).abs() < 1e-9);
    assert!(j["z_max"].as_f64().unwrap() > j["z_min"].as_f64().unwrap());
}

#[test]
fn bad_inputs_exit_1_with_a_message() {
    let o = pcsph()
        .args([
            "terrain",
            &dem("alps-montblanc_16bit.png"),
            "--png16",
            "/tmp/never.png",
        ])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("alps-montblanc_16bit.png") && e.contains("--z-range"),
        "{e}"
    );
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("N10E010.hgt");
    std::fs::write(&bad, [0u8; 10]).unwrap();
    let o = pcsph()
        .args(["terrain"])
        .arg(&bad)
        .arg("--info")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("N10E010.hgt"));
}

#[test]
fn sdf_of_a_mesh_writes_vti_and_caches() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/mesh/spot_triangulated.obj");
    let vti = dir.path().join("spot.vti");
    let run = || {
        pcsph()
            .arg("sdf")
            .arg(&mesh)
            .args(["--cell", "0.04", "--vti"])
            .arg(&vti)
            .arg("--cache")
            .arg(dir.path().join("cache"))
            .output()
            .unwrap()
    };
    let a = run();
    assert!(a.status.success(), "{}", String::from_utf8_lossy(&a.stderr));
    assert!(String::from_utf8_lossy(&a.stderr).contains("built"));
    let b = run();
    assert!(String::from_utf8_lossy(&b.stderr).contains("cached"));
    assert!(vtkio::Vtk::import(&vti).is_ok());
}
