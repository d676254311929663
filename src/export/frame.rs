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
    /// Σ m/ρ of the fluid (m³), where the writer knows it (the surface's volume target).
    pub fluid_volume: Option<f64>,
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
    /// Called instead of [`FrameSink::begin`] when a run resumes after the frames `earlier`
    /// (collections take them up again).
    fn resume(
        &mut self,
        info: &RunInfo,
        _earlier: &[crate::export::manifest::FrameRecord],
    ) -> crate::Result<()> {
        self.begin(info)
    }
}

impl FrameView<'_> {
    /// Error unless every field has one value per particle (`file` is the file being written).
    pub fn validate(&self, file: &std::path::Path) -> crate::Result<()> {
        let n = self.positions.len();
        for f in &self.fields {
            let len = match f.data {
                FieldData::Scalar(v) => v.len(),
                FieldData::Vector(v) => v.len(),
                FieldData::UInt(v) => v.len(),
            };
            if len != n {
                return Err(crate::Error::input(
                    file,
                    format!("frame {} field {}", self.index, f.name),
                    format!("{len} values for {n} particles"),
                    "pass one value per particle",
                ));
            }
        }
        Ok(())
    }

    /// The field called `name`, if the frame has it.
    pub fn field(&self, name: &str) -> Option<FieldData<'_>> {
        self.fields.iter().find(|f| f.name == name).map(|f| f.data)
    }
}

/// Owned values of one per-particle field, as read back from a file.
#[derive(Debug, Clone, PartialEq)]
pub enum FieldValues {
    /// One value per particle.
    Scalar(Vec<f32>),
    /// Three components per particle.
    Vector(Vec<Vec3A>),
    /// Integer per particle.
    UInt(Vec<u32>),
}

impl FieldValues {
    /// Number of particles the field covers.
    pub fn len(&self) -> usize {
        match self {
            FieldValues::Scalar(v) => v.len(),
            FieldValues::Vector(v) => v.len(),
            FieldValues::UInt(v) => v.len(),
        }
    }

    /// Whether the field is empty.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Borrow as [`FieldData`].
    pub fn as_data(&self) -> FieldData<'_> {
        match self {
            FieldValues::Scalar(v) => FieldData::Scalar(v),
            FieldValues::Vector(v) => FieldData::Vector(v),
            FieldValues::UInt(v) => FieldData::UInt(v),
        }
    }

    /// Index and value of the first non-finite number (always `None` for integers).
    pub fn first_non_finite(&self) -> Option<usize> {
        match self {
            FieldValues::Scalar(v) => v.iter().position(|x| !x.is_finite()),
            FieldValues::Vector(v) => v.iter().position(|x| !x.is_finite()),
            FieldValues::UInt(_) => None,
        }
    }
}

impl From<FieldData<'_>> for FieldValues {
    fn from(d: FieldData<'_>) -> Self {
        match d {
            FieldData::Scalar(v) => FieldValues::Scalar(v.to_vec()),
            FieldData::Vector(v) => FieldValues::Vector(v.to_vec()),
            FieldData::UInt(v) => FieldValues::UInt(v.to_vec()),
        }
    }
}

/// A frame read back from a file: positions and named fields (owned).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ParticleFrame {
    /// Particle positions.
    pub positions: Vec<Vec3A>,
    /// Fields in file order.
    pub fields: Vec<(String, FieldValues)>,
    /// Frame time stored in the file, if the format has one (`.vtu` `TimeValue`).
    pub time: Option<f64>,
}

impl ParticleFrame {
    /// Copy a [`FrameView`].
    pub fn from_view(v: &FrameView) -> Self {
        ParticleFrame {
            positions: v.positions.to_vec(),
            fields: v
                .fields
                .iter()
                .map(|f| (f.name.to_string(), f.data.into()))
                .collect(),
            time: Some(v.time),
        }
    }

    /// The field called `name`.
    pub fn field(&self, name: &str) -> Option<&FieldValues> {
        self.fields.iter().find(|(n, _)| n == name).map(|(_, v)| v)
    }

    /// Borrow as a [`FrameView`] with the given index and time.
    pub fn view(&self, index: usize, time: f64) -> FrameView<'_> {
        FrameView {
            index,
            time,
            positions: &self.positions,
            fields: self
                .fields
                .iter()
                .map(|(n, v)| Field {
                    name: n,
                    data: v.as_data(),
                })
                .collect(),
            fluid_volume: None,
        }
    }
}
