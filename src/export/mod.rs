//! Exporters: frames out to ParaView (.vtu + .pvd), PLY and POV-Ray, plus the run manifest.
//! Exporters know nothing of the solver's internals: they receive [`frame::FrameView`]s.

pub mod frame;
pub mod io;
pub mod manifest;
pub mod ply;
pub mod pov;
pub mod pvd;
pub mod shot;
pub mod spec;
pub mod vtk;
pub mod vtk_read;
