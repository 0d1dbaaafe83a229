//! Sanity run: `cargo run --release -p roughbed-verify --example sanity -- [--set k=v ...] [--t-end T]`.
//! Starts from init_scale × the 1-D profile and prints q(t) against the 1-D q.
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut sets = Vec::new();
    let mut t_end = None;
    let mut threads = None;
    let mut i = 0;
    while i < args.len() {
        match args[i].as_str() {
            "--set" => {
                sets.push(args[i + 1].clone());
                i += 1;
            }
            "--t-end" => {
                t_end = Some(args[i + 1].parse().unwrap());
                i += 1;
            }
            "--threads" => {
                threads = Some(args[i + 1].parse().unwrap());
                i += 1;
            }
            a => panic!("unknown arg {a}"),
        }
        i += 1;
    }
    let s: Vec<&str> = sets.iter().map(|s| s.as_str()).collect();
    let case = physics::Case::paper().with_overrides(&s).unwrap();
    let steady = column::solve_steady(&case).unwrap();
    let q1 = steady.summary.q;
    let scale = case.sph.init_scale;
    let zs: Vec<(f64, f64)> = (0..=400)
        .map(|k| {
            let z = case.bed.level + case.column_height() * k as f64 / 400.0;
            (z, scale * steady.velocity_at(z))
        })
        .collect();
    let opts = sph::RunOptions {
        init_profile: if case.sph.init == physics::Init::Column {
            Some(zs)
        } else {
            None
        },
        t_end,
        threads,
        ..Default::default()
    };
    let t0 = Instant::now();
    let mut last = -1.0;
    let out = sph::run(&case, &opts, &mut |p| {
        if p.t - last > 0.5 {
            last = p.t;
            eprintln!(
                "t = {:.2} s  q = {:.5e} ({:.3} of 1-D)  {:.2} Mpart-steps/s",
                p.t,
                p.q,
                p.q / q1,
                p.particle_steps_per_second / 1e6
            );
        }
    });
    match out {
        Ok(o) => {
            println!("1-D q = {q1:.5e}");
            for h in o.history.iter().step_by(50) {
                println!(
                    "t {:.2} q/q1d {:.4} umax {:.3} spread {:.2e} dt {:.2e}",
                    h.t,
                    h.q / q1,
                    h.u_max,
                    h.density_spread,
                    h.dt
                );
            }
            let mut num = 0.0;
            let mut den = 0.0;
            for (k, z) in o.profile.z.iter().enumerate() {
                if *z > 0.0 && *z < case.surface_band() && o.profile.u[k].is_finite() {
                    let u1 = steady.velocity_at(*z);
                    num += (o.profile.u[k] - u1).powi(2);
                    den += u1 * u1;
                }
            }
            println!(
                "E_u = {:.4}  q_mean/q1d = {:.4}  trend = {:.4} steady = {}",
                (num / den).sqrt(),
                o.q_mean / q1,
                o.trend,
                o.steady
            );
            println!("z  u_sph  u_1d  tau_model tau_visc tau_re");
            for k in 0..o.profile.z.len() {
                let z = o.profile.z[k];
                println!(
                    "{:.4} {:.4} {:.4} {:.3} {:.3} {:.3}",
                    z,
                    o.profile.u[k],
                    steady.velocity_at(z),
                    o.profile.tau_model[k],
                    o.profile.tau_visc[k],
                    o.profile.tau_reynolds[k]
                );
            }
            println!("plane z  pressure laminar turbulent reynolds total  lin  nu_num");
            let pf = &o.plane_flux;
            for k in 0..pf.z.len() {
                println!(
                    "{:.4} {:.3} {:.3} {:.3} {:.3} {:.3} {:.3} {:.2e}",
                    pf.z[k],
                    pf.pressure[k],
                    pf.laminar[k],
                    pf.turbulent[k],
                    pf.reynolds[k],
                    pf.total[k],
                    case.linear_shear_stress(pf.z[k]),
                    pf.nu_numerical[k]
                );
            }
            println!("stats {:?}", o.stats);
        }
        Err(e) => println!("ERROR: {e}"),
    }
    eprintln!("wall {:.1} s", t0.elapsed().as_secs_f64());
}
