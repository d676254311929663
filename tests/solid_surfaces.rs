//! The pipeline writes the scene's terrain and obstacles for ParaView and POV-Ray.

use std::process::Command;

fn run(scene: &str, out: &std::path::Path) {
    let o = Command::new(env!("CARGO_BIN_EXE_pcsph"))
        .args([
            "run",
            scene,
            "--preview",
            "--until",
            "0.02",
            "-q",
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn mesh_obstacle_is_written_as_vtp_that_vtkio_reads() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("spot");
    run("scenes/dambreak_spot.toml", &out);
    let vtk = vtkio::Vtk::import(out.join("obstacles.vtp")).expect("vtkio reads obstacles.vtp");
    let vtkio::model::DataSet::PolyData { pieces, .. } = vtk.data else {
        panic!("not PolyData")
    };
    let piece = pieces[0].load_piece_data(None).unwrap();
    // Spot: 2930 vertices, 5856 triangles.
    assert_eq!(piece.num_points(), 2930);
    assert_eq!(
        piece.polys.as_ref().map(|p| p.num_cells()).unwrap_or(0),
        5856
    );
}

#[test]
fn terrain_is_written_as_height_field_for_povray() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("casa");
    run("scenes/casa2009.toml", &out);
    let img = image::open(out.join("pov/terrain.png")).expect("terrain.png decodes");
    assert_eq!(img.color(), image::ColorType::L16);
    let inc = std::fs::read_to_string(out.join("pov/terrain.inc")).unwrap();
    assert!(
        inc.contains("height_field") && inc.contains("#declare Terrain"),
        "{inc}"
    );
    let scene = std::fs::read_to_string(out.join("pov/scene.pov")).unwrap();
    assert!(
        scene.contains("terrain.inc") && scene.contains("orthographic"),
        "casa2009 shot is orthographic"
    );
}
