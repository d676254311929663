//! `pcsph export`: a run's frames written again from its particle files equal what the run
//! itself writes, and run.json lists them.

use std::path::Path;
use std::process::Output;

mod common;
use common::pcsph_output as pcsph;

fn ok(o: &Output) -> String {
    assert!(
        o.status.success(),
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// One thread: splashsurf's parallel reconstruction orders (and rounds) the surface mesh by
/// thread timing, so only a one-thread mesh is the same file every time.
fn run_preview(scene: &Path, out: &Path) {
    ok(&pcsph(&[
        "--threads",
        "1",
        "run",
        scene.to_str().unwrap(),
        "--preview",
        "--until",
        "0.04",
        "-q",
        "--out",
        out.to_str().unwrap(),
    ]));
}

/// The 2D dam break at preview spacing to `until` seconds (VTU, PLY and PNG frames).
fn run_2d(out: &Path, until: &str) {
    ok(&pcsph(&[
        "run",
        "scenes/dambreak2d.toml",
        "--preview",
        "--until",
        until,
        "-q",
        "--out",
        out.to_str().unwrap(),
    ]));
}

fn manifest(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("run.json")).unwrap()).unwrap()
}

/// CASA 2009 at preview spacing, once with its PLY and POV-Ray output and once with PLY only
/// (the same scene, terrain path made absolute): `pcsph export --formats pov` of the second
/// (both on one thread) writes the first's POV-Ray files byte for byte (surface meshes of every frame, the terrain
/// height field, scene.pov) and lists them in run.json; the run then passes `pcsph check`.
#[test]
fn exported_pov_frames_equal_the_ones_the_run_writes() {
    let dir = tempfile::tempdir().unwrap();
    let with_pov = dir.path().join("with_pov");
    run_preview(Path::new("scenes/casa2009.toml"), &with_pov);

    let terrain = std::fs::canonicalize("terrains/casa2009.asc").unwrap();
    let text = std::fs::read_to_string("scenes/casa2009.toml").unwrap();
    let ply_only_text = text
        .replace("\"../terrains/casa2009.asc\"", &format!("{:?}", terrain))
        .replace("formats = [\"ply\", \"pov\"]", "formats = [\"ply\"]");
    assert_ne!(ply_only_text, text);
    assert!(ply_only_text.contains("formats = [\"ply\"]"));
    let scene = dir.path().join("casa2009.toml");
    std::fs::write(&scene, ply_only_text).unwrap();
    let ply_only = dir.path().join("ply_only");
    run_preview(&scene, &ply_only);
    assert!(!ply_only.join("pov").exists());

    let out = ok(&pcsph(&[
        "--threads",
        "1",
        "export",
        ply_only.to_str().unwrap(),
        "--formats",
        "pov",
        "-q",
    ]));
    let frames = manifest(&with_pov)["frames"].as_array().unwrap().len();
    assert_eq!(frames, 3, "frames at 0, 0.02, 0.04 s");
    assert!(out.contains(&format!("exported {frames} frames")), "{out}");

    for k in 0..frames {
        let inc = format!("pov/frame_{k:05}.inc");
        let a = std::fs::read(with_pov.join(&inc)).unwrap();
        let b = std::fs::read(ply_only.join(&inc)).unwrap();
        assert!(
            String::from_utf8_lossy(&b).contains("mesh2"),
            "{inc} is a mesh"
        );
        assert!(a == b, "{inc} differs from the run's own");
    }
    for f in ["pov/scene.pov", "pov/terrain.inc", "pov/terrain.png"] {
        assert!(
            std::fs::read(with_pov.join(f)).unwrap() == std::fs::read(ply_only.join(f)).unwrap(),
            "{f} differs"
        );
    }
    let m = manifest(&ply_only);
    assert!(m["formats"].as_array().unwrap().iter().any(|f| f == "pov"));
    for (k, rec) in m["frames"].as_array().unwrap().iter().enumerate() {
        let files: Vec<&str> = rec["files"]
            .as_array()
            .unwrap()
            .iter()
            .map(|f| f.as_str().unwrap())
            .collect();
        assert_eq!(
            files,
            [
                format!("ply/frame_{k:05}.ply"),
                format!("pov/frame_{k:05}.inc")
            ]
        );
    }
    ok(&pcsph(&["check", ply_only.to_str().unwrap()]));

    // Another look of one frame: blob components instead of the mesh, the others untouched.
    let before = std::fs::read(ply_only.join("pov/frame_00000.inc")).unwrap();
    ok(&pcsph(&[
        "export",
        ply_only.to_str().unwrap(),
        "--formats",
        "pov",
        "--pov-fluid",
        "blob",
        "--first",
        "1",
        "--last",
        "1",
        "-q",
    ]));
    let blob = std::fs::read_to_string(ply_only.join("pov/frame_00001.inc")).unwrap();
    assert!(
        blob.contains("blob") && !blob.contains("mesh2"),
        "frame 1 is a blob"
    );
    assert_eq!(
        std::fs::read(ply_only.join("pov/frame_00000.inc")).unwrap(),
        before
    );
    assert_eq!(manifest(&ply_only)["frames"], m["frames"]);
}

