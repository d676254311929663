//! `.vtu` / `.pvd` / `.vti` / `.vtp`: written by the hand-made writers, read back by our reader
//! (bit-exact) and by vtkio 0.6 (an independent parser).

mod common;

use common::{bits, bits3, synthetic};
use pcsph::export::frame::FieldValues;
use pcsph::export::pvd::{read_pvd, PvdWriter};
use pcsph::export::spec::{VtuCompression, VtuEncoding, VtuFormat};
use pcsph::export::vtk::{write_vtp_surface, write_vtu};
use pcsph::export::vtk_read::read_vtu;
use vtkio::model::{Attribute, DataSet, Piece, Vtk};

const FIELDS: [&str; 4] = ["velocity", "pressure", "density", "id"];

fn all_formats() -> Vec<VtuFormat> {
    let mut v = Vec::new();
    for encoding in [VtuEncoding::Raw, VtuEncoding::Base64] {
        for compression in [VtuCompression::None, VtuCompression::Zlib] {
            v.push(VtuFormat {
                encoding,
                compression,
            });
        }
    }
    v
}

fn assert_same(back: &pcsph::export::frame::ParticleFrame, s: &common::Synthetic, fields: &[&str]) {
    assert_eq!(bits3(&back.positions), bits3(&s.positions));
    let names: Vec<&str> = back.fields.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, fields);
    for (name, v) in &back.fields {
        match (name.as_str(), v) {
            ("velocity", FieldValues::Vector(v)) => assert_eq!(bits3(v), bits3(&s.velocity)),
            ("pressure", FieldValues::Scalar(v)) => assert_eq!(bits(v), bits(&s.pressure)),
            ("density", FieldValues::Scalar(v)) => assert_eq!(bits(v), bits(&s.density)),
            ("id", FieldValues::UInt(v)) => assert_eq!(v, &s.id),
            (n, v) => panic!("unexpected field {n}: {v:?}"),
        }
    }
}

#[test]
fn vtu_round_trips_bit_exact_raw_and_zlib() {
    let dir = tempfile::tempdir().unwrap();
    // More than one zlib block (ZLIB_BLOCK = 256 KiB) for the positions.
    let s = synthetic(30_000, 3, 1);
    for f in all_formats() {
        let path = dir
            .path()
            .join(format!("f_{:?}_{:?}.vtu", f.encoding, f.compression));
        let view = s.view(3, 0.125, &FIELDS);
        write_vtu(&path, &view, f).unwrap();
        let back = read_vtu(&path).unwrap();
        assert_eq!(back.time, Some(0.125));
        assert_same(&back, &s, &FIELDS);
    }
    let raw = std::fs::metadata(dir.path().join("f_Raw_None.vtu"))
        .unwrap()
        .len();
    let z = std::fs::metadata(dir.path().join("f_Raw_Zlib.vtu"))
        .unwrap()
        .len();
    assert!(z < raw, "zlib {z} should be smaller than raw {raw}");
}

#[test]
fn only_requested_fields_are_written() {
    let dir = tempfile::tempdir().unwrap();
    let s = synthetic(100, 2, 2);
    let path = dir.path().join("p.vtu");
    write_vtu(&path, &s.view(0, 0.0, &["pressure"]), VtuFormat::default()).unwrap();
    let back = read_vtu(&path).unwrap();
    assert_same(&back, &s, &["pressure"]);
}

