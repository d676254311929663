//! A small self-contained VTK ImageData (.vti) writer for the baked boundary, readable by
//! ParaView and by vtkio 0.6 (ASCII data arrays). Fields: `phi`, `psi`, `normal`, `grad_psi`,
//! `hydro`. (`export::vtk::write_vti` writes a [`super::dense::DenseGrid`] with appended binary
//! data, which vtkio 0.6 does not parse.)

use std::io::Write;
use std::path::Path;

use super::grid::BoundaryGrid;
use crate::{Error, Result};

/// Write every `stride`-th node of `g` as a .vti file.
pub fn write_vti(path: &Path, g: &BoundaryGrid, stride: usize) -> Result<()> {
    let s = stride.max(1);
    let n: Vec<usize> = (0..3).map(|a| (g.dims[a] - 1) / s + 1).collect();
    let mut phi = String::new();
    let mut psi = String::new();
    let mut nrm = String::new();
    let mut gp = String::new();
    let mut hy = String::new();
    use std::fmt::Write as _;
    for k in 0..n[2] {
        for j in 0..n[1] {
            for i in 0..n[0] {
                let b = g.node([i * s, j * s, k * s]);
                let _ = write!(phi, "{} ", b.phi);
                let _ = write!(psi, "{} ", b.psi);
                let _ = write!(nrm, "{} {} {} ", b.normal.x, b.normal.y, b.normal.z);
                let _ = write!(gp, "{} {} {} ", b.grad_psi.x, b.grad_psi.y, b.grad_psi.z);
                let _ = write!(hy, "{} {} {} ", b.hydro.x, b.hydro.y, b.hydro.z);
            }
        }
    }
    let sp = g.cell * s as f32;
    let ext = format!("0 {} 0 {} 0 {}", n[0] - 1, n[1] - 1, n[2] - 1);
    let text = format!(
        r#"<?xml version="1.0"?>
<VTKFile type="ImageData" version="1.0" byte_order="LittleEndian" header_type="UInt64">
  <ImageData WholeExtent="{ext}" Origin="{} {} {}" Spacing="{sp} {sp} {sp}">
    <Piece Extent="{ext}">
      <PointData Scalars="phi" Vectors="normal">
        <DataArray type="Float32" Name="phi" NumberOfComponents="1" format="ascii">{phi}</DataArray>
        <DataArray type="Float32" Name="psi" NumberOfComponents="1" format="ascii">{psi}</DataArray>
        <DataArray type="Float32" Name="normal" NumberOfComponents="3" format="ascii">{nrm}</DataArray>
        <DataArray type="Float32" Name="grad_psi" NumberOfComponents="3" format="ascii">{gp}</DataArray>
        <DataArray type="Float32" Name="hydro" NumberOfComponents="3" format="ascii">{hy}</DataArray>
      </PointData>
      <CellData>
      </CellData>
    </Piece>
  </ImageData>
</VTKFile>
"#,
        g.origin.x, g.origin.y, g.origin.z
    );
    let tmp = path.with_extension("vti.tmp");
    let res = std::fs::File::create(&tmp)
        .and_then(|mut f| f.write_all(text.as_bytes()))
        .and_then(|_| std::fs::rename(&tmp, path));
    res.map_err(|e| Error::io(path, e))
}
