//! Digitised experimental data (see `data/reference/README.md` for provenance).

/// Martin & Moyce (1952), Phil. Trans. R. Soc. Lond. A 244, 312–324,
/// doi:10.1098/rsta.1952.0006: surge front of a collapsing column with n² = 2 (height 2a),
/// a = 2.25 in, their Figure 3. Returns (T = t √(2g/a), Z/a).
pub fn martin_moyce_n2_2() -> (Vec<f64>, Vec<f64>) {
    parse_csv(include_str!(
        "../../data/reference/martin_moyce_1952_surge_front_n2_2_a2.25in.csv"
    ))
}

/// A measured time series with several columns (the probe table's shape: names, times,
/// columns).
pub type Series = crate::probes::ProbeTable;

/// SPHERIC Test 2 (Kleefsman et al. 2005, MARIN; Issa & Violeau 2006): pressures P1–P8 (Pa)
/// on the box.
pub fn spheric2_pressure() -> Series {
    parse_series(include_str!(
        "../../data/reference/spheric_test2_kleefsman_pressure.csv"
    ))
}

/// SPHERIC Test 2: water levels H1–H4 (m).
pub fn spheric2_water_level() -> Series {
    parse_series(include_str!(
        "../../data/reference/spheric_test2_kleefsman_water_level.csv"
    ))
}

/// A CSV with `#` comments, a header `t_s,NAME_unit,...` and numeric rows; the unit suffix is
/// dropped from the names.
fn parse_series(text: &str) -> Series {
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let names: Vec<String> = lines
        .next()
        .unwrap_or("")
        .split(',')
        .skip(1)
        .map(|n| n.split('_').next().unwrap_or(n).to_string())
        .collect();
    let mut s = Series {
        columns: vec![Vec::new(); names.len()],
        names,
        times: Vec::new(),
    };
    for line in lines {
        let v: Vec<f64> = line
            .split(',')
            .filter_map(|x| x.trim().parse().ok())
            .collect();
        if v.len() == s.names.len() + 1 {
            s.times.push(v[0]);
            for (c, x) in s.columns.iter_mut().zip(&v[1..]) {
                c.push(*x);
            }
        }
    }
    s
}

fn parse_csv(text: &str) -> (Vec<f64>, Vec<f64>) {
    let mut t = Vec::new();
    let mut z = Vec::new();
    for line in text.lines().filter(|l| !l.starts_with('#')).skip(1) {
        let mut it = line.split(',').map(|v| v.trim().parse::<f64>());
        if let (Some(Ok(a)), Some(Ok(b))) = (it.next(), it.next()) {
            t.push(a);
            z.push(b);
        }
    }
    (t, z)
}

#[cfg(test)]
mod tests {
    #[test]
    fn martin_moyce_has_fifteen_rows_starting_near_one() {
        let (t, z) = super::martin_moyce_n2_2();
        assert_eq!(t.len(), 15);
        assert!((z[0] - 1.217).abs() < 1e-9 && (t[14] - 9.237).abs() < 1e-9);
    }

    #[test]
    fn spheric2_series_have_every_row_and_column() {
        let p = super::spheric2_pressure();
        assert_eq!(p.names, ["P1", "P2", "P3", "P4", "P5", "P6", "P7", "P8"]);
        assert_eq!(p.times.len(), 7395);
        let h = super::spheric2_water_level();
        assert_eq!(h.names, ["H1", "H2", "H3", "H4"]);
        assert_eq!(h.times.len(), 7395);
        // The file header: "H4 reads 0.5467 m at t = 0".
        assert!((h.column("H4").unwrap()[0] - 0.5467).abs() < 1e-4);
    }
}
