//! Why a run is not usable, in three classes kept apart: the run blew up, the scene check
//! refused it at load, or it ran but missed an accuracy limit.
//!
//! * `blow_up`: the solver's guard found non-finite values (`non_finite`), a particle faster
//!   than the limit (`speed`), out of the domain (`left_domain`) or through a wall
//!   (`entered_solid`); the correction loop grew instead of converging
//!   (`correction_diverged`); or the kinetic energy grew beyond what gravity and the initial
//!   compression can supply (`energy_growth`, checked by the sweep, [`EnergyBudget`]).
//! * `kappa_refused`: the correction loop's convergence bound κ = Ω c² δt² λ_max < 2
//!   (`sph::stability`) refused the configuration at load.
//! * `accuracy_limit`: the density guard stopped the run (`density`: a compression limit, not
//!   an instability), or a completed run exceeded a limit the sweep sets ([`AccuracyLimits`]:
//!   `density_error`, `volume_drift`).

use serde::{Deserialize, Serialize};

use crate::error::{Diagnostic, FailedCheck};
use crate::sph::solver::{det_sum, Solver};

/// The class of a failed, refused or inaccurate run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FailureClass {
    /// Non-finite values, runaway speed or energy, a diverging correction loop, particles
    /// through walls or out of the domain.
    BlowUp,
    /// Refused at load by the correction loop's κ bound.
    KappaRefused,
    /// Ran (or was stopped by the density guard) but missed an accuracy limit.
    AccuracyLimit,
}

impl FailureClass {
    /// The name in `sweep.csv`, `run.json` and `boundary.csv`.
    pub fn name(self) -> &'static str {
        match self {
            FailureClass::BlowUp => "blow_up",
            FailureClass::KappaRefused => "kappa_refused",
            FailureClass::AccuracyLimit => "accuracy_limit",
        }
    }

    /// The class of a solver or sweep check (the `check` of a [`Diagnostic`]). The density
    /// guard is a compression limit; every other check (and an unknown one) is a blow-up.
    pub fn of_check(check: &FailedCheck) -> FailureClass {
        match check {
            FailedCheck::Density => FailureClass::AccuracyLimit,
            _ => FailureClass::BlowUp,
        }
    }
}

/// Accuracy limits of a completed run (None: not checked).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct AccuracyLimits {
    /// Largest allowed max over steps and particles of |ρ/ρ0 − 1|.
    pub density_error: Option<f64>,
    /// Largest allowed |V_end − V_0|/V_0, V = Σ m/ρ.
    pub volume_drift: Option<f64>,
}

impl AccuracyLimits {
    /// The first limit a completed run's measures exceed (its check name: `density_error` or
    /// `volume_drift`), None if within every limit. A missing measure exceeds no limit.
    pub fn exceeded(
        &self,
        max_density_error: Option<f64>,
        volume_drift: Option<f64>,
    ) -> Option<&'static str> {
        let over = |lim: Option<f64>, v: Option<f64>| matches!((lim, v), (Some(l), Some(v)) if v.is_nan() || v.abs() > l);
        if over(self.density_error, max_density_error) {
            Some("density_error")
        } else if over(self.volume_drift, volume_drift) {
            Some("volume_drift")
        } else {
            None
        }
    }
}

/// The energy a run may turn into motion: its initial kinetic energy, the potential energy its
/// particles lose by falling, and the elastic energy of the initial compression. Kinetic
/// energy beyond that budget (plus a margin of the potential energy above the lowest particle)
/// has no physical source: the scheme is pumping energy in.
#[derive(Debug, Clone, Copy)]
pub struct EnergyBudget {
    kinetic0: f64,
    potential0: f64,
    elastic0: f64,
    margin: f64,
    up: usize,
    g: f64,
}

/// The margin, as a fraction of the potential energy above the lowest particle: well above
/// the energy a stable explicit step can gain from its time discretisation, well below a
/// blow-up (whose kinetic energy grows by orders of magnitude).
pub const ENERGY_MARGIN: f64 = 0.25;

