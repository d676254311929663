//! The pressure methods behind one seam: how a step turns the velocity after the explicit
//! forces into the step's velocity, and what pressure it reports.
//!
//! * [`Wcsph`]: the equation of state's pressure is all there is; nothing to solve.
//! * [`Bao2009`]: the correction loop of eqs 11, 12 and 15 on the predicted velocity
//!   (`sph::bao2009_correction`), optionally density-invariant.
//! * [`Iisph`]: a pressure Poisson solve that does its own advection (`sph::iisph`), so the
//!   solver skips the explicit force stage for it.
//!
//! The solver owns one `Box<dyn PressureSolver>` made by [`for_params`]; a new method is a new
//! implementation here, not a branch in `Solver::step`.

use glam::Vec3A;

use super::bao2009_correction::{self, LoopReport};
use super::iisph;
use super::params::{Correction, IisphSettings, Method, SimParams};
use super::terms::PairCtx;
use crate::kernel::CubicSpline;

/// The particle arrays a solve may change, belonging to the context's positions.
pub struct SolveState<'a> {
    /// Velocities: on entry after the explicit forces (or the old ones, see
    /// [`PressureSolver::uses_explicit_forces`]), on exit the step's.
    pub v: &'a mut [Vec3A],
    /// Densities.
    pub rho: &'a mut [f32],
    /// Pressures: on entry the equation of state's, on exit the reported ones.
    pub p: &'a mut [f32],
    /// Stable particle ids.
    pub id: &'a [u32],
}

/// A correction loop that grew instead of converging.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Diverged {
    /// The loop's outcome.
    pub report: LoopReport,
    /// Index of the particle with the largest last pressure update.
    pub particle: usize,
}

/// One pressure method.
pub trait PressureSolver: Send + Sync {
    /// The method, as scene files and run.json name it.
    fn method(&self) -> Method;

    /// Whether the step applies the explicit forces (EOS pressure, viscosity, gravity, surface
    /// tension) to the velocity before [`PressureSolver::solve`]. False for a method that
    /// advects with its own forces.
    fn uses_explicit_forces(&self) -> bool {
        true
    }

    /// Name of the stage the solve is timed as (`pcsph bench`, stats).
    fn stage(&self) -> &'static str;

    /// Solve for the step `dt`; the report of the iterations run, None when nothing ran.
    fn solve(
        &mut self,
        ctx: &PairCtx,
        kernel: &CubicSpline,
        dt: f32,
        state: SolveState<'_>,
    ) -> Result<Option<LoopReport>, Diverged>;

    /// Prepare for a state restored from a checkpoint (`p` and `id` as restored).
    fn restore(&mut self, _p: &[f32], _id: &[u32]) {}

    /// Bytes of scratch space held between steps.
    fn bytes(&self) -> usize {
        0
    }
}

/// The pressure solver `params` ask for.
pub fn for_params(params: &SimParams) -> Box<dyn PressureSolver> {
    match params.method {
        Method::Wcsph => Box::new(Wcsph),
        Method::Bao2009 => Box::new(Bao2009::new(params.correction)),
        Method::Iisph => Box::new(Iisph::new(params.iisph)),
    }
}

/// Weakly compressible SPH: the explicit EOS pressure force only.
#[derive(Debug, Default, Clone, Copy)]
pub struct Wcsph;

impl PressureSolver for Wcsph {
    fn method(&self) -> Method {
        Method::Wcsph
    }

    fn stage(&self) -> &'static str {
        "correction"
    }

    fn solve(
        &mut self,
        _: &PairCtx,
        _: &CubicSpline,
        _: f32,
        _: SolveState<'_>,
    ) -> Result<Option<LoopReport>, Diverged> {
        Ok(None)
    }
}

/// Bao et al. (2009): WCSPH's predicted velocity corrected by the loop of eqs 11, 12, 15.
#[derive(Debug, Clone)]
pub struct Bao2009 {
    correction: Correction,
    scratch: bao2009_correction::Scratch,
}

impl Bao2009 {
    /// The method with the loop settings `correction` (0 iterations: WCSPH).
    pub fn new(correction: Correction) -> Self {
        Bao2009 {
            correction,
            scratch: Default::default(),
        }
    }
}

/// A loop whose last update is more than twice its first after at least three iterations is
/// diverging (κ above 2, see `sph::stability`): the run stops rather than amplify it.
fn diverging(rep: &LoopReport) -> bool {
    rep.iterations >= 3 && rep.last_max_dp > 2.0 * rep.first_max_dp && rep.last_max_dp > 0.0
}

impl PressureSolver for Bao2009 {
    fn method(&self) -> Method {
        Method::Bao2009
    }

    fn stage(&self) -> &'static str {
        "correction"
    }

    fn solve(
        &mut self,
        ctx: &PairCtx,
        _: &CubicSpline,
        dt: f32,
        state: SolveState<'_>,
    ) -> Result<Option<LoopReport>, Diverged> {
        if self.correction.iterations == 0 {
            return Ok(None);
        }
        let rep = bao2009_correction::correct(
            ctx,
            &self.correction,
            dt,
            state.v,
            state.rho,
            state.p,
            &mut self.scratch,
            |_, _| {},
        );
        if diverging(&rep) {
            let dp = self.scratch.last_dp();
            let particle =
                (0..dp.len()).fold(0, |b, i| if dp[i].abs() > dp[b].abs() { i } else { b });
            return Err(Diverged {
                report: rep,
                particle,
            });
        }
        Ok(Some(rep))
    }

    fn bytes(&self) -> usize {
        self.scratch.bytes()
    }
}

/// Implicit incompressible SPH (Ihmsen et al. 2014), warm-started from the last pressures.
#[derive(Debug, Clone)]
pub struct Iisph {
    settings: IisphSettings,
    scratch: iisph::Scratch,
}

impl Iisph {
    /// The method with the solve settings `settings`.
    pub fn new(settings: IisphSettings) -> Self {
        Iisph {
            settings,
            scratch: Default::default(),
        }
    }
}

impl PressureSolver for Iisph {
    fn method(&self) -> Method {
        Method::Iisph
    }

    fn uses_explicit_forces(&self) -> bool {
        false
    }

    fn stage(&self) -> &'static str {
        "pressure_solve"
    }

    fn solve(
        &mut self,
        ctx: &PairCtx,
        kernel: &CubicSpline,
        dt: f32,
        state: SolveState<'_>,
    ) -> Result<Option<LoopReport>, Diverged> {
        let rep = iisph::advance(
            ctx,
            kernel,
            &self.settings,
            dt,
            state.v,
            state.rho,
            state.p,
            state.id,
            &mut self.scratch,
        );
        Ok(Some(rep))
    }

    fn restore(&mut self, p: &[f32], id: &[u32]) {
        self.scratch.warm_start_from(p, id);
    }

    fn bytes(&self) -> usize {
        self.scratch.bytes()
    }
}
