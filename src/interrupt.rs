//! Ctrl-C / SIGTERM during a run: the run stops between two steps, writes the frames so far
//! completely, marks `run.json` as `interrupted` and exits with code 130 (a killed run would
//! leave `running` behind, and a half-written frame).
//!
//! The handler only sets a flag; [`crate::pipeline::run`] polls it once per step.

use std::sync::atomic::{AtomicBool, Ordering};

static REQUESTED: AtomicBool = AtomicBool::new(false);

/// Install the handler for SIGINT and SIGTERM (once per process; later calls do nothing).
pub fn install() {
    static INSTALLED: std::sync::Once = std::sync::Once::new();
    INSTALLED.call_once(|| {
        // A second Ctrl-C while the run winds down is ignored: the frames must stay complete.
        let _ = ctrlc::set_handler(request);
    });
}

/// Ask the running simulation to stop (what the signal handler does).
pub fn request() {
    REQUESTED.store(true, Ordering::SeqCst);
}

/// True once a stop was asked for.
pub fn requested() -> bool {
    REQUESTED.load(Ordering::SeqCst)
}
