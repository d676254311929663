//! User workflows around the pipeline: a scene from a DEM ([`from_dem`]), its cost before it
//! runs ([`cost`]) and a top-down picture of it ([`preview`]). The run directory API that
//! checks a finished shot is [`crate::run_dir`].

pub mod cost;
pub mod from_dem;
pub mod preview;
