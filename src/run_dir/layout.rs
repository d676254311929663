//! The names in a run directory (see docs/architecture.md): the per-frame formats with their
//! folders and extensions, frame file names, and the run's own files. Every writer and reader
//! takes its names from here.

use serde::{Deserialize, Serialize};

/// The manifest.
pub const RUN_JSON: &str = "run.json";
/// One row per step.
pub const STATS_CSV: &str = "stats.csv";
/// ParaView's collection of the `.vtu` frames with their times.
pub const FRAMES_PVD: &str = "frames.pvd";
/// The solver state after the last frame (for `--resume`).
pub const CHECKPOINT_BIN: &str = "checkpoint.bin";
/// One row per probe sample (when the scene has `[[probe]]` gauges).
pub const PROBES_CSV: &str = "probes.csv";
/// Held by the live run.
pub const RUN_LOCK: &str = "run.lock";
/// The terrain's surface for ParaView (3D runs with `vtu`).
pub const TERRAIN_VTP: &str = "terrain.vtp";
/// The obstacle meshes' surface for ParaView (3D runs with `vtu`).
pub const OBSTACLES_VTP: &str = "obstacles.vtp";
/// The POV-Ray folder: frame includes, `scene.pov`, the terrain and obstacle includes.
pub const POV_DIR: &str = "pov";

/// The files a fresh run removes besides the frame folders ([`frame_dirs`]).
pub const RUN_FILES: [&str; 7] = [
    FRAMES_PVD,
    RUN_JSON,
    STATS_CSV,
    TERRAIN_VTP,
    OBSTACLES_VTP,
    CHECKPOINT_BIN,
    PROBES_CSV,
];

/// A per-frame output format, named in `[output] formats`, `--formats` and run.json as
/// `vtu`, `ply`, `pov`, `png`, `surface_vtp`, `surface_obj`, `surface_ply`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(try_from = "String", into = "&'static str")]
pub enum OutputFormat {
    /// VTK XML unstructured grid (`vtk/frame_NNNNN.vtu`, listed in `frames.pvd`).
    Vtu,
    /// Stanford PLY points (`ply/frame_NNNNN.ply`).
    Ply,
    /// POV-Ray include (`pov/frame_NNNNN.inc`).
    Pov,
    /// 2D pressure plot (`png/frame_NNNNN.png`).
    Png,
    /// Fluid surface as VTK PolyData (`surface/frame_NNNNN.vtp`).
    SurfaceVtp,
    /// Fluid surface as Wavefront OBJ (`surface/frame_NNNNN.obj`).
    SurfaceObj,
    /// Fluid surface as PLY (`surface/frame_NNNNN.ply`).
    SurfacePly,
}

impl OutputFormat {
    /// Every format, in the order the docs list them.
    pub const ALL: [OutputFormat; 7] = [
        OutputFormat::Vtu,
        OutputFormat::Ply,
        OutputFormat::Pov,
        OutputFormat::Png,
        OutputFormat::SurfaceVtp,
        OutputFormat::SurfaceObj,
        OutputFormat::SurfacePly,
    ];

    /// The surface-mesh formats (3D runs).
    pub const SURFACES: [OutputFormat; 3] = [
        OutputFormat::SurfaceVtp,
        OutputFormat::SurfaceObj,
        OutputFormat::SurfacePly,
    ];

    /// The name in scenes, on the command line and in run.json.
    pub fn name(self) -> &'static str {
        match self {
            OutputFormat::Vtu => "vtu",
            OutputFormat::Ply => "ply",
            OutputFormat::Pov => "pov",
            OutputFormat::Png => "png",
            OutputFormat::SurfaceVtp => "surface_vtp",
            OutputFormat::SurfaceObj => "surface_obj",
            OutputFormat::SurfacePly => "surface_ply",
        }
    }

    /// The folder of its frame files.
    pub fn dir(self) -> &'static str {
        match self {
            OutputFormat::Vtu => "vtk",
            OutputFormat::Ply => "ply",
            OutputFormat::Pov => "pov",
            OutputFormat::Png => "png",
            _ => "surface",
        }
    }

    /// The extension of its frame files.
    pub fn extension(self) -> &'static str {
        match self {
            OutputFormat::Vtu => "vtu",
            OutputFormat::Ply | OutputFormat::SurfacePly => "ply",
            OutputFormat::Pov => "inc",
            OutputFormat::Png => "png",
            OutputFormat::SurfaceVtp => "vtp",
            OutputFormat::SurfaceObj => "obj",
        }
    }

    /// Whether it is a fluid surface mesh.
    pub fn is_surface(self) -> bool {
        Self::SURFACES.contains(&self)
    }

    /// Whether its files hold the particles and their fields (they can be read back).
    pub fn carries_particles(self) -> bool {
        matches!(self, OutputFormat::Vtu | OutputFormat::Ply)
    }

    /// The format of a particle file by its extension alone (`.vtu`, `.ply`), for a file
    /// given anywhere.
    pub fn of_particle_file(name: &str) -> Option<OutputFormat> {
        match name.rsplit('.').next()? {
            "vtu" => Some(OutputFormat::Vtu),
            "ply" => Some(OutputFormat::Ply),
            _ => None,
        }
    }

    /// The format of a frame file listed in run.json (`vtk/frame_00003.vtu`, ...) when it
    /// holds particles: its folder and extension are those of `vtu` or `ply` (a surface
    /// mesh's `.ply` is not a particle file).
    pub fn of_listed_particle_file(rel: &str) -> Option<OutputFormat> {
        [OutputFormat::Vtu, OutputFormat::Ply]
            .into_iter()
            .find(|f| {
                rel.strip_prefix(f.dir())
                    .and_then(|r| r.strip_prefix('/'))
                    .is_some_and(|r| r.ends_with(&format!(".{}", f.extension())))
            })
    }
}

