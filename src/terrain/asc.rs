//! ESRI ASCII grid (.asc) reader.
//!
//! Header keys (case-insensitive, any order before the values): `ncols`, `nrows`,
//! `xllcorner`|`xllcenter`, `yllcorner`|`yllcenter`, `cellsize` or `dx` + `dy`,
//! optional `NODATA_value`. Values are integers or floats, rows north first.

use std::path::Path;

use super::heightmap::{Crs, Heightmap};
use crate::{Error, Result};

/// Read an .asc file.
pub fn read(path: &Path) -> Result<Heightmap> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    parse(&text, path)
}

/// Parse .asc text; `path` is only used in error messages.
pub fn parse(text: &str, path: &Path) -> Result<Heightmap> {
    let bad = |place: String, problem: String| {
        Error::input(
            path,
            place,
            problem,
            "give an ESRI ASCII grid with ncols, nrows, xllcorner/yllcorner, cellsize, then nrows × ncols values",
        )
    };
    let mut tokens = text.split_whitespace().peekable();
    let (mut ncols, mut nrows) = (None, None);
    let (mut xll, mut yll, mut center) = (0.0f64, 0.0f64, false);
    let (mut cell, mut dx, mut dy, mut nodata) = (None, None, None, None::<f64>);
    let mut line = 0usize;
    while let Some(t) = tokens.peek() {
        if t.parse::<f64>().is_ok() {
            break;
        }
        let key = tokens.next().unwrap_or_default().to_ascii_lowercase();
        line += 1;
        let val = tokens.next().ok_or_else(|| {
            bad(
                format!("header line {line}"),
                format!("key '{key}' has no value"),
            )
        })?;
        let num: f64 = val.parse().map_err(|_| {
            bad(
                format!("header line {line}"),
                format!("value '{val}' of '{key}' is not a number"),
            )
        })?;
        match key.as_str() {
            "ncols" => ncols = Some(num as usize),
            "nrows" => nrows = Some(num as usize),
            "xllcorner" => xll = num,
            "yllcorner" => yll = num,
            "xllcenter" => {
                xll = num;
                center = true
            }
            "yllcenter" => {
                yll = num;
                center = true
            }
            "cellsize" => cell = Some(num),
            "dx" | "xcellsize" => dx = Some(num),
            "dy" | "ycellsize" => dy = Some(num),
            "nodata_value" | "nodata" => nodata = Some(num),
            _ => {
                return Err(bad(
                    format!("header line {line}"),
                    format!("unknown header key '{key}'"),
                ))
            }
        }
    }
    let missing = |k: &str| bad("header".into(), format!("missing '{k}'"));
    let nx = ncols.ok_or_else(|| missing("ncols"))?;
    let ny = nrows.ok_or_else(|| missing("nrows"))?;
    let dx = dx.or(cell).ok_or_else(|| missing("cellsize"))?;
    let dy = dy.or(cell).ok_or_else(|| missing("cellsize"))?;
    if nx < 2 || ny < 2 || dx <= 0.0 || dy <= 0.0 {
        return Err(bad(
            "header".into(),
            format!("grid {nx} x {ny} with cell {dx} x {dy} is empty or degenerate"),
        ));
    }
    let mut values = Vec::with_capacity(nx * ny);
    for t in tokens {
        let v: f64 = t.parse().map_err(|_| {
            bad(
                format!("value {} (row {})", values.len() + 1, values.len() / nx + 1),
                format!("'{t}' is not a number"),
            )
        })?;
        values.push(v as f32);
    }
    if values.len() != nx * ny {
        return Err(Error::input(
            path,
            "data",
            format!(
                "expected {} values ({} rows of {}), found {} (the file is truncated or the header is wrong)",
                nx * ny,
                ny,
                nx,
                values.len()
            ),
            "re-export the grid or correct ncols/nrows",
        ));
    }
    let nd = nodata.map(|v| v as f32);
    let mut h = Heightmap::from_north_up(nx, ny, &values, |v| Some(v) == nd);
    h.dx = dx;
    h.dy = dy;
    // Sample centres: the lower-left corner is half a cell outside.
    let (off_x, off_y) = if center {
        (0.0, 0.0)
    } else {
        (dx / 2.0, dy / 2.0)
    };
    h.x0 = xll + off_x;
    h.y0 = yll + off_y;
    let looks_geo = dx < 0.01 && xll.abs() <= 180.0 && yll.abs() <= 90.0;
    h.crs = if looks_geo {
        Crs::Geographic
    } else if xll == 0.0 && yll == 0.0 {
        Crs::Local
    } else {
        Crs::Projected
    };
    Ok(h)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_grid_orientation_and_nodata() {
        let t = "ncols 3\nnrows 2\nxllcorner 100\nyllcorner 200\ncellsize 10\nNODATA_value -9999\n1 2 3\n4 -9999 6.5\n";
        let h = parse(t, Path::new("t.asc")).unwrap();
        assert_eq!((h.nx, h.ny), (3, 2));
        assert_eq!(h.at(0, 1), 1.0); // first file row = north
        assert_eq!(h.at(2, 0), 6.5);
        assert_eq!(h.nodata_count(), 1);
        assert_eq!((h.x0, h.y0), (105.0, 205.0));
        assert_eq!(h.crs, Crs::Projected);
    }

    #[test]
    fn dx_dy_and_center() {
        let t = "ncols 2\nnrows 2\nxllcenter 0\nyllcenter 0\ndx 2\ndy 3\n1 2\n3 4\n";
        let h = parse(t, Path::new("t.asc")).unwrap();
        assert_eq!((h.dx, h.dy, h.x0, h.y0), (2.0, 3.0, 0.0, 0.0));
    }

    #[test]
    fn truncated_is_an_error() {
        let t = "ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2 3\n4\n";
        let e = parse(t, Path::new("cut.asc")).unwrap_err().to_string();
        assert!(
            e.contains("cut.asc") && e.contains("expected 6 values"),
            "{e}"
        );
        let e = parse("ncols 3\nnrows x\n", Path::new("b.asc"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("not a number"), "{e}");
    }
}
