fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let sets: Vec<&str> = a.iter().map(|s| s.as_str()).collect();
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../cases/laminar.toml");
    let case = physics::Case::from_file(std::path::Path::new(path), &sets).unwrap();
    let out = sph::run(&case, &sph::RunOptions::default(), &mut |_| {}).unwrap();
    let g = case.flow.gravity * case.flow.slope / case.flow.viscosity;
    let hh = case.column_height();
    let q = g * hh.powi(3) / 3.0;
    for h in out.history.iter().step_by(25) {
        println!(
            "t {:.2} q/qa {:.4} umax {:.4} spread {:.2e}",
            h.t,
            h.q / q,
            h.u_max,
            h.density_spread
        );
    }
    for k in 0..out.profile.z.len() {
        let zeta = out.profile.z_mean[k] - case.bed.level;
        let exact = g * (zeta * hh - 0.5 * zeta * zeta);
        println!(
            "z {:.5} u {:.5} exact {:.5} ratio {:.4}",
            out.profile.z_mean[k],
            out.profile.u[k],
            exact,
            out.profile.u[k] / exact
        );
    }
    println!("{:?}", out.stats);
}