#[test]
fn vtkio_reads_the_uncompressed_base64_vtu() {
    let dir = tempfile::tempdir().unwrap();
    let s = synthetic(1000, 3, 3);
    let path = dir.path().join("a.vtu");
    let f = VtuFormat {
        encoding: VtuEncoding::Base64,
        compression: VtuCompression::None,
    };
    write_vtu(&path, &s.view(0, 0.0, &FIELDS), f).unwrap();
    let vtk = Vtk::import(&path).expect("vtkio parses the inline base64 .vtu");
    let DataSet::UnstructuredGrid { pieces, .. } = vtk.data else {
        panic!("not an unstructured grid")
    };
    let piece = match &pieces[0] {
        Piece::Inline(p) => (**p).clone(),
        p => p.load_piece_data(None).unwrap(),
    };
    let pts: Vec<f32> = piece.points.cast_into().unwrap();
    let want: Vec<f32> = s.positions.iter().flat_map(|p| [p.x, p.y, p.z]).collect();
    assert_eq!(bits(&pts), bits(&want));
    assert_eq!(piece.cells.types.len(), 1000);
    let mut seen = Vec::new();
    for a in &piece.data.point {
        let Attribute::DataArray(a) = a else {
            panic!("field attribute")
        };
        seen.push(a.name.clone());
        if a.name == "pressure" {
            let p: Vec<f32> = a.data.clone().cast_into().unwrap();
            assert_eq!(bits(&p), bits(&s.pressure));
        }
        if a.name == "id" {
            let p: Vec<u32> = a.data.clone().cast_into().unwrap();
            assert_eq!(p, s.id);
        }
    }
    assert_eq!(seen, FIELDS);
}

#[test]
fn truncated_or_corrupt_vtu_is_an_error_not_a_panic() {
    let dir = tempfile::tempdir().unwrap();
    let s = synthetic(500, 3, 4);
    for comp in all_formats() {
        let path = dir.path().join("t.vtu");
        write_vtu(&path, &s.view(0, 0.0, &FIELDS), comp).unwrap();
        let full = std::fs::read(&path).unwrap();
        let step = (full.len() / 97).max(1);
        for cut in (0..full.len() - 1).step_by(step) {
            std::fs::write(&path, &full[..cut]).unwrap();
            assert!(
                read_vtu(&path).is_err(),
                "{comp:?}: truncated at {cut} of {} read fine",
                full.len()
            );
        }
        // A flipped byte inside the binary block must not panic (it may or may not be detected).
        let mut bad = full.clone();
        let mid = full.len() / 2;
        bad[mid] ^= 0xff;
        std::fs::write(&path, &bad).unwrap();
        let _ = read_vtu(&path);
    }
}

#[test]
fn pvd_lists_frames_with_their_times() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("frames.pvd");
    let fps = 30.0;
    let mut w = PvdWriter::new(&path);
    w.write().unwrap();
    assert!(read_pvd(&path).unwrap().is_empty());
    for k in 0..7 {
        w.push(k as f64 / fps, &format!("vtk/frame_{k:05}.vtu"))
            .unwrap();
    }
    let back = read_pvd(&path).unwrap();
    assert_eq!(back.len(), 7);
    for (k, e) in back.iter().enumerate() {
        assert_eq!(e.time, k as f64 / fps, "frame {k}");
        assert_eq!(e.file, format!("vtk/frame_{k:05}.vtu"));
    }
}

#[test]
fn vtp_surface_reads_back_with_vtkio() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("s.vtp");
    let v = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.5],
        [1.0, 1.0, 0.25],
    ];
    let t = [[0, 1, 2], [1, 3, 2]];
    write_vtp_surface(&path, &v, &t).unwrap();
    let vtk = Vtk::import(&path).unwrap();
    let DataSet::PolyData { pieces, .. } = vtk.data else {
        panic!("not polydata")
    };
    let piece = match &pieces[0] {
        Piece::Inline(p) => (**p).clone(),
        p => p.load_piece_data(None).unwrap(),
    };
    let pts: Vec<f32> = piece.points.cast_into().unwrap();
    assert_eq!(pts, v.iter().flatten().copied().collect::<Vec<f32>>());
    let (_, verts) = piece.polys.unwrap().into_legacy();
    assert_eq!(verts, vec![3, 0, 1, 2, 3, 1, 3, 2]);
    assert!(write_vtp_surface(&path, &v, &[[0, 1, 9]]).is_err());
}

/// What VTK 9 read: points, cells, positions (x, y, z), pressure, id.
struct Vtk9Read(usize, usize, Vec<f32>, Vec<f32>, Vec<u32>);