fn potential(solver: &Solver, up: usize, g: f64) -> f64 {
    let (m, x) = (solver.params.mass as f64, &solver.particles.x);
    det_sum(x.len(), |i| m * g * x[i][up] as f64)
}

impl EnergyBudget {
    /// The budget of `solver`'s current (initial) state. Elastic energy per particle of the
    /// ideal-gas law p = c²(ρ − ρ0): m c² (ln(ρ/ρ0) + ρ0/ρ − 1).
    pub fn new(solver: &Solver) -> EnergyBudget {
        let p = &solver.params;
        let up = p.up_axis();
        let g = p.gravity_vec().length() as f64;
        let (m, c2, rho0) = (
            p.mass as f64,
            (p.sound_speed as f64).powi(2),
            p.rest_density as f64,
        );
        let rho = &solver.particles.rho;
        let elastic0 = det_sum(rho.len(), |i| {
            let r = rho[i] as f64 / rho0;
            if r > 0.0 {
                m * c2 * (r.ln() + 1.0 / r - 1.0)
            } else {
                0.0
            }
        });
        let x = &solver.particles.x;
        let low = x.iter().map(|x| x[up] as f64).fold(f64::INFINITY, f64::min);
        let potential0 = potential(solver, up, g);
        let above_low = potential0 - m * g * low * x.len() as f64;
        EnergyBudget {
            kinetic0: solver.kinetic_energy(),
            potential0,
            elastic0,
            margin: ENERGY_MARGIN * above_low.max(0.0),
            up,
            g,
        }
    }

    /// `energy_growth` when the kinetic energy exceeds the budget.
    pub fn check(&self, solver: &Solver) -> Result<(), Box<Diagnostic>> {
        let ke = solver.kinetic_energy();
        let limit = self.kinetic0
            + (self.potential0 - potential(solver, self.up, self.g))
            + self.elastic0
            + self.margin;
        if ke.is_finite() && ke <= limit {
            return Ok(());
        }
        let v = &solver.particles.v;
        let fastest =
            (0..v.len()).fold(0, |b, i| if v[i].length() > v[b].length() { i } else { b });
        Err(Box::new(Diagnostic {
            step: solver.steps,
            time: solver.time,
            check: FailedCheck::EnergyGrowth,
            particle: solver.particles.id.get(fastest).copied().unwrap_or(u32::MAX),
            position: solver
                .particles
                .x
                .get(fastest)
                .map(|x| x.to_array())
                .unwrap_or([f32::NAN; 3]),
            value: ke,
            limit,
            message: format!(
                "energy_growth: kinetic energy {ke:.4e} J beyond what gravity and the initial compression supply ({limit:.4e} J); the scheme is adding energy (reduce dt or raise c)"
            ),
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checks_map_to_classes() {
        assert_eq!(
            FailureClass::of_check(&FailedCheck::Density),
            FailureClass::AccuracyLimit
        );
        for c in [
            "non_finite",
            "speed",
            "left_domain",
            "entered_solid",
            "correction_diverged",
            "energy_growth",
        ] {
            let check = FailedCheck::from(c);
            assert_eq!(check.name(), c, "names round-trip");
            assert_eq!(FailureClass::of_check(&check), FailureClass::BlowUp, "{c}");
        }
        let lim = AccuracyLimits {
            density_error: Some(0.05),
            volume_drift: Some(0.02),
        };
        assert_eq!(lim.exceeded(Some(0.04), Some(-0.01)), None);
        assert_eq!(lim.exceeded(Some(0.06), Some(0.0)), Some("density_error"));
        assert_eq!(lim.exceeded(Some(0.01), Some(-0.03)), Some("volume_drift"));
        assert_eq!(lim.exceeded(Some(f64::NAN), None), Some("density_error"));
        assert_eq!(
            AccuracyLimits::default().exceeded(Some(9.0), Some(9.0)),
            None
        );
    }
}
