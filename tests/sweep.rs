//! `pcsph sweep` and the IISPH reference method.

use pcsph::sph::params::Method;
use pcsph::validate::hydrostatic::{run_method, HydrostaticSetup};

/// IISPH holds a 2D tank at rest: time-averaged pressure within 8 % of ρ0 g (H − z) on average
/// (measured 5.9 %), bias within 2 % (0.4 %), no particle drifting more than 4 dx (2.1 dx), over
/// 1 s at dx = 0.025 m and dt = 1 ms.
#[test]
fn iisph_keeps_a_hydrostatic_tank() {
    let mut s = HydrostaticSetup::for_dim(2);
    s.spacing = 0.025;
    s.duration = 1.0;
    s.dt = 1e-3;
    let r = run_method(&s, Method::Iisph).unwrap();
    assert!(r.pressure_rel_error < 0.08, "{r:?}");
    assert!(r.pressure_bias.abs() < 0.02, "{r:?}");
    assert!(r.drift_dx < 4.0, "{r:?}");
}
