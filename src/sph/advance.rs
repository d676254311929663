//! The frame loop's rules, in one place: how many frames a run of a given length has, and how
//! the solver steps up to a frame time and lands on it exactly.

use super::solver::{Solver, StepReport};
use crate::error::Diagnostic;

/// Frames after the first (at t = 0) of a run to `end` at `fps`: the last frame is the last
/// multiple of 1/fps not beyond `end` (within 1e-9, so `end = 0.72` at 50 fps has 36).
pub fn frame_count(end: f64, fps: f64) -> usize {
    (end * fps + 1e-9).floor() as usize
}

/// Time of frame `k` at `fps`.
pub fn frame_time(k: usize, fps: f64) -> f64 {
    k as f64 / fps
}

impl Solver {
    /// Step until the simulated time reaches `t`: each step takes the step size the solver
    /// prefers, shortened so the last one lands on `t` (and the time is set to exactly `t`
    /// once within 1e-9 of it, so frame times do not drift). `before_step` runs before every
    /// step (e.g. to honour Ctrl-C), `after_step` after every successful one; the first error
    /// of either, or the step's diagnostic, ends the advance.
    pub fn advance_to<E: From<Box<Diagnostic>>>(
        &mut self,
        t: f64,
        mut before_step: impl FnMut(&Solver) -> Result<(), E>,
        mut after_step: impl FnMut(&mut Solver, &StepReport) -> Result<(), E>,
    ) -> Result<(), E> {
        while self.time < t - 1e-9 {
            before_step(self)?;
            let dt = self.preferred_dt().min(t - self.time);
            let rep = self.step(dt)?;
            if (t - self.time).abs() < 1e-9 {
                self.time = t;
            }
            after_step(self, &rep)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_stop_at_the_last_multiple_not_beyond_the_end() {
        assert_eq!(frame_count(0.72, 50.0), 36);
        assert_eq!(frame_count(0.73, 50.0), 36);
        assert_eq!(frame_count(0.7399, 50.0), 36);
        assert_eq!(frame_count(0.74, 50.0), 37);
        assert_eq!(frame_count(0.0, 50.0), 0);
        // 4.64 s at 25 fps: 4.64 · 25 = 115.99999999999999 in floating point.
        assert_eq!(frame_count(4.64, 25.0), 116);
    }
}
