//! How long work (a run's frames, an export's frames, a validation's simulated time) tells its
//! caller how far it has got. The library only calls this trait: the command line draws a bar
//! or prints a line every tenth, a library user may log, forward or ignore it ([`Silent`]).

/// Receives the progress of one piece of work, counted in units (frames) out of a total.
pub trait Progress {
    /// The work starts: `total` units to go.
    fn start(&mut self, total: usize) {
        let _ = total;
    }
    /// `done` units are done; `status` says where the work stands (simulated time, step).
    fn update(&mut self, done: usize, status: &str) {
        let _ = (done, status);
    }
    /// The work ended, finished or stopped.
    fn finish(&mut self) {}
}

/// Progress that goes nowhere: the default for library calls.
#[derive(Debug, Clone, Copy, Default)]
pub struct Silent;

impl Progress for Silent {}