/// Bad requests are input errors (exit 1) that name the flag or file and say what to do, and
/// leave run.json as it was.
#[test]
fn bad_exports_exit_1_naming_the_problem() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    run_2d(&run, "0.02");
    let before = std::fs::read(run.join("run.json")).unwrap();
    let r = run.to_str().unwrap();
    let missing = dir.path().join("missing");
    for (args, expect) in [
        (
            vec!["export", r, "--formats", "obj"],
            "unknown format 'obj'",
        ),
        (
            vec!["export", r, "--formats", "pov", "--last", "99"],
            "--first/--last",
        ),
        (
            vec![
                "export",
                r,
                "--formats",
                "pov",
                "--first",
                "2",
                "--last",
                "1",
            ],
            "first ≤ last",
        ),
        (
            vec!["export", missing.to_str().unwrap(), "--formats", "pov"],
            "run.json",
        ),
        // A 2D run has no surface to mesh.
        (
            vec!["export", r, "--formats", "pov", "--pov-fluid", "mesh"],
            "--pov-fluid",
        ),
    ] {
        let o = pcsph(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert!(err.contains(expect), "{args:?}: {err}");
        assert!(err.contains("Fix"), "{args:?}: {err}");
    }
    assert_eq!(std::fs::read(run.join("run.json")).unwrap(), before);
}

/// Exporting one frame of a run that has `.vtu` files rewrites that frame's file identically
/// and leaves `frames.pvd` listing every frame, before and after it, for ParaView; a format
/// exported for some frames only keeps the run directory consistent for `pcsph check`.
#[test]
fn exporting_one_vtu_frame_keeps_the_whole_collection() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    run_2d(&run, "0.04");
    let pvd = pcsph::export::pvd::read_pvd(&run.join("frames.pvd")).unwrap();
    assert_eq!(pvd.len(), 3);
    let vtu = run.join("vtk/frame_00001.vtu");
    let before = std::fs::read(&vtu).unwrap();
    std::fs::remove_file(&vtu).unwrap();
    ok(&pcsph(&[
        "export",
        run.to_str().unwrap(),
        "--formats",
        "vtu",
        "--first",
        "1",
        "--last",
        "1",
        "-q",
    ]));
    assert!(
        std::fs::read(&vtu).unwrap() == before,
        "frame 1's .vtu differs"
    );
    assert_eq!(
        pcsph::export::pvd::read_pvd(&run.join("frames.pvd")).unwrap(),
        pvd
    );
    ok(&pcsph(&["check", run.to_str().unwrap()]));

    // A new format for part of the run: listed for those frames, but `formats` (what every
    // frame has) gains it only once every frame has its file.
    let has_pov = || {
        manifest(&run)["formats"]
            .as_array()
            .unwrap()
            .iter()
            .any(|f| f == "pov")
    };
    assert!(!has_pov());
    ok(&pcsph(&[
        "export",
        run.to_str().unwrap(),
        "--formats",
        "pov",
        "--last",
        "0",
        "-q",
    ]));
    assert!(!has_pov());
    assert!(manifest(&run)["frames"][0]["files"]
        .as_array()
        .unwrap()
        .iter()
        .any(|f| f == "pov/frame_00000.inc"));
    ok(&pcsph(&["check", run.to_str().unwrap()]));
    ok(&pcsph(&[
        "export",
        run.to_str().unwrap(),
        "--formats",
        "pov",
        "-q",
    ]));
    assert!(has_pov());
    ok(&pcsph(&["check", run.to_str().unwrap()]));
}
