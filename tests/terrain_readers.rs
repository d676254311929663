//! Every shipped DEM read with the numbers of tests/data/README.md, plus malformed inputs.

use std::path::{Path, PathBuf};

use pcsph::terrain::{self, ops, Crs, TerrainSpec};

fn dem(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/dem")
        .join(name)
}

fn check(
    h: &terrain::Heightmap,
    size: (usize, usize),
    lo: f32,
    hi: f32,
    mean: f64,
    nodata: usize,
    tol: f32,
) {
    assert_eq!((h.nx, h.ny), size);
    let (a, b) = h.z_range().unwrap();
    assert!(
        (a - lo).abs() <= tol && (b - hi).abs() <= tol,
        "range {a}..{b}"
    );
    assert!(
        (h.z_mean().unwrap() - mean).abs() < 0.6,
        "mean {}",
        h.z_mean().unwrap()
    );
    assert_eq!(h.nodata_count(), nodata);
}

#[test]
fn boulder_asc() {
    let h = terrain::read_dem(&dem("landlab_SRTMGL3_boulder_co.asc"), None, None, None).unwrap();
    check(&h, (144, 144), 2186.0, 3345.0, 2727.0, 0, 0.0);
    assert_eq!(h.crs, Crs::Geographic);
    assert!((h.dx - 0.000833333).abs() < 1e-9);
    let m = ops::to_metric(&h);
    assert!(
        (m.dy - 92.5).abs() < 1.0 && (m.dx - 71.0).abs() < 1.0,
        "{} {}",
        m.dx,
        m.dy
    );
}

#[test]
fn hugo_site_asc() {
    let h = terrain::read_dem(&dem("landlab_hugo_site.asc"), None, None, None).unwrap();
    check(&h, (76, 55), 1660.0, 1711.0, 1690.0, 2028, 0.0);
    assert_eq!((h.dx, h.dy), (10.0, 10.0));
}

#[test]
fn squared_float32_tif() {
    let h = terrain::read_dem(&dem("gz_dem_squared_float32.tif"), None, None, None).unwrap();
    check(&h, (129, 129), 65.36, 318.44, 166.4, 0, 0.01);
    assert_eq!(h.crs, Crs::Geographic);
    assert!((h.x0 + 122.223).abs() < 1e-3 && (h.y0 - 37.966).abs() < 1e-3);
    let (ex, ey) = h.extent();
    assert!((h.x0 + ex + 122.187).abs() < 1e-3 && (h.y0 + ey - 38.002).abs() < 1e-3);
}

#[test]
fn mtsthelens_int16_tif_orientation() {
    let h =
        terrain::read_dem(&dem("gz_dem_nodata_mtsthelens_int16.tif"), None, None, None).unwrap();
    check(&h, (65, 65), 682.0, 2932.0, 1305.0, 96, 0.0);
    assert_eq!(h.crs, Crs::Projected);
    assert!((h.dx - 150.923).abs() < 1e-2 && h.dy == 216.0);
    // The summit (46.199 N, 122.190 W = NAD27 / UTM 10N E 562497, N 5116259) must land there;
    // with the rows upside down it would be ~2.4 km further south.
    let k = (0..h.z.len())
        .filter(|&k| h.valid[k])
        .max_by(|&a, &b| h.z[a].total_cmp(&h.z[b]))
        .unwrap();
    let (x, y) = (
        h.x0 + (k % h.nx) as f64 * h.dx,
        h.y0 + (k / h.nx) as f64 * h.dy,
    );
    assert!(
        (x - 562_497.0).abs() < 400.0 && (y - 5_116_259.0).abs() < 450.0,
        "summit at {x}, {y}"
    );
    let (f, n) = ops::fill_nodata(&h, ops::NodataPolicy::Nearest, Path::new("x")).unwrap();
    assert_eq!((n, f.nodata_count()), (96, 0));
}

#[test]
fn montblanc_png16() {
    let h = terrain::read_dem(
        &dem("alps-montblanc_16bit.png"),
        None,
        Some([454.0, 4810.0]),
        Some([92.74, 92.74]),
    )
    .unwrap();
    check(&h, (647, 647), 454.0, 4810.0, 1909.5, 0, 1e-3);
    let e = terrain::read_dem(&dem("alps-montblanc_16bit.png"), None, None, None)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("alps-montblanc_16bit.png") && e.contains("z_range"),
        "{e}"
    );
}

