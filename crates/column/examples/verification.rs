//! Prints the verification tables of docs/column.md:
//! `cargo run --release -p roughbed-column --example verification`.

use column::{solve_steady, spinup, SpinupOptions, Start};
use physics::Case;

fn laminar() -> Case {
    Case::from_toml(include_str!("../../../cases/laminar.toml"), "laminar", &[]).unwrap()
}

fn with(case: &Case, sets: &[String]) -> Case {
    let s: Vec<&str> = sets.iter().map(String::as_str).collect();
    case.with_overrides(&s).unwrap()
}

fn main() {
    println!("## Laminar closure vs half-Poiseuille parabola (cases/laminar.toml)\n");
    println!("max |u − u_exact| / u(H) over the cell centres; order = log2(e_N / e_2N)\n");
    println!("| cells | uniform (β = 0) | order | stretched (β = 2) | order |");
    println!("|---:|---:|---:|---:|---:|");
    let mut prev = [f64::NAN; 2];
    for n in [20, 40, 80, 160, 320] {
        let mut row = format!("| {n} |");
        for (j, beta) in [0.0, 2.0].iter().enumerate() {
            let case = with(
                &laminar(),
                &[
                    format!("column.cells={n}"),
                    format!("column.stretching={beta}"),
                ],
            );
            let s = solve_steady(&case).unwrap();
            let a = case.flow.gravity * case.flow.slope / case.flow.viscosity;
            let hp = case.column_height();
            let exact = |z: f64| {
                let x = z - case.bed.level;
                a * (x * hp - 0.5 * x * x)
            };
            let us = exact(case.flow.depth);
            let e = s
                .grid
                .centres
                .iter()
                .zip(&s.u_cells)
                .map(|(&z, &u)| (u - exact(z)).abs() / us)
                .fold(0.0, f64::max);
            let order = (prev[j] / e).log2();
            row.push_str(&format!(
                " {e:.3e} | {} |",
                if order.is_finite() {
                    format!("{order:.3}")
                } else {
                    "–".into()
                }
            ));
            prev[j] = e;
        }
        println!("{row}");
    }

    let paper = Case::paper();
    println!("\n## Turbulent paper case: grid convergence of q\n");
    let reference = solve_steady(&with(
        &paper,
        &["column.cells=20000".into(), "column.stretching=0".into()],
    ))
    .unwrap();
    println!(
        "reference: 20 000 uniform cells, q = {:.9e} m²/s, u(H) = {:.6} m/s\n",
        reference.summary.q, reference.summary.u_surface
    );
    println!("| grid | cells | q (m²/s) | rel. error q | order | rel. error u(H) | Newton its (+coarse) |");
    println!("|---|---:|---:|---:|---:|---:|---:|");
    for beta in [1.5, 0.0] {
        let mut prev = f64::NAN;
        for n in [50, 100, 200, 400, 800] {
            let s = solve_steady(&with(
                &paper,
                &[
                    format!("column.cells={n}"),
                    format!("column.stretching={beta}"),
                ],
            ))
            .unwrap()
            .summary;
            let e = (s.q - reference.summary.q).abs() / reference.summary.q;
            let order = (prev / e).log2();
            println!(
                "| β = {beta} | {n} | {:.9e} | {e:.2e} | {} | {:.2e} | {} (+{}) |",
                s.q,
                if order.is_finite() {
                    format!("{order:.2}")
                } else {
                    "–".into()
                },
                (s.u_surface - reference.summary.u_surface).abs() / reference.summary.u_surface,
                s.iterations,
                s.iterations_coarse
            );
            prev = e;
        }
    }

    println!(
        "\n## Newton convergence, default grid (scaled residual Σ|R_i|/(g S0 H') per iteration)\n"
    );
    let s = solve_steady(&paper).unwrap();
    println!(
        "fine grid ({} cells): {:?}",
        s.summary.cells,
        s.newton
            .history
            .iter()
            .map(|r| format!("{r:.2e}"))
            .collect::<Vec<_>>()
    );
    println!(
        "coarse-grid iterations of the nested start: {}",
        s.summary.iterations_coarse
    );
    let mut direct = paper.clone();
    direct.column.cells = 64; // no nested start at or below 64 cells
    let d = solve_steady(&direct).unwrap();
    println!(
        "64 cells from the local-equilibrium (log-law) start alone: {} iterations {:?}",
        d.summary.iterations,
        d.newton
            .history
            .iter()
            .map(|r| format!("{r:.2e}"))
            .collect::<Vec<_>>()
    );

    println!("\n## Paper case summary (default grid)\n");
    println!(
        "```json\n{}\n```",
        serde_json::to_string_pretty(&s.summary).unwrap()
    );

    println!("\n## Total stress vs linear law above the drag zone\n");
    let top = paper.drag().top;
    let e = s
        .profile
        .z
        .iter()
        .zip(&s.profile.tau_total)
        .filter(|(z, _)| **z >= top)
        .map(|(&z, &t)| (t - paper.linear_shear_stress(z)).abs())
        .fold(0.0, f64::max);
    println!(
        "max |τ_total − ρ g S0 (H − z)| / τ_b = {:.2e}",
        e / s.summary.tau_b
    );

    println!("\n## Spin-up from rest (paper case, backward Euler)\n");
    println!("| Δt (s) | steps | t_steady (1 % in q) (s) | Newton its |");
    println!("|---:|---:|---:|---:|");
    let base = spinup(&paper, Start::Rest, SpinupOptions::default()).unwrap();
    for k in [0u32, 1, 2] {
        let dt = base.dt / 2f64.powi(k as i32);
        let r = if k == 0 {
            base.clone()
        } else {
            spinup(
                &paper,
                Start::Rest,
                SpinupOptions {
                    dt: Some(dt),
                    ..Default::default()
                },
            )
            .unwrap()
        };
        println!(
            "| {:.4e} | {} | {:.4} | {} |",
            r.dt, r.steps, r.t_steady, r.newton_iterations
        );
    }
    let cn = spinup(
        &paper,
        Start::Rest,
        SpinupOptions {
            theta: 0.5,
            ..Default::default()
        },
    )
    .unwrap();
    println!(
        "| {:.4e} (θ = 0.5) | {} | {:.4} | {} |",
        cn.dt, cn.steps, cn.t_steady, cn.newton_iterations
    );
    let lam = laminar();
    let run = spinup(
        &lam,
        Start::Rest,
        SpinupOptions {
            tolerance: 1e-4,
            ..Default::default()
        },
    )
    .unwrap();
    let qs = run.steady.summary.q;
    let h = &run.history;
    let (a, b) = (&h[h.len() / 2], &h[h.len() - 1]);
    let rate = ((qs - a.q) / (qs - b.q)).ln() / (b.t - a.t);
    let exact =
        lam.flow.viscosity * std::f64::consts::PI.powi(2) / (4.0 * lam.column_height().powi(2));
    println!("\nlaminar spin-up: late decay rate of q_s − q = {rate:.5} 1/s, slowest mode ν π²/(4 H'²) = {exact:.5} 1/s (ratio {:.5})", rate / exact);
}
