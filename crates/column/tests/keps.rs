//! The k-ε closure of the column model against its analytic properties
//! (docs/column.md §7, docs/physics.md §2.1). Each tolerance says why it is
//! what it is; the measured values are in docs/column.md §7 and
//! docs/validation.md §8 (run with `-- --nocapture` to print them).

use column::{solve_steady, spinup, SpinupOptions, Start, Steady};
use physics::Case;

/// C_μ of the standard constants.
const C_MU: f64 = 0.09;

fn keps(base: &Case, sets: &[&str]) -> Case {
    let mut all = vec!["turbulence.model=k-epsilon"];
    all.extend_from_slice(sets);
    base.with_overrides(&all).unwrap()
}

/// A 1 m deep smooth-walled channel, no drag zone, S0 = 10⁻³: u* = 0.099
/// m/s, u* H'/ν0 = 9.9·10⁴ (a high-Reynolds-number flow with a log layer
/// from z+ ≈ 30 to well above z+ = 5000).
fn smooth_deep(cells: usize) -> Case {
    keps(
        &Case::paper(),
        &[
            "bed.drag_coefficient=0",
            "flow.depth=1.0",
            "bed.level=0",
            "turbulence.zero_reference=0",
            "flow.slope=0.001",
            &format!("column.cells={cells}"),
            "column.stretching=3",
        ],
    )
}

/// Least-squares slope of u against ln(z − z_b) over the cell centres with
/// lo < (z − z_b) < hi (m/s).
fn log_slope(case: &Case, s: &Steady, lo: f64, hi: f64) -> (f64, usize) {
    let zb = case.bed.level;
    let pts: Vec<(f64, f64)> = s
        .grid
        .centres
        .iter()
        .zip(&s.u_cells)
        .filter(|(z, _)| **z - zb > lo && **z - zb < hi)
        .map(|(z, u)| ((z - zb).ln(), *u))
        .collect();
    let (x, u): (Vec<f64>, Vec<f64>) = pts.iter().copied().unzip();
    let (slope, _) = physics::numeric::fit_line(&x, &u).expect("points spread in z");
    (slope, pts.len())
}

/// (a) Log law. In the inner layer of the smooth-wall channel,
/// 300 ν0/u* < z − z_b < 0.05 H' (above the wall cell and its neighbours,
/// where the stress is within 5 % of u*²), the slope du/d ln z is within
/// 2 % of u*/κ with κ = 0.41 (the target of docs/validation.md §8); it holds
/// here (measured −1.1 % and −1.3 % on 200 and 800 cells: grid-converged
/// to 0.2 %), and it is not the ideal constant-stress value
/// u*/κ_ε, κ_ε = sqrt((C_2ε − C_1ε) σ_ε sqrt(C_μ)) = 0.433, because the
/// stress falls linearly. Higher up, in 0.1 H' < z < 0.5 H', the standard
/// k-ε has a wake: the slope is 10–20 % above u*/κ (asserted below as a
/// band, measured +14 %); the Nezu–Rodi mixing length has none by
/// construction (docs/physics.md §2.1).
#[test]
fn log_law_slope_in_the_inner_layer() {
    for cells in [200, 800] {
        let case = smooth_deep(cells);
        let s = solve_steady(&case).unwrap();
        let us = case.shear_velocity();
        let nu = case.flow.viscosity;
        let hp = case.column_height();
        let (inner, n_in) = log_slope(&case, &s, 300.0 * nu / us, 0.05 * hp);
        let (outer, n_out) = log_slope(&case, &s, 0.1 * hp, 0.5 * hp);
        // κ of the log law the test compares with: the case's (docs/physics.md §2)
        let kappa = case.turbulence.kappa;
        let (ri, ro) = (inner / (us / kappa), outer / (us / kappa));
        println!(
            "{cells} cells ({} after the wall merge): inner slope / (u*/κ) = {ri:.4} \
             ({n_in} points), 0.1-0.5 H' slope / (u*/κ) = {ro:.4} ({n_out} points), \
             q = {:.6e} m^2/s",
            s.grid.cells(),
            s.summary.q
        );
        assert!(n_in >= 10 && n_out >= 10, "{n_in} {n_out}");
        assert!((ri - 1.0).abs() <= 0.02, "inner slope ratio {ri}");
        assert!(ro > 1.08 && ro < 1.22, "outer slope ratio {ro}");
    }
}