/// The string side of an enum that has `name()` and every variant in `ALL`: `Display`,
/// `FromStr` (the error `$unknown`, with `{s}` the name given), serde through `String`, and
/// comparison with a name.
macro_rules! named_enum {
    ($t:ty, $unknown:literal) => {
        impl std::fmt::Display for $t {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.name())
            }
        }

        impl std::str::FromStr for $t {
            type Err = String;
            fn from_str(s: &str) -> Result<Self, String> {
                Self::ALL
                    .into_iter()
                    .find(|f| f.name() == s)
                    .ok_or_else(|| format!($unknown, s = s))
            }
        }

        impl TryFrom<String> for $t {
            type Error = String;
            fn try_from(s: String) -> Result<Self, String> {
                s.parse()
            }
        }

        impl From<$t> for &'static str {
            fn from(f: $t) -> &'static str {
                f.name()
            }
        }

        impl PartialEq<&str> for $t {
            fn eq(&self, other: &&str) -> bool {
                self.name() == *other
            }
        }
    };
}
pub(crate) use named_enum;

named_enum!(
    OutputFormat,
    "unknown format '{s}': use any of \"vtu\", \"ply\", \"pov\", \"png\", \"surface_vtp\", \"surface_obj\", \"surface_ply\""
);

/// How every frame file's name begins.
pub const FRAME_PREFIX: &str = "frame_";

/// `frame_NNNNN.<ext>` for frame `index`.
pub fn frame_file_name(index: usize, ext: &str) -> String {
    format!("{FRAME_PREFIX}{index:05}.{ext}")
}

/// The file frame `index` of `format` has, relative to the run directory
/// (`vtk/frame_00003.vtu`, `surface/frame_00003.obj`, ...).
pub fn frame_file(format: OutputFormat, index: usize) -> String {
    format!(
        "{}/{}",
        format.dir(),
        frame_file_name(index, format.extension())
    )
}

/// The frame number of a `frame_NNNNN.<ext>` file name (None for any other name).
pub fn frame_index(file_name: &str) -> Option<usize> {
    file_name
        .strip_prefix(FRAME_PREFIX)
        .and_then(|r| r.split('.').next())
        .and_then(|n| n.parse::<usize>().ok())
}

/// The frame folders a reader looks for stray frames in: every format's folder, once.
pub fn frame_dirs() -> Vec<&'static str> {
    let mut dirs: Vec<&str> = OutputFormat::ALL.iter().map(|f| f.dir()).collect();
    dirs.dedup();
    dirs
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_files_follow_the_layout() {
        for f in OutputFormat::ALL {
            assert_eq!(f.name().parse::<OutputFormat>(), Ok(f));
            let json = serde_json::to_string(&f).unwrap();
            assert_eq!(json, format!("\"{}\"", f.name()));
            assert_eq!(serde_json::from_str::<OutputFormat>(&json).unwrap(), f);
        }
        assert_eq!(frame_file(OutputFormat::Pov, 3), "pov/frame_00003.inc");
        assert_eq!(frame_file(OutputFormat::Vtu, 12), "vtk/frame_00012.vtu");
        assert_eq!(
            frame_file(OutputFormat::SurfacePly, 0),
            "surface/frame_00000.ply"
        );
        assert_eq!(frame_index("frame_00042.vtu"), Some(42));
        assert_eq!(
            OutputFormat::of_listed_particle_file("ply/frame_00001.ply"),
            Some(OutputFormat::Ply)
        );
        assert_eq!(
            OutputFormat::of_listed_particle_file("surface/frame_00001.ply"),
            None
        );
        assert_eq!(frame_index("scene.pov"), None);
        assert_eq!(frame_dirs(), ["vtk", "ply", "pov", "png", "surface"]);
        let e = "obj".parse::<OutputFormat>().unwrap_err();
        assert!(e.contains("unknown format 'obj'"), "{e}");
    }
}
