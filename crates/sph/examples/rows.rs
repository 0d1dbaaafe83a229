//! Still-water diagnostics: mean z and ρ per lattice row after T seconds.
fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let sets: Vec<&str> = a[1..].iter().map(|s| s.as_str()).collect();
    let mut base = vec![
        "flow.slope=1e-9",
        "turbulence.model=laminar",
        "bed.drag_coefficient=0",
        "sph.init=rest",
    ];
    base.extend(sets);
    let case = physics::Case::paper().with_overrides(&base).unwrap();
    let t_end: f64 = a[0].parse().unwrap();
    let mut s = sph::Solver::new(&case, &|_| 0.0);
    let nx = s.lattice.nx;
    let nz = s.lattice.nz;
    while s.t < t_end {
        s.step(&mut |_| {});
    }
    s.evaluate();
    let p = &s.parts;
    let by = p.by_id();
    for j in 0..nz {
        let (mut zm, mut rm, mut pm, mut um) = (0.0, 0.0, 0.0, 0.0f64);
        for i in 0..nx {
            let k = by[j * nx + i];
            zm += p.z[k];
            rm += p.rho[k];
            pm += s.fields.p[k];
            um = um.max((p.u[k] * p.u[k] + p.w[k] * p.w[k]).sqrt());
        }
        let z0 = case.bed.level + (j as f64 + 0.5) * s.lattice.dz;
        println!(
            "row {j:2} umax {um:.2e} z0 {:.5} z {:.5} dz {:+.2e} rho {:.4} P {:.2} Phyd(z) {:.2}",
            z0,
            zm / nx as f64,
            zm / nx as f64 - z0,
            rm / nx as f64,
            pm / nx as f64,
            1000.0 * 9.81 * (case.flow.depth - zm / nx as f64)
        );
    }
}
