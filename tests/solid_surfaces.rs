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

/// `pcsph check RUN --scene SCENE` reads every frame back against the scene's exact solids:
/// it reports the deepest particle and fails (exit 1, naming the frame) for a solid the water
/// is inside of.
#[test]
fn check_with_scene_reports_the_deepest_particle_inside_the_solids() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("terrain_spot");
    run("scenes/dambreak_terrain_spot.toml", &out);
    let check = |scene: &str| {
        Command::new(env!("CARGO_BIN_EXE_pcsph"))
            .args(["check", out.to_str().unwrap(), "--scene", scene])
            .output()
            .unwrap()
    };
    let o = check("scenes/dambreak_terrain_spot.toml");
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let depth: f32 = stdout
        .split("deepest particle inside a solid: ")
        .nth(1)
        .and_then(|s| s.split(' ').next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no deepest-particle line in: {stdout}"));
    // Preview spacing 0.05 m: within the default tolerance of 0.1 spacing.
    assert!((0.0..0.005).contains(&depth), "{depth}");
    // The wet-bed tank is 0.4 m wide; this water fills 1 m: most of it is inside its walls.
    let o = check("scenes/wetbed.toml");
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("frame_00000") && stderr.contains("inside a solid"),
        "{stderr}"
    );
}
