//! Digitised experimental data (see `data/reference/README.md` for provenance).

/// Martin & Moyce (1952), Phil. Trans. R. Soc. Lond. A 244, 312–324,
/// doi:10.1098/rsta.1952.0006: surge front of a collapsing column with n² = 2 (height 2a),
/// a = 2.25 in, their Figure 3. Returns (T = t √(2g/a), Z/a).
pub fn martin_moyce_n2_2() -> (Vec<f64>, Vec<f64>) {
    parse_csv(include_str!(
        "../../data/reference/martin_moyce_1952_surge_front_n2_2_a2.25in.csv"
    ))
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
}
