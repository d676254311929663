//! Pressure and water-level probes (`[[probe]]` in a scene), sampled during a run into
//! `probes.csv`, as hydraulics users know them from DualSPHysics' gauges.
//!
//! * `kind = "pressure"`: the Shepard-normalised kernel interpolation of the fluid's pressure at
//!   `point`, Σ_j p_j W(x − x_j) / Σ_j W(x − x_j) over the particles within the kernel support
//!   2h. With no particle within the support the sample is 0 (gauge pressure: the probe is in
//!   air).
//! * `kind = "level"`: the free-surface elevation above a horizontal point (`point = [x]` in 2D,
//!   `[x, y]` in 3D; a further vertical coordinate sets the bottom of the gauge, default the
//!   domain's floor): the highest elevation z where the kernel-interpolated colour
//!   c(z) = Σ_j (m_j/ρ_j) W(x − x_j) is at least ½ (as DualSPHysics' MeasureTool with its
//!   default mass threshold). The vertical is scanned downwards from the highest particle of the
//!   gauge's column in steps of dx/4 and the crossing is bisected to dx/4096. A dry gauge (no
//!   elevation with c ≥ ½) reads its bottom.
//!
//! Sampling times: every probe of a scene shares one interval `every` (probes.csv has one time
//! column). Without `every` every step is sampled; with it, the first step that ends at or past
//! each multiple of `every` (a step is never shortened for a probe, so adding probes does not
//! change the run). The initial state (t = 0) is the first row.
//!
//! Sums run over the particles in their (deterministic) array order, in f64, on one thread per
//! probe: the samples are the same for any thread count.

pub mod sample;
pub mod table;

use glam::Vec3A;
use serde::{Deserialize, Serialize};

pub use table::{ProbeTable, ProbeWriter};

/// What a probe measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ProbeKind {
    /// Kernel-interpolated pressure at a point (Pa).
    Pressure,
    /// Free-surface elevation above a horizontal point (m).
    Level,
}

impl ProbeKind {
    /// The scene and run.json name.
    pub fn name(self) -> &'static str {
        match self {
            ProbeKind::Pressure => "pressure",
            ProbeKind::Level => "level",
        }
    }
}

/// One probe of a scene, validated.
#[derive(Debug, Clone, PartialEq)]
pub struct Probe {
    /// Column name in probes.csv.
    pub name: String,
    /// What it measures.
    pub kind: ProbeKind,
    /// Pressure: the sampling point. Level: the gauge's horizontal position, with the bottom of
    /// the gauge as its vertical coordinate.
    pub point: Vec3A,
}

/// The probes of a scene and their sampling interval.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ProbeSet {
    /// The probes, in scene order (the columns of probes.csv).
    pub probes: Vec<Probe>,
    /// Sampling interval (s); 0 = every step.
    pub every: f64,
}

impl ProbeSet {
    /// Whether the scene has no probe.
    pub fn is_empty(&self) -> bool {
        self.probes.is_empty()
    }

    /// Whether a step from `t_prev` to `t` takes a sample: every step with `every = 0`,
    /// otherwise when the step reaches or passes a multiple of `every` (a function of the two
    /// times only, so a resumed run samples where the uninterrupted one did).
    pub fn due(&self, t_prev: f64, t: f64) -> bool {
        self.every <= 0.0 || interval_index(t, self.every) > interval_index(t_prev, self.every)
    }

    /// Every probe's value in the solver's current state, in order.
    pub fn sample(&self, solver: &crate::sph::solver::Solver) -> Vec<f64> {
        self.probes
            .iter()
            .map(|p| sample::sample(p, solver))
            .collect()
    }

    /// What run.json records.
    pub fn manifest(&self, dim: usize) -> ProbeManifest {
        ProbeManifest {
            file: FILE.into(),
            every: self.every,
            columns: self
                .probes
                .iter()
                .map(|p| ProbeColumn {
                    name: p.name.clone(),
                    kind: p.kind,
                    point: p.point.to_array()[..dim]
                        .iter()
                        .map(|&c| c as f64)
                        .collect(),
                })
                .collect(),
        }
    }
}

/// The index of the sampling interval that `t` has reached (times within 1e-9 s of a multiple
/// count as reaching it, as frame times do).
pub fn interval_index(t: f64, every: f64) -> i64 {
    (t / every + 1e-9).floor() as i64
}

/// The probe file's name in a run directory.
pub const FILE: &str = "probes.csv";

/// `run.json`'s `probes` entry.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ProbeManifest {
    /// The file, relative to the run directory (`probes.csv`).
    pub file: String,
    /// Sampling interval (s); 0 = every step.
    pub every: f64,
    /// One entry per column after `time`, in order.
    pub columns: Vec<ProbeColumn>,
}

/// One probe column as recorded in run.json.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ProbeColumn {
    /// Column name.
    pub name: String,
    /// `pressure` (Pa) or `level` (m).
    pub kind: ProbeKind,
    /// The point as given in the scene (for a level gauge: its horizontal position and bottom).
    pub point: Vec<f64>,
}
