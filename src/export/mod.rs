//! Exporters: frames out to ParaView (.vtu + .pvd), PLY and POV-Ray, plus the run manifest.
//! Exporters know nothing of the solver's internals: they receive [`frame::FrameView`]s.

pub mod frame;
pub mod manifest;
pub mod spec;

/// The sinks for the formats in `spec` (placeholder until the writers land).
pub fn make_sinks(
    _spec: &spec::OutputSpec,
    _info: &frame::RunInfo,
) -> crate::Result<Vec<Box<dyn frame::FrameSink>>> {
    Ok(Vec::new())
}

/// Figure-1-like velocity plot of the divergence test (placeholder until the plotter lands).
pub fn plot_divergence(
    _path: &std::path::Path,
    _r: &crate::validate::divergence::DivergenceReport,
) -> crate::Result<()> {
    Ok(())
}
