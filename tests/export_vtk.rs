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