/// Read `path` with VTK 9's own reader (python3 with `import vtk`): its point count, cell count,
/// and the positions, pressure and id as VTK decodes them. `None` when VTK is missing here
/// (in CI, `CI=true`, that fails the test: .ci/run installs python3-vtk9).
fn read_with_vtk9(path: &std::path::Path) -> Option<Vtk9Read> {
    const SCRIPT: &str = r#"
import array, sys, vtk
r = vtk.vtkXMLUnstructuredGridReader()
r.SetFileName(sys.argv[1])
r.Update()
g = r.GetOutput()
pts = g.GetPoints()
n = g.GetNumberOfPoints()
xyz = array.array('f', [c for i in range(n) for c in pts.GetPoint(i)])
pd = g.GetPointData()
p = pd.GetArray("pressure")
ids = pd.GetArray("id")
pv = array.array('f', [p.GetValue(i) for i in range(p.GetNumberOfTuples())])
iv = array.array('I', [ids.GetValue(i) for i in range(ids.GetNumberOfTuples())])
with open(sys.argv[2], "wb") as f:
    for a in (xyz, pv, iv):
        f.write(array.array('Q', [len(a)]).tobytes())
        f.write(a.tobytes())
print(n, g.GetNumberOfCells())
"#;
    // Debian's python3-vtk9 serves the system interpreter, which a python3 first on PATH
    // (pyenv, a virtualenv) may not be.
    let python = ["python3", "/usr/bin/python3"].into_iter().find(|py| {
        std::process::Command::new(py)
            .args(["-c", "import vtk"])
            .output()
            .is_ok_and(|o| o.status.success())
    });
    let Some(python) = python else {
        assert!(
            std::env::var("CI").as_deref() != Ok("true"),
            "CI must have VTK 9 for python3 (apt-get install python3-vtk9)"
        );
        eprintln!("skipped: python3 cannot import vtk (apt-get install python3-vtk9)");
        return None;
    };
    let blob = path.with_extension("bin");
    let o = std::process::Command::new(python)
        .args(["-c", SCRIPT])
        .arg(path)
        .arg(&blob)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let counts: Vec<usize> = String::from_utf8_lossy(&o.stdout)
        .split_whitespace()
        .map(|w| w.parse().unwrap())
        .collect();
    let bytes = std::fs::read(&blob).unwrap();
    let mut at = 0;
    let mut next = || {
        let n = u64::from_le_bytes(bytes[at..at + 8].try_into().unwrap()) as usize;
        let words: Vec<u32> = bytes[at + 8..at + 8 + 4 * n]
            .chunks_exact(4)
            .map(|c| u32::from_le_bytes(c.try_into().unwrap()))
            .collect();
        at += 8 + 4 * n;
        words
    };
    let (xyz, p, id) = (next(), next(), next());
    let float = |w: Vec<u32>| w.into_iter().map(f32::from_bits).collect();
    Some(Vtk9Read(counts[0], counts[1], float(xyz), float(p), id))
}

#[test]
fn vtk9_reads_raw_and_zlib_vtu_bit_exact() {
    let dir = tempfile::tempdir().unwrap();
    // More than one zlib block (ZLIB_BLOCK = 256 KiB) for the positions.
    let s = synthetic(30_000, 3, 4);
    for f in all_formats() {
        let path = dir
            .path()
            .join(format!("f_{:?}_{:?}.vtu", f.encoding, f.compression));
        write_vtu(&path, &s.view(0, 0.0, &FIELDS), f).unwrap();
        let Some(Vtk9Read(points, cells, xyz, pressure, id)) = read_with_vtk9(&path) else {
            return;
        };
        let what = format!("{f:?}");
        assert_eq!((points, cells), (30_000, 30_000), "{what}");
        let want: Vec<f32> = s.positions.iter().flat_map(|p| [p.x, p.y, p.z]).collect();
        assert_eq!(bits(&xyz), bits(&want), "{what}: positions");
        assert_eq!(bits(&pressure), bits(&s.pressure), "{what}: pressure");
        assert_eq!(id, s.id, "{what}: id");
    }
}
