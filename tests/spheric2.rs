//! `pcsph validate spheric2` at a coarse spacing (0.06 m, 2880 particles) to 0.6 s: the JSON
//! report has its keys, the impact on the box (P1) comes when the measured one does, and the
//! reservoir gauge H4 starts at the water's 0.55 m and falls.

use pcsph::validate::reference::spheric2_pressure;
use pcsph::validate::spheric2;

/// First time the series exceeds `level`.
fn onset(t: &[f64], v: &[f64], level: f64) -> Option<f64> {
    t.iter().zip(v).find(|(_, &x)| x > level).map(|(&t, _)| t)
}

#[test]
fn coarse_spheric2_hits_the_box_when_the_experiment_does() {
    let dir = tempfile::tempdir().unwrap();
    let run = spheric2::run(
        &spheric2::Spheric2Options {
            spacing: Some(0.06),
            until: Some(0.6),
            ..Default::default()
        },
        &mut pcsph::progress::Silent,
    )
    .unwrap();
    let json = serde_json::to_value(&run.report).unwrap();
    let keys: Vec<&str> = json
        .as_object()
        .unwrap()
        .keys()
        .map(|k| k.as_str())
        .collect();
    assert_eq!(
        keys,
        [
            "density_diffusion",
            "density_error",
            "levels",
            "method",
            "particles",
            "pressures",
            "spacing",
            "volume_change",
            "wall_s"
        ]
    );
    assert_eq!(json["spacing"], 0.06);
    assert_eq!(json["method"], "bao2009");
    assert_eq!(json["particles"], 2880);
    for h in ["H1", "H2", "H3", "H4"] {
        for k in ["rms_m", "exp_mean_m", "sim_mean_m"] {
            assert!(
                json["levels"][h][k].is_number(),
                "{h}.{k}: {}",
                json["levels"][h]
            );
        }
    }
    for p in ["P1", "P2", "P3", "P4", "P5", "P6", "P7", "P8"] {
        for k in [
            "rms_pa",
            "exp_peak_pa",
            "sim_peak_pa",
            "exp_peak_t",
            "sim_peak_t",
        ] {
            assert!(
                json["pressures"][p][k].is_number(),
                "{p}.{k}: {}",
                json["pressures"][p]
            );
        }
    }
    // The scene's pressure options: the density term and density diffusion.
    assert_eq!(json["density_error"], 1.0);
    assert!((json["density_diffusion"].as_f64().unwrap() - 0.1).abs() < 1e-6);
    // The measured P1 passes 1 kPa at 0.394 s (peak 11.2 kPa at 0.415 s). Measured here: the
    // simulated P1 passes 1 kPa at 0.431 s, 0.037 s late (the box is 2.7 particles wide at
    // this spacing). Within 0.06 s of the experiment.
    let exp = spheric2_pressure();
    let exp_onset = onset(&exp.times, exp.column("P1").unwrap(), 1000.0).unwrap();
    let sim_onset = onset(&run.sim.times, run.sim.column("P1").unwrap(), 1000.0).unwrap();
    println!("P1 passes 1 kPa at {sim_onset:.4} s (measured {exp_onset:.4} s)");
    assert!((exp_onset - 0.394).abs() < 1e-3);
    assert!(
        (sim_onset - exp_onset).abs() < 0.06,
        "P1 onset {sim_onset} s vs {exp_onset} s"
    );
    // No tension (the scene's `no_tension`): no sensor reads a negative pressure. Measured
    // without it at this spacing (2026-12-17): P1 down to −11.4 kPa, P5 to −80.2 kPa.
    for p in ["P1", "P2", "P3", "P4", "P5", "P6", "P7", "P8"] {
        let lowest = run
            .sim
            .column(p)
            .unwrap()
            .iter()
            .fold(0.0f64, |m, &v| m.min(v));
        println!("{p}: lowest sample {lowest} Pa");
        assert!(lowest >= 0.0, "{p} reads {lowest} Pa");
    }
    // No pressure on the box before the water arrives (t < 0.3 s).
    let before = run.sim.times.iter().position(|&t| t >= 0.3).unwrap();
    assert!(run.sim.column("P1").unwrap()[..before]
        .iter()
        .all(|&p| p == 0.0));
    // H4: the water at rest (measured here 0.5400 m at t = 0: 9 layers of 0.06 m fit in the
    // 0.55 m column), falling to 0.390 m at 0.6 s (experiment: 0.396 m); RMS measured 0.003 m.
    let h4 = run.sim.column("H4").unwrap();
    println!(
        "H4: {:.4} m at 0, {:.4} m at {} s",
        h4[0],
        h4.last().unwrap(),
        run.end
    );
    assert!((h4[0] - 0.55).abs() < 0.25 * 0.06, "H4 starts at {}", h4[0]);
    assert!(
        *h4.last().unwrap() < 0.45 && *h4.last().unwrap() > 0.35,
        "H4 at 0.6 s: {}",
        h4.last().unwrap()
    );
    assert!(
        json["levels"]["H4"]["rms_m"].as_f64().unwrap() < 0.02,
        "{}",
        json["levels"]["H4"]
    );
    // The PNG of the run decodes at its size.
    let png = dir.path().join("spheric2.png");
    spheric2::write_png(&png, &run).unwrap();
    let img = image::open(&png).unwrap();
    assert_eq!((img.width(), img.height()), (1600, 800));
}
