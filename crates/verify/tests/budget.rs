//! Momentum budget on a CI-sized paper-case run (d_p = 4 mm, default
//! scheme, started from the 1-D profile):
//! * plane-flux total (pressure + laminar + turbulent pairs + resolved
//!   −ρ⟨u′w′⟩) against ρ g S0 (H − z) above the drag zone;
//! * drag-zone balance: −∫ρ⟨drag⟩dz + τ_bed(plane flux at z_b) + ρ0 dq/dt
//!   = ρ g S0 (H − z_b);
//! * SPS modelled stress ≪ mixing-length modelled stress at mid-depth.

use std::sync::OnceLock;

use physics::Case;

fn case(model: &str) -> Case {
    Case::paper()
        .with_overrides(&[
            "sph.particle_spacing=0.004",
            &format!("turbulence.model={model}"),
            "sph.init=column",
            "sph.init_scale=1.0",
            "sph.t_end=1.5",
            "sph.average_from=0.5",
            "sph.sample_every=0.01",
        ])
        .unwrap()
}

fn run(model: &str) -> (Case, sph::RunOutput) {
    let c = case(model);
    // the 1-D profile of the mixing-length case seeds both runs
    let steady = column::solve_steady(&case("mixing-length")).unwrap();
    let table: Vec<(f64, f64)> = (0..=200)
        .map(|k| {
            let z = c.bed.level + c.column_height() * k as f64 / 200.0;
            (z, steady.velocity_at(z))
        })
        .collect();
    let out = sph::run(
        &c,
        &sph::RunOptions {
            init_profile: Some(table),
            ..Default::default()
        },
        &mut |_| {},
    )
    .unwrap();
    (c, out)
}

fn mixing_length() -> &'static (Case, sph::RunOutput) {
    static RUN: OnceLock<(Case, sph::RunOutput)> = OnceLock::new();
    RUN.get_or_init(|| run("mixing-length"))
}

#[test]
fn plane_flux_total_matches_linear_law() {
    let (c, out) = mixing_length();
    let pf = &out.plane_flux;
    let top_drag = c.drag_top();
    // unsteady term ρ0 d/dt ∫_z^H ⟨u⟩ dz from the drift windows
    let dp = c.sph.particle_spacing;
    let windows: Vec<&sph::WindowProfile> = out
        .windows
        .iter()
        .filter(|w| w.t1 <= c.sph.t_end + 1e-9)
        .collect();
    assert!(windows.len() >= 3, "too few complete windows");
    let tm: Vec<f64> = windows.iter().map(|w| 0.5 * (w.t0 + w.t1)).collect();
    let rate_above = |k: usize| {
        let m: Vec<f64> = windows
            .iter()
            .map(|w| {
                (k..w.u.len())
                    .map(|j| {
                        let lo = c.bed.level + j as f64 * dp;
                        // an empty bin (no fluid there in that window) holds no momentum
                        let u = if w.u[j].is_finite() { w.u[j] } else { 0.0 };
                        u * ((lo + dp).min(c.flow.depth) - lo)
                    })
                    .sum::<f64>()
            })
            .collect();
        physics::numeric::fit_line(&tm, &m)
            .expect("windows at distinct times")
            .0
    };
    let (mut num, mut den) = (0.0, 0.0);
    for k in 0..pf.z.len() {
        let z = pf.z[k];
        if z < top_drag || z > c.surface_band() {
            continue;
        }
        let unsteady = c.flow.density * rate_above(k);
        let lin = c.linear_shear_stress(z) - unsteady;
        eprintln!(
            "z {z:.3}: total {:.3} (p {:.3} lam {:.3} turb {:.3} re {:.3}) lin - unsteady {lin:.3} (unsteady {unsteady:.3})",
            pf.total[k], pf.pressure[k], pf.laminar[k], pf.turbulent[k], pf.reynolds[k]
        );
        num += (pf.total[k] - lin).powi(2);
        den += lin * lin;
    }
    let e = (num / den).sqrt();
    eprintln!("E_tau(plane flux) = {e:.4}, trend {:.4}", out.trend);
    // the flow is not steady after 1.5 s, so the budget includes the rate of
    // change of the momentum above each plane, ρ0 d/dt ∫_z^H ⟨u⟩ dz, fitted
    // over four 0.25 s windows (its noise sets the tolerance)
    assert!(e < 0.06, "plane-flux total vs linear law: E = {e}");
}

#[test]
fn drag_zone_balances_driving_force() {
    let (c, out) = mixing_length();
    let p = &out.profile;
    let mut drag = 0.0;
    for k in 0..p.z.len() {
        let lo = c.bed.level + k as f64 * c.sph.particle_spacing;
        let hi = (lo + c.sph.particle_spacing).min(c.flow.depth);
        if p.drag[k].is_finite() {
            drag += c.flow.density * p.drag[k] * (hi - lo);
        }
    }
    let tau_bed = out.plane_flux.total[0];
    // unsteady term ρ0 dq/dt from the history over the averaging window
    let (tr, qm) = (out.trend, out.q_mean);
    let dqdt = tr * qm / (c.sph.t_end - c.sph.average_from);
    let drive = c.linear_shear_stress(c.bed.level);
    let resid = drive + drag - tau_bed - c.flow.density * dqdt;
    eprintln!(
        "drive {drive:.3} Pa, drag {:.3} Pa, bed {tau_bed:.3} Pa, rho dq/dt {:.3} Pa, residual {resid:.3}",
        -drag,
        c.flow.density * dqdt
    );
    assert!(
        resid.abs() < 0.05 * drive,
        "drag-zone balance off by {resid} Pa"
    );
}

#[test]
fn sps_stress_far_below_mixing_length() {
    let (_, ml) = mixing_length();
    let (c, sps) = run("sps");
    let (mut a, mut b) = (0.0, 0.0);
    for k in 0..ml.profile.z.len() {
        let z = ml.profile.z[k];
        if z > 0.01 && z < 0.03 {
            a += ml.profile.tau_model[k];
            b += sps.profile.tau_model[k];
        }
    }
    let ratio = b / a;
    eprintln!(
        "SPS / mixing-length modelled stress (10-30 mm) = {ratio:.4}; SPS trend {:.3}",
        sps.trend
    );
    let _ = c;
    assert!(ratio < 0.2, "ratio {ratio}");
}