/// (b) Momentum balance: the total stress at every face is the linear law
/// τ = ρ g S0 (H − z) (no drag), including the wall-function stress at
/// the bed; with the paper's drag zone it holds above the zone. The
/// residual tolerance 10⁻⁹ bounds Σ|R^u| by 10⁻⁹ g S0 H', and the stress
/// error at a face is a partial sum of the R^u, so 10⁻⁸ τ_b leaves a
/// margin of 10 for the other two terms of the norm.
#[test]
fn total_stress_is_the_linear_law() {
    for case in [
        smooth_deep(200),
        keps(&Case::paper(), &["bed.drag_coefficient=0"]),
        keps(&Case::paper(), &[]),
    ] {
        let s = solve_steady(&case).unwrap();
        let tau_b = s.summary.tau_b;
        let top = case.bed.level
            + if case.bed.drag_coefficient > 0.0 {
                case.bed.roughness_height
            } else {
                0.0
            };
        let mut worst: f64 = 0.0;
        for (k, &z) in s.profile.z.iter().enumerate() {
            if z + 1e-12 < top {
                continue;
            }
            let err = (s.profile.tau_total[k] - case.linear_shear_stress(z)).abs() / tau_b;
            worst = worst.max(err);
        }
        println!(
            "{}: max |tau - rho g S0 (H - z)| / tau_b = {worst:.2e} (C_d = {})",
            case.name, case.bed.drag_coefficient
        );
        assert!(worst < 1e-8, "{worst}");
    }
}

/// (c) k in the log layer: in local equilibrium (P = ε) of a layer with
/// shear stress τ, k = τ/sqrt(C_μ). The wall cell has k_P = u*²/sqrt(C_μ)
/// up to the stress drop over z_P (0.02 %) and the diffusion of k, within
/// 2 % (measured −0.3 %). In the inner layer 300 ν0/u* < z − z_b <
/// 0.05 H', k is within 3 % of the local τ(z)/sqrt(C_μ) (measured −0.6 to
/// −1.3 %: turbulent transport of k towards the surface, absent from the
/// equilibrium estimate); against the bed value u*²/sqrt(C_μ) it is within
/// 3 % below 0.02 H' (measured −1.2 to −2.7 %; the stress itself falls by
/// 2 % there).
#[test]
fn k_in_the_log_layer() {
    let case = smooth_deep(200);
    let s = solve_steady(&case).unwrap();
    let t = s.turbulence.as_ref().unwrap();
    let us2 = case.shear_velocity().powi(2);
    let eq = us2 / C_MU.sqrt();
    let wall = t.k[0] / eq;
    assert!((wall - 1.0).abs() < 0.02, "{wall}");
    assert!(t.wall_yplus_bed >= 30.0 && t.wall_ystar >= 30.0);
    let (zb, hp) = (case.bed.level, case.column_height());
    let lo = 300.0 * case.flow.viscosity / case.shear_velocity();
    let (mut local_range, mut bed_range) = ((f64::MAX, f64::MIN), (f64::MAX, f64::MIN));
    let mut n = 0;
    for (i, &z) in t.z.iter().enumerate() {
        if z - zb > lo && z - zb < 0.05 * hp {
            let local = case.linear_shear_stress(z) / case.flow.density / C_MU.sqrt();
            let rl = t.k[i] / local;
            local_range = (local_range.0.min(rl), local_range.1.max(rl));
            assert!(
                (rl - 1.0).abs() < 0.03,
                "z = {z}: k / (tau/sqrt(C_mu)) = {rl}"
            );
            if z - zb < 0.02 * hp {
                let rb = t.k[i] / eq;
                bed_range = (bed_range.0.min(rb), bed_range.1.max(rb));
                assert!(
                    (rb - 1.0).abs() < 0.03,
                    "z = {z}: k / (u*^2/sqrt(C_mu)) = {rb}"
                );
            }
            n += 1;
        }
    }
    println!(
        "wall cell: z_P u*/nu = {:.1}, y* = {:.1}, k_P / (u*^2/sqrt(C_mu)) = {wall:.4}; \
         inner layer: k / (tau/sqrt(C_mu)) in [{:.4}, {:.4}], below 0.02 H' \
         k / (u*^2/sqrt(C_mu)) in [{:.4}, {:.4}]",
        t.wall_yplus_bed, t.wall_ystar, local_range.0, local_range.1, bed_range.0, bed_range.1
    );
    assert!(n >= 10, "{n}");
}

