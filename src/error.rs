//! Error types shared by every stage, and their exit codes.
//!
//! * [`Error::Input`]: bad input (a scene key, a DEM, a mesh, a command-line value). The message
//!   names the file, the place in it, what is wrong and how to fix it. Exit code 1.
//! * [`Error::Unstable`]: the simulation blew up; carries the [`Diagnostic`]. Exit code 3.
//! * [`Error::Interrupted`]: Ctrl-C or SIGTERM stopped a run between steps. Exit code 130.
//! * [`Error::Io`]: an operating-system error on a named path. Exit code 1.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

/// The check a [`Diagnostic`] names, written to run.json and sweep.csv as `non_finite`,
/// `density`, `speed`, `left_domain`, `entered_solid`, `correction_diverged` or
/// `energy_growth`.
#[derive(Debug, Clone, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(from = "String", into = "String")]
pub enum FailedCheck {
    /// NaN or infinity in a position, velocity or density.
    NonFinite,
    /// The density guard: a density too far from rest (a compression limit).
    Density,
    /// A particle faster than the speed limit.
    Speed,
    /// A particle out of the domain.
    LeftDomain,
    /// A particle deeper in a solid than the wall guard repairs.
    EnteredSolid,
    /// The correction loop grew instead of converging.
    CorrectionDiverged,
    /// The kinetic energy grew beyond what gravity and the initial compression supply.
    EnergyGrowth,
    /// A name this version does not know (kept as written, e.g. in an older run.json).
    Other(String),
}

impl FailedCheck {
    /// The known checks.
    pub const KNOWN: [FailedCheck; 7] = [
        FailedCheck::NonFinite,
        FailedCheck::Density,
        FailedCheck::Speed,
        FailedCheck::LeftDomain,
        FailedCheck::EnteredSolid,
        FailedCheck::CorrectionDiverged,
        FailedCheck::EnergyGrowth,
    ];

    /// The name in run.json and sweep.csv.
    pub fn name(&self) -> &str {
        match self {
            FailedCheck::NonFinite => "non_finite",
            FailedCheck::Density => "density",
            FailedCheck::Speed => "speed",
            FailedCheck::LeftDomain => "left_domain",
            FailedCheck::EnteredSolid => "entered_solid",
            FailedCheck::CorrectionDiverged => "correction_diverged",
            FailedCheck::EnergyGrowth => "energy_growth",
            FailedCheck::Other(s) => s,
        }
    }
}

impl From<&str> for FailedCheck {
    fn from(s: &str) -> FailedCheck {
        Self::KNOWN
            .into_iter()
            .find(|c| c.name() == s)
            .unwrap_or_else(|| FailedCheck::Other(s.to_string()))
    }
}

impl From<String> for FailedCheck {
    fn from(s: String) -> FailedCheck {
        FailedCheck::from(s.as_str())
    }
}

impl From<FailedCheck> for String {
    fn from(c: FailedCheck) -> String {
        c.name().to_string()
    }
}

impl std::fmt::Display for FailedCheck {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl PartialEq<&str> for FailedCheck {
    fn eq(&self, other: &&str) -> bool {
        self.name() == *other
    }
}

/// Where and why a simulation stopped being trustworthy.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Diagnostic {
    /// Step number (0-based) at which the check failed.
    pub step: u64,
    /// Simulated time in seconds at that step.
    pub time: f64,
    /// Which check failed.
    pub check: FailedCheck,
    /// Index (original particle id) of the worst particle.
    pub particle: u32,
    /// Its position.
    pub position: [f32; 3],
    /// The offending value (density ratio error, speed, signed distance, ...).
    pub value: f64,
    /// The limit that it exceeded.
    pub limit: f64,
    /// A human-readable explanation with a hint.
    pub message: String,
}

impl std::fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "step {} (t = {:.6} s): check '{}' failed for particle {} at ({:.4}, {:.4}, {:.4}): {}",
            self.step,
            self.time,
            self.check,
            self.particle,
            self.position[0],
            self.position[1],
            self.position[2],
            self.message
        )
    }
}

/// The crate's error type.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Bad input; the message names the file, the place, the problem and the fix.
    #[error("{0}")]
    Input(String),
    /// An I/O error on a path.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The simulation became unstable.
    #[error("simulation unstable: {0}")]
    Unstable(Box<Diagnostic>),
    /// Stopped by Ctrl-C or SIGTERM between two steps (frames so far complete).
    #[error(
        "interrupted at step {step} (t = {time:.6} s); the frames written so far are complete"
    )]
    Interrupted {
        /// Steps taken.
        step: u64,
        /// Simulated time reached (s).
        time: f64,
    },
}

impl From<Box<Diagnostic>> for Error {
    /// A failed step is an unstable run.
    fn from(d: Box<Diagnostic>) -> Self {
        Error::Unstable(d)
    }
}

impl Error {
    /// A bad-input error: `file: place: problem. Fix: fix`.
    pub fn input(
        file: impl AsRef<Path>,
        place: impl std::fmt::Display,
        problem: impl std::fmt::Display,
        fix: impl std::fmt::Display,
    ) -> Self {
        let place = place.to_string();
        let sep = if place.is_empty() { "" } else { ": " };
        Error::Input(format!(
            "{}{sep}{place}: {problem}. Fix: {fix}",
            file.as_ref().display()
        ))
    }

    /// Wrap an I/O error with its path.
    pub fn io(path: impl AsRef<Path>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.as_ref().to_path_buf(),
            source,
        }
    }

    /// Process exit code for this error: 3 for an unstable simulation, 130 for an interrupted
    /// one (the shell's code for SIGINT), 1 otherwise.
    pub fn exit_code(&self) -> i32 {
        match self {
            Error::Unstable(_) => 3,
            Error::Interrupted { .. } => 130,
            _ => 1,
        }
    }
}

/// Result alias used across the crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;
