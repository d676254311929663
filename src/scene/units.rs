//! Quantities in scene files: a bare number in SI units, or a string with a unit
//! (`"20 mm"`, `"2e-4 s"`, `"30 m/s"`). A unit of the wrong kind is an error.

use serde::{Deserialize, Serialize};

/// A scalar as written in the scene: number (SI) or "value unit".
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Quantity {
    /// SI value.
    Number(f64),
    /// A value with a unit.
    Text(String),
}

/// The physical kind a key expects.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// Metres.
    Length,
    /// Seconds.
    Time,
    /// Metres per second.
    Speed,
    /// Square metres per second.
    Diffusivity,
    /// Kilograms per cubic metre.
    Density,
    /// Newtons per metre.
    SurfaceTension,
    /// A plain number.
    Dimensionless,
}

impl Kind {
    fn units(self) -> &'static [(&'static str, f64)] {
        match self {
            Kind::Length => &[("m", 1.0), ("cm", 0.01), ("mm", 0.001), ("km", 1000.0)],
            Kind::Time => &[("s", 1.0), ("ms", 0.001), ("us", 1e-6), ("min", 60.0)],
            Kind::Speed => &[
                ("m/s", 1.0),
                ("km/h", 1.0 / 3.6),
                ("cm/s", 0.01),
                ("mm/s", 0.001),
            ],
            Kind::Diffusivity => &[
                ("m2/s", 1.0),
                ("m^2/s", 1.0),
                ("mm2/s", 1e-6),
                ("cSt", 1e-6),
            ],
            Kind::Density => &[("kg/m3", 1.0), ("kg/m^3", 1.0), ("g/cm3", 1000.0)],
            Kind::SurfaceTension => &[("N/m", 1.0), ("mN/m", 0.001)],
            Kind::Dimensionless => &[("", 1.0)],
        }
    }

    /// The SI unit name.
    pub fn si(self) -> &'static str {
        self.units()[0].0
    }
}

impl Quantity {
    /// The value in SI units, or a message saying what is wrong.
    pub fn si(&self, kind: Kind) -> Result<f64, String> {
        match self {
            Quantity::Number(v) => Ok(*v),
            Quantity::Text(t) => {
                let t = t.trim();
                let split = t
                    .find(|c: char| !(c.is_ascii_digit() || "+-.eE".contains(c)))
                    .unwrap_or(t.len());
                let (num, unit) = t.split_at(split);
                let v: f64 = num.trim().parse().map_err(|_| {
                    format!("'{t}' is not a number with a unit (write e.g. 0.02 or \"20 mm\")")
                })?;
                let unit = unit.trim();
                kind.units()
                    .iter()
                    .find(|(u, _)| *u == unit)
                    .map(|(_, f)| v * f)
                    .ok_or_else(|| {
                        let names: Vec<&str> = kind.units().iter().map(|u| u.0).collect();
                        format!(
                            "unit '{unit}' is not a {kind:?} unit (expected one of: {})",
                            names.join(", ")
                        )
                    })
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_units_and_rejects_wrong_kinds() {
        assert_eq!(
            Quantity::Text("20 mm".into()).si(Kind::Length).unwrap(),
            0.02
        );
        assert_eq!(Quantity::Number(0.5).si(Kind::Time).unwrap(), 0.5);
        assert!((Quantity::Text("36 km/h".into()).si(Kind::Speed).unwrap() - 10.0).abs() < 1e-12);
        let e = Quantity::Text("0.02 s".into())
            .si(Kind::Length)
            .unwrap_err();
        assert!(e.contains("not a Length unit"), "{e}");
        assert!(Quantity::Text("abc".into()).si(Kind::Length).is_err());
    }
}
