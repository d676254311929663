//! The `[output]` table of a scene: which formats and which fields to write.

use serde::{Deserialize, Serialize};

/// Output formats and fields chosen in the scene (`[output]`).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Formats to write: any of `vtu`, `ply`, `pov`, `png` (2D pressure plots).
    #[serde(default = "default_formats")]
    pub formats: Vec<String>,
    /// Per-particle fields to write: any of `velocity`, `pressure`, `density`, `id`.
    #[serde(default = "default_fields")]
    pub fields: Vec<String>,
}

fn default_formats() -> Vec<String> {
    vec!["vtu".into(), "ply".into()]
}

fn default_fields() -> Vec<String> {
    vec!["velocity".into(), "pressure".into(), "density".into()]
}

impl Default for OutputSpec {
    fn default() -> Self {
        OutputSpec {
            formats: default_formats(),
            fields: default_fields(),
        }
    }
}