#[test]
fn synthetic_hgt_tile() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("N47E009.hgt");
    let n = 1201usize;
    let mut bytes = Vec::with_capacity(n * n * 2);
    for r in 0..n {
        for c in 0..n {
            // Height grows to the north (row 0 is north) and the east; one void.
            let v: i16 = if (r, c) == (5, 7) {
                -32768
            } else {
                (1000 + (n - 1 - r) + c) as i16
            };
            bytes.extend_from_slice(&v.to_be_bytes());
        }
    }
    std::fs::write(&p, &bytes).unwrap();
    let h = terrain::read_dem(&p, None, None, None).unwrap();
    assert_eq!((h.nx, h.ny, h.nodata_count()), (1201, 1201, 1));
    assert_eq!((h.x0, h.y0), (9.0, 47.0));
    assert_eq!(h.at(0, 0), 1000.0); // south-west
    assert_eq!(h.at(1200, 1200), 3400.0); // north-east
    assert!(!h.valid[h.idx(7, 1200 - 5)]);
    let bad = dir.path().join("N47E010.hgt");
    std::fs::write(&bad, &bytes[..1000]).unwrap();
    let e = terrain::read_dem(&bad, None, None, None)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("N47E010.hgt") && e.contains("this one has 1000"),
        "{e}"
    );
}

#[test]
fn malformed_inputs_name_file_and_problem() {
    let dir = tempfile::tempdir().unwrap();
    let asc = dir.path().join("cut.asc");
    let full = std::fs::read_to_string(dem("landlab_hugo_site.asc")).unwrap();
    std::fs::write(&asc, &full[..full.len() / 2]).unwrap();
    let e = terrain::read_dem(&asc, None, None, None)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("cut.asc") && e.contains("expected 4180 values"),
        "{e}"
    );

    // A TIFF with an unsupported sample format (8-bit signed).
    let tif = dir.path().join("i8.tif");
    {
        let f = std::fs::File::create(&tif).unwrap();
        let mut enc = tiff::encoder::TiffEncoder::new(f).unwrap();
        enc.write_image::<tiff::encoder::colortype::GrayI8>(4, 4, &[1i8; 16])
            .unwrap();
    }
    let e = terrain::read_dem(&tif, None, None, None)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("i8.tif") && e.contains("unsupported sample format"),
        "{e}"
    );

    // An 8-bit PNG.
    let png = dir.path().join("eight.png");
    image::GrayImage::from_fn(8, 8, |x, _| image::Luma([x as u8]))
        .save(&png)
        .unwrap();
    let e = terrain::read_dem(&png, None, Some([0.0, 1.0]), None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("eight.png") && e.contains("not 16-bit"), "{e}");

    let e = terrain::read_dem(&dir.path().join("none.xyz"), None, None, None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("does not exist"), "{e}");
}

#[test]
fn spec_fits_dem_into_ten_metres() {
    let mut s = TerrainSpec::new("gz_dem_squared_float32.tif");
    s.fit = Some(ops::Fit {
        size: [10.0, 10.0],
        origin: [0.0, 0.0],
        base: 0.0,
        relief: Some(1.5),
    });
    s.cell = Some(0.04);
    let (h, rep) = s.heightmap(&dem("")).unwrap();
    assert_eq!(rep.source_crs, Some(Crs::Geographic));
    assert_eq!((h.nx, h.ny), (251, 251));
    let (lo, hi) = h.z_range().unwrap();
    assert!(lo.abs() < 1e-3 && (hi - 1.5).abs() < 0.01, "{lo} {hi}");
    let spec: TerrainSpec = toml::from_str(
        "file = \"a.tif\"\nnodata = \"lowest\"\nfit = { size = [10, 10] }\ncell = 0.05\n",
    )
    .unwrap();
    assert_eq!(spec.cell, Some(0.05));
    assert!(toml::from_str::<TerrainSpec>("file = \"a.tif\"\nbogus = 1\n").is_err());
}
