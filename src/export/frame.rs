//! The plain data a solver hands to exporters: one frame of particles with named fields.

use std::path::PathBuf;

use glam::Vec3A;

/// The values of one per-particle field.
#[derive(Debug, Clone, Copy)]
pub enum FieldData<'a> {
    /// One value per particle.
    Scalar(&'a [f32]),
    /// Three components per particle (z = 0 in 2D).
    Vector(&'a [Vec3A]),
    /// Integer per particle (for example the stable particle id).
    UInt(&'a [u32]),
}

/// A named per-particle field.
#[derive(Debug, Clone, Copy)]
pub struct Field<'a> {
    /// Name as it appears in the files (`velocity`, `pressure`, `density`, `id`, ...).
    pub name: &'a str,
    /// The data, one entry per particle.
    pub data: FieldData<'a>,
}

/// One frame: particle positions and the fields chosen in the scene.
#[derive(Debug, Clone)]
pub struct FrameView<'a> {
    /// Frame number, from 0 at t = 0.
    pub index: usize,
    /// Simulated time of the frame in seconds (exactly index / fps).
    pub time: f64,
    /// Particle positions (z = 0 in 2D).
    pub positions: &'a [Vec3A],
    /// Requested fields.
    pub fields: Vec<Field<'a>>,
}

/// What every sink knows about the run before the first frame.
#[derive(Debug, Clone)]
pub struct RunInfo {
    /// The run directory.
    pub out_dir: PathBuf,
    /// 2 or 3.
    pub dim: usize,
    /// Initial particle spacing in metres.
    pub spacing: f32,
    /// Frames per second.
    pub fps: f64,
    /// Simulation domain (min, max corners).
    pub domain: (Vec3A, Vec3A),
    /// Rest density (kg/m³).
    pub rest_density: f32,
    /// Scene name (file stem).
    pub scene_name: String,
}

/// A receiver of frames. Sinks write each frame completely before returning, so a run that
/// stops early leaves only whole, valid frames behind.
pub trait FrameSink: Send {
    /// Called once before the first frame (create directories, headers).
    fn begin(&mut self, info: &RunInfo) -> crate::Result<()>;
    /// Write one frame; returns the files written, relative to the run directory.
    fn frame(&mut self, frame: &FrameView) -> crate::Result<Vec<String>>;
    /// Called once after the last frame, also after a failure (close collections).
    fn finish(&mut self) -> crate::Result<()>;
}
