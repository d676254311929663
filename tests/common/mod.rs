//! Synthetic frames shared by the export tests, and a tiny scene shared by the sweep tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use glam::Vec3A;
use pcsph::export::frame::{Field, FieldData, FrameSink, FrameView, RunInfo};
use pcsph::export::pov::PovSink;
use pcsph::export::spec::OutputSpec;

/// Owned particle data for a synthetic frame.
pub struct Synthetic {
    pub positions: Vec<Vec3A>,
    pub velocity: Vec<Vec3A>,
    pub pressure: Vec<f32>,
    pub density: Vec<f32>,
    pub id: Vec<u32>,
}

/// `n` particles on a jittered block in [0, 1]³ (z = 0 when `dim == 2`) with awkward values
/// (negative zero, subnormals, large and tiny numbers) so that bit-exactness is really tested.
pub fn synthetic(n: usize, dim: usize, seed: u32) -> Synthetic {
    let mut s = seed.wrapping_mul(2654435761).wrapping_add(12345);
    let mut rnd = move || {
        s ^= s << 13;
        s ^= s >> 17;
        s ^= s << 5;
        (s as f32) / (u32::MAX as f32)
    };
    let mut out = Synthetic {
        positions: Vec::with_capacity(n),
        velocity: Vec::with_capacity(n),
        pressure: Vec::with_capacity(n),
        density: Vec::with_capacity(n),
        id: Vec::with_capacity(n),
    };
    for i in 0..n {
        let z = if dim == 2 { 0.0 } else { rnd() };
        out.positions.push(Vec3A::new(rnd(), rnd(), z));
        out.velocity
            .push(Vec3A::new(rnd() - 0.5, -0.0, (rnd() - 0.5) * 1e-30));
        out.pressure.push(match i % 4 {
            0 => 1.0e-40,
            1 => 12345.678,
            2 => -0.0,
            _ => rnd() * 5000.0,
        });
        out.density.push(1000.0 + rnd());
        out.id.push((n - i) as u32 * 7);
    }
    out
}

impl Synthetic {
    /// View with the given fields (names from velocity, pressure, density, id).
    pub fn view<'a>(&'a self, index: usize, time: f64, fields: &[&'a str]) -> FrameView<'a> {
        let fields = fields
            .iter()
            .map(|&name| Field {
                name,
                data: match name {
                    "velocity" => FieldData::Vector(&self.velocity),
                    "pressure" => FieldData::Scalar(&self.pressure),
                    "density" => FieldData::Scalar(&self.density),
                    "id" => FieldData::UInt(&self.id),
                    _ => panic!("unknown test field {name}"),
                },
            })
            .collect();
        FrameView {
            index,
            time,
            positions: &self.positions,
            fields,
            fluid_volume: None,
        }
    }
}

/// Bit patterns of 3-vectors.
pub fn bits3(v: &[Vec3A]) -> Vec<[u32; 3]> {
    v.iter()
        .map(|p| [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()])
        .collect()
}

/// Bit patterns of floats.
pub fn bits(v: &[f32]) -> Vec<u32> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// A 3D run in `out_dir` at `spacing` (domain 1 × 0.5 × 0.5 m, 25 fps, water).
pub fn run_info_3d(out_dir: &Path, spacing: f32, scene_name: &str) -> RunInfo {
    RunInfo {
        out_dir: out_dir.to_path_buf(),
        dim: 3,
        spacing,
        fps: 25.0,
        domain: (Vec3A::ZERO, Vec3A::new(1.0, 0.5, 0.5)),
        rest_density: 1000.0,
        scene_name: scene_name.into(),
    }
}

/// Frame 0 of `positions` through a [`PovSink`] of `spec`: the path of `pov/frame_00000.inc`.
pub fn write_pov_frame(info: &RunInfo, spec: &OutputSpec, positions: &[Vec3A]) -> PathBuf {
    let mut sink = PovSink::new(spec, info);
    sink.begin(info).unwrap();
    let files = sink
        .frame(&FrameView {
            index: 0,
            time: 0.0,
            positions,
            fields: vec![],
            fluid_volume: None,
        })
        .unwrap();
    assert_eq!(files, vec!["pov/frame_00000.inc".to_string()]);
    sink.finish().unwrap();
    info.out_dir.join(&files[0])
}

/// Run `cmd`, assert it succeeded, and return its stdout and stderr.
pub fn run_ok(cmd: &mut std::process::Command) -> String {
    let out = cmd.output().expect("pcsph runs");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.status.success(), "{cmd:?} failed:\n{text}");
    text
}

/// 10 × 10 particles at rest in a 0.5 m tank (2D, dx = 0.05 m, c = 30 m/s, bao2009, dt = 2e-4 s,
/// to 0.06 s): the smallest scene a sweep runs in a second.
pub const TINY_TANK: &str = r#"
name = "tiny_tank"
dim = 2
[domain]
min = [0.0, 0.0]
max = [0.5, 1.0]
[[fluid]]
min = [0.0, 0.0]
max = [0.5, 0.5]
[[boundary]]
type = "tank"
min = [0.0, 0.0]
max = [0.5, 1.0]
[physics]
sound_speed = 30
artificial_viscosity = 0.02
[solver]
spacing = 0.05
dt = 2e-4
[frames]
fps = 50
end = 0.06
"#;

/// The `pcsph` binary under test, as a command to add arguments to.
pub fn pcsph() -> std::process::Command {
    std::process::Command::new(env!("CARGO_BIN_EXE_pcsph"))
}

/// Run the `pcsph` binary with `args` and collect its exit status and output.
pub fn pcsph_output(args: &[&str]) -> std::process::Output {
    pcsph().args(args).output().expect("the pcsph binary runs")
}
