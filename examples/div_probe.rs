fn main() {
    for ex in ['a', 'b'] {
        for (c, dt, om) in [(40.0, 0.001, 0.5), (5.0, 0.008, 0.5), (40.0, 0.001, 1.0)] {
            let s = pcsph::validate::divergence::DivergenceSetup {
                example: ex,
                c,
                dt,
                relax_velocity: om,
                ..Default::default()
            };
            let r = pcsph::validate::divergence::run(&s);
            let m0 = r.max_div[0];
            let s0 = r.sum_sq_div[0];
            println!("{ex} c={c} dt={dt} Om={om} kappa={:.3} max {:?} ratios {:?} sumsq {:?} ratios {:?}", r.kappa_max, r.max_div, r.max_div.iter().map(|m| m/m0).collect::<Vec<_>>(), r.sum_sq_div, r.sum_sq_div.iter().map(|m| m/s0).collect::<Vec<_>>());
        }
    }
}
