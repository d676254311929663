use pcsph::validate::hydrostatic::*;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let mut s = HydrostaticSetup::for_dim(args[1].parse().unwrap());
    s.duration = args[2].parse().unwrap();
    match run(&s) {
        Ok(r) => println!("{}", serde_json::to_string_pretty(&r).unwrap()),
        Err(e) => println!("{e}"),
    }
}