/// Positivity and finiteness: k, ε > 0 and every output finite, for the
/// bundled cases and a few grids (the unknowns are ln k and ln ε, so this
/// checks that nothing overflows).
#[test]
fn fields_positive_and_finite() {
    let gravel = Case::from_toml(
        include_str!("../../../cases/gravel-reach.toml"),
        "gravel",
        &[],
    )
    .unwrap();
    let cases = [
        keps(&Case::paper(), &[]),
        keps(&Case::paper(), &["column.cells=20", "column.stretching=0"]),
        keps(
            &Case::paper(),
            &["column.cells=1000", "column.stretching=2"],
        ),
        keps(&Case::paper(), &["flow.depth=0.3"]),
        keps(&gravel, &[]),
    ];
    for case in cases {
        let s = solve_steady(&case).unwrap();
        let t = s.turbulence.as_ref().unwrap();
        assert!(t
            .k
            .iter()
            .chain(&t.epsilon)
            .all(|v| v.is_finite() && *v > 0.0));
        assert!(s.u_cells.iter().all(|v| v.is_finite()));
        assert!(s.summary.q.is_finite() && s.summary.q > 0.0);
        assert!(s.profile.tau_total.iter().all(|v| v.is_finite()));
        assert!(s.summary.residual <= 2e-9, "{}", s.summary.residual);
    }
}

/// (d) Spin-up reaches the steady solution: from rest (seed turbulence)
/// and from 0.7 × the steady state, backward Euler, run to 0.1 % in q; the
/// end state is within 0.5 % of the steady profile (max over the cells,
/// relative to u(H)) — the 0.1 % discharge criterion allows about that
/// much profile difference in the slowest mode.
#[test]
fn spinup_reaches_the_steady_state() {
    let case = keps(&Case::paper(), &[]);
    for start in [Start::Rest, Start::Scaled(0.7)] {
        let run = spinup(
            &case,
            start,
            SpinupOptions {
                tolerance: 1e-3,
                ..Default::default()
            },
        )
        .unwrap();
        let qs = run.steady.summary.q;
        let last = run.history.last().unwrap();
        let end = run.profile_at(last.t);
        let us = run.steady.summary.u_surface;
        let worst = end
            .u
            .iter()
            .zip(&run.steady.profile.u)
            .map(|(a, b)| (a - b).abs() / us)
            .fold(0.0, f64::max);
        println!(
            "{start:?}: t_steady(0.1 %) = {:.3} s, {} steps, q_end/q_s = {:.5}, max |u - u_s|/u(H) = {worst:.2e}",
            run.t_steady,
            run.steps,
            last.q / qs
        );
        assert!(((last.q - qs) / qs).abs() <= 1e-3);
        assert!(worst < 5e-3, "{worst}");
        assert!(run.history.iter().all(|h| h.q.is_finite()));
    }
}

/// (e) Paper case: q with k-ε against the mixing length of the paper
/// (Nezu–Rodi with the paper's z_m). There is no right answer; the k-ε
/// carries momentum into the drag zone by turbulent diffusion and wake
/// production where the mixing length vanishes below z_m, so its q is
/// lower (measured −22.7 %). The test pins the value to within 30 % of the
/// mixing length (a regression bound, not an accuracy claim) and its grid
/// convergence to 0.5 % between 100 and 1000 cells.
#[test]
fn paper_case_discharge_against_the_mixing_length() {
    let ml = solve_steady(&Case::paper()).unwrap().summary;
    let ke = solve_steady(&keps(&Case::paper(), &[])).unwrap().summary;
    let fine = solve_steady(&keps(
        &Case::paper(),
        &["column.cells=1000", "column.stretching=2"],
    ))
    .unwrap()
    .summary;
    let d = ke.q / ml.q - 1.0;
    println!(
        "paper case: q_ml = {:.6e}, q_keps = {:.6e} ({:+.2} %), q_keps(1000 cells) = {:.6e}; \
         U {:.4} vs {:.4} m/s, u(H) {:.4} vs {:.4} m/s, n {:.5} vs {:.5}",
        ml.q,
        ke.q,
        100.0 * d,
        fine.q,
        ke.u_mean,
        ml.u_mean,
        ke.u_surface,
        ml.u_surface,
        ke.manning,
        ml.manning
    );
    assert!(ke.q.is_finite() && ke.q > 0.0);
    assert!(d.abs() < 0.3, "{d}");
    assert!((fine.q / ke.q - 1.0).abs() < 5e-3);
}
